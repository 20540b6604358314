"""ClosedChainRobotModel against MuJoCo's simulation, its constraint Jacobian and the 3-RRR's IK."""

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
from mujoco_reference import joint_friction

from armbench.dynamics import (
    ClosedChainRobotModel,
    LoopClosureError,
    RobotModel,
    perturbed_model,
    perturbed_robot_model_for,
    robot_model_for,
)
from armbench.envs.kinematics import parallel_3rrr as kin

ASSETS = Path(__file__).resolve().parents[2] / "armbench" / "assets"
ACTUATED = ("a1_joint", "a2_joint", "a3_joint")
ACTUATED_QPOS = [0, 3, 5]  # a1, a2, a3 in kin.QPOS_JOINTS, the MJCF's qpos order
MIDDLE_QPOS = [1, 4, 6]  # b1, b2, b3: their signs are the working mode
EQUALITY = mujoco.mjtConstraint.mjCNSTR_EQUALITY

# A four-bar in the x-z plane (hinges about y) with gravity in the plane, so g_a is not zero.
# Ground 0.35 m, crank 0.1 m, coupler 0.3 m, rocker 0.112 m; the loop closes at qpos0 (crank up,
# coupler level), which body-semantic equalities need. The loop is closed by a connect between
# sites, a connect with body1 + anchor, or a weld of the coupler to a pin hinged to the rocker.
FOUR_BAR_XML = """
<mujoco model="four_bar">
  <option gravity="0 0 -9.81" jacobian="dense"/>
  <default>
    <joint type="hinge" axis="0 1 0"/>
    <equality solref="0.001 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
  </default>
  <worldbody>
    <body name="crank">
      <joint name="crank_joint" armature="0.01" damping="0.02"/>
      <inertial pos="0 0 0.05" mass="0.2" diaginertia="2e-4 2e-4 1e-5"/>
      <body name="coupler" pos="0 0 0.1">
        <joint name="coupler_joint"/>
        <inertial pos="0.15 0 0.01" mass="0.4" diaginertia="1e-5 3e-3 3e-3"/>
        <site name="coupler_tip" pos="0.3 0 0"/>
      </body>
    </body>
    <body name="rocker" pos="0.35 0 0">
      <joint name="rocker_joint"/>
      <inertial pos="-0.025 0 0.05" mass="0.25" diaginertia="3e-4 3e-4 1e-5"/>
      <site name="rocker_tip" pos="-0.05 0 0.1"/>
      {pin}
    </body>
  </worldbody>
  <equality>{closure}</equality>
  <actuator>
    <motor name="crank" joint="crank_joint" ctrlrange="-2 2"/>
  </actuator>
</mujoco>
"""
PIN_XML = """<body name="pin" pos="-0.05 0 0.1">
        <joint name="pin_joint"/>
        <inertial pos="0.01 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>
      </body>"""
FOUR_BARS = {
    "connect_sites": ("", '<connect site1="coupler_tip" site2="rocker_tip"/>'),
    "connect_anchor": ("", '<connect body1="coupler" body2="rocker" anchor="0.3 0 0"/>'),
    "weld": (PIN_XML, '<weld body1="pin" body2="coupler"/>'),
}


def load_3rrr(name: str = "parallel_3rrr.xml") -> mujoco.MjModel:
    """Returns a model of the 3-RRR folder with a dense constraint Jacobian (efc_J as a matrix)."""
    model = mujoco.MjModel.from_xml_path(str(ASSETS / "parallel_3rrr" / name))
    model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    return model


def load_3rprr() -> mujoco.MjModel:
    """Returns the 3-RPRR (actuated a_i hinges and d_i slides) with a dense constraint Jacobian."""
    return load_3rrr("parallel_3rprr.xml")


