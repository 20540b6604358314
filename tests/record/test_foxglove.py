"""Tests of armbench.record.foxglove: body frames, geometry sizes and quaternion order."""

import hashlib
import json
import re

import jsonschema
import mujoco
import numpy as np
import pytest

from armbench.record import foxglove, schemas


def _entity(scene: dict, frame: str) -> dict:
    (entity,) = [e for e in scene["entities"] if e["frame_id"] == frame]
    return entity


def _xyz(v: dict) -> list[float]:
    return [v["x"], v["y"], v["z"]]


def _xyzw(q: dict) -> list[float]:
    return [q["x"], q["y"], q["z"], q["w"]]


def _matrix_from_xyzw(x, y, z, w) -> np.ndarray:
    """Rotation matrix of a unit quaternion given in Foxglove's (x, y, z, w) order."""
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


# Tolerance: MuJoCo normalises the MJCF quaternions in float64, a few ulp from the decimals.
TOL = dict(rtol=0, atol=1e-12)


def test_box_becomes_a_cube_of_full_edge_lengths_in_xyzw_order(model):
    """Box becomes a cube of full edge lengths in xyzw order."""
    (cube,) = _entity(foxglove.scene_update(model, 0), "base_link")["cubes"]
    # MJCF: size="0.1 0.2 0.3" (half-sizes) pos="0.01 0.02 0.03" quat="0.8 0 0.6 0" (w x y z)
    np.testing.assert_allclose(_xyz(cube["size"]), [0.2, 0.4, 0.6], **TOL)
    np.testing.assert_allclose(_xyz(cube["pose"]["position"]), [0.01, 0.02, 0.03], **TOL)
    np.testing.assert_allclose(_xyzw(cube["pose"]["orientation"]), [0, 0.6, 0, 0.8], **TOL)
    assert cube["color"] == pytest.approx({"r": 0.1, "g": 0.2, "b": 0.3, "a": 1.0})  # float32


def test_sphere_size_is_its_diameter_and_its_material_gives_the_colour(model):
    """Sphere size is its diameter and its material gives the colour."""
    upper = _entity(foxglove.scene_update(model, 0), "upper_link")
    sphere = [s for s in upper["spheres"] if _xyz(s["pose"]["position"]) == [0, 0, 0]]
    (sphere,) = sphere  # MJCF: size="0.07" material="red" at the body origin
    np.testing.assert_allclose(_xyz(sphere["size"]), [0.14, 0.14, 0.14], **TOL)
    assert sphere["color"] == {"r": 1.0, "g": 0.0, "b": 0.0, "a": 1.0}


def test_capsule_becomes_a_cylinder_and_two_end_spheres_along_its_axis(model):
    """Capsule becomes a cylinder and two end spheres along its axis."""
    upper = _entity(foxglove.scene_update(model, 0), "upper_link")
    # MJCF: size="0.05 0.2" (radius, half-length) pos="0 0 0.2" quat="0.6 0.8 0 0"
    (cyl,) = upper["cylinders"]
    np.testing.assert_allclose(_xyz(cyl["size"]), [0.1, 0.1, 0.4], **TOL)
    np.testing.assert_allclose(_xyz(cyl["pose"]["position"]), [0, 0, 0.2], **TOL)
    np.testing.assert_allclose(_xyzw(cyl["pose"]["orientation"]), [0.8, 0, 0, 0.6], **TOL)
    assert (cyl["bottom_scale"], cyl["top_scale"]) == (1.0, 1.0)
    # The capsule axis is the geom's z, rotated by 2*acos(0.6) about x: R e_z = (0, -0.96, -0.28).
    axis = np.array([0.0, -2 * 0.8 * 0.6, 0.6**2 - 0.8**2])
    caps = [s for s in upper["spheres"] if _xyz(s["pose"]["position"]) != [0, 0, 0]]
    ends = sorted(_xyz(s["pose"]["position"]) for s in caps)
    expected = sorted(([0, 0, 0.2] + sign * 0.2 * axis).tolist() for sign in (1, -1))
    np.testing.assert_allclose(ends, expected, **TOL)
    for s in caps:
        np.testing.assert_allclose(_xyz(s["size"]), [0.1, 0.1, 0.1], **TOL)
        assert s["color"] == pytest.approx({"r": 0.0, "g": 1.0, "b": 0.0, "a": 0.5})


