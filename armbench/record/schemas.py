"""JSON schemas (``jsonschema`` encoding) of every topic in an armbench log.

armbench's own topics (``armbench.*``) are flat objects of numbers and arrays of numbers, so every
field is plottable in Foxglove. Numbers may be ``null``: that is how a NaN is written (see
:mod:`armbench.record.jsonenc`). The Foxglove topics use Foxglove's well-known schema names, by
which Foxglove recognises them, and Foxglove's own published schema documents (vendored unchanged in
``foxglove_schemas/``, with their version and licence); they inline every nested type, so a reader
needs no ``$ref`` support.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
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

FOXGLOVE_SCHEMA_DIR = Path(__file__).with_name("foxglove_schemas")


def foxglove_schema(name: str) -> dict[str, Any]:
    """Returns Foxglove's published JSON schema of ``foxglove.<name>`` (vendored; see its README).

    Raises:
        ValueError: for a schema that is not vendored (the message lists those that are).
    """
    path = FOXGLOVE_SCHEMA_DIR / f"{name}.json"
    if not path.is_file():
        vendored = sorted(p.stem for p in FOXGLOVE_SCHEMA_DIR.glob("*.json"))
        raise ValueError(f"no vendored Foxglove schema {name!r}; vendored: {', '.join(vendored)}")
    return json.loads(path.read_text())


def scene_update_schema() -> dict[str, Any]:
    """Returns the ``foxglove.SceneUpdate`` schema (``/scene``: the geometry, written once)."""
    return foxglove_schema("SceneUpdate")


def frame_transforms_schema() -> dict[str, Any]:
    """Returns the ``foxglove.FrameTransforms`` schema (``/tf``: one transform per body)."""
    return foxglove_schema("FrameTransforms")
