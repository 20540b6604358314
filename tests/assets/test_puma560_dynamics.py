"""PUMA 560 model (armbench/assets/puma560) against published dynamics.

The references are the Robotics Toolbox for Python 1.5.0 `Puma560` values in
shared/reference/anchors.md §2.1 (printed to 4 decimals) and the simplified numeric model of Galhano
(1992), Table 2.2, implemented below.
"""

from pathlib import Path

import mujoco
import numpy as np
import pytest
from galhano_table_2_2 import TABLE_2_2_OFFSET, table_2_2
from mujoco_reference import inverse_dynamics

ASSET_DIR = Path(__file__).parents[2] / "armbench" / "assets" / "puma560"
JOINTS = (
    "waist_joint",
    "shoulder_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
G_ACC = 9.81

# --- Published parameters (Corke & Armstrong-Helouvry 1994 as in RTB 1.5.0; anchors.md §2.1). ---
GEAR = np.array([-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686])
TC_POS = np.array([0.395, 0.126, 0.132, 11.2e-3, 9.26e-3, 3.96e-3])  # motor Coulomb, qd > 0, N m
TC_NEG = np.array(
    [-0.435, -0.071, -0.105, -16.9e-3, -14.5e-3, -10.5e-3]
)  # motor Coulomb, qd < 0, N m
A2, A3, D3, D4 = 0.4318, 0.0203, 0.15005, 0.4318
MASS = np.array([0.0, 17.4, 4.8, 0.82, 0.34, 0.09])
R2 = np.array([-0.3638, 0.006, 0.2275])  # link-2 COM in DH frame 2, m
R3 = np.array([-0.0203, -0.0141, 0.070])
R4 = np.array([0.0, 0.019, 0.0])
I2 = np.array([0.13, 0.524, 0.539])  # link-2 principal inertia about the COM, kg m^2
SOURCE_IZZ3 = 0.0125  # raised to 0.0205 in the model (triangle inequality)
SOURCE_LINK1 = (
    0.0,
    np.array([0.0, 0.35, 0.0]),
)  # m1 = 0, I1; the model uses 0.001 kg, (0.175, 0.35, 0.175)

# --- RTB 1.5.0 golden values (anchors.md §2.1), 4 decimals. ---
GRAVLOAD = {
    "qz": [0, 37.4837, 0.2489, 0, 0, 0],
    "qr": [0, -0.7752, 0.2489, 0, 0, 0],
    "qs": [0, 46.0069, 8.7722, 0, 0.0283, 0],
    "qn": [0, 31.6399, 6.0351, 0, 0.0283, 0],
}
INERTIA_QZ_DIAGONAL = [3.9611, 4.4566, 0.9387, 0.1924, 0.1713, 0.1941]
INERTIA_QN = [
    [3.6594, -0.4044, 0.1006, -0.0025, 0, 0],
    [-0.4044, 4.4137, 0.3509, 0, 0.0024, 0],
    [0.1006, 0.3509, 0.9378, 0, 0.0015, 0],
    [-0.0025, 0, 0, 0.1925, 0, 0],
    [0, 0.0024, 0.0015, 0, 0.1713, 0],
    [0, 0, 0, 0, 0, 0.1941],
]
RNE_QD = np.array([0.5, -0.3, 0.2, 0.1, -0.1, 0.2])
RNE_QDD = np.array([1, 0.5, -0.5, 0.2, 0.1, -0.3])
RNE_FRICTIONLESS = [3.6236, 33.3933, 5.7175, 0.0357, 0.0457, -0.0582]
RNE_WITH_FRICTION = [31.2559, 22.8893, 13.6028, 0.9285, -1.0399, 0.2886]
FRICTION_AT_RNE_QD = [-27.6323, 10.5039, -7.8853, -0.8928, 1.0856, -0.3468]
# Half a unit in the 4th printed decimal; the unrounded values agree with MuJoCo to ~1e-10.
PRINTED_ATOL = 5e-5 + 1e-9

# The part of the toolbox's asymmetric Coulomb friction that the symmetric `frictionloss` leaves
# out. For qd != 0, -|G| Tc(sign qd) = -|G| (Tc+ - Tc-)/2 sign(qd) - |G| (Tc+ + Tc-)/2, and the
# last term is a constant.
COULOMB_RESIDUAL = -np.abs(GEAR) * (TC_POS + TC_NEG) / 2


def _load(name: str = "puma560.xml") -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSET_DIR / name))


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    """Returns the robot as shipped."""
    return _load()


