<mujoco model="puma560">
  <!-- Unimation PUMA 560, standard-DH model of the Robotics Toolbox for Python 1.5.0 (Puma560),
       dynamics of Corke & Armstrong-Helouvry (1994). Every number is listed with its source in README.md.
       Body i is DH frame i at theta_i = 0: pos = (a_i, 0, d_i), quat = Rx(alpha_i); joint i turns about
       z_(i-1), written in frame i as pos = (-a, -d sin(alpha), -d cos(alpha)), axis = (0, sin(alpha), cos(alpha)). -->
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <!-- RK4 at 1 ms: measured accuracy and cost are in README.md ("Timestep and integrator"). -->
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81"/>

  <default>
    <default class="puma560">
      <joint type="hinge"/>
      <motor gear="1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" material="cream"/>
      </default>
      <!-- Source: Corke & Armstrong-Helouvry (1994) as in RTB 1.5.0 Puma560: motor inertia Jm = 200e-6 kg m^2
           for the three big motors. armature = G^2 Jm, damping = G^2 B, frictionloss = |G| (Tc+ - Tc-) / 2
           (mean of the asymmetric Coulomb friction). Joint ranges: RTB qlim (Wang & Chen 1991).
           ctrlrange: maximum joint torques, Armstrong, Khatib & Burdick (1986), Table 7. -->
      <default class="big_drive">
        <!-- G = -62.6111, B = 1.48e-3, Tc = (0.395, -0.435): armature = 62.6111^2 * 200e-6 = 0.7840299686,
             damping = 62.6111^2 * 1.48e-3 = 5.801821768, frictionloss = 62.6111 * 0.415 = 25.9836065 -->
        <default class="waist">
          <joint armature="0.7840299686" damping="5.801821768" frictionloss="25.9836065" range="-2.7925268 2.7925268"/>
          <motor ctrlrange="-97.6 97.6"/>
        </default>
        <!-- G = 107.815, B = 0.817e-3, Tc = (0.126, -0.071): armature = 107.815^2 * 200e-6 = 2.324814845,
             damping = 107.815^2 * 0.817e-3 = 9.496868642, frictionloss = 107.815 * 0.0985 = 10.6197775 -->
        <default class="shoulder">
          <joint armature="2.324814845" damping="9.496868642" frictionloss="10.6197775" range="-0.78539816 3.9269908"/>
          <motor ctrlrange="-186.4 186.4"/>
        </default>
        <!-- G = -53.7063, B = 1.38e-3, Tc = (0.132, -0.105): armature = 53.7063^2 * 200e-6 = 0.5768733319,
             damping = 53.7063^2 * 1.38e-3 = 3.98042599, frictionloss = 53.7063 * 0.1185 = 6.36419655 -->
        <default class="elbow">
          <joint armature="0.5768733319" damping="3.98042599" frictionloss="6.36419655" range="-3.9269908 0.78539816"/>
          <motor ctrlrange="-89.4 89.4"/>
        </default>
      </default>
      <!-- Source: as for big_drive, with Jm = 33e-6 kg m^2 for the three wrist motors. -->
      <default class="wrist_drive">
        <!-- G = 76.0364, B = 71.2e-6, Tc = (11.2e-3, -16.9e-3): armature = 76.0364^2 * 33e-6 = 0.1907906261,
             damping = 76.0364^2 * 71.2e-6 = 0.4116452297, frictionloss = 76.0364 * 14.05e-3 = 1.06831142 -->
        <default class="wrist_1">
          <joint armature="0.1907906261" damping="0.4116452297" frictionloss="1.06831142" range="-1.9198622 2.9670597"/>
          <motor ctrlrange="-24.2 24.2"/>
        </default>
        <!-- G = 71.923, B = 82.6e-6, Tc = (9.26e-3, -14.5e-3): armature = 71.923^2 * 33e-6 = 0.1707062917,
             damping = 71.923^2 * 82.6e-6 = 0.4272830209, frictionloss = 71.923 * 11.88e-3 = 0.85444524 -->
        <default class="wrist_2">
          <joint armature="0.1707062917" damping="0.4272830209" frictionloss="0.85444524" range="-1.7453293 1.7453293"/>
          <motor ctrlrange="-20.1 20.1"/>
        </default>
        <!-- G = 76.686, B = 36.7e-6, Tc = (3.96e-3, -10.5e-3): armature = 76.686^2 * 33e-6 = 0.1940645057,
             damping = 76.686^2 * 36.7e-6 = 0.2158232533, frictionloss = 76.686 * 7.23e-3 = 0.55443978 -->
        <default class="wrist_3">
          <joint armature="0.1940645057" damping="0.2158232533" frictionloss="0.55443978" range="-4.6425758 4.6425758"/>
          <motor ctrlrange="-21.3 21.3"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="cream" rgba="0.86 0.84 0.78 1" specular="0.3" shininess="0.4"/>
    <material name="darkgray" rgba="0.25 0.25 0.27 1" specular="0.2"/>
    <material name="steel" rgba="0.62 0.64 0.67 1" specular="0.6" shininess="0.7"/>
  </asset>

  <worldbody>
    <!-- Welded to the world: it carries the pedestal geometry and no inertia (MuJoCo ignores it anyway). -->
    <body name="base_link" childclass="puma560">
      <geom name="base_plate" class="visual" type="cylinder" size="0.2 0.015" pos="0 0 0.015" material="darkgray"/>
      <geom name="pedestal" class="visual" type="cylinder" size="0.1 0.26" pos="0 0 0.29"/>
      <!-- DH frame 1: d1 = 26.45 in = 0.67183 m, alpha1 = pi/2. -->
      <body name="trunk_link" pos="0 0 0.67183" quat="0.70710678 0.70710678 0 0">
        <!-- Source has m1 = 0 and I1 = (0, 0.35, 0): tiny mass on the joint axis, Ixx = Izz = Iyy/2 (see README). -->
        <inertial pos="0 0 0" mass="0.001" diaginertia="0.175 0.35 0.175"/>
        <joint name="waist_joint" class="waist" pos="0 -0.67183 0" axis="0 1 0"/>
        <geom name="column" class="visual" type="cylinder" fromto="0 -0.14 0 0 -0.03 0" size="0.1"/>
        <geom name="shoulder_housing" class="visual" type="cylinder" fromto="0 0 -0.11 0 0 0.16" size="0.105"/>
        <!-- DH frame 2: a2 = 0.4318 m. -->
        <body name="upper_arm_link" pos="0.4318 0 0">
          <inertial pos="-0.3638 0.006 0.2275" mass="17.4" diaginertia="0.13 0.524 0.539"/>
          <joint name="shoulder_joint" class="shoulder" pos="-0.4318 0 0" axis="0 0 1"/>
          <geom name="shoulder_hub" class="visual" type="cylinder" fromto="-0.4318 0 0.16 -0.4318 0 0.29" size="0.1"/>
          <geom name="upper_arm" class="visual" type="capsule" fromto="-0.47 0 0.23 0 0 0.23" size="0.075"/>
          <geom name="elbow_hub" class="visual" type="cylinder" fromto="0 0 0.19 0 0 0.29" size="0.07" material="darkgray"/>
          <!-- DH frame 3: d3 = 0.15005 m, a3 = 0.0203 m, alpha3 = -pi/2. -->
          <body name="forearm_link" pos="0.0203 0 0.15005" quat="0.70710678 -0.70710678 0 0">
            <!-- Source Izz3 = 0.0125 violates Ixx + Izz >= Iyy: raised to 0.0205 (see README). -->
            <inertial pos="-0.0203 -0.0141 0.07" mass="4.8" diaginertia="0.066 0.086 0.0205"/>
            <joint name="elbow_joint" class="elbow" pos="-0.0203 0.15005 0" axis="0 -1 0"/>
            <geom name="elbow_housing" class="visual" type="cylinder" fromto="-0.0203 -0.045 0 -0.0203 0.045 0" size="0.065"/>
            <geom name="forearm" class="visual" type="capsule" fromto="0 0 -0.05 0 0 0.3" size="0.052"/>
            <geom name="forearm_tip" class="visual" type="capsule" fromto="0 0 0.25 0 0 0.36" size="0.04"/>
            <!-- DH frame 4: d4 = 0.4318 m, alpha4 = pi/2. -->
            <body name="wrist_1_link" pos="0 0 0.4318" quat="0.70710678 0.70710678 0 0">
              <inertial pos="0 0.019 0" mass="0.82" diaginertia="0.0018 0.0013 0.0018"/>
              <joint name="wrist_1_joint" class="wrist_1" pos="0 -0.4318 0" axis="0 1 0"/>
              <geom name="wrist_roll" class="visual" type="cylinder" fromto="0 -0.075 0 0 -0.035 0" size="0.04" material="darkgray"/>
              <geom name="wrist_fork_a" class="visual" type="box" pos="0 -0.02 0.037" size="0.028 0.025 0.006"/>
              <geom name="wrist_fork_b" class="visual" type="box" pos="0 -0.02 -0.037" size="0.028 0.025 0.006"/>
              <!-- DH frame 5: alpha5 = -pi/2. -->
              <body name="wrist_2_link" quat="0.70710678 -0.70710678 0 0">
                <inertial pos="0 0 0" mass="0.34" diaginertia="0.0003 0.0004 0.0003"/>
                <joint name="wrist_2_joint" class="wrist_2" pos="0 0 0" axis="0 -1 0"/>
                <geom name="wrist_hub" class="visual" type="cylinder" fromto="0 -0.03 0 0 0.03 0" size="0.026"/>
                <geom name="wrist_stub" class="visual" type="cylinder" fromto="0 0 0 0 0 0.04" size="0.022"/>
                <!-- DH frame 6: d6 = a6 = alpha6 = 0 (no tool transform in the source). -->
                <body name="wrist_3_link">
                  <inertial pos="0 0 0.032" mass="0.09" diaginertia="0.00015 0.00015 0.00004"/>
                  <joint name="wrist_3_joint" class="wrist_3" pos="0 0 0" axis="0 0 1"/>
                  <geom name="flange" class="visual" type="cylinder" fromto="0 0 0.04 0 0 0.056" size="0.03" material="steel"/>
                  <geom name="flange_mark" class="visual" type="box" pos="0.024 0 0.05" size="0.006 0.004 0.0065" material="darkgray"/>
                  <!-- DH frame 6 origin and orientation (the wrist centre), as RTB fkine reports it. -->
                  <site name="end_effector" pos="0 0 0" size="0.01" rgba="1 0.3 0.1 1" group="4"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="waist" class="waist" joint="waist_joint"/>
    <motor name="shoulder" class="shoulder" joint="shoulder_joint"/>
    <motor name="elbow" class="elbow" joint="elbow_joint"/>
    <motor name="wrist_1" class="wrist_1" joint="wrist_1_joint"/>
    <motor name="wrist_2" class="wrist_2" joint="wrist_2_joint"/>
    <motor name="wrist_3" class="wrist_3" joint="wrist_3_joint"/>
  </actuator>

  <!-- Poses of RTB 1.5.0 Puma560; home = qn. ctrl = g(q) (RTB gravload), so each key is a rest state. -->
  <keyframe>
    <key name="home" qpos="0 0.78539816339745 -3.14159265358979 0 0.78539816339745 0" ctrl="0 31.63988 6.035138 0 0.028253 0"/>
    <key name="qz" qpos="0 0 0 0 0 0" ctrl="0 37.483667 0.248929 0 0 0"/>
    <key name="qr" qpos="0 1.5707963267949 -1.5707963267949 0 0 0" ctrl="0 -0.775235 0.248929 0 0 0"/>
    <key name="qs" qpos="0 0 -1.5707963267949 0 0 0" ctrl="0 46.006938 8.7722 0 0.028253 0"/>
    <key name="qn" qpos="0 0.78539816339745 -3.14159265358979 0 0.78539816339745 0" ctrl="0 31.63988 6.035138 0 0.028253 0"/>
  </keyframe>
</mujoco>
