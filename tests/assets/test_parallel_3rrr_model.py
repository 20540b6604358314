"""The 3-RRR model folder: geometry, keyframes, drives, variants and loop closure in simulation."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from armbench.envs.kinematics import parallel_3rrr as kin

FOLDER = Path(__file__).resolve().parents[2] / "armbench" / "assets" / "parallel_3rrr"
ROBOTS = ["parallel_3rrr.xml", "parallel_3rrr_b_actuated.xml", "parallel_3rprr.xml", "parallel_3rprr_b_actuated.xml"]
SCENES = ["scene.xml", "scene_b_actuated.xml", "scene_3rprr.xml", "scene_3rprr_b_actuated.xml"]
RPRR = "parallel_3rprr.xml"
RPRR_B = "parallel_3rprr_b_actuated.xml"
PRISMATIC = (RPRR, RPRR_B)


def load(name: str) -> mujoco.MjModel:
    """Returns the compiled model of a file in the folder."""
    return mujoco.MjModel.from_xml_path(str(FOLDER / name))


def loop_gap(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Returns the largest distance between the two sites of a loop-closure constraint, m."""
    return max(
        np.linalg.norm(data.site_xpos[model.eq_obj1id[i]] - data.site_xpos[model.eq_obj2id[i]])
        for i in range(model.neq)
    )


def warnings_of(data: mujoco.MjData) -> dict[str, int]:
    """Returns the MuJoCo warnings raised so far, by name."""
    return {mujoco.mjtWarning(i).name: w.number for i, w in enumerate(data.warning) if w.number}


def qpos_for(
    name: str, pose: np.ndarray, mode: str, extension: np.ndarray | None = None
) -> np.ndarray:
    """Returns the closing qpos of the model in file `name` (zero extension for the 3-RPRR)."""
    if name in PRISMATIC:
        return kin.qpos_from_pose_3rprr(pose, mode, np.zeros(3) if extension is None else extension)
    return kin.qpos_from_pose(pose, mode)


def bang_bang(model: mujoco.MjModel, duration: float, seed: int) -> np.ndarray:
    """Returns saturated controls, shape (steps, nu): each actuator at +-limit, switching at random.

    Each sign is held for a uniform random 20-200 ms, so the mechanism reaches high speeds (tens of
    rad/s at the drives, 100-200 rad/s at passive joints through singular postures).
    """
    rng = np.random.default_rng(seed)
    steps = int(round(duration / model.opt.timestep))
    controls = np.empty((steps, model.nu))
    for j, limit in enumerate(model.actuator_ctrlrange[:, 1]):
        start = 0
        while start < steps:
            hold = int(rng.uniform(0.02, 0.2) / model.opt.timestep)
            controls[start : start + hold, j] = limit * rng.choice([-1.0, 1.0])
            start += hold
    return controls


@pytest.mark.parametrize(
    "name, joints",
    [
        ("parallel_3rrr.xml", kin.QPOS_JOINTS),
        ("parallel_3rrr_b_actuated.xml", kin.QPOS_JOINTS),
        (RPRR, kin.QPOS_JOINTS_3RPRR),
        (RPRR_B, kin.QPOS_JOINTS_3RPRR),
    ],
)
def test_joint_order_is_the_one_the_kinematics_module_writes(name, joints):
    """qpos_from_pose(_3rprr) fills qpos in the model's own joint order, one entry per joint."""
    model = load(name)
    assert tuple(model.joint(i).name for i in range(model.njnt)) == joints
    np.testing.assert_array_equal(model.jnt_qposadr, np.arange(len(joints)))