def load_variant(variant: str) -> tuple[mujoco.MjModel, tuple[str, ...], np.ndarray, np.ndarray]:
    """Returns (model, actuated joints, their home positions, spread) of a test mechanism.

    The spread is how far random configurations go from home per joint: 0.3 rad, or 1 cm on the
    3-RPRR's slides (stroke +-5 cm).
    """
    if variant == "parallel_3rrr":
        model = load_3rrr()
        return model, ACTUATED, model.key("home").qpos[ACTUATED_QPOS], np.full(3, 0.3)
    if variant == "parallel_3rprr":
        model, joints = load_3rprr(), (*ACTUATED, "d1_joint", "d2_joint", "d3_joint")
        dofs = [model.joint(name).dofadr[0] for name in joints]
        return model, joints, model.key("home").qpos[dofs], np.repeat([0.3, 0.01], 3)
    pin, closure = FOUR_BARS[variant]
    model = mujoco.MjModel.from_xml_string(FOUR_BAR_XML.format(pin=pin, closure=closure))
    return model, ("crank_joint",), np.zeros(1), np.full(1, 0.3)


@pytest.fixture(scope="module")
def parallel_3rrr() -> mujoco.MjModel:
    """Returns the 3-RRR model (dense constraint Jacobian)."""
    return load_3rrr()


def random_poses(count: int, seed: int) -> np.ndarray:
    """Returns platform poses within 4 cm and 0.2 rad of home, shape (count, 3)."""
    rng = np.random.default_rng(seed)
    return kin.HOME_POSE + rng.uniform([-0.04, -0.04, -0.2], [0.04, 0.04, 0.2], size=(count, 3))


def random_states(count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Returns (q_a, qd_a) pairs of the 3-RRR near home, in the home mode."""
    rng = np.random.default_rng(seed)
    poses = random_poses(count, seed)
    return [
        (kin.qpos_from_pose(p, kin.HOME_MODE)[ACTUATED_QPOS], rng.uniform(-3, 3, 3)) for p in poses
    ]


def wrapped(angles: np.ndarray) -> np.ndarray:
    """Returns angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angles, 2 * np.pi)


def constraint_jacobian(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """Returns MuJoCo's Jacobian of the equality rows (efc_J) after mj_forward."""
    return data.efc_J.reshape(data.nefc, model.nv)[data.efc_type == EQUALITY].copy()


def rigid_closure_accelerations(model, qpos, qvel, ctrl) -> np.ndarray:
    """Returns the tree's qacc under rigid loop closures, from MuJoCo's M, bias and efc_J alone.

    M a = f - c + J' lambda with J a = -dJ/dt qvel (dJ/dt qvel by central differences of efc_J
    along qvel), solved through the constraint-space inertia J M^-1 J' by least squares (its
    out-of-plane rows are zero).
    """
    data, h = mujoco.MjData(model), 1e-6
    jacobians = []
    for sign in (1, -1):
        data.qpos[:] = qpos + sign * h * qvel
        mujoco.mj_forward(model, data)
        jacobians.append(constraint_jacobian(model, data))
    jacobian_rate_times_qvel = (jacobians[0] - jacobians[1]) @ qvel / (2 * h)
    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos, qvel, ctrl
    mujoco.mj_forward(model, data)
    jacobian, mass = constraint_jacobian(model, data), np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    free = np.linalg.solve(mass, data.qfrc_actuator + data.qfrc_passive - data.qfrc_bias)
    response = np.linalg.solve(mass, jacobian.T)
    rhs = -jacobian_rate_times_qvel - jacobian @ free
    return free + response @ np.linalg.lstsq(jacobian @ response, rhs)[0]


def predicted_accelerations(robot, q, qd, data) -> np.ndarray:
    """Returns M_a^-1 (tau_a - C_a qd - g_a), tau_a = G' (actuator + passive forces) of ``data``.

    The joints' viscous damping (a passive force, not rigid-body dynamics, so in no RobotModel)
    enters as the generalized force MuJoCo applied.
    """
    force = robot.velocity_map(q).T @ (data.qfrc_actuator + data.qfrc_passive)
    return np.linalg.solve(robot.mass_matrix(q), force - robot.bias(q, qd))


def test_reduced_model_predicts_the_simulated_actuated_accelerations(parallel_3rrr):
    """M_a^-1 (tau - C_a qd - g_a) is MuJoCo's qacc of a1..a3 up to the closures' softness.

    States on the closure manifold (qpos from the IK, qvel = G qd_a), random torques in the limits.
    """
    model, robot = parallel_3rrr, ClosedChainRobotModel(parallel_3rrr, ACTUATED)
    data, rng = mujoco.MjData(model), np.random.default_rng(0)
    mass = np.zeros((model.nv, model.nv))
    for pose in random_poses(20, seed=1):
        qpos = kin.qpos_from_pose(pose, kin.HOME_MODE)
        q, qd = qpos[ACTUATED_QPOS], rng.uniform(-3, 3, 3)
        data.qpos[:], data.qvel[:] = qpos, robot.velocity_map(q) @ qd
        data.ctrl[:] = rng.uniform(-4.2, 4.2, 3)
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, mass)
        # MuJoCo's equalities are soft: with impedance d = 0.9999 (the model's solimp, MuJoCo's
        # upper limit) the solver delivers the acceleration the closures demand, M^-1 J' f, short
        # by up to a fraction 1 - d of it (over all joints: up to 8.7e-5 of |M^-1 qfrc_constraint|;
        # at the drives, over 1000 such states: 2.6e-5 of it, 4.4e-5 of |qacc|). Hence the
        # tolerance 1e-4 |M^-1 qfrc_constraint|; the same states under rigid closures agree to
        # 1e-11 (next test).
        closure_acceleration = np.linalg.norm(np.linalg.solve(mass, data.qfrc_constraint))
        np.testing.assert_allclose(
            predicted_accelerations(robot, q, qd, data),
            data.qacc[ACTUATED_QPOS],
            rtol=0,
            atol=1e-4 * closure_acceleration,
            err_msg=f"at pose {pose}, qd_a {qd}",
        )


