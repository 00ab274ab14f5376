<!-- Marker pen lying along x, 18 mm x 130 mm, 0.015 kg (mp-gym object; see README.md). Rests on z = 0 at identity orientation. -->
<mujoco model="marker">
  <worldbody>
    <body name="marker" pos="0 0 0.009">
      <freejoint name="marker_free"/>
      <geom name="marker_body" type="cylinder" size="0.009 0.065" quat="0.7071068 0 0.7071068 0" mass="0.015" condim="6" friction="0.5 0.005 0.0001" priority="1" solref="0.005 1" solimp="0.95 0.99 0.001" rgba="0.1 0.3 0.8 1"/>
      <site name="marker_centre" pos="0 0 0" size="0.005" rgba="1 0 0 0.5" group="4"/>
    </body>
  </worldbody>
</mujoco>