def test_cylinder_size_is_diameter_and_full_height(model):
    """Cylinder size is diameter and full height."""
    fore = _entity(foxglove.scene_update(model, 0), "fore_link")
    (cyl,) = fore["cylinders"]  # MJCF: size="0.04 0.15" pos="0 0.1 0" quat="0.5 0.5 0.5 0.5"
    np.testing.assert_allclose(_xyz(cyl["size"]), [0.08, 0.08, 0.3], **TOL)
    np.testing.assert_allclose(_xyz(cyl["pose"]["position"]), [0, 0.1, 0], **TOL)
    np.testing.assert_allclose(_xyzw(cyl["pose"]["orientation"]), [0.5, 0.5, 0.5, 0.5], **TOL)


def test_collision_geoms_are_not_drawn_and_the_floor_is_a_thin_cube(model):
    """Collision geoms are not drawn and the floor is a thin cube."""
    scene = foxglove.scene_update(model, 0)
    assert _entity(scene, "fore_link")["cubes"] == []  # fore_collision is group 3
    (floor,) = _entity(scene, "world")["cubes"]  # MJCF: plane size="1 2 0.1"
    np.testing.assert_allclose(_xyz(floor["size"]), [2, 4, foxglove.PLANE_THICKNESS], **TOL)
    assert floor["pose"]["position"]["z"] == pytest.approx(-foxglove.PLANE_THICKNESS / 2)


def test_every_entity_follows_its_body_frame_forever(model):
    """Every entity follows its body frame forever."""
    scene = foxglove.scene_update(model, 1_500_000_000)
    assert [e["frame_id"] for e in scene["entities"]] == [
        "world", "base_link", "upper_link", "fore_link"]
    for e in scene["entities"]:
        assert e["frame_locked"] is True
        assert e["lifetime"] == {"sec": 0, "nsec": 0}
        assert e["timestamp"] == {"sec": 1, "nsec": 500_000_000}


def test_tf_rotation_is_the_body_orientation_in_xyzw_order(model):
    """Tf rotation is the body orientation in xyzw order."""
    data = mujoco.MjData(model)
    data.qpos[:] = [0.3, -0.7, 1.1]
    mujoco.mj_forward(model, data)
    message = foxglove.frame_transforms(model, data, 0)
    names = foxglove.body_frame_ids(model)
    for tf in message["transforms"]:
        b = names.index(tf["child_frame_id"])
        assert tf["parent_frame_id"] == "world"
        np.testing.assert_allclose(_xyz(tf["translation"]), data.xpos[b], rtol=0, atol=0)
        rotation = _matrix_from_xyzw(*_xyzw(tf["rotation"]))
        np.testing.assert_allclose(rotation, data.xmat[b].reshape(3, 3), rtol=0, atol=1e-12)


def test_fast_tf_encoder_matches_the_plain_implementation(model):
    """Fast tf encoder matches the plain implementation."""
    data = mujoco.MjData(model)
    data.qpos[:] = [0.3, -0.7, 1.1]
    mujoco.mj_forward(model, data)
    encoder = foxglove.FrameTransformsEncoder(model)
    assert encoder.load(data.xpos, data.xquat)
    t_ns = 12_345_678_901
    assert json.loads(encoder.encode(t_ns)) == foxglove.frame_transforms(model, data, t_ns)


def test_fast_tf_encoder_reports_non_finite_poses(model):
    """Fast tf encoder reports non finite poses."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    data.xpos[2, 1] = np.nan
    assert not foxglove.FrameTransformsEncoder(model).load(data.xpos, data.xquat)


def _violations(instance: dict, schema: dict) -> list[str]:
    """Returns jsonschema's violations of schema by instance, as 'path: message' strings."""
    validator = jsonschema.Draft202012Validator(schema)
    return [f"{error.json_path}: {error.message}" for error in validator.iter_errors(instance)]


