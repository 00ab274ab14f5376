<!-- Flat speaker-like slab, 140 x 54 x 35 mm, 0.35 kg (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="speaker">
  <worldbody>
    <body name="speaker" pos="0 0 0.0175">
      <freejoint name="speaker_free"/>
      <geom name="speaker_body" type="box" size="0.07 0.027 0.0175" mass="0.35" condim="3" friction="0.5 0.005 0.0001" rgba="0.15 0.15 0.15 1"/>
      <site name="speaker_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
