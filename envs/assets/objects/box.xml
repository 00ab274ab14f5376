<!-- The open box for box emptying (mp-gym): static, bottom + 4 walls, 10 mm thick.
     Inner 0.26 m (x) x 0.20 m (y), walls 0.08 m high, centred at (0, -0.09, 0) on the table.
     Inner space: x in [-0.13, 0.13], y in [-0.19, 0.01], z in [0.01, 0.08] (world). -->
<mujoco model="box">
  <worldbody>
    <body name="box" pos="0 -0.09 0">
      <geom name="box_bottom" type="box" size="0.14 0.11 0.005" pos="0 0 0.005" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.6 0.45 0.3 1"/>
      <geom name="box_wall_px" type="box" size="0.005 0.11 0.04" pos="0.135 0 0.04" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.65 0.5 0.33 1"/>
      <geom name="box_wall_nx" type="box" size="0.005 0.11 0.04" pos="-0.135 0 0.04" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.65 0.5 0.33 1"/>
      <geom name="box_wall_py" type="box" size="0.13 0.005 0.04" pos="0 0.105 0.04" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.65 0.5 0.33 1"/>
      <geom name="box_wall_ny" type="box" size="0.13 0.005 0.04" pos="0 -0.105 0.04" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.65 0.5 0.33 1"/>
      <!-- the inner space as a (non-colliding) site: world.py reads the box bounds from it -->
      <site name="box_inner" type="box" pos="0 0 0.045" size="0.13 0.1 0.035" group="5" rgba="0 0 1 0.1"/>
    </body>
  </worldbody>
</mujoco>
