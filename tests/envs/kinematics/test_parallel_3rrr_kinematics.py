"""3-RRR / 3-RPRR kinematics: IK/FK round trips, Weihmann's postures, Jacobians, MuJoCo."""

from pathlib import Path

import mujoco
import numpy as np
import pytest
from thesis_tables import TABLE_7_3, TABLE_7_5, TABLE_7_6

from armbench.envs.kinematics import UnreachablePoseError
from armbench.envs.kinematics import parallel_3rrr as kin

FOLDER = Path(__file__).resolve().parents[3] / "armbench" / "assets" / "parallel_3rrr"


def random_poses(count: int, seed: int) -> np.ndarray:
    """Returns poses within 4 cm and 0.4 rad of home, shape (count, 3)."""
    rng = np.random.default_rng(seed)
    return kin.HOME_POSE + rng.uniform([-0.04, -0.04, -0.4], [0.04, 0.04, 0.4], size=(count, 3))


@pytest.mark.parametrize("mode", kin.MODES)
def test_forward_kinematics_inverts_inverse_kinematics_in_every_mode(mode):
    """FK(IK(pose)) = pose from the home guess, and IK returns theta_b with the mode's signs."""
    for pose in random_poses(20, seed=kin.MODES.index(mode)):
        legs = kin.inverse_kinematics(pose, mode)
        np.testing.assert_array_equal(
            np.sign(legs.theta_b), kin.mode_signs(mode), err_msg=f"{pose}"
        )
        found = kin.forward_kinematics(legs.theta_a, mode)
        # Newton stops at a closure error of 1e-13 m; the pose error is of the same order.
        np.testing.assert_allclose(found, pose, atol=1e-10, err_msg=f"mode {mode}, pose {pose}")


@pytest.mark.parametrize("mode", ["mmm", "mpp", "pmp"])
def test_3rprr_forward_kinematics_inverts_inverse_kinematics_for_given_extensions(mode):
    """With the prismatic coordinates given, the 3-RPRR legs are 2R chains of length 0.2 + d_i."""
    rng = np.random.default_rng(7)
    for pose in random_poses(20, seed=11):
        extension = rng.uniform(-0.05, 0.05, 3)
        legs = kin.inverse_kinematics(pose, mode, extension)
        elbows = kin.elbow_points(legs.theta_a, extension)
        np.testing.assert_allclose(
            np.linalg.norm(elbows - kin.BASE_POINTS, axis=1), kin.L1 + extension
        )
        found = kin.forward_kinematics(legs.theta_a, mode, extension=extension)
        np.testing.assert_allclose(found, pose, atol=1e-10, err_msg=f"mode {mode}, pose {pose}")


def test_forward_kinematics_returns_the_requested_mode_when_the_guess_is_in_another_assembly():
    """From a guess on the far side of the workspace, the restarts still find the IK pose."""
    pose = kin.HOME_POSE + np.array([0.02, -0.01, 0.2])
    theta_a = kin.inverse_kinematics(pose, "mmm").theta_a
    found = kin.forward_kinematics(theta_a, "mmm", guess=np.array([0.25, 0.3, 2.5]))
    legs = kin.inverse_kinematics(found, "mmm")
    np.testing.assert_allclose(legs.theta_a, theta_a, atol=1e-10, err_msg=f"found {found}")


def test_inverse_kinematics_names_the_pose_and_legs_when_out_of_reach():
    """A pose farther than l1 + l2 from a base joint raises UnreachablePoseError, a ValueError."""
    with pytest.raises(UnreachablePoseError, match=r"Pose \[0.9, 0.9, 0.0\].*legs \[1, 2, 3\]"):
        kin.inverse_kinematics(np.array([0.9, 0.9, 0.0]), "mmm")
    assert issubclass(UnreachablePoseError, ValueError)


def test_forward_kinematics_names_the_angles_when_no_pose_closes_the_loops():
    """All proximal links pointing away from the base centroid leave the platform out of reach."""
    outward = np.arctan2(*(kin.BASE_POINTS - kin.HOME_POSE[:2]).T[::-1])
    with pytest.raises(UnreachablePoseError, match="theta_a"):
        kin.forward_kinematics(outward, "mmm")


def test_unknown_mode_is_refused_with_the_list_of_modes():
    """Mode strings are three letters from {p, m}."""
    with pytest.raises(ValueError, match="valid modes are"):
        kin.mode_signs("abc")


