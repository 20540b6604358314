"""Every robot folder follows the Menagerie contract; every scene compiles, is fully named and steps cleanly."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from armbench.envs.robot_spec import ASSETS_DIR

FOLDERS = sorted(path for path in ASSETS_DIR.iterdir() if path.is_dir() and not path.name.startswith("_"))
SCENES = [scene for folder in FOLDERS for scene in sorted(folder.glob("scene*.xml"))]


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_model_folder_has_the_required_files(folder: Path):
    """README.md, CHANGELOG.md, LICENSE, <robot>.xml and a scene*.xml exist."""
    required = ["README.md", "CHANGELOG.md", "LICENSE", f"{folder.name}.xml"]
    missing = [name for name in required if not (folder / name).exists()]
    assert not missing, f"{folder.name} lacks {missing}"
    assert list(folder.glob("scene*.xml")), f"{folder.name} has no scene*.xml"


_NAMED_OBJECTS = {
    "body": (mujoco.mjtObj.mjOBJ_BODY, "nbody"),
    "joint": (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    "geom": (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"),
    "site": (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    "actuator": (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
    "camera": (mujoco.mjtObj.mjOBJ_CAMERA, "ncam"),
    "light": (mujoco.mjtObj.mjOBJ_LIGHT, "nlight"),
    "equality": (mujoco.mjtObj.mjOBJ_EQUALITY, "neq"),
    "key": (mujoco.mjtObj.mjOBJ_KEY, "nkey"),
}


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_components_have_names(scene: Path):
    """Every body (but the world), joint, geom, site, actuator, camera, light, equality and key is named."""
    model = mujoco.MjModel.from_xml_path(str(scene))
    unnamed = []
    for kind, (obj, count) in _NAMED_OBJECTS.items():
        first = 1 if kind == "body" else 0
        unnamed += [f"{kind} {i}" for i in range(first, getattr(model, count)) if not mujoco.mj_id2name(model, obj, i)]
    assert not unnamed, f"{scene}: unnamed {unnamed}"


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_actuators_are_force_motors_in_physical_units_with_a_home_key(scene: Path):
    """Actuators are unit-gear motors limited to a real (not normalised) range; a home keyframe exists."""
    model = mujoco.MjModel.from_xml_path(str(scene))
    assert model.nu > 0
    np.testing.assert_array_equal(model.actuator_gear[:, 0], 1.0, err_msg=f"{scene}: gear must be 1")
    assert model.actuator_ctrllimited.all(), f"{scene}: every actuator needs a ctrlrange"
    assert model.actuator_biastype.tolist() == [0] * model.nu, f"{scene}: motors only (no servo bias)"
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home") >= 0, f"{scene}: no 'home' key"
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "end_effector") >= 0, f"{scene}: no end_effector"


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_one_second_of_pseudo_random_torques_raises_no_warning(scene: Path):
    """From home, 1 s of deterministic Halton-sequence torques spanning ctrlrange triggers no MuJoCo warning."""
    model = mujoco.MjModel.from_xml_path(str(scene))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    low, high = model.actuator_ctrlrange.T
    primes = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37][: model.nu]
    for step in range(int(round(1.0 / model.opt.timestep))):
        halton = np.array([mujoco.mju_Halton(step + 1, p) for p in primes])
        data.ctrl[:] = low + halton * (high - low)
        mujoco.mj_step(model, data)
    warnings = {mujoco.mjtWarning(i).name: w.number for i, w in enumerate(data.warning) if w.number}
    assert not warnings, f"{scene}: {warnings}"
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
