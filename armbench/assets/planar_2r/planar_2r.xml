<mujoco model="planar_2r">
  <!-- Galhano (1992) 2R arm in a vertical plane. Every number is sourced in README.md. -->
  <compiler angle="radian" autolimits="true"/>

  <!-- The closed-form reference dynamics (Galhano eqs. 4.14-4.16) have no contacts and no friction. -->
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="planar_2r">
      <joint type="hinge" axis="0 -1 0" range="-3.14159265358979 3.14159265358979"/>
      <motor gear="1"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <!-- Assumption: torque limits about 2.8x (shoulder) and 4x (elbow) the worst static gravity
        torque, 10.6 and 2.47 N m with the arm stretched horizontally (README, "Assumptions"). -->
      <default class="shoulder_drive">
        <motor ctrlrange="-30 30"/>
      </default>
      <default class="elbow_drive">
        <motor ctrlrange="-10 10"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="link_blue" rgba="0.20 0.40 0.75 1"/>
    <material name="joint_gray" rgba="0.35 0.35 0.38 1"/>
    <material name="base_dark" rgba="0.15 0.15 0.17 1"/>
  </asset>

  <worldbody>
    <body name="base_link" pos="0 0 0.8" childclass="planar_2r">
      <geom name="base_pedestal" class="visual" type="cylinder" size="0.04 0.4" pos="0 0.06 -0.4"
        material="base_dark"/>
      <!-- Source: Galhano (1992) Table 3.1: l1 = 0.30 m, m1 = 2.16 kg, I1 = 0.01755 kg m^2.
        Assumption: centre of mass at l1/2; axial inertia of a 25 mm-radius tube (no planar effect). -->
      <body name="upper_arm_link">
        <joint name="shoulder_joint"/>
        <inertial pos="0.15 0 0" mass="2.16" diaginertia="0.000675 0.01755 0.01755"/>
        <geom name="shoulder_housing" class="visual" type="cylinder" size="0.035 0.03"
          zaxis="0 1 0" material="joint_gray"/>
        <geom name="upper_arm" class="visual" size="0.025" fromto="0 0 0 0.3 0 0" material="link_blue"/>
        <!-- Source: Galhano (1992) Table 3.1: l2 = 0.30 m, m2 = 1.68 kg, I2 = 0.01324 kg m^2.
          Assumption: centre of mass at l2/2; axial inertia of a 20 mm-radius tube. -->
        <body name="forearm_link" pos="0.3 0 0">
          <joint name="elbow_joint"/>
          <inertial pos="0.15 0 0" mass="1.68" diaginertia="0.000336 0.01324 0.01324"/>
          <geom name="elbow_housing" class="visual" type="cylinder" size="0.03 0.03"
            zaxis="0 1 0" material="joint_gray"/>
          <geom name="forearm" class="visual" size="0.02" fromto="0 0 0 0.3 0 0" material="link_blue"/>
          <site name="end_effector" pos="0.3 0 0" size="0.012" rgba="0.9 0.3 0.2 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="shoulder" joint="shoulder_joint" class="shoulder_drive"/>
    <motor name="elbow" joint="elbow_joint" class="elbow_drive"/>
  </actuator>

  <keyframe>
    <!-- Elbow bent a quarter turn (Galhano's kinematic optimum q2 = pi/2), tip in front of the shoulder. -->
    <key name="home" qpos="-0.785398163397448 1.570796326794897"/>
  </keyframe>
</mujoco>
