<mujoco model="planar_3r scene">
  <include file="planar_3r.xml"/>

  <!-- Framing: the 3 m arm sweeps a disc of radius 3 m around its base, 3.2 m above the floor. -->
  <statistic center="0.8 0 3.0" extent="4.5"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="90" elevation="-10" offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.28 0.32" rgb2="0.20 0.22 0.25"
      width="300" height="300" mark="edge" markrgb="0.3 0.33 0.37"/>
    <material name="grid" texture="grid" texrepeat="5 5" texuniform="true" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="key_light" pos="0.5 -6 8" dir="0 0.5 -1" directional="true"/>
    <geom name="floor" type="plane" size="6 6 0.05" material="grid" contype="0" conaffinity="0"/>
    <!-- Looks along +y at the plane of motion (x-z). -->
    <camera name="front" pos="0.8 -9.5 3.0" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
</mujoco>
