<mujoco model="parallel_3rrr scene">
  <include file="parallel_3rrr.xml"/>

  <!-- Framing: the base triangle (side 0.5 m) centred on its centroid, which is also the home position
    of the platform centre P. -->
  <statistic center="0.25 0.1443376 0" extent="0.6"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="-90" elevation="-65"/>
  </visual>

  <asset>
    <!-- A gradient needs few texels; 512x3072 put 4.7 MB into every compiled model (and every log). -->
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="64"
      height="384"/>
    <texture name="floor" type="2d" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="floor" texture="floor" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <light name="overhead" pos="0.25 0.1443376 1.5" dir="0 0 -1" directional="true"/>
    <!-- The mechanism moves in the plane z = 0 with gravity along -z; the floor sits below the base. -->
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -0.04" material="floor"/>
    <!-- Looks at the base centroid from 0.39 m behind it and 0.9 m above (about 24 deg from vertical). -->
    <camera name="top" pos="0.25 -0.25 0.9" xyaxes="1 0 0 0 0.91596 0.40131"/>
  </worldbody>
</mujoco>
