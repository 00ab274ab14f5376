<!-- Soda can, 58 mm x 120 mm, 0.35 kg (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="can">
  <worldbody>
    <body name="can" pos="0 0 0.06">
      <freejoint name="can_free"/>
      <geom name="can_body" type="cylinder" size="0.029 0.06" mass="0.35" condim="6" friction="0.5 0.005 0.0001" rgba="0.8 0.1 0.1 1"/>
      <site name="can_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