@pytest.mark.parametrize("variant", ["parallel_3rrr", "parallel_3rprr", *FOUR_BARS])
def test_reduced_model_equals_rigid_closure_dynamics_from_mujoco_constraint_jacobian(variant):
    """The reduced accelerations are those of rigid closures built from MuJoCo's M, bias and efc_J.

    Mechanisms: the 3-RRR, the 3-RPRR (six actuated joints, three of them slides), and a four-bar
    in a vertical plane closed by a connect between sites, a connect with an anchor, or a weld.
    MuJoCo's own closure residual vanishes at the solution.
    """
    model, joints, home, spread = load_variant(variant)
    robot, rng = ClosedChainRobotModel(model, joints), np.random.default_rng(2)
    data = mujoco.MjData(model)
    dofs = [model.joint(name).dofadr[0] for name in joints]
    for _ in range(10):
        q = home + spread * rng.uniform(-1, 1, robot.n)
        qd = 10 * spread * rng.uniform(-1, 1, robot.n)  # up to 3 rad/s, 0.1 m/s
        ctrl = model.actuator_ctrlrange[:, 1] * rng.uniform(-1, 1, model.nu)
        qpos, qvel = robot.full_configuration(q), robot.velocity_map(q) @ qd
        data.qpos[:], data.qvel[:], data.ctrl[:] = qpos, qvel, ctrl
        mujoco.mj_forward(model, data)
        residual = np.max(np.abs(data.efc_pos[data.efc_type == EQUALITY]))
        assert residual < 1e-12, f"{variant}: MuJoCo sees the loops open by {residual} at q_a {q}"
        expected = rigid_closure_accelerations(model, qpos, qvel, ctrl)[dofs]
        # Central differences of efc_J with h = 1e-6: truncation ~h^2, round-off ~1e-16 / h
        # relative (measured: 5e-11 relative at worst).
        np.testing.assert_allclose(
            predicted_accelerations(robot, q, qd, data),
            expected,
            rtol=1e-8,
            atol=1e-8,
            err_msg=f"{variant} at q_a {q}, qd_a {qd}",
        )


def ik_velocity(pose: np.ndarray, twist: np.ndarray, h: float = 1e-5) -> np.ndarray:
    """Returns the 3-RRR's full joint velocity at ``twist``, by central differences of the IK."""
    forward = kin.qpos_from_pose(pose + h * twist, kin.HOME_MODE)
    backward = kin.qpos_from_pose(pose - h * twist, kin.HOME_MODE)
    return wrapped(forward - backward) / (2 * h)


def random_twist(rng: np.random.Generator) -> np.ndarray:
    """Returns a platform twist (xd, yd, phid) of up to 0.3 m/s and 2 rad/s."""
    return rng.uniform([-0.3, -0.3, -2.0], [0.3, 0.3, 2.0])


