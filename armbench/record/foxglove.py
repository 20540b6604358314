"""MuJoCo model/data -> Foxglove ``FrameTransforms`` (body poses) and ``SceneUpdate`` (geometry).

Frames: ``world`` is MuJoCo's world body; every other body ``b`` is a frame named after it (see
:func:`body_frame_ids`) whose transform from ``world`` is ``(xpos[b], xquat[b])``. MuJoCo writes
quaternions (w, x, y, z), Foxglove (x, y, z, w); this module does the reordering.

Geometry: one ``SceneEntity`` per body that has drawable geoms, in the body's frame, with
``frame_locked`` so it follows the body's transform, and a zero lifetime (forever). Geoms of groups
0-2 are drawn (the groups MuJoCo's viewer shows by default); collision geoms in groups 3-5 are not.
Each MuJoCo geom type becomes Foxglove primitives as follows (MuJoCo sizes are radii and
half-lengths, Foxglove sizes are diameters and full lengths):

===========  ==================================================================================
MuJoCo       Foxglove
===========  ==================================================================================
sphere r     sphere, size (2r, 2r, 2r)
capsule r,h  cylinder size (2r, 2r, 2h) plus two spheres of diameter 2r at +-h along local z
ellipsoid    sphere, size (2a, 2b, 2c)
cylinder r,h cylinder, size (2r, 2r, 2h) (both along local z)
box a,b,c    cube, size (2a, 2b, 2c)
plane a,b    cube (2a, 2b, 1 mm) just below the plane's surface; an infinite plane (a or b = 0)
             gets a half-size of 2 * model.stat.extent
mesh         approximated by its bounding box (geom_aabb) as a cube
hfield, sdf  not drawn
===========  ==================================================================================

Colour: ``geom_rgba``, or the material's rgba when the geom has a material and its rgba is
MuJoCo's default (0.5, 0.5, 0.5, 1), which is the rule MuJoCo's renderer follows.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import orjson

WORLD_FRAME = "world"
VISUAL_GROUPS = (0, 1, 2)
PLANE_THICKNESS = 0.001  # m; thin enough to read as a surface, thick enough to render
_DEFAULT_RGBA = (0.5, 0.5, 0.5, 1.0)  # MuJoCo's internal default geom rgba

_G = mujoco.mjtGeom


def body_frame_ids(model: mujoco.MjModel) -> list[str]:
    """Returns the frame id of every body, indexed by body id (body 0 is ``world``).

    A body without a name gets ``body<id>`` (MuJoCo names are unique, so only an unnamed body
    needs the fallback).
    """
    return [model.body(i).name or f"body{i}" for i in range(model.nbody)]


def timestamp(t_ns: int) -> dict[str, int]:
    """Returns a Foxglove time ``{sec, nsec}`` for a time in ns."""
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def wxyz_to_xyzw(quat_wxyz: np.ndarray) -> dict[str, float]:
    """Returns a Foxglove Quaternion dict from a MuJoCo quaternion (w, x, y, z)."""
    w, x, y, z = (float(v) for v in quat_wxyz)
    return {"x": x, "y": y, "z": z, "w": w}


def _vec3(v: np.ndarray) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


# --- /tf ----------------------------------------------------------------------------------------


def frame_transforms(model: mujoco.MjModel, data: mujoco.MjData, t_ns: int) -> dict[str, Any]:
    """Returns the ``foxglove.FrameTransforms`` message of all bodies but ``world``.

    This is the plain reference implementation; the recorder uses :class:`FrameTransformsEncoder`.
    """
    names = body_frame_ids(model)
    stamp = timestamp(t_ns)
    return {"transforms": [
        {
            "timestamp": dict(stamp),
            "parent_frame_id": WORLD_FRAME,
            "child_frame_id": names[b],
            "translation": _vec3(data.xpos[b]),
            "rotation": wxyz_to_xyzw(data.xquat[b]),
        }
        for b in range(1, model.nbody)
    ]}


class FrameTransformsEncoder:
    """Encodes the ``/tf`` message of a model as JSON, fast: the message of :func:`frame_transforms`.

    The poses are copied into one array by :meth:`load`; :meth:`encode` builds the message from it
    and encodes it with orjson, which writes every float exactly (see :mod:`armbench.record.jsonenc`).
    """

    def __init__(self, model: mujoco.MjModel):
        """Keeps the frame names of model's bodies 1..nbody-1."""
        self._names = body_frame_ids(model)[1:]
        self._values = np.empty((len(self._names), 7))

    def load(self, xpos: np.ndarray, xquat: np.ndarray) -> bool:
        """Copies the body poses (all bodies, world included) in; returns True if all finite."""
        v = self._values
        v[:, 0:3] = xpos[1:]
        v[:, 3:6] = xquat[1:, 1:4]
        v[:, 6] = xquat[1:, 0]
        return bool(np.isfinite(v).all())

    def encode(self, t_ns: int) -> bytes:
        """Returns the UTF-8 JSON of the poses last loaded (which must be finite), stamped t_ns."""
        stamp = timestamp(t_ns)
        return orjson.dumps({"transforms": [
            {
                "timestamp": stamp,
                "parent_frame_id": WORLD_FRAME,
                "child_frame_id": name,
                "translation": {"x": x, "y": y, "z": z},
                "rotation": {"x": qx, "y": qy, "z": qz, "w": qw},
            }
            for name, (x, y, z, qx, qy, qz, qw) in zip(self._names, self._values.tolist(), strict=True)
        ]})


