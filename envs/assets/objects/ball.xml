<!-- Ball, 60 mm, 0.06 kg (tennis-ball-like) (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="ball">
  <worldbody>
    <body name="ball" pos="0 0 0.03">
      <freejoint name="ball_free"/>
      <geom name="ball_body" type="sphere" size="0.03" mass="0.06" condim="6" friction="0.5 0.005 0.0001" rgba="0.8 0.9 0.2 1"/>
      <site name="ball_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
