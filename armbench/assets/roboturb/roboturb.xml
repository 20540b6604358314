<mujoco model="roboturb">
  <!-- The 7-DOF spatial Roboturb (Weihmann 2011, sec. 7.2 and 7.2.7): a RECONSTRUCTION. The thesis prints
    no link offsets, axis table or masses (they were only in its Fig. 7.10); README.md says what the
    geometry was rebuilt from, and sources every number or marks it "assumption". -->
  <compiler angle="radian" autolimits="true"/>

  <!-- README "Timestep": over 1 s of random torques updated every step, RK4 at 1 ms stays within
    7.3e-4 rad of a 0.025 ms RK4 reference (implicitfast: 2.1e-3; the zero-order hold dominates both).
    The thesis's statics have no contacts; the model has none either. -->
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="roboturb">
      <joint type="hinge" range="-3.14159265358979 3.14159265358979" damping="0" frictionloss="0"/>
      <motor gear="1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <!-- Source: Weihmann (2011) eqs. 7.49/7.50: 0.05 < L_A < 0.3 m, |F_A| < 70 N, the rail along base y.
        The axis points along -y, the sign that puts Table 7.18's carriage (printed L_A = -0.2558 m) at
        L_A = +0.2558 m, inside the stroke (README, step 3).
        Assumption (no drive data in the thesis): ball screw of lead 0.01 m driven by the 4.0e-6 kg m^2
        rotor of the large drives; armature = Jm (2 pi / lead)^2 = 4.0e-6 * (2 pi / 0.01)^2 = 1.579 kg.
        No friction data: damping = frictionloss = 0. -->
      <default class="rail_drive">
        <joint type="slide" axis="0 -1 0" range="0.05 0.3" armature="1.579"/>
        <motor ctrlrange="-70 70"/>
      </default>
      <!-- Assumption: geared drives with G = 100; rotor inertia Jm = 4.0e-6 kg m^2 (large drive: B, C, D)
        and 1.0e-6 kg m^2 (small drive: E, F, G); armature = G^2 Jm = 100^2 * 4.0e-6 = 0.04 and
        100^2 * 1.0e-6 = 0.01 kg m^2. Source of the torque limits: Weihmann (2011) eq. 7.50. -->
      <default class="large_drive">
        <joint armature="0.04"/>
        <default class="drive10">
          <motor ctrlrange="-10 10"/>
        </default>
        <default class="drive8">
          <motor ctrlrange="-8 8"/>
        </default>
      </default>
      <default class="drive4">
        <joint armature="0.01"/>
        <motor ctrlrange="-4 4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="link_orange" rgba="0.90 0.55 0.15 1"/>
    <material name="drive_gray" rgba="0.35 0.35 0.38 1"/>
    <material name="rail_dark" rgba="0.15 0.15 0.17 1"/>
    <material name="tool_steel" rgba="0.70 0.72 0.75 1"/>
  </asset>

  <worldbody>
    <!-- base_link is the thesis's base frame (rail along y, reconstruction of Fig. 7.10). The quaternion
      turns it by +pi/2 about world x: base y (the rail) is world +z, so the rail is vertical, B is a
      gravity-free yaw about it and C, D, F are horizontal pitch axes (README, step 5). -->
    <body name="base_link" pos="0 0 1.0" quat="0.707106781186548 0.707106781186548 0 0" childclass="roboturb">
      <!-- Assumption: the fixed column, aluminium bar 40 mm in diameter and 1.05 m long; welded to the world,
        so it does not enter the dynamics. Mass 2700 * pi * 0.02^2 * 1.05 = 3.563 kg. -->
      <inertial pos="0 -0.475 0" mass="3.563" diaginertia="0.3277 0.000713 0.3277"/>
      <geom name="column" class="visual" type="cylinder" size="0.02" fromto="0 0.05 0 0 -1.0 0"
        material="rail_dark"/>
      <body name="rail_link">
        <joint name="rail_joint" class="rail_drive"/>
        <!-- Assumption: carriage plate 0.08 x 0.10 x 0.02 m (0.432 kg) plus the 0.30 kg B drive on the rail
          axis. -->
        <inertial pos="0 0 0" mass="0.732" diaginertia="0.00051128 0.00033855 0.00072728"/>
        <geom name="carriage" class="visual" type="cylinder" size="0.035" fromto="0 0.05 0 0 -0.05 0"
          material="drive_gray"/>
        <!-- Reconstruction (README, step 4): B turns about the rail axis; Table 7.18's tau_B = 1.601 N m
          under F_x = 17.99 N puts the arm plane 1.601 / 17.99 = 0.089 m from it, the Z_Pdes = -0.089 m
          of sec. 7.2.7. -->
        <body name="b_link">
          <joint name="b_joint" class="drive10" axis="0 -1 0"/>
          <!-- Assumption: bracket 0.15 x 0.04 x 0.02 m and drop 0.04 x 0.02 x 0.089 m of aluminium
            (0.324 + 0.19224 kg) plus the 0.30 kg C drive at C. -->
          <inertial pos="0.120229 0 -0.043192" mass="0.81624"
            fullinertia="0.00155846 0.00324105 0.00187556 0 0.00104955 0"/>
          <geom name="b_bracket" class="visual" type="box" size="0.075 0.02 0.01" pos="0.075 0 0"
            material="link_orange"/>
          <geom name="b_drop" class="visual" type="box" size="0.02 0.01 0.0445" pos="0.15 0 -0.0445"
            material="link_orange"/>
          <!-- Reconstruction: C is 0.15 m out along base x from the rail axis (fits Table 7.18's
            X_Pdes = 0.4 m to 4e-7 m) and 0.089 m from it along base -z. -->
          <body name="c_link" pos="0.15 0 -0.089">
            <joint name="c_joint" class="drive10" axis="0 0 1"/>
            <!-- Assumption: 40 x 40 x 2 mm aluminium tube, 0.3 m (0.24624 kg), plus the 0.30 kg D drive. -->
            <inertial pos="0.232381 0 0" mass="0.54624" diaginertia="0.00025573 0.00508594 0.00504281"/>
            <geom name="c_drive" class="visual" type="cylinder" size="0.025 0.03" material="drive_gray"/>
            <geom name="c_tube" class="visual" type="box" size="0.15 0.02 0.02" pos="0.15 0 0"
              material="link_orange"/>
            <!-- Source: robots.md / planar model: C-D = 0.3 m, D-wrist = 0.3 m (eqs. 7.54/7.55). -->
            <body name="d_link" pos="0.3 0 0">
              <joint name="d_joint" class="drive8" axis="0 0 1"/>
              <!-- Assumption: 30 x 30 x 2 mm aluminium tube, 0.3 m (0.18144 kg), plus the 0.10 kg E drive
                0.05 m past D. -->
              <inertial pos="0.114468 0 0" mass="0.28144" diaginertia="0.0000629700 0.00205384 0.00205384"/>
              <geom name="d_drive" class="visual" type="cylinder" size="0.025 0.03" material="drive_gray"/>
              <geom name="d_tube" class="visual" type="box" size="0.15 0.015 0.015" pos="0.15 0 0"
                material="link_orange"/>
              <geom name="e_drive" class="visual" type="cylinder" size="0.0175"
                fromto="0.0275 0 0 0.0725 0 0" material="drive_gray"/>
              <!-- Spherical wrist (sec. 7.2.1): E, F and G intersect at the wrist centre W. -->
              <body name="e_link" pos="0.3 0 0">
                <joint name="e_joint" class="drive4" axis="1 0 0"/>
                <!-- Assumption: the 0.10 kg F drive, a 35 mm x 45 mm cylinder on the F axis. -->
                <inertial pos="0 0 0" mass="0.1" diaginertia="0.00002453 0.00002453 0.00001531"/>
                <geom name="f_drive" class="visual" type="cylinder" size="0.0175 0.0225"
                  material="drive_gray"/>
                <body name="f_link">
                  <joint name="f_joint" class="drive4" axis="0 0 1"/>
                  <!-- Assumption: the 0.10 kg G drive, centred 0.02 m past W on the G axis. -->
                  <inertial pos="0.02 0 0" mass="0.1" diaginertia="0.00001531 0.00002453 0.00002453"/>
                  <geom name="g_drive" class="visual" type="cylinder" size="0.0175"
                    fromto="-0.0025 0 0 0.0425 0 0" material="drive_gray"/>
                  <body name="g_link">
                    <joint name="g_joint" class="drive4" axis="1 0 0"/>
                    <!-- Assumption: flange, solid aluminium bar 20 mm in diameter, 0.05 m (0.0424115 kg). -->
                    <inertial pos="0.025 0 0" mass="0.0424115" diaginertia="0.00000212 0.0000099 0.0000099"/>
                    <geom name="flange" class="visual" type="cylinder" size="0.01" fromto="0 0 0 0.05 0 0"
                      material="tool_steel"/>
                    <!-- Source: robots.md: a 0.05 m flange after the wrist; the contact point of
                      sec. 7.2.7 is on the flange. x points along the flange (approach direction). -->
                    <site name="end_effector" pos="0.05 0 0" size="0.008" rgba="0.9 0.2 0.2 1"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="rail" joint="rail_joint" class="rail_drive"/>
    <motor name="b" joint="b_joint" class="drive10"/>
    <motor name="c" joint="c_joint" class="drive10"/>
    <motor name="d" joint="d_joint" class="drive8"/>
    <motor name="e" joint="e_joint" class="drive4"/>
    <motor name="f" joint="f_joint" class="drive4"/>
    <motor name="g" joint="g_joint" class="drive4"/>
  </actuator>

  <keyframe>
    <!-- The planar home carried over (planar B, C, D = spatial C, D, F): rail mid-stroke, elbow-up
      (theta_D = -pi/2), flange horizontal, wrist away from its theta_F = 0 singularity.
      ctrl = gravity load at this pose (README). -->
    <key name="home" qpos="0.175 0 1.0471975511966 -1.5707963267949 0 0.523598775511966 0"
      ctrl="-25.685832 0 2.315023 0.921555 0 0.030021 0"/>
  </keyframe>
</mujoco>
