<!-- The destination tray (mp-gym): static, 570 mm (x) x 250 mm (y) outside, 4 mm bottom, 5 mm
     lips 60 mm high, centred at (0, 0.16, 0) on the table, 25 mm beside the box: room for the
     5 objects of a box set down side by side (one row of 5 places, each object's long side
     along y), lips that stop a rolling ball and a tall object tipping over once let go (a
     bottle held tilted at its neck stands on its rim; over 30 mm lips 5 of 40 fell out of the
     tray, over 60 mm 1); every place is inside the envs' workspace and reached top-down by
     both robots.
     Inner space: x in [-0.28, 0.28], y in [0.04, 0.28], z in [0.004, 0.06] (world). -->
<mujoco model="tray">
  <worldbody>
    <body name="tray" pos="0 0.16 0">
      <geom name="tray_bottom" type="box" size="0.285 0.125 0.002" pos="0 0 0.002" condim="3"
            friction="0.5 0.005 0.0001" rgba="0.2 0.55 0.3 1"/>
      <geom name="tray_lip_px" type="box" size="0.0025 0.125 0.03" pos="0.2825 0 0.03"
            condim="3" friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <geom name="tray_lip_nx" type="box" size="0.0025 0.125 0.03" pos="-0.2825 0 0.03"
            condim="3" friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <geom name="tray_lip_py" type="box" size="0.28 0.0025 0.03" pos="0 0.1225 0.03"
            condim="3" friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <geom name="tray_lip_ny" type="box" size="0.28 0.0025 0.03" pos="0 -0.1225 0.03"
            condim="3" friction="0.5 0.005 0.0001" rgba="0.25 0.6 0.35 1"/>
      <!-- the inner space as a (non-colliding) site: mp_gym/world reads the tray bounds from it -->
      <site name="tray_inner" type="box" pos="0 0 0.032" size="0.28 0.12 0.028" group="5"
            rgba="0 0 1 0.1"/>
    </body>
  </worldbody>
</mujoco>
