<!--
  UR5e-like 6-DOF arm with a Schunk SDH2-like 3-finger, 7-joint hand (mp-gym's third robot, an
  embodiment plugin). Primitive geoms only; see README.md for the sources of every dimension and
  what is approximated. Naming contract: mp-gym's envs/assets/CONVENTIONS.md.
-->
<mujoco model="ur5e_sdh">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="50"/>

  <default>
    <default class="ur5e_sdh">
      <site group="4" rgba="1 0 0 0.4"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" mass="0"/>
      </default>
      <!-- Robot geoms: contype 2 / conaffinity 1, so they touch the world and objects but never
           each other (no self-collision pairs to test). -->
      <default class="collision">
        <geom contype="2" conaffinity="1" group="3" condim="3" friction="1 0.005 0.0001"/>
      </default>
      <default class="pad">
        <geom contype="2" conaffinity="1" group="3" condim="4" friction="1 0.005 0.0001" priority="1"
              solref="0.005 1" solimp="0.95 0.99 0.001"/>
        <!-- the pad over a fingertip's end: rubber-soft, so the three tips of a level hand landing on
             the table share the load -->
        <default class="tip_pad">
          <geom solref="0.04 1" solimp="0.9 0.95 0.004"/>
        </default>
      </default>
      <default class="touch">
        <site type="box" group="4" rgba="1 0.3 0.3 0.3"/>
      </default>
      <default class="arm">
        <joint damping="2" actuatorgravcomp="true"/>
        <position dampratio="1" inheritrange="1"/>
        <default class="size3">
          <joint armature="1"/>
          <position kp="2000" forcerange="-150 150"/>
        </default>
        <default class="size1">
          <joint armature="0.2"/>
          <position kp="500" forcerange="-28 28"/>
        </default>
      </default>
      <default class="finger">
        <position kp="20" dampratio="1" inheritrange="1"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="ur_grey" rgba="0.75 0.77 0.8 1"/>
    <material name="ur_blue" rgba="0.35 0.55 0.75 1"/>
    <material name="ur_black" rgba="0.12 0.12 0.13 1"/>
    <material name="sdh_grey" rgba="0.55 0.57 0.6 1"/>
    <material name="sdh_dark" rgba="0.2 0.2 0.22 1"/>
    <material name="rubber" rgba="0.1 0.1 0.1 1"/>
  </asset>

  <worldbody>
    <!-- UR5e (MuJoCo Menagerie's kinematic layout of universal_robots_ur5e, from UR's published
         dimensions: d1 0.1625, a2 0.425, a3 0.3922, d4 0.1333, d5 0.0997, d6 0.0996 m) on the table
         at x = -0.42, facing +x -->
    <body name="arm_base" pos="-0.42 0 0" childclass="ur5e_sdh">
      <geom class="collision" type="cylinder" size="0.075 0.045" pos="0 0 0.045" mass="4"/>
      <geom class="visual" type="cylinder" size="0.075 0.045" pos="0 0 0.045" material="ur_grey"/>
      <body name="arm_link1" pos="0 0 0.163" gravcomp="1">
        <joint name="arm_joint1" class="size3" axis="0 0 1" range="-6.2832 6.2832"/>
        <geom class="collision" type="cylinder" size="0.06 0.06" pos="0 0 0" mass="3.7"/>
        <geom class="visual" type="cylinder" size="0.06 0.06" pos="0 0 0" material="ur_blue"/>
        <body name="arm_link2" pos="0 0.138 0" quat="1 0 1 0" gravcomp="1">
          <joint name="arm_joint2" class="size3" axis="0 1 0" range="-6.2832 6.2832"/>
          <geom class="collision" type="capsule" fromto="0 0 0 0 0 0.425" size="0.054" mass="8.393"/>
          <geom class="visual" type="capsule" fromto="0 0 0 0 0 0.425" size="0.054" material="ur_grey"/>
          <body name="arm_link3" pos="0 -0.131 0.425" gravcomp="1">
            <joint name="arm_joint3" class="size3" axis="0 1 0" range="-3.1416 3.1416"/>
            <geom class="collision" type="capsule" fromto="0 0 0 0 0 0.392" size="0.04" mass="2.275"/>
            <geom class="visual" type="capsule" fromto="0 0 0 0 0 0.392" size="0.04" material="ur_grey"/>
            <body name="arm_link4" pos="0 0 0.392" quat="1 0 1 0" gravcomp="1">
              <joint name="arm_joint4" class="size1" axis="0 1 0" range="-6.2832 6.2832"/>
              <geom class="collision" type="cylinder" fromto="0 -0.01 0 0 0.09 0" size="0.04" mass="1.219"/>
              <geom class="visual" type="cylinder" fromto="0 -0.01 0 0 0.09 0" size="0.04" material="ur_blue"/>
              <body name="arm_link5" pos="0 0.127 0" gravcomp="1">
                <joint name="arm_joint5" class="size1" axis="0 0 1" range="-6.2832 6.2832"/>
                <geom class="collision" type="cylinder" fromto="0 0 -0.04 0 0 0.06" size="0.04" mass="1.219"/>
                <geom class="visual" type="cylinder" fromto="0 0 -0.04 0 0 0.06" size="0.04" material="ur_blue"/>
                <body name="arm_link6" pos="0 0 0.1" gravcomp="1">
                  <joint name="arm_joint6" class="size1" axis="0 1 0" range="-6.2832 6.2832"/>
                  <geom class="collision" type="cylinder" fromto="0 0.03 0 0 0.1 0" size="0.032" mass="0.188"/>
                  <geom class="visual" type="cylinder" fromto="0 0.03 0 0 0.1 0" size="0.032" material="ur_black"/>
                  <!-- the tool flange (Menagerie's attachment_site): z out of the flange -->
                  <body name="hand" pos="0 0.1 0" quat="-1 1 0 0" gravcomp="1">
                    <!-- the UR5e's built-in flange F/T sensor -->
                    <site name="wrist" pos="0 0 0" size="0.01"/>
                    <!-- tcp: where the pads of a hand closed on a 60 mm object meet, 218 mm from the
                         flange and 9.5 mm towards the thumb (the fingers' triangle is not centred
                         on the flange axis); z out of the palm, x from the thumb towards f1 / f2 -->
                    <site name="tcp" pos="-0.0125 0 0.218" size="0.008" rgba="0 1 0 0.5"/>
                    <!-- SDH2-like hand body: about 1.5 kg of the hand's 1.95 kg, palm face 98 mm from
                         the flange -->
                    <geom class="collision" type="cylinder" size="0.045 0.049" pos="0 0 0.049" mass="1.5"/>
                    <geom class="visual" type="cylinder" size="0.045 0.049" pos="0 0 0.049" material="sdh_dark"/>
          <body name="f1_knuckle" pos="0.025 0.033 0.098" quat="1 0 0 0" gravcomp="1">
            <joint name="hand_f1_spread" axis="0 0 1" range="0 1.5708" armature="0.005" damping="0.05"/>
            <geom class="collision" type="cylinder" size="0.017 0.008" pos="0 0 0.008" mass="0.04"/>
            <geom class="visual" type="cylinder" size="0.017 0.008" pos="0 0 0.008" material="sdh_dark"/>
            <body name="f1_proximal" pos="0 0 0.016" gravcomp="1">
              <joint name="hand_f1_proximal" axis="0 -1 0" range="-1.0 0.37" armature="0.005" damping="0.05"/>
              <geom class="collision" type="box" size="0.011 0.0145 0.04325" pos="0 0 0.04325" mass="0.06"/>
              <geom class="visual" type="box" size="0.011 0.0145 0.04325" pos="0 0 0.04325" material="sdh_grey"/>
              <geom class="pad" type="box" size="0.002 0.012 0.03" pos="-0.013 0 0.045" mass="0.003"/>
              <geom class="visual" type="box" size="0.002 0.012 0.03" pos="-0.013 0 0.045" material="rubber"/>
              <site name="touch_f1_6" class="touch" size="0.005 0.0065 0.016" pos="-0.015 0 0.030"/>
              <site name="touch_f1_7" class="touch" size="0.005 0.0065 0.016" pos="-0.015 0 0.062"/>
              <body name="f1_distal" pos="0 0 0.0865" gravcomp="1">
                <joint name="hand_f1_distal" axis="0 -1 0" range="-1.5708 1.5708" armature="0.003" damping="0.03"/>
                <geom class="collision" type="box" size="0.009 0.0135 0.031" pos="0 0 0.031" mass="0.045"/>
                <geom class="visual" type="box" size="0.009 0.0135 0.031" pos="0 0 0.031" material="sdh_grey"/>
                <geom class="pad" type="box" size="0.002 0.012 0.028" pos="-0.011 0 0.034" mass="0.003"/>
                <geom class="visual" type="box" size="0.002 0.012 0.028" pos="-0.011 0 0.034" material="rubber"/>
                <site name="touch_f1_0" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 0.0065 0.020"/>
                <site name="touch_f1_1" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 -0.0065 0.020"/>
                <site name="touch_f1_2" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 0.0065 0.049"/>
                <site name="touch_f1_3" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 -0.0065 0.049"/>
                <geom class="tip_pad" type="box" size="0.009 0.0135 0.0015" pos="0 0 0.0635" mass="0.002"/>
                <geom class="visual" type="box" size="0.009 0.0135 0.0015" pos="0 0 0.0635" material="rubber"/>
                <site name="touch_f1_4" class="touch" size="0.0095 0.0068 0.004" pos="0 0.0068 0.065"/>
                <site name="touch_f1_5" class="touch" size="0.0095 0.0068 0.004" pos="0 -0.0068 0.065"/>
              </body>
            </body>
          </body>
          <body name="f2_knuckle" pos="0.025 -0.033 0.098" quat="1 0 0 0" gravcomp="1">
            <joint name="hand_f2_spread" axis="0 0 -1" range="0 1.5708" armature="0.005" damping="0.05"/>
            <geom class="collision" type="cylinder" size="0.017 0.008" pos="0 0 0.008" mass="0.04"/>
            <geom class="visual" type="cylinder" size="0.017 0.008" pos="0 0 0.008" material="sdh_dark"/>
            <body name="f2_proximal" pos="0 0 0.016" gravcomp="1">
              <joint name="hand_f2_proximal" axis="0 -1 0" range="-1.0 0.37" armature="0.005" damping="0.05"/>
              <geom class="collision" type="box" size="0.011 0.0145 0.04325" pos="0 0 0.04325" mass="0.06"/>
              <geom class="visual" type="box" size="0.011 0.0145 0.04325" pos="0 0 0.04325" material="sdh_grey"/>
              <geom class="pad" type="box" size="0.002 0.012 0.03" pos="-0.013 0 0.045" mass="0.003"/>
              <geom class="visual" type="box" size="0.002 0.012 0.03" pos="-0.013 0 0.045" material="rubber"/>
              <site name="touch_f2_6" class="touch" size="0.005 0.0065 0.016" pos="-0.015 0 0.030"/>
              <site name="touch_f2_7" class="touch" size="0.005 0.0065 0.016" pos="-0.015 0 0.062"/>
              <body name="f2_distal" pos="0 0 0.0865" gravcomp="1">
                <joint name="hand_f2_distal" axis="0 -1 0" range="-1.5708 1.5708" armature="0.003" damping="0.03"/>
                <geom class="collision" type="box" size="0.009 0.0135 0.031" pos="0 0 0.031" mass="0.045"/>
                <geom class="visual" type="box" size="0.009 0.0135 0.031" pos="0 0 0.031" material="sdh_grey"/>
                <geom class="pad" type="box" size="0.002 0.012 0.028" pos="-0.011 0 0.034" mass="0.003"/>
                <geom class="visual" type="box" size="0.002 0.012 0.028" pos="-0.011 0 0.034" material="rubber"/>
                <site name="touch_f2_0" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 0.0065 0.020"/>
                <site name="touch_f2_1" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 -0.0065 0.020"/>
                <site name="touch_f2_2" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 0.0065 0.049"/>
                <site name="touch_f2_3" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 -0.0065 0.049"/>
                <geom class="tip_pad" type="box" size="0.009 0.0135 0.0015" pos="0 0 0.0635" mass="0.002"/>
                <geom class="visual" type="box" size="0.009 0.0135 0.0015" pos="0 0 0.0635" material="rubber"/>
                <site name="touch_f2_4" class="touch" size="0.0095 0.0068 0.004" pos="0 0.0068 0.065"/>
                <site name="touch_f2_5" class="touch" size="0.0095 0.0068 0.004" pos="0 -0.0068 0.065"/>
              </body>
            </body>
          </body>
          <body name="thumb_knuckle" pos="-0.05 0 0.098" quat="0 0 0 1" gravcomp="1">
            <geom class="collision" type="cylinder" size="0.017 0.008" pos="0 0 0.008" mass="0.04"/>
            <geom class="visual" type="cylinder" size="0.017 0.008" pos="0 0 0.008" material="sdh_dark"/>
            <body name="thumb_proximal" pos="0 0 0.016" gravcomp="1">
              <joint name="hand_thumb_proximal" axis="0 -1 0" range="-1.0 0.37" armature="0.005" damping="0.05"/>
              <geom class="collision" type="box" size="0.011 0.0145 0.04325" pos="0 0 0.04325" mass="0.06"/>
              <geom class="visual" type="box" size="0.011 0.0145 0.04325" pos="0 0 0.04325" material="sdh_grey"/>
              <geom class="pad" type="box" size="0.002 0.012 0.03" pos="-0.013 0 0.045" mass="0.003"/>
              <geom class="visual" type="box" size="0.002 0.012 0.03" pos="-0.013 0 0.045" material="rubber"/>
              <site name="touch_thumb_6" class="touch" size="0.005 0.0065 0.016" pos="-0.015 0 0.030"/>
              <site name="touch_thumb_7" class="touch" size="0.005 0.0065 0.016" pos="-0.015 0 0.062"/>
              <body name="thumb_distal" pos="0 0 0.0865" gravcomp="1">
                <joint name="hand_thumb_distal" axis="0 -1 0" range="-1.5708 1.5708" armature="0.003" damping="0.03"/>
                <geom class="collision" type="box" size="0.009 0.0135 0.031" pos="0 0 0.031" mass="0.045"/>
                <geom class="visual" type="box" size="0.009 0.0135 0.031" pos="0 0 0.031" material="sdh_grey"/>
                <geom class="pad" type="box" size="0.002 0.012 0.028" pos="-0.011 0 0.034" mass="0.003"/>
                <geom class="visual" type="box" size="0.002 0.012 0.028" pos="-0.011 0 0.034" material="rubber"/>
                <site name="touch_thumb_0" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 0.0065 0.020"/>
                <site name="touch_thumb_1" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 -0.0065 0.020"/>
                <site name="touch_thumb_2" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 0.0065 0.049"/>
                <site name="touch_thumb_3" class="touch" size="0.005 0.0065 0.0145" pos="-0.013 -0.0065 0.049"/>
                <geom class="tip_pad" type="box" size="0.009 0.0135 0.0015" pos="0 0 0.0635" mass="0.002"/>
                <geom class="visual" type="box" size="0.009 0.0135 0.0015" pos="0 0 0.0635" material="rubber"/>
                <site name="touch_thumb_4" class="touch" size="0.0095 0.0068 0.004" pos="0 0.0068 0.065"/>
                <site name="touch_thumb_5" class="touch" size="0.0095 0.0068 0.004" pos="0 -0.0068 0.065"/>
              </body>
            </body>
          </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- SDH2 axis 0: one motor turns fingers 1 and 3 (here f1, f2) about their own axes, opposite ways -->
    <joint name="spread_coupling" joint1="hand_f2_spread" joint2="hand_f1_spread" polycoef="0 1 0 0 0" solref="0.005 1"/>
    <!-- the curl synergy (approximated: the SDH2 drives its distal joints independently): each
         distal joint = 0.45 rad - 0.25 x its proximal joint, so the distal phalanx turns in at
         0.75 of the proximal's rate, from straight down in the open hand (proximal -0.6) to
         0.45 rad in with the proximal links straight down: the closing fingertips keep their
         height within 5 mm, and their pads meet a low object below its equator -->
    <joint name="f1_curl" joint1="hand_f1_distal" joint2="hand_f1_proximal" polycoef="0.45 -0.25 0 0 0" solref="0.005 1"/>
    <joint name="f2_curl" joint1="hand_f2_distal" joint2="hand_f2_proximal" polycoef="0.45 -0.25 0 0 0" solref="0.005 1"/>
    <joint name="thumb_curl" joint1="hand_thumb_distal" joint2="hand_thumb_proximal" polycoef="0.45 -0.25 0 0 0" solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="arm_act1" class="size3" joint="arm_joint1"/>
    <position name="arm_act2" class="size3" joint="arm_joint2"/>
    <position name="arm_act3" class="size3" joint="arm_joint3"/>
    <position name="arm_act4" class="size1" joint="arm_joint4"/>
    <position name="arm_act5" class="size1" joint="arm_joint5"/>
    <position name="arm_act6" class="size1" joint="arm_joint6"/>
    <!-- SDH2 joint drives: proximal 2.1 Nm peak (Schunk data sheet); the distal joints follow
         through the curl synergy -->
    <position name="hand_act_f1" class="finger" joint="hand_f1_proximal" forcerange="-2.1 2.1"/>
    <position name="hand_act_f2" class="finger" joint="hand_f2_proximal" forcerange="-2.1 2.1"/>
    <position name="hand_act_thumb" class="finger" joint="hand_thumb_proximal" forcerange="-2.1 2.1"/>
    <position name="hand_act_spread" class="finger" joint="hand_f1_spread" forcerange="-2.1 2.1"/>
  </actuator>

  <sensor>
    <force name="wrist_force" site="wrist"/>
    <torque name="wrist_torque" site="wrist"/>
    <touch name="touch_f1_0" site="touch_f1_0"/>
    <touch name="touch_f1_1" site="touch_f1_1"/>
    <touch name="touch_f1_2" site="touch_f1_2"/>
    <touch name="touch_f1_3" site="touch_f1_3"/>
    <touch name="touch_f1_4" site="touch_f1_4"/>
    <touch name="touch_f1_5" site="touch_f1_5"/>
    <touch name="touch_f1_6" site="touch_f1_6"/>
    <touch name="touch_f1_7" site="touch_f1_7"/>
    <touch name="touch_f2_0" site="touch_f2_0"/>
    <touch name="touch_f2_1" site="touch_f2_1"/>
    <touch name="touch_f2_2" site="touch_f2_2"/>
    <touch name="touch_f2_3" site="touch_f2_3"/>
    <touch name="touch_f2_4" site="touch_f2_4"/>
    <touch name="touch_f2_5" site="touch_f2_5"/>
    <touch name="touch_f2_6" site="touch_f2_6"/>
    <touch name="touch_f2_7" site="touch_f2_7"/>
    <touch name="touch_thumb_0" site="touch_thumb_0"/>
    <touch name="touch_thumb_1" site="touch_thumb_1"/>
    <touch name="touch_thumb_2" site="touch_thumb_2"/>
    <touch name="touch_thumb_3" site="touch_thumb_3"/>
    <touch name="touch_thumb_4" site="touch_thumb_4"/>
    <touch name="touch_thumb_5" site="touch_thumb_5"/>
    <touch name="touch_thumb_6" site="touch_thumb_6"/>
    <touch name="touch_thumb_7" site="touch_thumb_7"/>
  </sensor>

  <keyframe>
    <!-- tcp 0.30 m above the table centre, pointing down, tcp x along world +x, hand open
         (proximal -0.6 rad, distal 0.6 rad: the distal links straight down) -->
    <key name="home" qpos="-0.315 -1.7577 1.6622 -1.4752 -1.5708 -1.8858  0 -0.6 0.6  0 -0.6 0.6  -0.6 0.6"
         ctrl="-0.315 -1.7577 1.6622 -1.4752 -1.5708 -1.8858  -0.6 -0.6 -0.6  0"/>
  </keyframe>
</mujoco>
