<!-- Mug with a handle on +x, body 58 mm x 90 mm, 0.32 kg (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="mug">
  <worldbody>
    <body name="mug" pos="0 0 0.045">
      <freejoint name="mug_free"/>
      <geom name="mug_body" type="cylinder" size="0.029 0.045" mass="0.28" condim="6" friction="0.5 0.005 0.0001" rgba="0.95 0.95 0.9 1"/>
      <geom name="mug_handle_top" type="box" size="0.012 0.006 0.005" pos="0.041 0 0.03" mass="0.01" condim="6" friction="0.5 0.005 0.0001" rgba="0.95 0.95 0.9 1"/>
      <geom name="mug_handle_bottom" type="box" size="0.012 0.006 0.005" pos="0.041 0 -0.03" mass="0.01" condim="6" friction="0.5 0.005 0.0001" rgba="0.95 0.95 0.9 1"/>
      <geom name="mug_handle_side" type="box" size="0.005 0.006 0.035" pos="0.05 0 0" mass="0.02" condim="6" friction="0.5 0.005 0.0001" rgba="0.95 0.95 0.9 1"/>
      <site name="mug_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