@pytest.fixture(scope="module")
def source_model() -> mujoco.MjModel:
    """The model with the source's own link-1 and link-3 data put back after compiling.

    The compiler refuses these values (a moving body without mass; Ixx + Izz < Iyy), but the
    dynamics routines evaluate them, which isolates the effect of the two data fixes.
    """
    source = _load()
    trunk, forearm = source.body("trunk_link").id, source.body("forearm_link").id
    source.body_mass[trunk], source.body_inertia[trunk] = SOURCE_LINK1
    source.body_inertia[forearm, 2] = SOURCE_IZZ3
    return source


def _mass_matrix(model: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    return mass


def _bias(model: mujoco.MjModel, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Returns C(q, qd) qd + g(q), N m."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = q, qd
    mujoco.mj_forward(model, data)
    return data.qfrc_bias.copy()




def _izz3_fix_torque(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Returns the torque the Izz3 raise adds, from its closed form.

    Izz3 is the inertia about the forearm axis z3. Only the waist turns the forearm about that axis
    (joints 2 and 3 are perpendicular to it), with rate qd1 cos(q2 + q3), so the fix adds the
    kinetic energy T = dI/2 (qd1 c23)^2 and, by Lagrange, these torques.
    """
    delta = 0.0205 - SOURCE_IZZ3
    c23, s23 = np.cos(q[1] + q[2]), np.sin(q[1] + q[2])
    torque = np.zeros(6)
    torque[0] = delta * (c23**2 * qdd[0] - 2.0 * c23 * s23 * (qd[1] + qd[2]) * qd[0])
    torque[1] = torque[2] = delta * c23 * s23 * qd[0] ** 2
    return torque


def _random_states(count: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (count, 6)),
        rng.uniform(-1.0, 1.0, (count, 6)),
        rng.uniform(-1.0, 1.0, (count, 6)),
    )


# ---------------------------------------------------------------------------------------------
# The model file itself.


def test_joints_and_actuators_follow_the_naming_scheme(model):
    """Joints are <part>_joint in DH order, each driven by a gear-1 motor named <part>."""
    assert [model.joint(i).name for i in range(model.njnt)] == list(JOINTS)
    for i, joint in enumerate(JOINTS):
        actuator = model.actuator(i)
        assert actuator.name == joint.removesuffix("_joint")
        assert model.joint(actuator.trnid[0]).name == joint
        assert actuator.gear[0] == 1.0


def test_robot_geoms_never_collide(model):
    """All robot geoms have contype = conaffinity = 0, so the arm is simulated contact-free."""
    assert not np.any(model.geom_contype) and not np.any(model.geom_conaffinity)


def test_torque_limits_are_the_akb_maximum_joint_torques(model):
    """The ctrlrange is +-(97.6, 186.4, 89.4, 24.2, 20.1, 21.3) N m (AKB 1986, Table 7)."""
    limit = np.array([97.6, 186.4, 89.4, 24.2, 20.1, 21.3])
    np.testing.assert_array_equal(model.actuator_ctrlrange, np.column_stack([-limit, limit]))


def test_joint_parameters_are_the_published_drive_data(model):
    """The armature is G^2 Jm, damping = G^2 B, frictionloss = mean |G| Tc, range = qlim."""
    jm = np.array([200e-6] * 3 + [33e-6] * 3)
    b = np.array([1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6])
    qlim = np.radians([[-160, 160], [-45, 225], [-225, 45], [-110, 170], [-100, 100], [-266, 266]])
    # The XML carries 10 significant digits (8 for the ranges).
    np.testing.assert_allclose(model.dof_armature, GEAR**2 * jm, rtol=1e-9, err_msg="armature")
    np.testing.assert_allclose(model.dof_damping, GEAR**2 * b, rtol=1e-9, err_msg="damping")
    np.testing.assert_allclose(
        model.dof_frictionloss,
        np.abs(GEAR) * (TC_POS - TC_NEG) / 2,
        rtol=1e-9,
        err_msg="frictionloss",
    )
    np.testing.assert_allclose(model.jnt_range, qlim, rtol=0, atol=5e-8, err_msg="range")


# ---------------------------------------------------------------------------------------------
# RTB 1.5.0 golden values.


@pytest.mark.parametrize("key", sorted(GRAVLOAD))
def test_gravity_torque_matches_toolbox_gravload(model, key):
    """qfrc_bias at zero velocity equals RTB gravload; neither data fix touches gravity."""
    q = model.key(key).qpos
    np.testing.assert_allclose(
        _bias(model, q, np.zeros(6)), GRAVLOAD[key], rtol=0, atol=PRINTED_ATOL, err_msg=key
    )


def test_mass_matrix_with_source_data_matches_toolbox_inertia(model, source_model):
    """M(q) from mj_fullM with the source's link data equals RTB inertia at qz and qn."""
    np.testing.assert_allclose(
        np.diag(_mass_matrix(source_model, model.key("qz").qpos)),
        INERTIA_QZ_DIAGONAL,
        rtol=0,
        atol=PRINTED_ATOL,
        err_msg="qz diagonal",
    )
    np.testing.assert_allclose(
        _mass_matrix(source_model, model.key("qn").qpos),
        INERTIA_QN,
        rtol=0,
        atol=PRINTED_ATOL,
        err_msg="qn",
    )


def test_data_fixes_change_only_what_their_closed_form_predicts(model, source_model):
    """The link-1 fix changes nothing; the Izz3 fix adds only dIzz3 cos^2(q2 + q3) to M11."""
    for q, qd, qdd in zip(*_random_states(30, seed=10), strict=True):
        expected_mass = _mass_matrix(source_model, q)
        expected_mass[0, 0] += (0.0205 - SOURCE_IZZ3) * np.cos(q[1] + q[2]) ** 2
        # Both sides are sums of O(1) float64 products: 1e-12 is far above rounding, far below 1e-4.
        np.testing.assert_allclose(
            _mass_matrix(model, q), expected_mass, rtol=0, atol=1e-12, err_msg=f"{q}"
        )
        np.testing.assert_allclose(
            inverse_dynamics(model, q, qd, qdd),
            inverse_dynamics(source_model, q, qd, qdd) + _izz3_fix_torque(q, qd, qdd),
            rtol=0,
            atol=1e-12,
            err_msg=f"q={q} qd={qd} qdd={qdd}",
        )


def test_mass_matrix_of_the_model_is_toolbox_inertia_plus_the_izz3_fix(model):
    """As shipped, M(q) is RTB inertia with M11 raised by 0.008 cos^2(q2 + q3), at qz and qn."""
    q_qz, q_qn = model.key("qz").qpos, model.key("qn").qpos
    expected_qz = np.array(INERTIA_QZ_DIAGONAL) + [0.008, 0, 0, 0, 0, 0]  # cos(0) = 1
    np.testing.assert_allclose(
        np.diag(_mass_matrix(model, q_qz)), expected_qz, rtol=0, atol=PRINTED_ATOL, err_msg="qz"
    )
    expected_qn = np.array(INERTIA_QN)
    expected_qn[0, 0] += 0.008 * np.cos(q_qn[1] + q_qn[2]) ** 2  # = 0.004
    np.testing.assert_allclose(
        _mass_matrix(model, q_qn), expected_qn, rtol=0, atol=PRINTED_ATOL, err_msg="qn"
    )


def test_inverse_dynamics_matches_toolbox_rne(model, source_model):
    """M qdd + C qd + g (mj_rne + armature) equals RTB rne (no friction) at the toolbox's state."""
    q = model.key("qn").qpos
    np.testing.assert_allclose(
        inverse_dynamics(source_model, q, RNE_QD, RNE_QDD),
        RNE_FRICTIONLESS,
        rtol=0,
        atol=PRINTED_ATOL,
        err_msg="source data",
    )
    np.testing.assert_allclose(
        inverse_dynamics(model, q, RNE_QD, RNE_QDD),
        np.array(RNE_FRICTIONLESS) + _izz3_fix_torque(q, RNE_QD, RNE_QDD),
        rtol=0,
        atol=PRINTED_ATOL,
        err_msg="model (with the Izz3 fix)",
    )


def test_friction_torque_matches_toolbox_friction_up_to_the_asymmetric_residual(model):
    """MuJoCo's damping and frictionloss forces are RTB friction(qd) minus a constant residual."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = model.key("qn").qpos, RNE_QD
    mujoco.mj_forward(model, data)
    # Only the six friction-loss rows are active (no limit is near). At these speeds each row sits
    # at its bound: stopping the joint within the constraint's 0.02 s time constant needs more.
    assert np.all(data.efc_type == mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF)
    friction = data.qfrc_damper + data.qfrc_constraint
    np.testing.assert_allclose(
        friction,
        np.array(FRICTION_AT_RNE_QD) - COULOMB_RESIDUAL,
        rtol=0,
        atol=PRINTED_ATOL,
        err_msg="viscous + mean Coulomb",
    )
    # The residual is what the symmetric model cannot carry: up to 2.96 N m (shoulder).
    np.testing.assert_allclose(
        COULOMB_RESIDUAL,
        [1.2522, -2.9649, -0.7250, 0.2167, 0.1884, 0.2508],
        rtol=0,
        atol=PRINTED_ATOL,
    )


def test_inverse_dynamics_with_friction_matches_toolbox_rne_up_to_the_residual(source_model):
    """mj_inverse (rigid body, damping, frictionloss) is RTB rne with friction plus the residual."""
    data = mujoco.MjData(source_model)
    data.qpos[:], data.qvel[:] = source_model.key("qn").qpos, RNE_QD
    mujoco.mj_forward(source_model, data)
    data.qacc[:] = RNE_QDD
    mujoco.mj_inverse(source_model, data)
    np.testing.assert_allclose(
        data.qfrc_inverse, np.array(RNE_WITH_FRICTION) + COULOMB_RESIDUAL, rtol=0, atol=PRINTED_ATOL
    )


# ---------------------------------------------------------------------------------------------
# Keyframes and the stability rollout.


def test_keyframes_are_the_toolbox_poses_and_rest_states(model):
    """The keys are RTB's poses, home is qn, and each key's ctrl holds the arm still for 1 s."""
    expected = {
        "qz": [0, 0, 0, 0, 0, 0],
        "qr": [0, np.pi / 2, -np.pi / 2, 0, 0, 0],
        "qs": [0, 0, -np.pi / 2, 0, 0, 0],
        "qn": [0, np.pi / 4, -np.pi, 0, np.pi / 4, 0],
        "home": [0, np.pi / 4, -np.pi, 0, np.pi / 4, 0],
    }
    data = mujoco.MjData(model)
    for key, qpos in expected.items():
        # The XML writes angles with 14-15 significant digits.
        np.testing.assert_allclose(model.key(key).qpos, qpos, rtol=0, atol=1e-13, err_msg=key)
        mujoco.mj_resetDataKeyframe(model, data, model.key(key).id)
        mujoco.mj_step(model, data, nstep=1000)
        # ctrl is g(q) to 6 decimals; frictionloss absorbs the rest, up to a soft-constraint creep.
        np.testing.assert_allclose(data.qpos, qpos, rtol=0, atol=1e-6, err_msg=f"{key} drifted")


# ---------------------------------------------------------------------------------------------
# Galhano (1992), Table 2.2: the simplified numeric PUMA 560 model (from Armstrong, Khatib & Burdick
# 1986, 1 % pruning), an independent reference built from a different version of the AKB parameters.
# The transcription and its angle convention are in tests/galhano_table_2_2.py.

# Three parameter groups differ between the two published sets (README "Galhano's Table 2.2"):
# mu: first moment of forearm + wrist about the elbow, along the forearm (kg m); printed as
#     0.744 = 2 a2 mu, 0.372 = a2 mu and 8.4 = g mu. AKB put the link-4 COM 0.019 m on the elbow
#     side of the wrist centre, with d4 = 0.4331 m; the consensus set puts it 0.019 m beyond it,
#     with d4 = 0.4318 m.
# lam: mu times the lateral offset of the forearm (kg m^2); printed as 0.134 and 0.267 = 2 lam.
# k_c2c2: the cos^2(q2) coefficient of D11 (kg m^2), printed 1.38 (2.76 in the Coriolis terms).
M_WRIST = MASS[3] + MASS[4] + MASS[5]
MU_CONSENSUS = MASS[2] * R3[2] + MASS[3] * (D4 + R4[1]) + (MASS[4] + MASS[5]) * D4
MU_AKB = MASS[2] * 0.070 + MASS[3] * (0.4331 - 0.019) + (MASS[4] + MASS[5]) * 0.4331
LAMBDA_CONSENSUS = MASS[2] * R3[2] * (D3 - R3[1]) + (MU_CONSENSUS - MASS[2] * R3[2]) * D3
LAMBDA_AKB = MASS[2] * 0.070 * (0.1501 + 0.014) + (MU_AKB - MASS[2] * 0.070) * 0.1501
K_C2C2_CONSENSUS = (
    (I2[1] - I2[0]) + MASS[1] * ((A2 + R2[0]) ** 2 - R2[1] ** 2) + (MASS[2] + M_WRIST) * A2**2
)


def _galhano_samples(model: mujoco.MjModel, count: int = 200, seed: int = 20):
    """Returns random configurations in Table 2.2 angles, and our M and g at them."""
    configurations = np.random.default_rng(seed).uniform(-np.pi, np.pi, (count, 6))
    mass = np.array([_mass_matrix(model, q) for q in configurations])
    gravity = np.array([_bias(model, q, np.zeros(6)) for q in configurations])
    return configurations + TABLE_2_2_OFFSET, mass, gravity


def _basis(q: np.ndarray) -> dict[str, np.ndarray]:
    """Returns Table 2.2's trigonometric terms and those its pruning dropped, one row per sample."""
    s, c = np.sin(q), np.cos(q)
    s23, c23 = np.sin(q[:, 1] + q[:, 2]), np.cos(q[:, 1] + q[:, 2])
    return {
        "1": np.ones(len(q)),
        "S2": s[:, 1],
        "C2": c[:, 1],
        "S3": s[:, 2],
        "C3": c[:, 2],
        "S23": s23,
        "C23": c23,
        "C2C2": c[:, 1] ** 2,
        "SS23": s23**2,
        "C2S23": c[:, 1] * s23,
        "SC23": s23 * c23,
        "C2C23": c[:, 1] * c23,
        "S2C2": s[:, 1] * c[:, 1],
        "S4S5": s[:, 3] * s[:, 4],
        "C4C5": c[:, 3] * c[:, 4],
        "S23S4S5": s23 * s[:, 3] * s[:, 4],
        "C23S5": c23 * s[:, 4],
        "S23C4C5": s23 * c[:, 3] * c[:, 4],
        "S23C5": s23 * c[:, 4],
        "C23C4S5": c23 * c[:, 3] * s[:, 4],
    }


# Each Table 2.2 entry: (row, column) of D or ("G", joint), its printed terms {term: coefficient},
# and the terms the 1 % pruning dropped, which are fitted too so they do not leak into the others.
TABLE_2_2_ENTRIES = {
    "D11": (
        (0, 0),
        {"1": 2.57, "C2C2": 1.38, "SS23": 0.3, "C2S23": 0.744},
        ("SC23", "C2C23", "S2C2"),
    ),
    "D12": ((0, 1), {"S2": 0.69, "C23": -0.134, "C2": 0.0238}, ("S23",)),
    "D13": ((0, 2), {"C23": -0.134, "S23": -0.00397}, ()),
    "D22": ((1, 1), {"1": 6.79, "S3": 0.744}, ("C3",)),
    "D23": ((1, 2), {"1": 0.333, "S3": 0.372, "C3": -0.011}, ()),
    "D33": ((2, 2), {"1": 1.16}, ()),
    "D34": ((2, 3), {"S4S5": -0.00125}, ()),
    "D35": ((2, 4), {"C4C5": 0.00125}, ()),
    "D44": ((3, 3), {"1": 0.2}, ()),
    "D55": ((4, 4), {"1": 0.18}, ()),
    "D66": ((5, 5), {"1": 0.19}, ()),
    "G2": (("G", 1), {"C2": -37.2, "S23": -8.4, "S2": 1.02}, ("C23", "S23C5", "C23C4S5")),
    "G3": (("G", 2), {"S23": -8.4, "C23": 0.25}, ("S23C5", "C23C4S5")),
    "G4": (("G", 3), {"S23S4S5": 0.028}, ()),
    "G5": (("G", 4), {"C23S5": -0.028, "S23C4C5": -0.028}, ()),
}

# Where the two parameter sets differ, what our coefficient must be (consensus closed form, or the
# measured offset from the printed value that README documents), and the printed value's own closed
# form from the AKB parameters where one exists.
KNOWN_DIFFERENCES = {
    ("D11", "C2S23"): dict(ours=2 * A2 * MU_CONSENSUS, printed=2 * A2 * MU_AKB),
    ("D22", "S3"): dict(ours=2 * A2 * MU_CONSENSUS, printed=2 * A2 * MU_AKB),
    ("D23", "S3"): dict(ours=A2 * MU_CONSENSUS, printed=A2 * MU_AKB),
    # 8.4 stands for g mu_AKB = 8.454: printed with two digits, truncated (0.6 %).
    ("G2", "S23"): dict(ours=-G_ACC * MU_CONSENSUS, printed=-G_ACC * MU_AKB, printed_atol=0.06),
    ("G3", "S23"): dict(ours=-G_ACC * MU_CONSENSUS, printed=-G_ACC * MU_AKB, printed_atol=0.06),
    ("D12", "C23"): dict(ours=-LAMBDA_CONSENSUS, printed=-LAMBDA_AKB),
    ("D13", "C23"): dict(ours=-LAMBDA_CONSENSUS, printed=-LAMBDA_AKB),
    # The AKB values of 000_galhano.md §8 give 1.60 too: Table 2.2 has another link-2 version.
    ("D11", "C2C2"): dict(ours=K_C2C2_CONSENSUS),
    # Constant terms: rotor inertias G^2 Jm of another version, and the link-3 inertia about the
    # elbow axis (0.066 in AKB, 0.086 in the consensus set). Measured offsets, ours - printed.
    ("D11", "1"): dict(offset=-0.225),
    ("D22", "1"): dict(offset=-2.358),
    ("D23", "1"): dict(offset=+0.026),
    ("D33", "1"): dict(offset=-0.224),
    ("D44", "1"): dict(offset=-0.0075),
    ("D55", "1"): dict(offset=-0.0087),
    ("D66", "1"): dict(offset=+0.0041),
}
# Least-squares coefficients of our model on 200 configurations are good to ~1e-3 of the leftover
# (pruned) terms; the offsets above are quoted to 3 significant digits.
FIT_ATOL = 2e-3


def _fit_table_2_2(model):
    """Returns least-squares fits of our model on the Table 2.2 terms, and the samples.

    The fits are {entry: ({term: our coefficient}, our values of the entry, printed coefficients)}.
    """
    q, mass, gravity = _galhano_samples(model)
    basis = _basis(q)
    fits = {}
    for name, ((row, col), printed, pruned) in TABLE_2_2_ENTRIES.items():
        ours = gravity[:, col] if row == "G" else mass[:, row, col]
        terms = list(printed) + list(pruned)
        coefficients = np.linalg.lstsq(
            np.column_stack([basis[t] for t in terms]), ours, rcond=None
        )[0]
        fits[name] = (dict(zip(terms, coefficients, strict=True)), ours, printed)
    return fits, basis, mass, gravity


def _pruning_tolerance(name: str, mass: np.ndarray, gravity: np.ndarray) -> float:
    """Returns 1 % of an entry's significant value.

    That is the largest diagonal inertia (or gravity torque) of the torque equations it appears in.
    """
    (row, col) = TABLE_2_2_ENTRIES[name][0]
    if row == "G":
        return 0.01 * np.max(np.abs(gravity[:, col]))
    return 0.01 * min(np.max(np.abs(mass[:, row, row])), np.max(np.abs(mass[:, col, col])))


def _half_last_digit(value: float) -> float:
    decimals = len(repr(abs(value)).split(".")[1]) if "." in repr(value) else 0
    return 0.5 * 10.0 ** (-decimals)


def test_table_2_2_coefficients_agree_where_the_parameter_sets_agree(model):
    """Printed coefficients match ours where the parameter sets agree.

    Each coefficient not listed as a known difference matches our fitted one within the table's 1 %
    pruning or its printed rounding, whichever is larger.
    """
    fits, _, mass, gravity = _fit_table_2_2(model)
    checked = 0
    for name, (ours, _, printed) in fits.items():
        for term, value in printed.items():
            if (name, term) in KNOWN_DIFFERENCES:
                continue
            tolerance = max(_pruning_tolerance(name, mass, gravity), _half_last_digit(value))
            np.testing.assert_allclose(
                ours[term], value, rtol=0, atol=tolerance, err_msg=f"{name} {term}"
            )
            checked += 1
    assert checked == 13


def test_table_2_2_coefficients_differ_exactly_as_documented(model):
    """Known differences are the documented ones.

    Our coefficient equals the consensus closed form (or the documented offset), and the printed one
    equals the AKB closed form to its printed rounding.
    """
    fits, _, mass, gravity = _fit_table_2_2(model)
    for (name, term), known in KNOWN_DIFFERENCES.items():
        ours, printed = fits[name][0][term], fits[name][2][term]
        expected = known["ours"] if "ours" in known else printed + known["offset"]
        np.testing.assert_allclose(
            ours, expected, rtol=0, atol=FIT_ATOL, err_msg=f"{name} {term}: ours"
        )
        if "printed" in known:
            tolerance = known.get("printed_atol", _half_last_digit(printed))
            np.testing.assert_allclose(
                printed, known["printed"], rtol=0, atol=tolerance, err_msg=f"{name} {term}: AKB"
            )
    # D11's two differences cancel with the upper arm horizontal (cos^2 q2 = 1), within the pruning.
    d11 = fits["D11"][0]
    np.testing.assert_allclose(
        d11["1"] + d11["C2C2"], 2.57 + 1.38, rtol=0, atol=_pruning_tolerance("D11", mass, gravity)
    )


def test_table_2_2_pruned_terms_stay_near_the_pruning_level(model):
    """What Table 2.2 prunes from our M and g stays near 1 % of the significant value.

    The printed terms leave at most 1 %; the wrist couplings D14, D15, D24, D25 that the table drops
    reach 1.6 % of D44, D55 (documented in the README, bounded here).
    """
    fits, basis, mass, gravity = _fit_table_2_2(model)
    for name, (ours, values, printed) in fits.items():
        fitted = np.column_stack([basis[t] for t in printed]) @ np.array([ours[t] for t in printed])
        leftover = np.max(np.abs(values - fitted))
        assert leftover <= _pruning_tolerance(name, mass, gravity), (
            f"{name}: {leftover:.5f} left over"
        )
    # Bound: 2 % of D55 = 0.0034 kg m^2; the sampled maxima are 0.0023 to 0.0030.
    dropped = {(0, 3): 0.0034, (0, 4): 0.0034, (1, 3): 0.0034, (1, 4): 0.0034}
    for (row, col), bound in dropped.items():
        assert np.max(np.abs(mass[:, row, col])) <= bound, f"D{row + 1}{col + 1}"
    others = [(0, 5), (1, 5), (2, 5), (3, 4), (3, 5), (4, 5)]
    assert max(np.max(np.abs(mass[:, r, c])) for r, c in others) <= 1e-4


def test_table_2_2_coriolis_and_gravity_agree_once_the_parameter_groups_match(model):
    """Table 2.2's bias torque matches ours once the three parameter groups are matched.

    With the differing groups set to the consensus values, Table 2.2's C(q, qd) qd + g(q) equals
    MuJoCo's qfrc_bias within 1 % of each joint's significant torque.
    """
    scales = dict(
        mu=MU_CONSENSUS / MU_AKB, lam=LAMBDA_CONSENSUS / LAMBDA_AKB, c2c2=K_C2C2_CONSENSUS / 1.38
    )
    configurations, velocities, accelerations = _random_states(200, seed=21)
    errors, significant = [], []
    for q, qd, qdd in zip(configurations, velocities, accelerations, strict=True):
        d, coriolis, gravity = table_2_2(q + TABLE_2_2_OFFSET, qd, qdd, **scales)
        errors.append(_bias(model, q, qd) - coriolis - gravity)
        significant.append(d @ qdd + coriolis + gravity)
    errors, significant = np.abs(errors).max(axis=0), np.abs(significant).max(axis=0)
    assert np.all(errors <= 0.01 * significant), f"max error {errors} vs 1 % of {significant}"
