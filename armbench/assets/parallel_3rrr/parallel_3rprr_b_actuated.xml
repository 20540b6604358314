<mujoco model="parallel_3rprr_b_actuated">
  <!-- 3-RPRR with actuation redundancy, Weihmann (2011) §7.1.6: parallel_3rprr.xml with motors also at the
    middle joints B1, B2, B3 (the A drive, +-4.2 N m, L2931; motor mass ignored, assumption). Everything else
    is identical to parallel_3rprr.xml (a test compares the two).
    3-RPRR planar parallel manipulator (kinematic redundancy), Weihmann (2011) §7.1.5: the 3-RRR of
    parallel_3rrr.xml with an actuated prismatic joint D_i along link A_iB_i. |A_iB_i| = 0.2 m + d_i, with
    d_i in [-0.05, 0.05] m and +-20 N (the thesis prints the 0.2 m offset as "0.02 m", a typo). Base,
    distal links, platform, drives at A and solver settings are those of parallel_3rrr.xml.
    Kinematic tree: world - base_link - leg 1 (a1, d1, b1) - platform_link (c1), and legs 2 and 3 (a2, d2,
    b2; a3, d3, b3) hanging free; the loops are closed at C2 and C3 by connect constraints between site
    pairs. Every number and its source: README.md. -->
  <compiler angle="radian" autolimits="true"/>

  <!-- Chosen by measurement (README.md, Validation): with RK4 at 0.25 ms the loop gap stays below 1e-5 m
    through 5 s of saturated bang-bang torques; implicitfast, or RK4 at 0.5 ms and above, do not. The
    constraint problem has equalities only (plus the 3-RPRR's stroke limits): Newton converges in 1-3
    iterations. -->
  <option timestep="0.00025" integrator="RK4" solver="Newton" iterations="10" tolerance="1e-10"/>

  <default>
    <default class="parallel_3rrr">
      <joint type="hinge" axis="0 0 1"/>
      <!-- Loop closures: time constant 1 ms (above the 2-timestep floor, so not clamped), critically
        damped; impedance 0.9999 (0.9 and 0.99 leave gaps of 1e-3 and 1e-4 m under full torque). -->
      <equality solref="0.001 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2"/>
      </default>
      <!-- Source: Weihmann (2011) Table 7.2, actuator limits +-4.2 N m (those of Nokleby et al. 2005).
        The thesis gives no drive data. Assumed geared DC motor: ratio G = 30, so 4.2 / 30 = 0.14 N m at
        the motor; rotor inertia Jm = 1.4e-5 kg m^2; armature = G^2 Jm = 900 * 1.4e-5 = 0.0126 kg m^2.
        Assumed lumped viscous loss of the gear train at the joint: damping = 0.05 N m s/rad. -->
      <default class="rotary_drive">
        <joint armature="0.0126" damping="0.05" frictionloss="0"/>
        <motor gear="1" ctrlrange="-4.2 4.2"/>
      </default>
      <!-- Source: Weihmann (2011) eqs. 7.38 and 7.40: stroke +-0.05 m, force +-20 N. No drive data: assumed
        lead-screw drive of lead p = 0.01 m/rev and rotor inertia Jm = 2.5e-6 kg m^2 (motor torque
        20 * 0.01 / (2 pi) = 0.032 N m); armature = Jm (2 pi / p)^2 = 2.5e-6 * 628.3^2 = 0.987 kg.
        Assumed viscous loss damping = 2 N s/m. End stops as stiff as the timestep allows (solreflimit =
        2 timesteps, impedance 0.99-0.999): under 20 N bang-bang the slider overtravels the stroke by < 1 mm
        (README.md). -->
      <default class="linear_drive">
        <joint type="slide" axis="1 0 0" range="-0.05 0.05" armature="0.987" damping="2" frictionloss="0"
          solreflimit="0.0005 1" solimplimit="0.99 0.999 0.001 0.5 2"/>
        <motor gear="1" ctrlrange="-20 20"/>
      </default>
      <!-- Passive joints: frictionless, as in the thesis statics (assumption). -->
      <default class="passive">
        <joint armature="0" damping="0" frictionloss="0"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="aluminium" rgba="0.75 0.77 0.80 1"/>
    <material name="dark" rgba="0.20 0.22 0.25 1"/>
    <material name="platform" rgba="0.15 0.45 0.75 1"/>
    <!-- Equilateral plate of side 0.2 m and thickness 0.006 m, vertices at C1, C2, C3 (frame at P). -->
    <mesh name="platform_plate" vertex="-0.1 -0.05773502691896258 -0.003  0.1 -0.05773502691896258 -0.003
      0 0.11547005383792516 -0.003  -0.1 -0.05773502691896258 0.003  0.1 -0.05773502691896258 0.003
      0 0.11547005383792516 0.003"/>
  </asset>

  <worldbody>
    <!-- World frame = thesis frame: origin at A1, motion in the x-y plane, z up. -->
    <body name="base_link" childclass="parallel_3rrr">
      <!-- Fixed to the world (no joint), so its inertia never enters the dynamics. A frame of three
        0.5 x 0.025 x 0.01 m aluminium bars along the base edges (assumption): m = 3 * 2700 * 0.5 * 0.025 * 0.01
        = 1.0125 kg; inertia about the base centroid from the bars' own inertias and the parallel-axis
        theorem (README.md). -->
      <inertial pos="0.25 0.14433756729740643 -0.02" mass="1.0125" diaginertia="0.0211286 0.0211286 0.0422402"/>
      <geom name="base_edge_12" class="visual" type="capsule" size="0.008"
        fromto="0 0 -0.02 0.5 0 -0.02" material="dark"/>
      <geom name="base_edge_23" class="visual" type="capsule" size="0.008"
        fromto="0.5 0 -0.02 0.25 0.4330127018922193 -0.02" material="dark"/>
      <geom name="base_edge_31" class="visual" type="capsule" size="0.008"
        fromto="0.25 0.4330127018922193 -0.02 0 0 -0.02" material="dark"/>

      <!-- Leg 1. Rail a_i_link: uniform aluminium bar 0.25 x 0.025 x 0.01 m (it must carry B_i out to
        0.25 m), density 2700 kg/m^3 (assumption); m = 2700 * 0.25 * 0.025 * 0.01 = 0.16875 kg; about its
        centre Ixx = m (w^2 + t^2) / 12 = 1.01953125e-5, Iyy = m (l^2 + t^2) / 12 = 8.803125e-4,
        Izz = m (l^2 + w^2) / 12 = 8.876953125e-4 kg m^2.
        Slider d_i_link: aluminium block 0.04 x 0.03 x 0.015 m centred on B_i (assumption);
        m = 2700 * 0.04 * 0.03 * 0.015 = 0.0486 kg; Ixx = m (b^2 + c^2) / 12 = 4.55625e-6,
        Iyy = m (a^2 + c^2) / 12 = 7.39125e-6, Izz = m (a^2 + b^2) / 12 = 1.0125e-5 kg m^2.
        Distal link b_i_link: as in parallel_3rrr.xml, uniform bar 0.2 x 0.025 x 0.01 m, m = 0.135 kg,
        Ixx = 8.15625e-6, Iyy = 4.51125e-4, Izz = 4.5703125e-4 kg m^2. -->
      <body name="a1_link" pos="0 0 0">
        <joint name="a1_joint" class="rotary_drive"/>
        <inertial pos="0.125 0 0" mass="0.16875" diaginertia="1.01953125e-5 8.803125e-4 8.876953125e-4"/>
        <geom name="a1_rail" class="visual" type="box" size="0.125 0.0125 0.005" pos="0.125 0 0" material="aluminium"/>
        <geom name="a1_hub" class="visual" type="cylinder" size="0.016 0.012" pos="0 0 -0.008" material="dark"/>
        <body name="d1_link">
          <joint name="d1_joint" class="linear_drive"/>
          <inertial pos="0.2 0 0" mass="0.0486" diaginertia="4.55625e-6 7.39125e-6 1.0125e-5"/>
          <geom name="d1_slider" class="visual" type="box" size="0.02 0.015 0.0075" pos="0.2 0 0" material="dark"/>
          <body name="b1_link" pos="0.2 0 0">
            <joint name="b1_joint" class="rotary_drive"/>
            <inertial pos="0.1 0 0" mass="0.135" diaginertia="8.15625e-6 4.51125e-4 4.5703125e-4"/>
            <geom name="b1_bar" class="visual" type="box" size="0.1 0.0125 0.005" pos="0.1 0 0.012"
              material="aluminium"/>
            <geom name="b1_pin" class="visual" type="cylinder" size="0.008 0.012" pos="0 0 0.006" material="dark"/>
            <!-- Frame at P; C1 = P + (-0.1, -0.057735) at phi = 0, so P = C1 + (0.1, 0.057735) in b1_link. -->
            <body name="platform_link" pos="0.3 0.05773502691896258 0">
              <joint name="c1_joint" class="passive" pos="-0.1 -0.05773502691896258 0"/>
              <!-- Equilateral aluminium plate, side a = 0.2 m, thickness t = 0.006 m (assumption):
                m = 2700 * (sqrt(3) / 4) * 0.2^2 * 0.006 = 0.280592 kg; Izz = m a^2 / 12 = 9.35307e-4,
                Ixx = Iyy = m a^2 / 24 + m t^2 / 12 = 4.68496e-4 kg m^2, about the centroid P. -->
              <inertial pos="0 0 0" mass="0.280592" diaginertia="4.68496e-4 4.68496e-4 9.35307e-4"/>
              <geom name="platform_plate" class="visual" type="mesh" mesh="platform_plate" pos="0 0 0.024"
                material="platform"/>
              <geom name="c1_pin" class="visual" type="cylinder" size="0.008 0.012"
                pos="-0.1 -0.05773502691896258 0.018" material="dark"/>
              <geom name="c2_pin" class="visual" type="cylinder" size="0.008 0.012"
                pos="0.1 -0.05773502691896258 0.018" material="dark"/>
              <geom name="c3_pin" class="visual" type="cylinder" size="0.008 0.012"
                pos="0 0.11547005383792516 0.018" material="dark"/>
              <site name="end_effector" pos="0 0 0" size="0.006" rgba="1 0.3 0.1 1" group="2"/>
              <site name="c2_platform_site" pos="0.1 -0.05773502691896258 0" size="0.004" group="5"/>
              <site name="c3_platform_site" pos="0 0.11547005383792516 0" size="0.004" group="5"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Leg 2, same bodies as leg 1. -->
      <body name="a2_link" pos="0.5 0 0">
        <joint name="a2_joint" class="rotary_drive"/>
        <inertial pos="0.125 0 0" mass="0.16875" diaginertia="1.01953125e-5 8.803125e-4 8.876953125e-4"/>
        <geom name="a2_rail" class="visual" type="box" size="0.125 0.0125 0.005" pos="0.125 0 0" material="aluminium"/>
        <geom name="a2_hub" class="visual" type="cylinder" size="0.016 0.012" pos="0 0 -0.008" material="dark"/>
        <body name="d2_link">
          <joint name="d2_joint" class="linear_drive"/>
          <inertial pos="0.2 0 0" mass="0.0486" diaginertia="4.55625e-6 7.39125e-6 1.0125e-5"/>
          <geom name="d2_slider" class="visual" type="box" size="0.02 0.015 0.0075" pos="0.2 0 0" material="dark"/>
          <body name="b2_link" pos="0.2 0 0">
            <joint name="b2_joint" class="rotary_drive"/>
            <inertial pos="0.1 0 0" mass="0.135" diaginertia="8.15625e-6 4.51125e-4 4.5703125e-4"/>
            <geom name="b2_bar" class="visual" type="box" size="0.1 0.0125 0.005" pos="0.1 0 0.012"
              material="aluminium"/>
            <geom name="b2_pin" class="visual" type="cylinder" size="0.008 0.012" pos="0 0 0.006" material="dark"/>
            <site name="c2_leg_site" pos="0.2 0 0" size="0.004" group="5"/>
          </body>
        </body>
      </body>

      <!-- Leg 3, same bodies as leg 1. -->
      <body name="a3_link" pos="0.25 0.4330127018922193 0">
        <joint name="a3_joint" class="rotary_drive"/>
        <inertial pos="0.125 0 0" mass="0.16875" diaginertia="1.01953125e-5 8.803125e-4 8.876953125e-4"/>
        <geom name="a3_rail" class="visual" type="box" size="0.125 0.0125 0.005" pos="0.125 0 0" material="aluminium"/>
        <geom name="a3_hub" class="visual" type="cylinder" size="0.016 0.012" pos="0 0 -0.008" material="dark"/>
        <body name="d3_link">
          <joint name="d3_joint" class="linear_drive"/>
          <inertial pos="0.2 0 0" mass="0.0486" diaginertia="4.55625e-6 7.39125e-6 1.0125e-5"/>
          <geom name="d3_slider" class="visual" type="box" size="0.02 0.015 0.0075" pos="0.2 0 0" material="dark"/>
          <body name="b3_link" pos="0.2 0 0">
            <joint name="b3_joint" class="rotary_drive"/>
            <inertial pos="0.1 0 0" mass="0.135" diaginertia="8.15625e-6 4.51125e-4 4.5703125e-4"/>
            <geom name="b3_bar" class="visual" type="box" size="0.1 0.0125 0.005" pos="0.1 0 0.012"
              material="aluminium"/>
            <geom name="b3_pin" class="visual" type="cylinder" size="0.008 0.012" pos="0 0 0.006" material="dark"/>
            <site name="c3_leg_site" pos="0.2 0 0" size="0.004" group="5"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Loop closure: revolute joints C2 and C3 as connect constraints (a point-to-point constraint is a
    revolute joint about z here, since every body moves in the plane; its z row is redundant). -->
  <equality>
    <connect name="c2_closure" class="parallel_3rrr" site1="c2_leg_site" site2="c2_platform_site"/>
    <connect name="c3_closure" class="parallel_3rrr" site1="c3_leg_site" site2="c3_platform_site"/>
  </equality>

  <actuator>
    <motor name="a1" class="rotary_drive" joint="a1_joint"/>
    <motor name="a2" class="rotary_drive" joint="a2_joint"/>
    <motor name="a3" class="rotary_drive" joint="a3_joint"/>
    <motor name="d1" class="linear_drive" joint="d1_joint"/>
    <motor name="d2" class="linear_drive" joint="d2_joint"/>
    <motor name="d3" class="linear_drive" joint="d3_joint"/>
    <motor name="b1" class="rotary_drive" joint="b1_joint"/>
    <motor name="b2" class="rotary_drive" joint="b2_joint"/>
    <motor name="b3" class="rotary_drive" joint="b3_joint"/>
  </actuator>

  <!-- Platform at the base centroid, P = (0.25, 0.1443376) m, phi = 0, prismatic joints at 0 (|AB| = 0.2 m),
    in each working mode. Joint order a1 d1 b1 c1 a2 d2 b2 a3 d3 b3; values from
    armbench.envs.kinematics.parallel_3rrr.qpos_from_pose_3rprr (exact closure). mode_<s1 s2 s3>: p for
    theta_Bi > 0, m for theta_Bi < 0; home = mode_mmm = Weihmann's (d). -->
  <keyframe>
    <key name="home" qpos="1.6465627054642629 0.0 -2.2459278597319283 0.5993651542676655
      -2.542227499322127 0.0 -2.2459278597319283 -0.4478323969289324 0.0
      -2.2459278597319283"/>
    <key name="mode_ppp" qpos="-0.5993651542676655 0.0 2.2459278597319283 -1.6465627054642624
      1.4950299481255303 0.0 2.2459278597319283 -2.6937602566608607 0.0
      2.2459278597319283"/>
    <key name="mode_ppm" qpos="-0.5993651542676655 0.0 2.2459278597319283 -1.6465627054642624
      1.4950299481255303 0.0 2.2459278597319283 -0.4478323969289324 0.0
      -2.2459278597319283"/>
    <key name="mode_pmp" qpos="-0.5993651542676655 0.0 2.2459278597319283 -1.6465627054642624
      -2.542227499322127 0.0 -2.2459278597319283 -2.6937602566608607 0.0
      2.2459278597319283"/>
    <key name="mode_pmm" qpos="-0.5993651542676655 0.0 2.2459278597319283 -1.6465627054642624
      -2.542227499322127 0.0 -2.2459278597319283 -0.4478323969289324 0.0
      -2.2459278597319283"/>
    <key name="mode_mpp" qpos="1.6465627054642629 0.0 -2.2459278597319283 0.5993651542676655
      1.4950299481255303 0.0 2.2459278597319283 -2.6937602566608607 0.0
      2.2459278597319283"/>
    <key name="mode_mpm" qpos="1.6465627054642629 0.0 -2.2459278597319283 0.5993651542676655
      1.4950299481255303 0.0 2.2459278597319283 -0.4478323969289324 0.0
      -2.2459278597319283"/>
    <key name="mode_mmp" qpos="1.6465627054642629 0.0 -2.2459278597319283 0.5993651542676655
      -2.542227499322127 0.0 -2.2459278597319283 -2.6937602566608607 0.0
      2.2459278597319283"/>
    <key name="mode_mmm" qpos="1.6465627054642629 0.0 -2.2459278597319283 0.5993651542676655
      -2.542227499322127 0.0 -2.2459278597319283 -0.4478323969289324 0.0
      -2.2459278597319283"/>
  </keyframe>
</mujoco>
