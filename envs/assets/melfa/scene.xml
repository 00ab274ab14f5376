<!-- Melfa on the mp-gym work table: world origin at the centre of the table top (z = 0). -->
<mujoco model="melfa scene">
  <include file="melfa.xml"/>

  <statistic center="0 0 0.15" extent="0.9"/>
  <visual>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="150" elevation="-25"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="512"/>
    <texture name="groundplane" type="2d" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
    <material name="table" rgba="0.55 0.45 0.35 1"/>
  </asset>

  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <light pos="0.6 -0.6 1.2" dir="-0.5 0.5 -1" diffuse="0.3 0.3 0.3"/>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -0.75" material="groundplane"/>
    <!-- table top 1.2 m x 0.9 m, top face at z = 0 -->
    <geom name="table" type="box" size="0.6 0.45 0.02" pos="0 0 -0.02" material="table" condim="3"
          friction="0.5 0.005 0.0001"/>
    <geom name="table_leg1" type="box" size="0.025 0.025 0.365" pos="0.56 0.41 -0.405" material="table" contype="0" conaffinity="0"/>
    <geom name="table_leg2" type="box" size="0.025 0.025 0.365" pos="-0.56 0.41 -0.405" material="table" contype="0" conaffinity="0"/>
    <geom name="table_leg3" type="box" size="0.025 0.025 0.365" pos="0.56 -0.41 -0.405" material="table" contype="0" conaffinity="0"/>
    <geom name="table_leg4" type="box" size="0.025 0.025 0.365" pos="-0.56 -0.41 -0.405" material="table" contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