def test_velocity_map_is_the_derivative_of_the_inverse_kinematics(parallel_3rrr):
    """G(q_a) qd_a equals the rate of the IK's joint angles along a random platform twist."""
    robot, rng = ClosedChainRobotModel(parallel_3rrr, ACTUATED), np.random.default_rng(3)
    for pose in random_poses(20, seed=4):
        qd_full = ik_velocity(pose, random_twist(rng))
        q = kin.qpos_from_pose(pose, kin.HOME_MODE)[ACTUATED_QPOS]
        # Central differences with h = 1e-5: truncation ~h^2 |q'''| ~ 1e-9 of rates of ~1 rad/s.
        np.testing.assert_allclose(
            robot.velocity_map(q) @ qd_full[ACTUATED_QPOS], qd_full, atol=1e-7, err_msg=f"at {pose}"
        )


def test_reduced_kinetic_energy_is_the_kinetic_energy_of_the_whole_chain():
    """1/2 qd_a' M_a qd_a equals MuJoCo's kinetic energy of the tree moving at the IK's rates."""
    model = load_3rrr()
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    robot, data = ClosedChainRobotModel(model, ACTUATED), mujoco.MjData(model)
    rng = np.random.default_rng(5)
    for pose in random_poses(20, seed=6):
        data.qpos[:] = kin.qpos_from_pose(pose, kin.HOME_MODE)
        data.qvel[:] = ik_velocity(pose, random_twist(rng))
        mujoco.mj_forward(model, data)
        q, qd = data.qpos[ACTUATED_QPOS], data.qvel[ACTUATED_QPOS]
        # The IK rates are good to ~1e-9 relative (central differences), the energy to twice that.
        np.testing.assert_allclose(
            0.5 * qd @ robot.mass_matrix(q) @ qd, data.energy[1], rtol=1e-7, err_msg=f"at {pose}"
        )


def test_mdot_minus_2c_is_skew_and_c_is_the_christoffel_form_of_the_reduced_mass_matrix(
    parallel_3rrr,
):
    """dM_a/dt - 2 C_a is skew, and C_a is the Christoffel form of M_a(q_a).

    dM_a/dt is a central difference along a closing motion, and the Christoffel symbols come from
    central differences of M_a (each a closure solve) along each actuated coordinate.
    """
    robot, h = ClosedChainRobotModel(parallel_3rrr, ACTUATED), 1e-5
    for q, qd in random_states(10, seed=7):
        c_matrix = robot.coriolis_matrix(q, qd)
        m_dot = (robot.mass_matrix(q + h * qd) - robot.mass_matrix(q - h * qd)) / (2 * h)
        skew = m_dot - 2 * c_matrix
        # Central differences with h = 1e-5: truncation ~h^2 |qd|^3 |M_a'''| / 6 (measured: up to
        # 2e-9 over 50 states) and the closure solve's 1e-12 m tolerance over 2h (< 2e-9), against
        # |dM_a/dt| up to 0.07 kg m^2/s. Leaving out G' M dG/dt breaks this by ~1e-2.
        np.testing.assert_allclose(skew, -skew.T, atol=1e-8, err_msg=f"at q_a {q}, qd_a {qd}")
        # partial[k, i, j] = dM_ij/dq_k; C_ij = sum_k (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k/2.
        partial = np.array(
            [
                (robot.mass_matrix(q + h * e) - robot.mass_matrix(q - h * e)) / (2 * h)
                for e in np.eye(3)
            ]
        )
        christoffel = 0.5 * (
            np.einsum("kij,k->ij", partial, qd)
            + np.einsum("jik,k->ij", partial, qd)
            - np.einsum("ijk,k->ij", partial, qd)
        )
        # Same error budget (measured: 2e-11).
        np.testing.assert_allclose(
            c_matrix, christoffel, atol=1e-8, err_msg=f"at q_a {q}, qd_a {qd}"
        )


