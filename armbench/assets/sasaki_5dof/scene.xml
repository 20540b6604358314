<mujoco model="sasaki_5dof scene">
  <include file="sasaki_5dof.xml"/>

  <!-- Framing: the arm spans about 0.6 m around its shoulder, 0.85 m above the floor. -->
  <statistic center="0.1 0 0.95" extent="0.8"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="135" elevation="-20" offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <!-- A gradient needs few texels; 512x3072 put 4.7 MB into every compiled model (and every log). -->
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="64" height="384"/>
    <texture name="groundplane" type="2d" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <light name="key_light" pos="0.5 -1 3" dir="-0.1 0.3 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" contype="0" conaffinity="0"/>
    <!-- Looks at (0.1, 0, 0.95) from (1.0, -0.9, 1.4). -->
    <camera name="overview" pos="1.0 -0.9 1.4" xyaxes="0.7071 0.7071 0 -0.2357 0.2357 0.9428"/>
  </worldbody>
</mujoco>
