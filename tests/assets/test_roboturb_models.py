"""The Roboturb models (planar PRRR, spatial 7-DOF): folder, names, limits, stability."""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path

import mujoco
import numpy as np
import pytest

import armbench

ASSETS = Path(armbench.__file__).resolve().parent / "assets"
PI = np.pi

# The data sheet (shared/reference/robots.md; Weihmann 2011 eqs. 7.49, 7.50, 7.62, 7.64), in
# actuator order.
DATA_SHEET = {
    "roboturb_planar": {
        "joints": ("rail_joint", "b_joint", "c_joint", "d_joint"),
        "types": ("slide", "hinge", "hinge", "hinge"),
        "ranges": [(0.05, 0.3), (-PI, PI), (-PI, PI), (-PI, PI)],
        "force_limits": (70.0, 10.0, 8.0, 4.0),
    },
    "roboturb": {
        "joints": ("rail_joint", "b_joint", "c_joint", "d_joint", "e_joint", "f_joint", "g_joint"),
        "types": ("slide",) + ("hinge",) * 6,
        "ranges": [(0.05, 0.3)] + [(-PI, PI)] * 6,
        "force_limits": (70.0, 10.0, 10.0, 8.0, 4.0, 4.0, 4.0),
    },
}
ROBOTS = sorted(DATA_SHEET)
_JOINT_TYPES = {
    int(mujoco.mjtJoint.mjJNT_SLIDE): "slide",
    int(mujoco.mjtJoint.mjJNT_HINGE): "hinge",
}


def _scene(robot: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSETS / robot / "scene.xml"))


def _at(model: mujoco.MjModel, qpos: np.ndarray) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    return data


@pytest.mark.parametrize("robot", ROBOTS)
def test_joints_and_actuators_follow_the_naming_scheme_in_data_sheet_order(robot):
    """Asserts <part>_joint / <part> names, actuator i on joint i, gear 1, <part>_link bodies."""
    model = _scene(robot)
    sheet = DATA_SHEET[robot]
    joints = tuple(model.joint(i).name for i in range(model.njnt))
    assert joints == sheet["joints"], f"{robot}: joint order {joints}"
    assert tuple(_JOINT_TYPES[int(t)] for t in model.jnt_type) == sheet["types"], (
        f"{robot}: joint types"
    )
    for i, joint in enumerate(joints):
        actuator = model.actuator(i)
        assert actuator.name == joint.removesuffix("_joint"), (
            f"{robot}: actuator {i} is {actuator.name!r}"
        )
        assert model.actuator_trnid[i, 0] == model.joint(joint).id, (
            f"{robot}: {actuator.name} drives another joint"
        )
        np.testing.assert_array_equal(
            actuator.gear, [1, 0, 0, 0, 0, 0], err_msg=f"{robot}: {actuator.name} gear"
        )
    bodies = [model.body(i).name for i in range(1, model.nbody)]
    assert all(body.endswith("_link") for body in bodies), f"{robot}: bodies {bodies}"
    assert model.site("end_effector").bodyid == model.nbody - 1, (
        f"{robot}: end_effector is not on the last link"
    )
    assert model.key("home") is not None


@pytest.mark.parametrize("robot", ROBOTS)
def test_limits_in_the_mjcf_equal_the_data_sheet(robot):
    """Asserts joint ranges (m, rad) and actuator ranges (N, N m): eqs. 7.49/7.50/7.62/7.64."""
    model = _scene(robot)
    sheet = DATA_SHEET[robot]
    # 1e-12: the MJCF writes pi to 15 significant digits.
    np.testing.assert_allclose(
        model.jnt_range, sheet["ranges"], rtol=0, atol=1e-12, err_msg=f"{robot}: joint ranges"
    )
    assert model.jnt_limited.all() and model.actuator_ctrllimited.all(), (
        f"{robot}: a joint or actuator is unlimited"
    )
    limits = np.array(sheet["force_limits"])
    np.testing.assert_array_equal(
        model.actuator_ctrlrange, np.stack([-limits, limits], axis=1), err_msg=robot
    )


@pytest.mark.parametrize("robot", ROBOTS)
def test_visual_geoms_are_in_the_visual_class_and_never_collide(robot):
    """Asserts every robot geom uses class ``visual`` (group 2, contype = conaffinity = 0)."""
    spec = mujoco.MjSpec.from_file(str(ASSETS / robot / f"{robot}.xml"))
    model = spec.compile()
    for geom in spec.geoms:
        assert geom.classname.name == "visual", (
            f"{robot}: geom {geom.name} has class {geom.classname.name!r}"
        )
        compiled = model.geom(geom.name)
        assert compiled.contype == 0 and compiled.conaffinity == 0 and compiled.group == 2, (
            f"{robot}: {geom.name}"
        )


