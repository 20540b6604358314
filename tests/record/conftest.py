"""Shared fixtures of the armbench.record tests: a tiny 3-joint arm and a scripted run."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import pytest

from armbench.record import Recorder

# One geom of each drawn kind, with non-trivial poses, plus a collision-only geom (group 3).
MODEL_XML = """
<mujoco model="record_test">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001"/>
  <asset>
    <material name="red" rgba="1 0 0 1"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="1 2 0.1" rgba="0.8 0.8 0.8 1"/>
    <body name="base_link" pos="0 0 0.1">
      <joint name="yaw_joint" axis="0 0 1"/>
      <geom name="base_box" type="box" size="0.1 0.2 0.3" pos="0.01 0.02 0.03"
            quat="0.8 0 0.6 0" rgba="0.1 0.2 0.3 1"/>
      <body name="upper_link" pos="0 0 0.4">
        <joint name="pitch_joint" axis="0 1 0"/>
        <geom name="upper_capsule" type="capsule" size="0.05 0.2" pos="0 0 0.2"
              quat="0.6 0.8 0 0" rgba="0 1 0 0.5"/>
        <geom name="upper_sphere" type="sphere" size="0.07" material="red"/>
        <body name="fore_link" pos="0 0 0.4">
          <joint name="roll_joint" axis="1 0 0"/>
          <geom name="fore_cylinder" type="cylinder" size="0.04 0.15" pos="0 0.1 0"
                quat="0.5 0.5 0.5 0.5"/>
          <geom name="fore_collision" type="box" size="0.01 0.01 0.01" group="3"/>
          <site name="end_effector" pos="0 0 0.3"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="yaw" joint="yaw_joint" ctrlrange="-2 2"/>
    <motor name="pitch" joint="pitch_joint" ctrlrange="-2 2"/>
    <motor name="roll" joint="roll_joint" ctrlrange="-2 2"/>
  </actuator>
</mujoco>
"""

CONFIG = {"robot": "record_test", "controller": {"name": "pd", "kp": [10.0, 10.0, 5.0]},
          "seed": 7, "control_period": 0.001}
METADATA = {"armbench": "0.1.0", "robot": "record_test", "seed": 7, "timestep": 0.001,
            "gains": {"kp": [10.0, 10.0, 5.0]}}


@pytest.fixture
def model() -> mujoco.MjModel:
    """Returns the compiled 3-joint test arm."""
    return mujoco.MjModel.from_xml_string(MODEL_XML)


@dataclass
class Written:
    """Everything a scripted run passed to log_step, stacked per topic and field."""

    topics: dict[str, dict[str, list]] = field(default_factory=dict)

    def add(self, topic: str, **fields) -> None:
        """Appends a copy of each field's value to that field's column of the topic."""
        columns = self.topics.setdefault(topic, {})
        for name, value in fields.items():
            columns.setdefault(name, []).append(np.array(value, dtype=float, copy=True))

    def arrays(self) -> dict[str, dict[str, np.ndarray]]:
        """Returns every column stacked into one array, per topic and field."""
        return {t: {k: np.stack(v) for k, v in cols.items()} for t, cols in self.topics.items()}


def run(recorder: Recorder, model: mujoco.MjModel, steps: int, *, nan_from: int | None = None,
        ) -> Written:
    """Steps the model under a scripted torque and logs every step; returns what was logged.

    From step nan_from on, the reference and a signal hold NaN and +-inf, as a diverged run's do.
    """
    data = mujoco.MjData(model)
    written = Written()
    ee = model.site("end_effector").id
    for k in range(steps):
        raw = 3.0 * np.sin(0.01 * k + np.arange(3))
        tau = np.clip(raw, -2.0, 2.0)
        data.ctrl[:] = tau
        mujoco.mj_step(model, data)
        t = data.time
        phase = t + np.arange(3)
        q_ref, qd_ref, qdd_ref = np.sin(phase), np.cos(phase), -np.sin(phase)
        signals = {"error_norm": float(np.linalg.norm(q_ref - data.qpos)), "s": data.qvel - qd_ref}
        if nan_from is not None and k >= nan_from:
            qdd_ref = np.array([np.nan, np.inf, -np.inf])
            signals["error_norm"] = np.nan
        plant = {"end_effector_position": data.site_xpos[ee].copy(), "clipped_actions": raw != tau}
        recorder.log_step(data.time, data.qpos, data.qvel, q=data.qpos, qd=data.qvel, tau=tau, q_ref=q_ref,
                          qd_ref=qd_ref, qdd_ref=qdd_ref, signals=signals, plant=plant)
        written.add("/armbench/state", t=t, q=data.qpos, qd=data.qvel, tau=tau, qpos=data.qpos,
                    qvel=data.qvel)
        written.add("/armbench/reference", t=t, q_ref=q_ref, qd_ref=qd_ref, qdd_ref=qdd_ref)
        written.add("/armbench/controller", t=t, **signals)
        written.add("/armbench/plant", t=t, **plant)
    return written


def record(path: Path, model: mujoco.MjModel, steps: int, **kwargs) -> Written:
    """Records a complete run of the given number of steps to path."""
    nan_from = kwargs.pop("nan_from", None)
    with Recorder(path, model, model_xml=MODEL_XML, config=CONFIG, metadata=METADATA,
                  **kwargs) as recorder:
        return run(recorder, model, steps, nan_from=nan_from)
