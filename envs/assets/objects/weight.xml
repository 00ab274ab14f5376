<!-- Asymmetric weight: 40 mm bar with a heavy block at +x, 170 x 50 x 50 mm, 0.5 kg, centre of mass 43 mm off the geometric centre (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="weight">
  <worldbody>
    <body name="weight" pos="0 0 0.025">
      <freejoint name="weight_free"/>
      <geom name="weight_bar" type="box" size="0.06 0.02 0.02" pos="-0.025 0 -0.005" mass="0.1" condim="3" friction="0.5 0.005 0.0001" rgba="0.5 0.5 0.55 1"/>
      <geom name="weight_block" type="box" size="0.025 0.025 0.025" pos="0.06 0 0" mass="0.4" condim="3" friction="0.5 0.005 0.0001" rgba="0.3 0.3 0.35 1"/>
      <site name="weight_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