@pytest.mark.parametrize("variant", ["parallel_3rrr", "weld"])
def test_regressor_times_parameters_is_the_reduced_dynamics(variant):
    """Y_a(q, qd, qd_r, qdd_r) theta = M_a qdd_r + C_a(q, qd) qd_r + g_a + G' f(G qd_r), also for a wrong model.

    f is every tree joint's viscous and smooth Coulomb friction, written out from the MJCF. A model with wrong
    inertial and friction parameters has the same Y_a: it depends on the kinematics only.
    """
    model, joints, home, _ = load_variant(variant)
    robot = ClosedChainRobotModel(model, joints)
    wrong = ClosedChainRobotModel(perturbed_model(model, 0.3, np.random.default_rng(8)), joints)
    theta = robot.parameters()
    width = robot._tree.joint_friction_model.width
    assert len(theta) == len(robot.parameter_names())
    assert not np.allclose(wrong.parameters(), theta)
    rng = np.random.default_rng(9)
    for _ in range(10):
        q = home + rng.uniform(-0.2, 0.2, robot.n)
        qd, qd_r, qdd_r = rng.uniform(-3, 3, size=(3, robot.n))
        velocity_map = robot.velocity_map(q)
        friction = velocity_map.T @ joint_friction(model, velocity_map @ qd_r, width)
        expected = robot.mass_matrix(q) @ qdd_r + robot.coriolis(q, qd, qd_r) + robot.gravity(q) + friction
        # Both sides sum the same MuJoCo terms in another order: round-off only.
        for name, model_used in [("exact", robot), ("perturbed", wrong)]:
            np.testing.assert_allclose(
                model_used.regressor(q, qd, qd_r, qdd_r) @ theta,
                expected,
                rtol=1e-9,
                atol=1e-11,
                err_msg=f"{variant}, {name} model, at q_a {q}",
            )


