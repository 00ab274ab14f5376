<!-- Juice carton, 64 x 44 x 110 mm, 0.22 kg (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="juice_box">
  <worldbody>
    <body name="juice_box" pos="0 0 0.055">
      <freejoint name="juice_box_free"/>
      <geom name="juice_box_body" type="box" size="0.032 0.022 0.055" mass="0.22" condim="3" friction="0.5 0.005 0.0001" rgba="0.95 0.6 0.1 1"/>
      <site name="juice_box_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
