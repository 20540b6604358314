"""JSON schemas (``jsonschema`` encoding) of every topic in an armbench log.

armbench's own topics (``armbench.*``) are flat objects of numbers and arrays of numbers, so every
field is plottable in Foxglove. Numbers may be ``null``: that is how a NaN is written (see
:mod:`armbench.record.jsonenc`). The Foxglove topics use Foxglove's well-known schema names, by
which Foxglove recognises them; their documents below are written from Foxglove's published field
lists (``foxglove.FrameTransforms``, ``foxglove.SceneUpdate``) and inline every nested type, so a
reader needs no ``$ref`` support.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

TOPIC_STATE = "/armbench/state"
TOPIC_REFERENCE = "/armbench/reference"
TOPIC_CONTROLLER = "/armbench/controller"
TOPIC_PLANT = "/armbench/plant"
TOPIC_TF = "/tf"
TOPIC_SCENE = "/scene"

SCHEMA_STATE = "armbench.JointState"
SCHEMA_REFERENCE = "armbench.Reference"
SCHEMA_CONTROLLER = "armbench.ControllerSignals"
SCHEMA_PLANT = "armbench.PlantInfo"
SCHEMA_TF = "foxglove.FrameTransforms"
SCHEMA_SCENE = "foxglove.SceneUpdate"

_DRAFT = "https://json-schema.org/draft/2020-12/schema"
_NUMBER = ["number", "null"]  # null = NaN


def _number(description: str) -> dict[str, Any]:
    return {"type": _NUMBER, "description": description}


def _vector(description: str, length: int | None = None) -> dict[str, Any]:
    schema: dict[str, Any] = {
        "type": "array",
        "items": {"type": _NUMBER},
        "description": description,
    }
    if length is not None:
        schema["minItems"] = schema["maxItems"] = length
    return schema


def _flat_object(title: str, description: str, fields: Mapping[str, dict]) -> dict[str, Any]:
    return {
        "$schema": _DRAFT,
        "title": title,
        "description": description,
        "type": "object",
        "properties": dict(fields),
        "required": list(fields),
        "additionalProperties": False,
    }


_T = _number("Simulation time mjData.time, s.")
_JOINT_UNITS = "rad for hinge joints, m for slide joints"


def joint_state_schema() -> dict[str, Any]:
    """Returns the schema of ``/armbench/state`` (one message per control step)."""
    return _flat_object(
        SCHEMA_STATE,
        "Measured joint state and applied torque of the controlled joints after one control "
        "step, plus MuJoCo's full generalized state for replay.",
        {
            "t": _T,
            "q": _vector(f"Joint positions of the controlled joints, shape (n,), {_JOINT_UNITS}."),
            "qd": _vector("Joint velocities of the controlled joints, shape (n,), rad/s or m/s."),
            "tau": _vector(
                "Torque applied to the controlled joints after clipping to the actuator "
                "limits, shape (n,), N m (hinge) or N (slide)."
            ),
            "qpos": _vector(
                "MuJoCo generalized positions mjData.qpos, shape (nq,); free and ball joints "
                "hold quaternions (w, x, y, z)."
            ),
            "qvel": _vector("MuJoCo generalized velocities mjData.qvel, shape (nv,)."),
        },
    )


def reference_schema() -> dict[str, Any]:
    """Returns the schema of ``/armbench/reference`` (the task's reference at each step)."""
    return _flat_object(
        SCHEMA_REFERENCE,
        "Reference trajectory of the controlled joints at the step's time.",
        {
            "t": _T,
            "q_ref": _vector(f"Reference joint positions, shape (n,), {_JOINT_UNITS}."),
            "qd_ref": _vector("Reference joint velocities, shape (n,), rad/s or m/s."),
            "qdd_ref": _vector("Reference joint accelerations, shape (n,), rad/s^2 or m/s^2."),
        },
    )


def signals_schema(title: str, description: str, shapes: Mapping[str, int | None]) -> dict:
    """Returns the schema of a dict-of-signals topic whose keys are fixed for the run.

    Args:
        title: ``SCHEMA_CONTROLLER`` or ``SCHEMA_PLANT``.
        description: what the signals are.
        shapes: signal name -> length of its vector, or None for a scalar.
    """
    fields = {"t": _T}
    for name, length in shapes.items():
        if length is None:
            fields[name] = _number(f"Signal {name!r} (scalar).")
        else:
            fields[name] = _vector(f"Signal {name!r}, shape ({length},).", length)
    return _flat_object(title, description, fields)


def controller_schema(shapes: Mapping[str, int | None]) -> dict[str, Any]:
    """Returns the schema of ``/armbench/controller`` for the controller's signal names."""
    return signals_schema(
        SCHEMA_CONTROLLER,
        "The controller's signals() at each step (units are the controller's; see its docs).",
        shapes,
    )


def plant_schema(shapes: Mapping[str, int | None]) -> dict[str, Any]:
    """Returns the schema of ``/armbench/plant`` for the env's per-step info keys."""
    return signals_schema(
        SCHEMA_PLANT,
        "Per-step plant quantities from the env's info (e.g. end-effector position in m, "
        "loop-closure error in m, clipped actions as 0/1).",
        shapes,
    )


# --- Foxglove ---------------------------------------------------------------------------------


def _obj(title: str, description: str, props: Mapping[str, dict]) -> dict[str, Any]:
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": dict(props),
        "required": list(props),
    }


def _float(description: str) -> dict[str, Any]:
    return {"type": "number", "description": description}


