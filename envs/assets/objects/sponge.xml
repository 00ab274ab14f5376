<!-- Kitchen sponge, 90 x 60 x 40 mm, 0.025 kg (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="sponge">
  <worldbody>
    <body name="sponge" pos="0 0 0.02">
      <freejoint name="sponge_free"/>
      <geom name="sponge_body" type="box" size="0.045 0.03 0.02" mass="0.025" condim="3" friction="0.5 0.005 0.0001" rgba="0.95 0.85 0.2 1"/>
      <site name="sponge_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