@pytest.mark.parametrize("name", ROBOTS)
def test_mujoco_geometry_matches_the_kinematics_module(name):
    """At random closing configurations, base, elbow, platform joints and P agree to round-off."""
    model = load(name)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    for mode in kin.MODES:
        pose = kin.HOME_POSE + rng.uniform([-0.03, -0.03, -0.3], [0.03, 0.03, 0.3])
        extension = rng.uniform(-0.05, 0.05, 3) if name in PRISMATIC else None
        data.qpos[:] = qpos_for(name, pose, mode, extension)
        mujoco.mj_kinematics(model, data)
        theta_a = kin.inverse_kinematics(pose, mode, extension).theta_a
        elbows = [data.body(f"b{i}_link").xpos[:2] for i in (1, 2, 3)]
        bases = [data.body(f"a{i}_link").xpos[:2] for i in (1, 2, 3)]
        platform = [data.site(f"c{i}_platform_site").xpos[:2] for i in (2, 3)]
        legs = [data.site(f"c{i}_leg_site").xpos[:2] for i in (2, 3)]
        ee = data.site("end_effector")
        phi = np.arctan2(ee.xmat[3], ee.xmat[0])
        # Both sides compute the same trigonometry in double precision: 1e-12 m is round-off.
        msg = f"{name}, mode {mode}, pose {pose}"
        np.testing.assert_allclose(bases, kin.BASE_POINTS, atol=1e-12, err_msg=msg)
        np.testing.assert_allclose(
            elbows, kin.elbow_points(theta_a, extension), atol=1e-12, err_msg=msg
        )
        np.testing.assert_allclose(platform, kin.platform_points(pose)[1:], atol=1e-12, err_msg=msg)
        np.testing.assert_allclose(legs, kin.platform_points(pose)[1:], atol=1e-12, err_msg=msg)
        np.testing.assert_allclose([*ee.xpos[:2], phi], pose, atol=1e-12, err_msg=msg)
        np.testing.assert_allclose(
            ee.xpos[2], 0.0, atol=1e-15, err_msg=f"{msg}: P leaves the plane"
        )


@pytest.mark.parametrize("name", ROBOTS)
def test_keyframes_close_the_loops_and_sit_in_their_stated_modes(name):
    """Every key puts P at the home pose in the mode its name states, with the loops closed."""
    model = load(name)
    data = mujoco.MjData(model)
    keys = [model.key(i).name for i in range(model.nkey)]
    assert keys == ["home"] + [f"mode_{mode}" for mode in kin.MODES], f"{name}: keys {keys}"
    b_columns = [model.joint(f"b{i}_joint").qposadr[0] for i in (1, 2, 3)]
    for key in keys:
        mode = kin.HOME_MODE if key == "home" else key.removeprefix("mode_")
        mujoco.mj_resetDataKeyframe(model, data, model.key(key).id)
        mujoco.mj_kinematics(model, data)
        # Keys are written with 17 significant digits, so only round-off separates the two sites.
        assert loop_gap(model, data) < 1e-9, f"{name} {key}: loop gap {loop_gap(model, data):.2e} m"
        assert kin.mode_of(data.qpos[b_columns]) == mode, (
            f"{name} {key}: theta_b {data.qpos[b_columns]}"
        )
        np.testing.assert_allclose(
            data.qpos, qpos_for(name, kin.HOME_POSE, mode), atol=1e-15, err_msg=f"{name} {key}"
        )
        np.testing.assert_allclose(
            data.site("end_effector").xpos[:2],
            kin.HOME_POSE[:2],
            atol=1e-12,
            err_msg=f"{name} {key}",
        )


@pytest.mark.parametrize(
    "name, motors",
    [
        ("parallel_3rrr.xml", {"a1": 4.2, "a2": 4.2, "a3": 4.2}),
        (
            "parallel_3rrr_b_actuated.xml",
            {"a1": 4.2, "a2": 4.2, "a3": 4.2, "b1": 4.2, "b2": 4.2, "b3": 4.2},
        ),
        (RPRR, {"a1": 4.2, "a2": 4.2, "a3": 4.2, "d1": 20.0, "d2": 20.0, "d3": 20.0}),
        (
            RPRR_B,
            {"a1": 4.2, "a2": 4.2, "a3": 4.2, "d1": 20.0, "d2": 20.0, "d3": 20.0, "b1": 4.2, "b2": 4.2, "b3": 4.2},
        ),
    ],
)
def test_actuators_are_unit_gear_motors_with_the_thesis_limits(name, motors):
    """+-4.2 N m at A (and B), +-20 N at D (Weihmann Table 7.2, eq. 7.40), each on <name>_joint."""
    model = load(name)
    assert [model.actuator(i).name for i in range(model.nu)] == list(motors)
    for motor, limit in motors.items():
        actuator = model.actuator(motor)
        assert model.joint(actuator.trnid[0]).name == f"{motor}_joint", motor
        np.testing.assert_array_equal(actuator.gear[0], 1.0, err_msg=motor)
        np.testing.assert_array_equal(actuator.ctrlrange, [-limit, limit], err_msg=motor)
        assert actuator.ctrllimited[0] and actuator.biastype[0] == 0, (
            f"{motor}: a plain limited motor"
        )