@pytest.mark.parametrize("robot", ROBOTS)
def test_every_body_has_an_explicit_inertial(robot):
    """Asserts CONTRIBUTING.md's rule: no inertia inferred from visual geoms."""
    tree = ElementTree.parse(ASSETS / robot / f"{robot}.xml")
    missing = [body.get("name") for body in tree.iter("body") if body.find("inertial") is None]
    assert not missing, f"{robot}: bodies without <inertial>: {missing}"


@pytest.mark.parametrize("robot", ROBOTS)
def test_home_key_is_elbow_up_inside_the_limits_and_its_ctrl_holds_it(robot):
    """Asserts home is elbow-up (-pi < elbow < 0, sec. 7.2.1), its ctrl its gravity load."""
    model = _scene(robot)
    key = model.key("home")
    elbow = {"roboturb_planar": "c_joint", "roboturb": "d_joint"}[robot]
    assert -PI < key.qpos[model.joint(elbow).qposadr[0]] < 0, f"{robot}: home is not elbow-up"
    assert np.all((key.qpos > model.jnt_range[:, 0]) & (key.qpos < model.jnt_range[:, 1])), (
        f"{robot}: home at a limit"
    )
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, key.id)
    mujoco.mj_forward(model, data)
    # ctrl is printed to 1e-6 N m, so the residual acceleration is at most ~1e-6 / 0.01 kg m^2 =
    # 1e-4 rad/s^2.
    np.testing.assert_allclose(
        data.qacc, 0, atol=1e-4, err_msg=f"{robot}: home ctrl does not hold home"
    )


def test_planar_model_moves_in_a_vertical_plane_with_gravity_in_it():
    """Asserts the README's choice: horizontal hinge axes; rail and gravity in the plane."""
    model = _scene("roboturb_planar")
    data = _at(model, model.key("home").qpos)
    gravity = model.opt.gravity / np.linalg.norm(model.opt.gravity)
    axes = data.xaxis[[model.joint(name).id for name in DATA_SHEET["roboturb_planar"]["joints"]]]
    for hinge in axes[1:]:
        np.testing.assert_allclose(
            np.cross(hinge, axes[1]), 0, atol=1e-12, err_msg="hinge axes not parallel"
        )
        np.testing.assert_allclose(
            hinge @ gravity, 0, atol=1e-12, err_msg="gravity not in the plane of motion"
        )
    np.testing.assert_allclose(
        axes[0] @ axes[1], 0, atol=1e-12, err_msg="rail not in the plane of motion"
    )
    # The rail climbs at pi/6 above the horizontal (sec. 7.2.1), so gravity pulls along it with g
    # sin(pi/6).
    np.testing.assert_allclose(
        -axes[0] @ gravity, np.sin(PI / 6), atol=1e-12, err_msg="rail inclination"
    )


def test_spatial_model_has_a_vertical_rail_and_horizontal_parallel_pitch_axes():
    """Asserts the README's mounting: rail and B vertical; C, D, F parallel, horizontal."""
    model = _scene("roboturb")
    rng = np.random.default_rng(1)
    gravity = model.opt.gravity / np.linalg.norm(model.opt.gravity)
    for _ in range(5):
        qpos = rng.uniform(model.jnt_range[:, 0], model.jnt_range[:, 1])
        qpos[model.joint("e_joint").qposadr[0]] = 0.0
        data = _at(model, qpos)
        axis = {
            name: data.joint(name).xaxis
            for name in ("rail_joint", "b_joint", "c_joint", "d_joint", "f_joint")
        }
        for name in ("rail_joint", "b_joint"):
            np.testing.assert_allclose(
                abs(axis[name] @ gravity), 1, atol=1e-12, err_msg=f"{name} not vertical"
            )
        for name in ("d_joint", "f_joint"):
            np.testing.assert_allclose(
                np.cross(axis[name], axis["c_joint"]),
                0,
                atol=1e-12,
                err_msg=f"{name} not parallel to C",
            )
        np.testing.assert_allclose(
            axis["c_joint"] @ gravity, 0, atol=1e-12, err_msg="pitch axes not horizontal"
        )


@pytest.mark.parametrize("robot", ROBOTS)
def test_worst_static_gravity_load_is_under_half_of_each_limit(robot):
    """Asserts the README's mass budget: arm held out level, gravity < 50 % of each limit."""
    model = _scene(robot)
    stretched = {"roboturb_planar": [0.175, 0, 0, 0], "roboturb": [0.175, 0, 0, 0, 0, 0, 0]}[robot]
    data = _at(model, np.array(stretched, dtype=float))
    ratio = np.abs(data.qfrc_bias) / model.actuator_ctrlrange[:, 1]
    assert np.all(ratio < 0.5), f"{robot}: gravity load / limit = {np.round(ratio, 3).tolist()}"