def _time(title: str, description: str, sec_minimum: int | None) -> dict[str, Any]:
    sec: dict[str, Any] = {"type": "integer", "description": "Whole seconds."}
    if sec_minimum is not None:
        sec["minimum"] = sec_minimum
    nsec = {"type": "integer", "minimum": 0, "maximum": 999_999_999,
            "description": "Additional nanoseconds, 0 to 999999999."}
    return _obj(title, description, {"sec": sec, "nsec": nsec})


def _timestamp(description: str) -> dict[str, Any]:
    return _time("time", description + " Simulation time.", 0)


def _vector3(description: str) -> dict[str, Any]:
    axes = {a: _float(f"{a} component") for a in "xyz"}
    return _obj("foxglove.Vector3", description, axes)


def _quaternion(description: str) -> dict[str, Any]:
    parts = {a: _float(f"{a} value") for a in "xyzw"}
    return _obj("foxglove.Quaternion", description + " Order x, y, z, w.", parts)


def _pose(description: str) -> dict[str, Any]:
    return _obj("foxglove.Pose", description, {
        "position": _vector3("Position in the entity's frame, m."),
        "orientation": _quaternion("Orientation in the entity's frame."),
    })


def _color(description: str) -> dict[str, Any]:
    channels = {c: {**_float(f"{c} channel, 0 to 1"), "minimum": 0, "maximum": 1} for c in "rgba"}
    return _obj("foxglove.Color", description, channels)


def _primitive(title: str, description: str, size: str, **extra: dict) -> dict[str, Any]:
    return _obj(title, description, {
        "pose": _pose("Pose of the primitive's centre."),
        "size": _vector3(size),
        **extra,
        "color": _color("Colour of the primitive."),
    })


def _unused(kind: str) -> dict[str, Any]:
    return {"type": "array", "items": {"type": "object"},
            "description": f"{kind} primitives (armbench writes none: always empty)."}


def _scene_entity() -> dict[str, Any]:
    cube = _primitive("foxglove.CubePrimitive", "A cube or rectangular prism.",
                      "Full edge lengths along x, y, z, m.")
    sphere = _primitive("foxglove.SpherePrimitive", "A sphere or ellipsoid.",
                        "Diameters along x, y, z, m.")
    cylinder = _primitive(
        "foxglove.CylinderPrimitive",
        "A cylinder, elliptic cylinder or truncated cone; flat faces perpendicular to local z.",
        "Bounding box: diameters along x and y, height along z, m.",
        bottom_scale=_float("Ratio of the bottom face (min z) diameter to the box, 0 to 1."),
        top_scale=_float("Ratio of the top face (max z) diameter to the box, 0 to 1."),
    )
    key_value = _obj("foxglove.KeyValuePair", "A key with its value.", {
        "key": {"type": "string", "description": "Key."},
        "value": {"type": "string", "description": "Value."},
    })
    return _obj("foxglove.SceneEntity", "A visual element in a 3D scene.", {
        "timestamp": _timestamp("Timestamp of the entity."),
        "frame_id": {"type": "string", "description": "Frame of reference (a body name)."},
        "id": {"type": "string", "description": "Identifier; replaces earlier entities."},
        "lifetime": _time("duration", "Time until removal; zero means forever.", None),
        "frame_locked": {"type": "boolean", "description": "Follow frame_id when it moves."},
        "metadata": {"type": "array", "items": key_value, "description": "Extra key/values."},
        "arrows": _unused("Arrow"),
        "cubes": {"type": "array", "items": cube, "description": "Cube primitives."},
        "spheres": {"type": "array", "items": sphere, "description": "Sphere primitives."},
        "cylinders": {"type": "array", "items": cylinder, "description": "Cylinder primitives."},
        "lines": _unused("Line"),
        "triangles": _unused("Triangle list"),
        "texts": _unused("Text"),
        "models": _unused("Model"),
    })


def scene_update_schema() -> dict[str, Any]:
    """Returns the ``foxglove.SceneUpdate`` schema (``/scene``: the geometry, written once)."""
    deletion = _obj("foxglove.SceneEntityDeletion", "Command to remove entities.", {
        "timestamp": _timestamp("Only matching entities earlier than this are deleted."),
        "type": {"type": "integer", "enum": [0, 1], "description": "0 MATCHING_ID, 1 ALL."},
        "id": {"type": "string", "description": "Id to match when type is MATCHING_ID."},
    })
    schema = _obj("foxglove.SceneUpdate", "An update to the entities of a 3D scene.", {
        "deletions": {"type": "array", "items": deletion, "description": "Entities to delete."},
        "entities": {"type": "array", "items": _scene_entity(),
                     "description": "Entities to add or replace (one per MuJoCo body)."},
    })
    return {"$schema": _DRAFT, **schema}


def frame_transforms_schema() -> dict[str, Any]:
    """Returns the ``foxglove.FrameTransforms`` schema (``/tf``: one transform per body)."""
    transform = _obj("foxglove.FrameTransform", "Pose of a child frame in its parent frame.", {
        "timestamp": _timestamp("Timestamp of the transform."),
        "parent_frame_id": {"type": "string", "description": "Parent frame (always 'world')."},
        "child_frame_id": {"type": "string", "description": "Child frame (the body name)."},
        "translation": _vector3("Body origin in the parent frame (mjData.xpos), m."),
        "rotation": _quaternion("Body orientation in the parent frame (mjData.xquat reordered)."),
    })
    schema = _obj("foxglove.FrameTransforms", "A list of transforms.", {
        "transforms": {"type": "array", "items": transform, "description": "The transforms."},
    })
    return {"$schema": _DRAFT, **schema}