# --- /scene -------------------------------------------------------------------------------------


def geom_color(model: mujoco.MjModel, g: int) -> dict[str, float]:
    """Returns the Foxglove Color of geom g (its rgba, or its material's; see module doc)."""
    rgba = model.geom_rgba[g]
    matid = model.geom_matid[g]
    if matid >= 0 and tuple(rgba) == _DEFAULT_RGBA:
        rgba = model.mat_rgba[matid]
    r, gr, b, a = (float(c) for c in rgba)
    return {"r": r, "g": gr, "b": b, "a": a}


def _offset(pos: np.ndarray, quat: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Returns pos + R(quat) @ local, a point of the geom's frame in the body's frame."""
    out = np.empty(3)
    mujoco.mju_rotVecQuat(out, np.asarray(local, dtype=float), quat)
    return pos + out


def _prim(position: np.ndarray, quat_wxyz: np.ndarray, size, color) -> dict[str, Any]:
    return {
        "pose": {"position": _vec3(position), "orientation": wxyz_to_xyzw(quat_wxyz)},
        "size": _vec3(np.asarray(size, dtype=float)),
        "color": dict(color),
    }


def _cylinder(position, quat_wxyz, size, color) -> dict[str, Any]:
    return {**_prim(position, quat_wxyz, size, color), "bottom_scale": 1.0, "top_scale": 1.0}


def geom_primitives(model: mujoco.MjModel, g: int) -> dict[str, list[dict[str, Any]]]:
    """Returns geom g as Foxglove primitives in its body's frame: {"cubes"|"spheres"|...: [...]}.

    An undrawn type (hfield, sdf) returns an empty dict.
    """
    kind = model.geom_type[g]
    pos, quat, size = model.geom_pos[g], model.geom_quat[g], model.geom_size[g]
    color = geom_color(model, g)
    if kind == _G.mjGEOM_SPHERE:
        return {"spheres": [_prim(pos, quat, [2 * size[0]] * 3, color)]}
    if kind == _G.mjGEOM_ELLIPSOID:
        return {"spheres": [_prim(pos, quat, 2 * size[:3], color)]}
    if kind == _G.mjGEOM_BOX:
        return {"cubes": [_prim(pos, quat, 2 * size[:3], color)]}
    if kind == _G.mjGEOM_CYLINDER:
        d, h = 2 * size[0], 2 * size[1]
        return {"cylinders": [_cylinder(pos, quat, [d, d, h], color)]}
    if kind == _G.mjGEOM_CAPSULE:
        d, half = 2 * size[0], size[1]
        caps = [_prim(_offset(pos, quat, [0, 0, s * half]), quat, [d] * 3, color) for s in (1, -1)]
        return {"cylinders": [_cylinder(pos, quat, [d, d, 2 * half], color)], "spheres": caps}
    if kind == _G.mjGEOM_PLANE:
        fallback = 2 * model.stat.extent
        a, b = (s if s > 0 else fallback for s in size[:2])
        centre = _offset(pos, quat, [0, 0, -PLANE_THICKNESS / 2])
        return {"cubes": [_prim(centre, quat, [2 * a, 2 * b, PLANE_THICKNESS], color)]}
    if kind == _G.mjGEOM_MESH:
        aabb = model.geom_aabb[g]  # centre (3) and half-sizes (3) in the geom frame
        return {"cubes": [_prim(_offset(pos, quat, aabb[:3]), quat, 2 * aabb[3:], color)]}
    return {}


def scene_update(model: mujoco.MjModel, t_ns: int) -> dict[str, Any]:
    """Returns the ``foxglove.SceneUpdate`` drawing every visual geom, one entity per body."""
    names = body_frame_ids(model)
    stamp = timestamp(t_ns)
    kinds = ("cubes", "spheres", "cylinders")
    entities = []
    for b in range(model.nbody):
        geoms = [g for g in range(model.ngeom)
                 if model.geom_bodyid[g] == b and model.geom_group[g] in VISUAL_GROUPS]
        prims: dict[str, list] = {k: [] for k in kinds}
        for g in geoms:
            for k, items in geom_primitives(model, g).items():
                prims[k].extend(items)
        if not any(prims.values()):
            continue
        entities.append({
            "timestamp": dict(stamp),
            "frame_id": names[b],
            "id": names[b],
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": True,
            "metadata": [{"key": "mujoco_body_id", "value": str(b)}],
            "arrows": [], **prims, "lines": [], "triangles": [], "texts": [], "models": [],
        })
    return {"deletions": [], "entities": entities}