def test_inverse_dynamics_and_bias_are_the_sums_of_their_terms(parallel_3rrr):
    """inverse_dynamics = M_a qdd + C_a(q, qd) qd + g_a + f_a(qd) and bias = C_a(q, qd) qd + g_a.

    The polarization C_a qd and the direct bias are independent computations; f_a is the drives' damping
    G' D G qd, written out from the MJCF.
    """
    robot, rng = ClosedChainRobotModel(parallel_3rrr, ACTUATED), np.random.default_rng(10)
    for q, qd in random_states(10, seed=11):
        qdd = rng.uniform(-50, 50, 3)
        bias = robot.coriolis(q, qd, qd) + robot.gravity(q)
        velocity_map = robot.velocity_map(q)  # the 3-RRR has no dry friction: the sign width does not matter
        np.testing.assert_allclose(robot.bias(q, qd), bias, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(
            robot.inverse_dynamics(q, qd, qdd),
            robot.mass_matrix(q) @ qdd + bias + velocity_map.T @ joint_friction(parallel_3rrr, velocity_map @ qd, 1.0),
            rtol=1e-9,
            atol=1e-12,
        )


def test_closure_solve_reproduces_the_ik_passive_angles_in_the_home_mode(parallel_3rrr):
    """From the home keyframe, the closed configuration at the IK's q_a is the IK's qpos."""
    for pose in random_poses(20, seed=12):
        expected = kin.qpos_from_pose(pose, kin.HOME_MODE)
        robot = ClosedChainRobotModel(parallel_3rrr, ACTUATED)
        solved = robot.full_configuration(expected[ACTUATED_QPOS])
        # Newton stops below 1e-12 m of closure error on 0.2 m links: angles to ~1e-11 rad.
        np.testing.assert_allclose(wrapped(solved - expected), 0, atol=1e-10, err_msg=f"at {pose}")


def test_closure_solve_keeps_the_working_mode_along_a_path(parallel_3rrr):
    """Warm-started along a wide path, every solution is the IK's in the mode the model started in.

    The path is an 8 cm circle about home with a +-0.4 rad turn, in the home mode (d) and in mode
    (e), picked by the closure guess. It keeps the type-II measure above 0.33 in both modes: nearer
    a parallel singularity two assemblies with the same theta_b signs meet, and the mode letters no
    longer name one of them.
    """
    times = np.linspace(0, 1, 200)
    turn = 0.4 * np.sin(4 * np.pi * times)
    circle = 0.08 * np.column_stack([np.cos(2 * np.pi * times), np.sin(2 * np.pi * times)])
    path = kin.HOME_POSE + np.column_stack([circle, turn])
    for mode, key in [(kin.HOME_MODE, "home"), ("ppp", "mode_ppp")]:
        guess = parallel_3rrr.key(key).qpos
        robot = ClosedChainRobotModel(parallel_3rrr, ACTUATED, closure_guess=guess)
        expected_path = np.array([kin.qpos_from_pose(pose, mode) for pose in path])
        # The IK wraps angles to (-pi, pi]; the drives' angles are continuous.
        actuated_path = np.unwrap(expected_path[:, ACTUATED_QPOS], axis=0)
        for pose, expected, q in zip(path, expected_path, actuated_path, strict=True):
            solved = robot.full_configuration(q)
            assert kin.mode_of(solved[MIDDLE_QPOS]) == mode, f"left mode {mode} at pose {pose}"
            np.testing.assert_allclose(
                wrapped(solved - expected), 0, atol=1e-10, err_msg=f"{mode} at {pose}"
            )


def test_unreachable_actuated_configuration_raises_naming_it(parallel_3rrr):
    """Turning a1 by 1 rad from home pulls leg 1 out of reach: the error names the q_a.

    The model still answers at reachable configurations afterwards.
    """
    robot = ClosedChainRobotModel(parallel_3rrr, ACTUATED)
    home = parallel_3rrr.key("home").qpos
    unreachable = home[ACTUATED_QPOS] + [1.0, 0.0, 0.0]
    with pytest.raises(LoopClosureError, match=re.escape(f"q_a = {unreachable.tolist()}")):
        robot.full_configuration(unreachable)
    np.testing.assert_allclose(robot.full_configuration(home[ACTUATED_QPOS]), home, atol=1e-12)


def answers(robot: ClosedChainRobotModel, q: np.ndarray, qd: np.ndarray) -> dict[str, np.ndarray]:
    """Returns the model's answers at one state, by name."""
    return {
        "M": robot.mass_matrix(q),
        "bias": robot.bias(q, qd),
        "C": robot.coriolis_matrix(q, qd),
        "Y": robot.regressor(q, qd, 2 * qd, qd),
        "G": robot.velocity_map(q),
    }


def test_cached_queries_equal_those_of_fresh_models(parallel_3rrr):
    """Alternating between configurations, a model answers as a fresh model would at each one."""
    robot = ClosedChainRobotModel(parallel_3rrr, ACTUATED)
    states = random_states(4, seed=13)
    for q, qd in states + states[::-1] + states:
        reference = answers(ClosedChainRobotModel(parallel_3rrr, ACTUATED), q, qd)
        for name, answer in answers(robot, q, qd).items():
            # Both closure solves stop below 1e-12 m, from different starts: round-off differences.
            np.testing.assert_allclose(
                answer, reference[name], rtol=1e-9, atol=1e-12, err_msg=f"{name} at {q}"
            )


def test_torque_limits_and_parameters_cover_the_drives_and_the_whole_tree(parallel_3rrr):
    """torque_limit is the A drives' 4.2 N m; theta has each moving body and joint armature."""
    robot = ClosedChainRobotModel(parallel_3rrr, ACTUATED)
    np.testing.assert_array_equal(robot.torque_limit, [4.2, 4.2, 4.2])
    theta = dict(zip(robot.parameter_names(), robot.parameters(), strict=True))
    assert theta["a1_joint.armature"] == pytest.approx(0.0126)
    assert theta["b1_joint.armature"] == 0.0
    assert theta["platform_link.m"] == pytest.approx(0.280592)
    assert "base_link.m" not in theta  # fixed to the world
    assert robot.n == 3 and robot.joints == ACTUATED


def test_factory_returns_robot_model_for_serial_arms_and_closed_chain_model_for_the_3rrr(
    parallel_3rrr,
):
    """robot_model_for and perturbed_robot_model_for pick the class from the model's equalities."""
    rng = np.random.default_rng(14)
    for folder in ["planar_2r", "puma560"]:
        model = mujoco.MjModel.from_xml_path(str(ASSETS / folder / f"{folder}.xml"))
        joints = [model.joint(j).name for j in range(model.njnt)]
        assert type(robot_model_for(model, joints)) is RobotModel
        assert type(perturbed_robot_model_for(model, joints, 0.1, rng)) is RobotModel
    assert type(robot_model_for(parallel_3rrr, ACTUATED)) is ClosedChainRobotModel
    wrong = perturbed_robot_model_for(parallel_3rrr, ACTUATED, 0.1, rng)
    assert type(wrong) is ClosedChainRobotModel