@pytest.mark.parametrize(
    "table, mode, extension, atol",
    [
        # Tables 7.3 and 7.5 close to e_g = 3e-9 m, so the angles agree to ~1e-8 rad.
        (TABLE_7_3, "mpp", None, 5e-8),
        (TABLE_7_5, "mmm", None, 5e-8),
        # Table 7.6 closes to e_g = 2e-6 m (and needs the 0.2 m offset, not the printed 0.02 m).
        (TABLE_7_6, "mmm", TABLE_7_6["extension"], 1e-5),
    ],
    ids=["table_7_3", "table_7_5", "table_7_6"],
)
def test_inverse_kinematics_reproduces_weihmann_postures_at_home(table, mode, extension, atol):
    """The thesis's optimised joint angles at P = (0.25, 0.1443376), phi = 0 are our IK's."""
    legs = kin.inverse_kinematics(kin.HOME_POSE, mode, extension)
    np.testing.assert_allclose(legs.theta_a, table["theta_a"], atol=atol, err_msg="theta_a")
    np.testing.assert_allclose(legs.theta_b, table["theta_b"], atol=atol, err_msg="theta_b")


def test_statics_reproduce_the_thesis_wrenches():
    """Table 7.3: F = (46.46, 0), Mz = 0; 7.5: 90.86 N at -0.2996 rad; 7.6: 56.15 N, F_D1 -18.04 N.

    Tolerances: 7.3's fitness 2.152336 = 100 / F gives F to +-1e-5 N; 7.5 and 7.6 are printed to
    0.01 N, and Table 7.6's posture closes only to 2e-6 m, which tilts F by ~1e-4 rad (Fy ~ 3 mN).
    """
    s = kin.statics(kin.HOME_POSE, TABLE_7_3["theta_a"], TABLE_7_3["tau_a"])
    np.testing.assert_allclose(s.wrench[0], 100 / 2.152336, atol=2e-4, err_msg="Table 7.3 Fx")
    np.testing.assert_allclose(s.wrench[1:], 0.0, atol=1e-5, err_msg="Table 7.3 Fy, Mz")

    s = kin.statics(kin.HOME_POSE, TABLE_7_5["theta_a"], TABLE_7_5["tau_a"], TABLE_7_5["tau_b"])
    theta_f = TABLE_7_5["theta_f"]
    along = s.wrench[0] * np.cos(theta_f) + s.wrench[1] * np.sin(theta_f)
    across = -s.wrench[0] * np.sin(theta_f) + s.wrench[1] * np.cos(theta_f)
    np.testing.assert_allclose(along, 90.86, atol=5e-3, err_msg="Table 7.5 F_app")
    np.testing.assert_allclose(across, 0.0, atol=2e-2, err_msg="Table 7.5 F_para")
    np.testing.assert_allclose(s.wrench[2], 0.0, atol=1e-4, err_msg="Table 7.5 Mz")

    ext = TABLE_7_6["extension"]
    s = kin.statics(kin.HOME_POSE, TABLE_7_6["theta_a"], TABLE_7_6["tau_a"], extension=ext)
    np.testing.assert_allclose(s.wrench[0], 56.15, atol=1e-2, err_msg="Table 7.6 Fx")
    np.testing.assert_allclose(s.wrench[1:], 0.0, atol=5e-3, err_msg="Table 7.6 Fy, Mz")
    np.testing.assert_allclose(s.prismatic_forces[0], -18.04, atol=5e-3, err_msg="Table 7.6 F_D1")


@pytest.mark.parametrize("extension", [None, np.array([0.03, -0.02, 0.01])], ids=["3rrr", "3rprr"])
def test_platform_jacobian_matches_finite_differences_of_forward_kinematics(extension):
    """Column j of J = A^-1 B is d(pose)/d(rate j), by central differences of FK (step 1e-6)."""
    for mode, pose in zip(kin.MODES, random_poses(8, seed=3), strict=True):
        theta_a = kin.inverse_kinematics(pose, mode, extension).theta_a
        jacobian = kin.platform_jacobian(pose, theta_a, extension)
        coordinates = theta_a if extension is None else np.r_[theta_a, extension]
        numeric = np.empty_like(jacobian)
        for j in range(coordinates.size):
            step = np.zeros(coordinates.size)
            step[j] = 1e-6
            plus, minus = coordinates + step, coordinates - step
            numeric[:, j] = (
                kin.forward_kinematics(
                    plus[:3], mode, pose, None if extension is None else plus[3:]
                )
                - kin.forward_kinematics(
                    minus[:3], mode, pose, None if extension is None else minus[3:]
                )
            ) / 2e-6
        # Central differences: truncation ~ h^2 * |third derivative| ~ 1e-10; round-off ~ 1e-13 / h.
        np.testing.assert_allclose(
            jacobian, numeric, atol=1e-6, err_msg=f"mode {mode}, pose {pose}"
        )


def test_jacobians_b_inverse_a_match_finite_differences_of_inverse_kinematics():
    """B^-1 A maps the platform twist to theta_a rates, as central differences of the IK do."""
    for mode, pose in zip(kin.MODES, random_poses(8, seed=4), strict=True):
        theta_a = kin.inverse_kinematics(pose, mode).theta_a
        a, b = kin.jacobians(pose, theta_a)
        numeric = np.column_stack(
            [
                (
                    kin.inverse_kinematics(pose + 1e-6 * e, mode).theta_a
                    - kin.inverse_kinematics(pose - 1e-6 * e, mode).theta_a
                )
                / 2e-6
                for e in np.eye(3)
            ]
        )
        np.testing.assert_allclose(
            np.linalg.solve(b, a), numeric, atol=1e-6, err_msg=f"mode {mode}"
        )