def test_scene_and_tf_validate_against_foxglove_s_published_schemas(model):
    """/scene and /tf messages validate against Foxglove's own schemas (the vendored @foxglove/schemas files)."""
    data = mujoco.MjData(model)
    data.qpos[:] = [0.3, -0.7, 1.1]
    mujoco.mj_forward(model, data)
    scene = json.loads(json.dumps(foxglove.scene_update(model, 2_000_000)))
    encoder = foxglove.FrameTransformsEncoder(model)
    assert encoder.load(data.xpos, data.xquat)
    tf = json.loads(encoder.encode(2_000_000))  # what the recorder writes
    assert schemas.scene_update_schema()["title"] == "foxglove.SceneUpdate"
    assert schemas.frame_transforms_schema()["title"] == "foxglove.FrameTransforms"
    assert _violations(scene, schemas.scene_update_schema()) == []
    assert _violations(tf, schemas.frame_transforms_schema()) == []


def test_foxglove_s_schemas_reject_a_drifted_message(model):
    """A missing field, a wrong type or a negative time each fail Foxglove's schemas (the check can fail)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    tf = foxglove.frame_transforms(model, data, 0)
    tf["transforms"][0]["rotation"].pop("w")
    assert _violations(tf, schemas.frame_transforms_schema()) == [
        "$.transforms[0].rotation: 'w' is a required property"]
    scene = json.loads(json.dumps(foxglove.scene_update(model, 0)))
    scene["entities"][0]["frame_locked"] = 1
    scene["entities"][0]["timestamp"]["sec"] = -1
    assert sorted(_violations(scene, schemas.scene_update_schema())) == [
        "$.entities[0].frame_locked: 1 is not of type 'boolean'",
        "$.entities[0].timestamp.sec: -1 is less than the minimum of 0",
    ]


@pytest.mark.parametrize("name", ["FrameTransforms", "SceneUpdate"])
def test_vendored_foxglove_schemas_are_the_files_their_readme_names(name):
    """Each vendored schema file has the sha256 its README records (a local edit of Foxglove's file fails)."""
    readme = (schemas.FOXGLOVE_SCHEMA_DIR / "README.md").read_text()
    (recorded,) = re.findall(rf"^\| {name}\.json \| `([0-9a-f]{{64}})` \|$", readme, flags=re.MULTILINE)
    actual = hashlib.sha256((schemas.FOXGLOVE_SCHEMA_DIR / f"{name}.json").read_bytes()).hexdigest()
    assert actual == recorded
    assert (schemas.FOXGLOVE_SCHEMA_DIR / "LICENSE").read_text().startswith("MIT License")


def test_unnamed_bodies_get_a_frame_id_from_their_index():
    """Unnamed bodies get a frame id from their index."""
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>")
    assert foxglove.body_frame_ids(model) == ["world", "body1"]


def test_ellipsoid_mesh_and_infinite_plane_are_approximated_as_documented():
    """Ellipsoid mesh and infinite plane are approximated as documented."""
    model = mujoco.MjModel.from_xml_string("""
      <mujoco>
        <asset><mesh name="wedge" vertex="0 0 0  0.2 0 0  0 0.4 0  0 0 0.6"/></asset>
        <worldbody>
          <geom name="ground" type="plane" size="0 0 1"/>
          <body name="b">
            <geom type="ellipsoid" size="0.1 0.2 0.3"/>
            <geom name="wedge_geom" type="mesh" mesh="wedge"/>
          </body>
        </worldbody>
      </mujoco>""")
    scene = foxglove.scene_update(model, 0)
    body = _entity(scene, "b")
    (ellipsoid,) = body["spheres"]
    np.testing.assert_allclose(_xyz(ellipsoid["size"]), [0.2, 0.4, 0.6], **TOL)
    (box,) = body["cubes"]  # the mesh's bounding box, in the geom frame the compiler chose
    g = model.geom("wedge_geom").id
    aabb, rotation = model.geom_aabb[g], np.zeros(9)
    mujoco.mju_quat2Mat(rotation, model.geom_quat[g])
    centre = model.geom_pos[g] + rotation.reshape(3, 3) @ aabb[:3]
    np.testing.assert_allclose(_xyz(box["size"]), 2 * aabb[3:], **TOL)
    np.testing.assert_allclose(_xyz(box["pose"]["position"]), centre, **TOL)
    np.testing.assert_allclose(_xyzw(box["pose"]["orientation"]),
                               [*model.geom_quat[g][1:], model.geom_quat[g][0]], **TOL)
    (ground,) = _entity(scene, "world")["cubes"]
    side = 4 * model.stat.extent
    np.testing.assert_allclose(_xyz(ground["size"])[:2], [side, side], **TOL)