@pytest.mark.parametrize("name", PRISMATIC)
def test_prismatic_joints_slide_along_the_proximal_link_with_a_0_05_m_stroke(name):
    """d_i_joint is a limited slide along link A_iB_i (body x), from 0.15 to 0.25 m from A_i."""
    model = load(name)
    for i in (1, 2, 3):
        joint = model.joint(f"d{i}_joint")
        assert joint.type[0] == mujoco.mjtJoint.mjJNT_SLIDE, joint.name
        assert joint.limited[0], joint.name
        np.testing.assert_array_equal(joint.range, [-0.05, 0.05], err_msg=joint.name)
        np.testing.assert_array_equal(joint.axis, [1.0, 0.0, 0.0], err_msg=joint.name)
        np.testing.assert_allclose(model.body(f"b{i}_link").pos, [kin.L1, 0, 0], err_msg=joint.name)


def test_b_actuated_variant_is_the_3rrr_plus_drives_at_b():
    """Same bodies, inertias, sites, constraints, keys and options; B joints get the A drive."""
    base, variant = load("parallel_3rrr.xml"), load("parallel_3rrr_b_actuated.xml")
    shared = [
        "body_pos",
        "body_quat",
        "body_mass",
        "body_inertia",
        "body_ipos",
        "jnt_pos",
        "site_pos",
    ]
    for field in [*shared, "eq_data", "eq_solref", "eq_solimp", "key_qpos"]:
        np.testing.assert_array_equal(getattr(variant, field), getattr(base, field), err_msg=field)
    assert (
        variant.opt.timestep == base.opt.timestep and variant.opt.integrator == base.opt.integrator
    )
    a_dofs = [base.joint(f"a{i}_joint").dofadr[0] for i in (1, 2, 3)]
    for i in (1, 2, 3):
        b_dof = variant.joint(f"b{i}_joint").dofadr[0]
        assert variant.dof_armature[b_dof] == base.dof_armature[a_dofs[0]] > 0, f"b{i}"
        assert variant.dof_damping[b_dof] == base.dof_damping[a_dofs[0]] > 0, f"b{i}"


def test_3rprr_b_actuated_variant_is_the_3rprr_plus_drives_at_b():
    """Weihmann §7.1.6: the 3-RPRR's bodies, inertias, sites, closures, keys, options and stops; B gets the A drive."""
    base, variant = load(RPRR), load(RPRR_B)
    fields = ["body_pos", "body_quat", "body_mass", "body_inertia", "body_ipos", "jnt_pos", "jnt_range", "site_pos"]
    for field in [*fields, "eq_data", "eq_solref", "eq_solimp", "key_qpos", "jnt_solref", "jnt_solimp"]:
        np.testing.assert_array_equal(getattr(variant, field), getattr(base, field), err_msg=field)
    for attribute in ["timestep", "integrator", "solver", "iterations", "tolerance"]:
        assert getattr(variant.opt, attribute) == getattr(base.opt, attribute), attribute
    for i in (1, 2, 3):
        b_dof, a_dof = variant.joint(f"b{i}_joint").dofadr[0], base.joint(f"a{i}_joint").dofadr[0]
        assert variant.dof_armature[b_dof] == base.dof_armature[a_dof] > 0, f"b{i}"
        assert variant.dof_damping[b_dof] == base.dof_damping[a_dof] > 0, f"b{i}"
        d_dof = base.joint(f"d{i}_joint").dofadr[0]
        assert variant.dof_armature[d_dof] == base.dof_armature[d_dof], f"d{i}"