def test_type_i_measure_vanishes_as_a_leg_stretches():
    """Leg 1 stretched to 0.4 - 1e-8 m: |sin theta_b1| ~ 3e-4, and so is the type-I measure."""
    direction = np.array([np.cos(0.5), np.sin(0.5)])
    pose = kin.HOME_POSE.copy()
    pose[:2] = (2 * kin.L2 - 1e-8) * direction - kin.PLATFORM_POINTS[0]
    theta_a = kin.inverse_kinematics(pose, "mmm").theta_a
    type_i, type_ii = kin.singularity_measures(pose, theta_a)
    assert type_i < 1e-3 and type_ii > 1e-2, (type_i, type_ii)


def test_type_ii_measure_vanishes_where_det_a_changes_sign():
    """Sweeping phi at the home position in mode (d), det A changes sign; there the measure is 0."""
    phis = np.linspace(-1.2, 1.2, 241)

    def det_a(phi: float) -> float:
        pose = np.array([*kin.HOME_POSE[:2], phi])
        return np.linalg.det(kin.jacobians(pose, kin.inverse_kinematics(pose, "mmm").theta_a)[0])

    values = np.array([det_a(phi) for phi in phis])
    crossing = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    assert crossing.size, "no parallel singularity in the sweep"
    low, high = phis[crossing[0]], phis[crossing[0] + 1]
    for _ in range(60):  # bisection to machine precision
        mid = (low + high) / 2
        low, high = (mid, high) if np.sign(det_a(mid)) == np.sign(det_a(low)) else (low, mid)
    pose = np.array([*kin.HOME_POSE[:2], low])
    type_i, type_ii = kin.singularity_measures(pose, kin.inverse_kinematics(pose, "mmm").theta_a)
    assert type_ii < 1e-8 and type_i > 1e-2, (type_i, type_ii, low)


def test_forward_kinematics_and_jacobian_agree_with_the_simulated_platform():
    """While the platform tracks a circle and turns by +-0.3 rad, FK and J match MuJoCo's P.

    A saturating joint PD follows the IK of the path, so the motion is MuJoCo's own dynamics. FK
    runs every 5 ms from the previous pose, as an observer would. The loops are soft (gap ~1e-9 m
    here), so poses agree to 1e-7 m and twists to 1e-4 relative.
    """
    model = mujoco.MjModel.from_xml_path(str(FOLDER / "parallel_3rrr.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    a_cols = [model.joint(f"a{i}_joint").qposadr[0] for i in (1, 2, 3)]
    b_cols = [model.joint(f"b{i}_joint").qposadr[0] for i in (1, 2, 3)]
    site = model.site("end_effector").id

    def reference(t: float) -> np.ndarray:
        angle = 2 * np.pi * t
        offset = np.array([0.04 * (np.cos(angle) - 1.0), 0.04 * np.sin(angle), 0.3 * np.sin(angle)])
        return kin.inverse_kinematics(kin.HOME_POSE + offset, kin.HOME_MODE).theta_a

    guess, velocity, compared = kin.HOME_POSE, np.zeros(6), 0
    for step in range(int(round(1.0 / model.opt.timestep))):
        rate = (reference(data.time + 1e-6) - reference(data.time - 1e-6)) / 2e-6
        torque = 300.0 * (reference(data.time) - data.qpos[a_cols]) + 10.0 * (
            rate - data.qvel[a_cols]
        )
        data.ctrl[:] = np.clip(torque, -4.2, 4.2)
        mujoco.mj_step(model, data)
        if step % 20 != 19:
            continue
        mujoco.mj_forward(model, data)
        theta_a, mode = data.qpos[a_cols], kin.mode_of(data.qpos[b_cols])
        pose = guess = kin.forward_kinematics(theta_a, mode, guess)
        xmat = data.site_xmat[site]
        simulated = [*data.site_xpos[site][:2], np.arctan2(xmat[3], xmat[0])]
        np.testing.assert_allclose(pose, simulated, atol=1e-7, err_msg=f"t = {data.time:.3f} s")
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, site, velocity, 0)
        twist = np.array([velocity[3], velocity[4], velocity[2]])  # world frame, [angular; linear]
        predicted = kin.platform_jacobian(pose, theta_a) @ data.qvel[a_cols]
        np.testing.assert_allclose(
            predicted, twist, rtol=1e-4, atol=1e-6, err_msg=f"t = {data.time:.3f} s"
        )
        compared += 1
    assert compared == 200
