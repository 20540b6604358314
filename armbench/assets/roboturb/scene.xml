<mujoco model="roboturb scene">
  <include file="roboturb.xml"/>

  <statistic center="0.3 0 0.9" extent="1.6"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20" offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.28 0.32" rgb2="0.20 0.22 0.25"
      width="300" height="300" mark="edge" markrgb="0.3 0.33 0.37"/>
    <material name="grid" texture="grid" texrepeat="5 5" texuniform="true" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="key_light" pos="0.5 -1.5 3.0" dir="0 0.5 -1" directional="true"/>
    <!-- Visual only (the model has no contacts); the column stands on it, the tool reaches 0.05 m above it. -->
    <geom name="floor" type="plane" size="2 2 0.05" material="grid" contype="0" conaffinity="0"/>
    <!-- Looks along +y at the arm plane at theta_B = 0 (world x-z). -->
    <camera name="front" pos="0.35 -2.6 0.9" xyaxes="1 0 0 0 0 1"/>
    <camera name="oblique" pos="1.9 -1.9 1.8" xyaxes="0.707 0.707 0 -0.3 0.3 0.905"/>
  </worldbody>
</mujoco>