def test_3rprr_keeps_the_platform_distal_links_and_settings_of_the_3rrr():
    """Platform, distal links, closures, A drives and options are shared with parallel_3rrr.xml."""
    base, rprr = load("parallel_3rrr.xml"), load(RPRR)
    for body in ["platform_link", "b1_link", "b2_link", "b3_link"]:
        for field in ["mass", "inertia", "ipos"]:
            np.testing.assert_array_equal(
                getattr(rprr.body(body), field),
                getattr(base.body(body), field),
                err_msg=f"{body} {field}",
            )
    for field in ["eq_solref", "eq_solimp"]:
        np.testing.assert_array_equal(getattr(rprr, field), getattr(base, field), err_msg=field)
    for attribute in ["timestep", "integrator", "solver", "iterations", "tolerance"]:
        assert getattr(rprr.opt, attribute) == getattr(base.opt, attribute), attribute
    for joint in ["a1_joint", "a2_joint", "a3_joint"]:
        assert rprr.joint(joint).armature[0] == base.joint(joint).armature[0], joint
        assert rprr.joint(joint).damping[0] == base.joint(joint).damping[0], joint


@pytest.mark.parametrize("name", ROBOTS)
def test_loops_stay_closed_at_rest(name):
    """2 s from home with zero torque: nothing moves, the gap stays at round-off (spec: 1e-5 m)."""
    model = load(name)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    worst = 0.0
    for _ in range(int(round(2.0 / model.opt.timestep))):
        mujoco.mj_step(model, data)
        worst = max(worst, loop_gap(model, data))
    assert worst < 1e-12, f"{name}: loop gap {worst:.2e} m at rest"


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("seed", [0, 1])
def test_loops_stay_closed_under_five_seconds_of_saturated_bang_bang_torques(name, seed):
    """Spec: gap < 1e-4 m at full torque. Measured worst of 5 seeds: 1e-5 m (README, Validation)."""
    model = load(name)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    worst = 0.0
    for ctrl in bang_bang(model, 5.0, seed):
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data)
        worst = max(worst, loop_gap(model, data))
    assert not warnings_of(data), f"{name}, seed {seed}: {warnings_of(data)}"
    assert worst < 1e-4, f"{name}, seed {seed}: loop gap {worst:.2e} m"


@pytest.mark.parametrize("radius, frequency", [(0.03, 1.0), (0.05, 2.0)])
def test_loops_stay_closed_while_the_platform_tracks_a_circle(radius, frequency):
    """A saturating joint PD on the IK of a circle about home: smooth motion keeps the gap < 1e-6 m.

    Measured: 2e-9 and 3e-9 m, with the torques at their 4.2 N m limit during the start transient.
    """
    model = load("parallel_3rrr.xml")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    actuated = [model.joint(f"a{i}_joint").qposadr[0] for i in (1, 2, 3)]
    limit = model.actuator_ctrlrange[:, 1]

    def reference(t: float) -> np.ndarray:
        angle = 2 * np.pi * frequency * t
        offset = radius * np.array([np.cos(angle) - 1.0, np.sin(angle), 0.0])
        return kin.inverse_kinematics(kin.HOME_POSE + offset, kin.HOME_MODE).theta_a

    worst, peak = 0.0, 0.0
    for _ in range(int(round(2.0 / model.opt.timestep))):
        rate = (reference(data.time + 1e-6) - reference(data.time - 1e-6)) / 2e-6
        error = reference(data.time) - data.qpos[actuated]
        data.ctrl[:] = np.clip(300.0 * error + 10.0 * (rate - data.qvel[actuated]), -limit, limit)
        peak = max(peak, np.max(np.abs(data.ctrl)))
        mujoco.mj_step(model, data)
        worst = max(worst, loop_gap(model, data))
    assert peak == pytest.approx(4.2), "the test should drive the motors to their limit"
    assert worst < 1e-6, f"loop gap {worst:.2e} m on the circle"


@pytest.mark.parametrize("name", PRISMATIC)
def test_prismatic_end_stops_hold_under_full_force(name):
    """5 s of +-20 N bang-bang on the sliders: they overtravel the 0.05 m stroke by < 1 mm."""
    model = load(name)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    sliders = [model.joint(f"d{i}_joint").qposadr[0] for i in (1, 2, 3)]
    travel = 0.0
    for ctrl in bang_bang(model, 5.0, seed=2):
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data)
        travel = max(travel, np.max(np.abs(data.qpos[sliders])))
    assert travel < 0.051, f"slider reached {travel:.4f} m"
