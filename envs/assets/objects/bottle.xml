<!-- Plastic bottle, 56 mm x 220 mm, 0.40 kg (partly full) (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="bottle">
  <worldbody>
    <body name="bottle" pos="0 0 0.11">
      <freejoint name="bottle_free"/>
      <geom name="bottle_body" type="cylinder" size="0.028 0.08" pos="0 0 -0.03" mass="0.36" condim="6" friction="0.5 0.005 0.0001" rgba="0.6 0.8 0.95 1"/>
      <geom name="bottle_shoulder" type="cylinder" size="0.02 0.01" pos="0 0 0.06" mass="0.02" condim="6" friction="0.5 0.005 0.0001" rgba="0.6 0.8 0.95 1"/>
      <geom name="bottle_neck" type="cylinder" size="0.013 0.02" pos="0 0 0.09" mass="0.02" condim="6" friction="0.5 0.005 0.0001" rgba="0.2 0.4 0.9 1"/>
      <site name="bottle_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
