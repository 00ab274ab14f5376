<!-- Glass tumbler with a heavy base, 56 mm x 100 mm, 0.2 kg (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="glass">
  <worldbody>
    <body name="glass" pos="0 0 0.05">
      <freejoint name="glass_free"/>
      <geom name="glass_base" type="cylinder" size="0.027 0.006" pos="0 0 -0.044" mass="0.08" condim="6" friction="0.5 0.005 0.0001" rgba="0.7 0.85 0.9 1"/>
      <geom name="glass_body" type="cylinder" size="0.028 0.044" pos="0 0 0.006" mass="0.12" condim="6" friction="0.5 0.005 0.0001" rgba="0.7 0.85 0.9 0.6"/>
      <site name="glass_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
