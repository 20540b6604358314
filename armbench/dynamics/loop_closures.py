"""The loop closures of a MuJoCo model: its connect and weld equalities as residual, Jacobian and gap."""

from __future__ import annotations

import math

import mujoco
import numpy as np


class LoopClosures:
    """The active connect and weld equalities of a model: residual phi, Jacobian J and dJ/dt.

    Each closure has 3 rows for its points (point 1 minus point 2, world frame, m) and a weld 3
    more for the orientation (rotation vector of frame 1 relative to frame 2, world frame, rad),
    zero when MuJoCo's equality is satisfied. The points and frames are MuJoCo's
    (mj_instantiateEquality): the two sites, or the body anchors stored in eq_data, each held as an
    offset and a rotation in its body's frame. The velocity rows are J_p(body 1, point 1) -
    J_p(body 2, point 2) and J_r(body 1) - J_r(body 2).
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        """Collects the active equalities; raises ValueError for kinds other than connect, weld."""
        self.model = model
        equalities = np.flatnonzero(model.eq_active0)
        connect, weld = int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)
        for i in equalities:
            if model.eq_type[i] not in (connect, weld):
                name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, i) or f"#{i}"
                raise ValueError(
                    f"equality {name!r} is a {mujoco.mjtEq(model.eq_type[i]).name}; "
                    "ClosedChainRobotModel closes loops with connect and weld equalities only"
                )
        sides = [self._sides(i) for i in equalities]
        self._bodies = np.array([[side[0] for side in pair] for pair in sides], dtype=int)
        self._bodies = self._bodies.reshape(-1, 2)
        self._offsets = np.array([[side[1] for side in pair] for pair in sides]).reshape(-1, 2, 3)
        # A weld with torquescale 0 leaves the orientation free, as in MuJoCo.
        self._welds = [
            (row, sides[row][0][2], sides[row][1][2])
            for row, i in enumerate(equalities)
            if model.eq_type[i] == weld and model.eq_data[i, 10] != 0
        ]
        self.rows = 3 * len(sides) + 3 * len(self._welds)
        self._jac_p = np.zeros((len(sides), 2, 3, model.nv))
        self._jac_r = np.zeros((len(sides), 2, 3, model.nv))
        # (point index, body, Jacobian buffers) per side, for the per-point MuJoCo calls; the rotational
        # Jacobian only where a weld uses it.
        welded = {closure for closure, _, _ in self._welds}
        self._calls = [
            (2 * closure + side, int(body), self._jac_p[closure, side],
             self._jac_r[closure, side] if closure in welded else None)
            for (closure, side), body in np.ndenumerate(self._bodies)
        ]  # fmt: skip
        # Both points' bodies in point order and their offsets as columns, for _points.
        self._point_bodies = self._bodies.ravel().astype(np.intp)
        self._offset_columns = self._offsets.reshape(-1, 3, 1)

    def _sides(self, i: int) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """Returns (body, offset, rotation) of both sides of equality i, in the body frames."""
        model = self.model
        if model.eq_objtype[i] == mujoco.mjtObj.mjOBJ_SITE:
            sites = model.eq_obj1id[i], model.eq_obj2id[i]
            return [
                (model.site_bodyid[s], model.site_pos[s].copy(), _matrix(model.site_quat[s]))
                for s in sites
            ]
        anchors = [model.eq_data[i, 0:3].copy(), model.eq_data[i, 3:6].copy()]
        rotations = [np.eye(3), np.eye(3)]
        if model.eq_type[i] == mujoco.mjtEq.mjEQ_WELD:
            anchors.reverse()  # a weld stores body 2's anchor first, then body 1's (relpose)
            rotations[0] = _matrix(model.eq_data[i, 6:10])
        bodies = model.eq_obj1id[i], model.eq_obj2id[i]
        return list(zip(bodies, anchors, rotations, strict=True))

    def _points(self, data: mujoco.MjData) -> np.ndarray:
        """Returns both points of every closure, world frame, shape (2k, 3), side 1 first."""
        bodies = self._point_bodies
        rotations = data.xmat[bodies].reshape(-1, 3, 3)
        return data.xpos[bodies] + (rotations @ self._offset_columns)[:, :, 0]

    def residual_and_jacobian(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Returns phi, shape (rows,), and J, shape (rows, nv); needs mj_kinematics, mj_comPos."""
        points = self._points(data)
        for point, body, jac_p, jac_r in self._calls:
            mujoco.mj_jac(self.model, data, jac_p, jac_r, points[point], body)
        residual = [(points[0::2] - points[1::2]).ravel()]
        jacobian = [(self._jac_p[:, 0] - self._jac_p[:, 1]).reshape(-1, self.model.nv)]
        if not self._welds:
            return residual[0], jacobian[0]
        for closure, rotation_1, rotation_2 in self._welds:
            frames = data.xmat[self._bodies[closure]].reshape(2, 3, 3)
            residual.append(_rotation_vector(frames[0] @ rotation_1, frames[1] @ rotation_2))
            jacobian.append(self._jac_r[closure, 0] - self._jac_r[closure, 1])
        return np.concatenate(residual), np.concatenate(jacobian)

    def gap(self, data: mujoco.MjData) -> float:
        """Returns the largest distance between the two points of a closure, m (needs mj_kinematics)."""
        if not len(self._bodies):
            return 0.0
        points = self._points(data)
        gaps = points[0::2] - points[1::2]
        # np.linalg.norm(gaps, axis=1)'s arithmetic, without its overhead; the largest root is the root of the
        # largest square (sqrt is monotone and correctly rounded).
        return math.sqrt(np.add.reduce(gaps * gaps, axis=1).max())

    def jacobian_rate(self, data: mujoco.MjData) -> np.ndarray:
        """Returns dJ/dt, shape (rows, nv), along data.qvel; needs mj_comVel after mj_comPos."""
        points = self._points(data)
        for point, body, jac_p, jac_r in self._calls:
            mujoco.mj_jacDot(self.model, data, jac_p, jac_r, points[point], body)
        rate = (self._jac_p[:, 0] - self._jac_p[:, 1]).reshape(-1, self.model.nv)
        if not self._welds:
            return rate
        rotations = [self._jac_r[closure, 0] - self._jac_r[closure, 1] for closure, _, _ in self._welds]
        return np.concatenate([rate, *rotations])


def _matrix(quaternion: np.ndarray) -> np.ndarray:
    """Returns the rotation matrix of a unit quaternion (w, x, y, z), shape (3, 3)."""
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, quaternion)
    return rotation.reshape(3, 3)


def _rotation_vector(rotation_1: np.ndarray, rotation_2: np.ndarray) -> np.ndarray:
    """Returns the rotation vector of frame 1 relative to frame 2, in the world frame, rad."""
    quaternion, relative = np.zeros(4), np.zeros(3)
    mujoco.mju_mat2Quat(quaternion, (rotation_2.T @ rotation_1).ravel())
    mujoco.mju_quat2Vel(relative, quaternion, 1.0)
    return rotation_2 @ relative
