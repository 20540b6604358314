<mujoco model="sasaki_5dof">
  <!-- The EPUSP 5-DOF aluminium teaching arm of Sasaki (1997): DH table A.1, inertial data of Appendix B.
    Every number is sourced in README.md; "assumption" marks the ones the thesis does not give (d1, drives,
    friction, limits). Body i is DH frame i (Fu et al., standard DH) at theta_i = 0: pos = (a_i, 0, d_i),
    quat = Rx(alpha_i); joint i turns about z_(i-1), written in frame i as pos = (-a, -d sin(alpha),
    -d cos(alpha)), axis = (0, sin(alpha), cos(alpha)). -->
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <!-- g = 9.8062 m/s^2 is the thesis's (eq. 2.24). RK4 at 1 ms under the 22 ms control period. No contacts:
    the thesis's model has none. -->
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.8062">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="sasaki_5dof">
      <joint type="hinge"/>
      <motor gear="1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" material="aluminium"/>
      </default>
      <!-- Assumption (the thesis gives no drive data): 24 V DC gearmotors. armature = G^2 Jm,
        damping = G^2 Bm, frictionloss = G Tc (Tc: motor-side dry friction, gearhead included),
        ctrlrange = G tau_m,max. Joint ranges: assumption (limit switches exist, no values are given). -->
      <!-- Large motor (joints 1, 2): Jm = 5.0e-6 kg m^2, Bm = 5.0e-6 N m s/rad, Tc = 5.0e-3 N m,
        tau_m,max = 0.1 N m. -->
      <default class="big_drive">
        <!-- G = 100: armature = 100^2 * 5.0e-6 = 0.05, damping = 100^2 * 5.0e-6 = 0.05,
          frictionloss = 100 * 5.0e-3 = 0.5, ctrlrange = 100 * 0.1 = 10 -->
        <default class="waist">
          <joint armature="0.05" damping="0.05" frictionloss="0.5" range="-2.61799387799 2.61799387799"/>
          <motor ctrlrange="-10 10"/>
        </default>
        <!-- G = 200: armature = 200^2 * 5.0e-6 = 0.2, damping = 0.2, frictionloss = 200 * 5.0e-3 = 1.0,
          ctrlrange = 200 * 0.1 = 20 -->
        <default class="shoulder">
          <joint armature="0.2" damping="0.2" frictionloss="1.0" range="-0.523598775598 3.66519142919"/>
          <motor ctrlrange="-20 20"/>
        </default>
      </default>
      <!-- Small motor (joints 3-5): Jm = 1.0e-6 kg m^2, Bm = 1.0e-6 N m s/rad, tau_m,max = 0.04 N m. -->
      <default class="small_drive">
        <!-- "The reduction used in this joint is large" and its friction outweighs gravity [L1202]:
          G = 200, Tc = 1.0e-2 N m (three-stage gearhead). armature = 200^2 * 1.0e-6 = 0.04, damping = 0.04,
          frictionloss = 200 * 1.0e-2 = 2.0, ctrlrange = 200 * 0.04 = 8 -->
        <default class="elbow">
          <joint armature="0.04" damping="0.04" frictionloss="2.0" range="-2.61799387799 2.61799387799"/>
          <motor ctrlrange="-8 8"/>
        </default>
        <!-- G = 50, Tc = 4.0e-4 N m: armature = 50^2 * 1.0e-6 = 0.0025, damping = 0.0025,
          frictionloss = 50 * 4.0e-4 = 0.02, ctrlrange = 50 * 0.04 = 2 -->
        <default class="wrist_drive">
          <joint armature="0.0025" damping="0.0025" frictionloss="0.02"/>
          <motor ctrlrange="-2 2"/>
          <default class="wrist_pitch">
            <joint range="-2.09439510239 2.09439510239"/>
          </default>
          <default class="wrist_roll">
            <joint range="-3.14159265359 3.14159265359"/>
          </default>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="aluminium" rgba="0.75 0.76 0.78 1" specular="0.5" shininess="0.5"/>
    <material name="motor_black" rgba="0.12 0.12 0.13 1" specular="0.3"/>
    <material name="base_blue" rgba="0.20 0.30 0.55 1"/>
  </asset>

  <worldbody>
    <!-- DH frame 0 on the table top, z0 up. Welded to the world: no inertia needed. -->
    <body name="base_link" pos="0 0 0.75" childclass="sasaki_5dof">
      <geom name="table" class="visual" type="cylinder" size="0.25 0.375" pos="0 0 -0.375" material="base_blue"/>
      <geom name="base_plate" class="visual" type="cylinder" size="0.09 0.01" pos="0 0 0.01"/>
      <!-- DH frame 1: d1 = 0.10 m (assumption; d1 enters neither H nor g), alpha1 = pi/2. -->
      <body name="trunk_link" pos="0 0 0.1" quat="0.707106781186548 0.707106781186548 0 0">
        <!-- Source: Appendix B, link 1, eqs. B.6-B.12 summed (= Tables B.2/B.3: 3.07 kg; J about the frame
          origin 323.73, 291.73, 207.511, Jxy 58.48 kg cm^2); centre of mass the parts' average; inertia
          about it by the parallel-axis theorem, off-diagonal = -printed product (README, step 3). -->
        <inertial pos="-0.0355700325732899 -0.05439739413680783 -0.0007817589576547232" mass="3.07"
          fullinertia="0.023286758957654724 0.025286876221498375 0.007782487622149838 9.219543973941566e-05
            8.536807817589577e-05 0.0001305537459283388"/>
        <joint name="waist_joint" class="waist" pos="0 -0.1 0" axis="0 1 0"/>
        <geom name="base_housing" class="visual" type="box" size="0.06 0.045 0.05" pos="-0.03 -0.055 0"/>
        <geom name="waist_motor" class="visual" type="cylinder" size="0.02 0.04" pos="-0.058 -0.045 0"
          zaxis="0 1 0" material="motor_black"/>
        <!-- DH frame 2: a2 = 0.26 m, d2 = 0.005 m (Table A.1). -->
        <body name="upper_arm_link" pos="0.26 0 0.005">
          <!-- Source: Appendix B, link 2, eqs. B.13-B.18 summed (= Tables B.2/B.3: 0.81 kg; 23.71, 270.74,
            261.677, Jxz 6.18 kg cm^2). -->
          <inertial pos="-0.14632098765432103 0 0.0019506172839506178" mass="0.81"
            fullinertia="0.0023679180246913567 0.009728954567901231 0.00882573654320987 0 -0.0008491871604938272 0"/>
          <joint name="shoulder_joint" class="shoulder" pos="-0.26 0 -0.005" axis="0 0 1"/>
          <geom name="shoulder_hub" class="visual" type="cylinder" size="0.03 0.025" pos="-0.26 0 -0.005"
            material="motor_black"/>
          <geom name="upper_arm_side_a" class="visual" type="box" size="0.14 0.025 0.003" pos="-0.13 0 0.02"/>
          <geom name="upper_arm_side_b" class="visual" type="box" size="0.14 0.025 0.003" pos="-0.13 0 -0.029"/>
          <!-- DH frame 3: a3 = 0.22 m (Table A.1). -->
          <body name="forearm_link" pos="0.22 0 0">
            <!-- Source: Appendix B, link 3, eqs. B.19-B.29 summed, B.23's OCR "2809" read as 0.2809 (= Tables
              B.2/B.3: 2.07 kg; 23.1933, 1044.834, 1040.113, Jxy 0.027, Jxz 9.8352, Jyz -3.108 kg cm^2).
              The wrist motors sit behind the elbow (x = -0.303 m). -->
            <inertial pos="-0.15413043478260866 0 -0.0021739130434782605" mass="2.07"
              fullinertia="0.0023095473913043447 0.05529830217391305 0.054835984782608704 -2.7e-06
                -0.00028993304347826117 0.0003108"/>
            <joint name="elbow_joint" class="elbow" pos="-0.22 0 0" axis="0 0 1"/>
            <geom name="elbow_hub" class="visual" type="cylinder" size="0.025 0.03" pos="-0.22 0 0"
              material="motor_black"/>
            <geom name="forearm" class="visual" type="box" size="0.11 0.02 0.02" pos="-0.11 0 0"/>
            <geom name="wrist_motors" class="visual" type="cylinder" size="0.018 0.03" pos="-0.303 0 0"
              zaxis="0 1 0" material="motor_black"/>
            <!-- DH frame 4: alpha4 = pi/2, at the wrist centre (a4 = d4 = 0). -->
            <body name="wrist_pitch_link" quat="0.707106781186548 0.707106781186548 0 0">
              <!-- Source: Appendix B, link 4, eqs. B.30-B.31 summed (0.07 kg; 0.295, 0.28, 0.058 kg cm^2). -->
              <inertial pos="0 0 0.01314285714285714" mass="0.07"
                diaginertia="1.7408571428571433e-05 1.5908571428571437e-05 5.8e-06"/>
              <joint name="wrist_pitch_joint" class="wrist_pitch" pos="0 0 0" axis="0 1 0"/>
              <geom name="wrist_housing" class="visual" type="cylinder" size="0.015 0.022" zaxis="0 1 0"/>
              <geom name="wrist_shaft" class="visual" type="cylinder" size="0.006 0.012" pos="0 0 0.023"/>
              <!-- DH frame 5: alpha5 = 0, d5 = a5 = 0 (the tool frame is at the wrist centre). -->
              <body name="wrist_roll_link">
                <!-- Source: Appendix B, link 5 without payload, eqs. B.32-B.33 summed (0.12 kg; 1.05, 1.05,
                  0.2 kg cm^2); the payload (B.34) is the `payload` scenario. -->
                <inertial pos="0 0 0.027666666666666673" mass="0.12"
                  diaginertia="1.3146666666666627e-05 1.3146666666666627e-05 2e-05"/>
                <joint name="wrist_roll_joint" class="wrist_roll" pos="0 0 0" axis="0 0 1"/>
                <geom name="wrist_gear" class="visual" type="cylinder" size="0.016 0.004" pos="0 0 0.024"/>
                <geom name="gripper_finger_a" class="visual" type="box" size="0.004 0.012 0.02" pos="0.012 0 0.05"
                  material="motor_black"/>
                <geom name="gripper_finger_b" class="visual" type="box" size="0.004 0.012 0.02" pos="-0.012 0 0.05"
                  material="motor_black"/>
                <!-- DH frame 5 origin (the wrist centre) and orientation. -->
                <site name="end_effector" pos="0 0 0" size="0.008" rgba="0.9 0.3 0.2 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="waist" joint="waist_joint" class="waist"/>
    <motor name="shoulder" joint="shoulder_joint" class="shoulder"/>
    <motor name="elbow" joint="elbow_joint" class="elbow"/>
    <motor name="wrist_pitch" joint="wrist_pitch_joint" class="wrist_pitch"/>
    <motor name="wrist_roll" joint="wrist_roll_joint" class="wrist_roll"/>
  </actuator>

  <keyframe>
    <!-- Upper arm vertical (as in Sasaki's joint-3 runs, E4 [L1175]), forearm horizontal, gripper pointing
      down. ctrl = g(q) at this pose, so the key is a rest state. -->
    <key name="home" qpos="0 1.5707963267949 -1.5707963267949 0 0" ctrl="0 1.746975 1.746975 0 0"/>
  </keyframe>
</mujoco>
