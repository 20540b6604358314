"""Shared fixtures of the armbench.record tests: a tiny 3-joint arm."""

from __future__ import annotations

import mujoco
import pytest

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

@pytest.fixture
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(MODEL_XML)
