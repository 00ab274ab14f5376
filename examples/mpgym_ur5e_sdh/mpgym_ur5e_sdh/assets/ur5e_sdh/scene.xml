<!-- The UR5e-SDH robot at the work table. World frame: origin at the centre of the table top, z up. -->
<mujoco model="ur5e_sdh_scene">
  <include file="ur5e_sdh.xml"/>

  <statistic center="-0.1 0 0.3" extent="1.2"/>

  <visual>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="150" elevation="-25" offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <texture type="2d" name="floor_grid" builtin="checker" mark="edge" rgb1="0.3 0.32 0.35"
             rgb2="0.2 0.22 0.25" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="floor" texture="floor_grid" texuniform="true" texrepeat="5 5" reflectance="0.1"/>
    <material name="table_top" rgba="0.72 0.6 0.45 1"/>
  </asset>

  <worldbody>
    <light pos="0 -0.5 2.5" dir="0 0.2 -1" directional="true"/>
    <light pos="0.8 0.8 2" dir="-0.3 -0.3 -1" diffuse="0.3 0.3 0.3"/>
    <geom name="floor" type="plane" size="3 3 0.05" pos="0 0 -0.75" material="floor"/>
    <!-- 1.2 m x 0.9 m table, top face at z = 0 -->
    <geom name="table" type="box" size="0.6 0.45 0.02" pos="0 0 -0.02" friction="0.5 0.005 0.0001"
          material="table_top"/>
  </worldbody>
</mujoco>
