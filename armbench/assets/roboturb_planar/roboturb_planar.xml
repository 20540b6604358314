<mujoco model="roboturb_planar">
  <!-- The PRRR planar equivalent of the Roboturb (Weihmann 2011, sec. 7.2.1, after Simas 2008).
    Every number is sourced in README.md; "assumption" marks the ones the thesis does not give. -->
  <compiler angle="radian" autolimits="true"/>

  <!-- README "Timestep": over 1 s of random torques updated every step, RK4 at 1 ms stays within
    1.0e-3 rad of a 0.025 ms RK4 reference (implicitfast: 2.3e-3; the zero-order hold dominates both).
    The thesis's statics have no contacts; the model has none either. -->
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="roboturb_planar">
      <joint type="hinge" axis="0 0 1" range="-3.14159265358979 3.14159265358979" damping="0"
        frictionloss="0"/>
      <motor gear="1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <!-- Source: Weihmann (2011) eqs. 7.62 and 7.64: 0.05 < L_A < 0.3 m along theta_A = pi/6, |F_A| < 70 N.
        Assumption (no drive data in the thesis): ball screw of lead 0.01 m driven by the 4.0e-6 kg m^2
        rotor of the large drives; reflected mass armature = Jm (2 pi / lead)^2
        = 4.0e-6 * (2 pi / 0.01)^2 = 1.579 kg. No friction data: damping = frictionloss = 0. -->
      <default class="rail_drive">
        <joint type="slide" axis="0.866025403784439 0.5 0" range="0.05 0.3" armature="1.579"/>
        <motor ctrlrange="-70 70"/>
      </default>
      <!-- Assumption: geared drives with G = 100; rotor inertia Jm = 4.0e-6 kg m^2 (large drive, B and C)
        and 1.0e-6 kg m^2 (small drive, D); armature = G^2 Jm = 100^2 * 4.0e-6 = 0.04 and
        100^2 * 1.0e-6 = 0.01 kg m^2. Source of the torque limits: Weihmann (2011) eq. 7.62. -->
      <default class="large_drive">
        <joint armature="0.04"/>
        <default class="drive10">
          <motor ctrlrange="-10 10"/>
        </default>
        <default class="drive8">
          <motor ctrlrange="-8 8"/>
        </default>
      </default>
      <!-- Tables 7.15/7.16 reproduce only with 6 N m at D (README "Known issues"); 4 N m is the data sheet. -->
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
    <!-- base_link is the thesis frame: x, y span the plane of motion, y points up. The quaternion turns it
      by +pi/2 about world x, so the plane of motion is the world x-z plane, thesis +y is world +z (against
      gravity) and the joint axes (thesis +z) point along world -y. -->
    <body name="base_link" pos="0 0 0.6" quat="0.707106781186548 0.707106781186548 0 0"
      childclass="roboturb_planar">
      <!-- Assumption: the fixed rail beam, aluminium 0.40 x 0.03 x 0.02 m, centred on mid-stroke
        (0.475 m along pi/6 from the origin): 2700 * 2.4e-4 = 0.648 kg. It is welded to the world, so it
        does not enter the dynamics. -->
      <inertial pos="0.411362 0.2375 -0.02" quat="0.965925826289068 0 0 0.258819045102521" mass="0.648"
        diaginertia="0.0000702 0.008662 0.008689"/>
      <geom name="rail_beam" class="visual" type="box" size="0.2 0.015 0.01" pos="0.411362 0.2375 -0.02"
        quat="0.965925826289068 0 0 0.258819045102521" material="rail_dark"/>
      <geom name="pedestal" class="visual" type="cylinder" size="0.015"
        fromto="0.238157 0.1375 -0.02 0.238157 -0.6 -0.02"
        material="rail_dark"/>
      <!-- Source: Weihmann (2011) sec. 7.2.1: joint A starts at (0.26, 0.15) m, rounded from
        0.3 (cos pi/6, sin pi/6) = (0.259807621, 0.15) m, the value that closes Table 7.12 exactly. -->
      <body name="rail_link" pos="0.259807621135332 0.15 0">
        <joint name="rail_joint" class="rail_drive"/>
        <!-- Assumption: carriage plate 0.10 x 0.08 x 0.02 m (0.432 kg) plus the 0.30 kg B drive. -->
        <inertial pos="0 0 0" quat="0.965925826289068 0 0 0.258819045102521" mass="0.732"
          diaginertia="0.00038168 0.00051128 0.00068415"/>
        <geom name="carriage" class="visual" type="box" size="0.05 0.04 0.01" pos="0 0 -0.02"
          quat="0.965925826289068 0 0 0.258819045102521" material="drive_gray"/>
        <body name="b_link">
          <joint name="b_joint" class="drive10"/>
          <!-- Assumption: 40 x 40 x 2 mm aluminium tube, 0.3 m (0.24624 kg), plus the 0.30 kg C drive. -->
          <inertial pos="0.232381 0 0" mass="0.54624" diaginertia="0.00025573 0.00508594 0.00504281"/>
          <geom name="b_drive" class="visual" type="cylinder" size="0.025 0.03" material="drive_gray"/>
          <geom name="b_tube" class="visual" type="box" size="0.15 0.02 0.02" pos="0.15 0 0"
            material="link_orange"/>
          <body name="c_link" pos="0.3 0 0">
            <joint name="c_joint" class="drive8"/>
            <!-- Assumption: 30 x 30 x 2 mm aluminium tube, 0.3 m (0.18144 kg), plus the 0.10 kg D drive. -->
            <inertial pos="0.203297 0 0" mass="0.28144" diaginertia="0.0000721900 0.00285970 0.00285048"/>
            <geom name="c_drive" class="visual" type="cylinder" size="0.025 0.03" material="drive_gray"/>
            <geom name="c_tube" class="visual" type="box" size="0.15 0.015 0.015" pos="0.15 0 0"
              material="link_orange"/>
            <body name="d_link" pos="0.3 0 0">
              <joint name="d_joint" class="drive4"/>
              <!-- Assumption: solid aluminium bar, 20 mm diameter, 0.05 m (0.0424115 kg). -->
              <inertial pos="0.025 0 0" mass="0.0424115" diaginertia="0.00000212 0.0000099 0.0000099"/>
              <geom name="d_drive" class="visual" type="cylinder" size="0.0175 0.0225"
                material="drive_gray"/>
              <geom name="d_tool" class="visual" type="cylinder" size="0.01" fromto="0 0 0 0.05 0 0"
                material="tool_steel"/>
              <!-- Source: eqs. 7.54/7.55: tool length D-P = 0.05 m; x along the tool, so theta_P is the
                angle of the site x axis about thesis z. -->
              <site name="end_effector" pos="0.05 0 0" size="0.008" rgba="0.9 0.2 0.2 1"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="rail" joint="rail_joint" class="rail_drive"/>
    <motor name="b" joint="b_joint" class="drive10"/>
    <motor name="c" joint="c_joint" class="drive8"/>
    <motor name="d" joint="d_joint" class="drive4"/>
  </actuator>

  <keyframe>
    <!-- Rail mid-stroke; elbow-up (-pi < theta_C < 0) with theta_C = -pi/2, the 2R optimum of
      manipulability; tool horizontal (theta_P = 0). ctrl = gravity load at this pose (README). -->
    <key name="home" qpos="0.175 1.0471975511966 -1.5707963267949 0.523598775511966"
      ctrl="7.858259 1.703753 0.604586 0.010401"/>
  </keyframe>
</mujoco>
