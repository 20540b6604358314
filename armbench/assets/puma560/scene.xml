<mujoco model="puma560 scene">
  <include file="puma560.xml"/>

  <!-- Framing: the arm spans about x in [-0.2, 0.9] m and z in [0, 1.55] m over its keyframes. -->
  <statistic center="0.3 -0.1 0.8" extent="1.3"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="135" elevation="-20"/>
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
    <!-- The robot's geoms have contype = conaffinity = 0, so the floor never touches the arm. -->
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane"/>
    <!-- Looks at (0.3, -0.1, 0.8) from (1.7, -1.55, 1.35). -->
    <camera name="overview" pos="1.7 -1.55 1.35" xyaxes="0.7194 0.6946 0 -0.1829 0.1894 0.9647"/>
  </worldbody>
</mujoco>
