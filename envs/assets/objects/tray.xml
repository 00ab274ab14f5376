<!-- The destination tray (mp-gym): static, shallow (15 mm lips), 0.22 m (x) x 0.10 m (y) outside,
     centred at (0, 0.14, 0) on the table. Inner space: x in [-0.104, 0.104], y in [0.096, 0.184],
     z in [0.004, 0.015] (world). -->
<mujoco model="tray">
  <worldbody>
    <body name="tray" pos="0 0.14 0">
      <geom name="tray_bottom" type="box" size="0.11 0.05 0.002" pos="0 0 0.002" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.2 0.55 0.3 1"/>
      <geom name="tray_lip_px" type="box" size="0.003 0.05 0.0075" pos="0.107 0 0.0075" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <geom name="tray_lip_nx" type="box" size="0.003 0.05 0.0075" pos="-0.107 0 0.0075" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <geom name="tray_lip_py" type="box" size="0.104 0.003 0.0075" pos="0 0.047 0.0075" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <geom name="tray_lip_ny" type="box" size="0.104 0.003 0.0075" pos="0 -0.047 0.0075" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <!-- the inner space as a (non-colliding) site: world.py reads the tray bounds from it -->
      <site name="tray_inner" type="box" pos="0 0 0.0095" size="0.104 0.044 0.0055" group="5" rgba="0 0 1 0.1"/>
    </body>
  </worldbody>
</mujoco>
