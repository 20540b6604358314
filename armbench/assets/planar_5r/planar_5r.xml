<mujoco model="planar_5r">
  <!-- Duarte (2002) planar 5R arm in a vertical plane: total length 3 m and mass 3 kg split equally.
    Every number is sourced in README.md; "assumption" marks the ones the thesis does not give. -->
  <compiler angle="radian" autolimits="true"/>

  <!-- As planar_2r: RK4 at 1 ms, no contacts (the thesis's kinematics and inverse dynamics have none). -->
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="planar_5r">
      <!-- Assumption: no joint limits (the thesis gives none; CLP turns joint 1 by tens of rad) and no
        friction (none in the thesis). -->
      <joint type="hinge" axis="0 -1 0" limited="false" damping="0" frictionloss="0"/>
      <motor gear="1"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <!-- Assumption (the thesis models no drives): torque limit tau_max = twice the worst static gravity
        torque of the joint, rounded up to 1 N m: the links beyond joint j stretched horizontally load it
        with 9 g (n - j + 1)^2 / (2 n^2) N m (n = 5). Geared drives, G = 100, whose motor has a rotor
        inertia of 1e-4 s^2 times its rated torque tau_max / G (a 150 W DC motor: 1.4e-5 kg m^2, 0.18 N m):
        armature = G^2 Jm = 100 * 1e-4 * tau_max = 0.01 s^2 * tau_max. -->
      <!-- joint 1: tau_max = 2 x 44.1450 = 88.2900 -> 89 N m; armature = 0.01 * 89 = 0.89 kg m^2 -->
      <default class="drive1">
        <joint armature="0.89"/>
        <motor ctrlrange="-89 89"/>
      </default>
      <!-- joint 2: tau_max = 2 x 28.2528 = 56.5056 -> 57 N m; armature = 0.01 * 57 = 0.57 kg m^2 -->
      <default class="drive2">
        <joint armature="0.57"/>
        <motor ctrlrange="-57 57"/>
      </default>
      <!-- joint 3: tau_max = 2 x 15.8922 = 31.7844 -> 32 N m; armature = 0.01 * 32 = 0.32 kg m^2 -->
      <default class="drive3">
        <joint armature="0.32"/>
        <motor ctrlrange="-32 32"/>
      </default>
      <!-- joint 4: tau_max = 2 x 7.0632 = 14.1264 -> 15 N m; armature = 0.01 * 15 = 0.15 kg m^2 -->
      <default class="drive4">
        <joint armature="0.15"/>
        <motor ctrlrange="-15 15"/>
      </default>
      <!-- joint 5: tau_max = 2 x 1.7658 = 3.5316 -> 4 N m; armature = 0.01 * 4 = 0.04 kg m^2 -->
      <default class="drive5">
        <joint armature="0.04"/>
        <motor ctrlrange="-4 4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="link_green" rgba="0.25 0.60 0.45 1"/>
    <material name="joint_gray" rgba="0.35 0.35 0.38 1"/>
    <material name="base_dark" rgba="0.15 0.15 0.17 1"/>
  </asset>

  <worldbody>
    <!-- The plane of motion is world x-z (Duarte's x, y), joint 1 3.2 m above the floor; the hinges turn
      about -y, so a positive angle lifts a link towards +z. -->
    <body name="base_link" pos="0 0 3.2" childclass="planar_5r">
      <geom name="base_pedestal" class="visual" type="cylinder" size="0.06 1.6" pos="0 0.08 -1.6" material="base_dark"/>
      <!-- Source: Duarte (2002) L2335: l_i = 3 / 5 = 0.6 m, m_i = 3 / 5 = 0.6 kg.
        Assumption: each link's mass is a point at mid-link (eq. 3.36 has only m_i r_i^2 terms, no rotational
        inertia; r_i is not given); 1e-9 kg m^2 is the nominal inertia MuJoCo needs on a moving body. -->
      <body name="q1_link">
        <joint name="q1_joint" class="drive1"/>
        <inertial pos="0.3 0 0" mass="0.6" diaginertia="1e-9 1e-9 1e-9"/>
        <geom name="q1_housing" class="visual" type="cylinder" size="0.042 0.03" zaxis="0 1 0" material="joint_gray"/>
        <geom name="q1_segment" class="visual" size="0.030" fromto="0 0 0 0.6 0 0" material="link_green"/>
        <body name="q2_link" pos="0.6 0 0">
          <joint name="q2_joint" class="drive2"/>
          <inertial pos="0.3 0 0" mass="0.6" diaginertia="1e-9 1e-9 1e-9"/>
          <geom name="q2_housing" class="visual" type="cylinder" size="0.038 0.03" zaxis="0 1 0" material="joint_gray"/>
          <geom name="q2_segment" class="visual" size="0.026" fromto="0 0 0 0.6 0 0" material="link_green"/>
          <body name="q3_link" pos="0.6 0 0">
            <joint name="q3_joint" class="drive3"/>
            <inertial pos="0.3 0 0" mass="0.6" diaginertia="1e-9 1e-9 1e-9"/>
            <geom name="q3_housing" class="visual" type="cylinder" size="0.034 0.03" zaxis="0 1 0" material="joint_gray"/>
            <geom name="q3_segment" class="visual" size="0.022" fromto="0 0 0 0.6 0 0" material="link_green"/>
            <body name="q4_link" pos="0.6 0 0">
              <joint name="q4_joint" class="drive4"/>
              <inertial pos="0.3 0 0" mass="0.6" diaginertia="1e-9 1e-9 1e-9"/>
              <geom name="q4_housing" class="visual" type="cylinder" size="0.030 0.03" zaxis="0 1 0" material="joint_gray"/>
              <geom name="q4_segment" class="visual" size="0.018" fromto="0 0 0 0.6 0 0" material="link_green"/>
              <body name="q5_link" pos="0.6 0 0">
                <joint name="q5_joint" class="drive5"/>
                <inertial pos="0.3 0 0" mass="0.6" diaginertia="1e-9 1e-9 1e-9"/>
                <geom name="q5_housing" class="visual" type="cylinder" size="0.026 0.03" zaxis="0 1 0" material="joint_gray"/>
                <geom name="q5_segment" class="visual" size="0.014" fromto="0 0 0 0.6 0 0" material="link_green"/>
                <site name="end_effector" pos="0.6 0 0" size="0.03" rgba="0.9 0.3 0.2 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="q1" joint="q1_joint" class="drive1"/>
    <motor name="q2" joint="q2_joint" class="drive2"/>
    <motor name="q3" joint="q3_joint" class="drive3"/>
    <motor name="q4" joint="q4_joint" class="drive4"/>
    <motor name="q5" joint="q5_joint" class="drive5"/>
  </actuator>

  <keyframe>
    <!-- Joint 1 at pi/3 and the distal joints at the arm's largest manipulability (mu = sqrt(det(J J^T)),
      rounded to 1e-6 rad), the branch of Duarte's 3R max-mu configuration (pi/3, -0.796, -1.134) (sec. 3.2).
      ctrl = gravity torque at this pose, so the key is a rest state. -->
    <key name="home" qpos="1.0471975511966 -0.198147 -0.553317 -0.930288 -0.322037" ctrl="29.842254 21.896154 13.729554 5.283833 1.017646"/>
  </keyframe>
</mujoco>
