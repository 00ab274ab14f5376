<!--
  Tombatossals (UJI humanoid torso, Felip et al. Sec. 5 / Fig. 13), one arm: a Mitsubishi PA10-7C-like
  7-DOF arm carrying a Barrett BH8-282-like 3-finger hand with tactile fingertips and a JR3-like wrist
  F/T sensor, plus the torso's Kinect-like head depth camera. Primitive geoms only; see README.md
  for where each dimension comes from and what is approximated. Naming contract: ../CONVENTIONS.md.
-->
<mujoco model="tombatossals">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="50"/>

  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" mass="0"/>
    </default>
    <default class="collision">
      <geom group="3" condim="3" friction="1 0.005 0.0001" rgba="0.5 0.5 0.6 0.4"/>
    </default>
    <default class="pad">
      <geom group="3" condim="4" friction="1 0.005 0.0001" priority="1" solref="0.005 1"
            solimp="0.95 0.99 0.001" rgba="0.2 0.2 0.2 0.6"/>
      <!-- the pad over a fingertip's end: rubber-soft (about 1 mm at 25 N), so the three tips
           of a level hand landing on the table share the load (see README) -->
      <default class="tip_pad">
        <geom solref="0.04 1" solimp="0.9 0.95 0.004"/>
      </default>
    </default>
    <default class="touch">
      <site type="box" size="0.005 0.0055 0.012" group="4" rgba="1 0.3 0.3 0.3"/>
    </default>
    <default class="arm">
      <joint armature="0.5" damping="2" actuatorgravcomp="true"/>
      <position dampratio="1"/>
    </default>
    <default class="finger">
      <position kp="20" dampratio="1" forcerange="-3 3" inheritrange="1"/>
    </default>
  </default>

  <asset>
    <material name="arm_white" rgba="0.92 0.92 0.9 1"/>
    <material name="arm_blue" rgba="0.25 0.4 0.75 1"/>
    <material name="dark" rgba="0.15 0.15 0.17 1"/>
    <material name="light" rgba="0.75 0.75 0.78 1"/>
    <material name="rubber" rgba="0.1 0.1 0.1 1"/>
    <material name="torso" rgba="0.55 0.57 0.6 1"/>
  </asset>

  <worldbody>
    <!-- torso (static): column behind the table edge, a bracket carrying the arm base, the head -->
    <body name="torso" pos="-0.9 0 0">
      <geom class="visual" type="box" size="0.1 0.22 0.875" pos="0 0 0.125" material="torso"/>
      <geom class="visual" type="box" size="0.1 0.06 0.025" pos="0.2 0 0.04" material="torso"/>
      <body name="head" pos="0.4 0.25 1.05">
        <geom class="visual" type="box" size="0.04 0.14 0.035" material="dark"/>
        <geom class="visual" type="box" size="0.02 0.02 0.15" pos="-0.2 -0.1 -0.12" euler="0 -0.9 0" material="torso"/>
        <camera name="head_depth" pos="0 0 0" xyaxes="-0.4333 -0.9013 0 0.7806 -0.3753 0.4998"
                fovy="45" resolution="160 120"/>
      </body>
    </body>

    <!-- PA10-7C-like arm: S1 S2 S3 E1 E2 W1 W2 = arm_joint1..7; shoulder 0.317 above the base,
         upper arm 0.45, forearm 0.48, wrist to flange 0.07 -->
    <body name="arm_base" pos="-0.62 0 0.113">
      <geom name="arm_base_col" class="collision" type="cylinder" size="0.08 0.03" pos="0 0 -0.03"/>
      <geom class="visual" type="cylinder" size="0.08 0.03" pos="0 0 -0.03" material="arm_blue"/>
      <body name="arm_link1" gravcomp="1">
        <joint name="arm_joint1" class="arm" axis="0 0 1" range="-3.089 3.089" armature="2"/>
        <geom name="arm_link1_col" class="collision" type="capsule" fromto="0 0 0.03 0 0 0.24" size="0.075" mass="9"/>
        <geom class="visual" type="capsule" fromto="0 0 0.03 0 0 0.24" size="0.075" material="arm_white"/>
        <body name="arm_link2" pos="0 0 0.317" gravcomp="1">
          <joint name="arm_joint2" class="arm" axis="0 1 0" range="-1.64 1.64" armature="2"/>
          <geom name="arm_link2_col" class="collision" type="capsule" fromto="0 -0.07 0 0 0.07 0" size="0.07" mass="5"/>
          <geom class="visual" type="capsule" fromto="0 -0.07 0 0 0.07 0" size="0.07" material="arm_blue"/>
          <body name="arm_link3" gravcomp="1">
            <joint name="arm_joint3" class="arm" axis="0 0 1" range="-3.037 3.037" armature="1"/>
            <geom name="arm_link3_col" class="collision" type="capsule" fromto="0 0 0.08 0 0 0.38" size="0.06" mass="4"/>
            <geom class="visual" type="capsule" fromto="0 0 0.08 0 0 0.38" size="0.06" material="arm_white"/>
            <body name="arm_link4" pos="0 0 0.45" gravcomp="1">
              <joint name="arm_joint4" class="arm" axis="0 1 0" range="-2.391 2.391" armature="1"/>
              <geom name="arm_link4_col" class="collision" type="capsule" fromto="0 -0.055 0 0 0.055 0" size="0.055" mass="3"/>
              <geom class="visual" type="capsule" fromto="0 -0.055 0 0 0.055 0" size="0.055" material="arm_blue"/>
              <body name="arm_link5" gravcomp="1">
                <joint name="arm_joint5" class="arm" axis="0 0 1" range="-4.45 4.45" armature="0.3"/>
                <geom name="arm_link5_col" class="collision" type="capsule" fromto="0 0 0.07 0 0 0.42" size="0.05" mass="2.5"/>
                <geom class="visual" type="capsule" fromto="0 0 0.07 0 0 0.42" size="0.05" material="arm_white"/>
                <body name="arm_link6" pos="0 0 0.48" gravcomp="1">
                  <joint name="arm_joint6" class="arm" axis="0 1 0" range="-2.88 2.88" armature="0.2"/>
                  <geom name="arm_link6_col" class="collision" type="capsule" fromto="0 -0.045 0 0 0.045 0" size="0.045" mass="1.5"/>
                  <geom class="visual" type="capsule" fromto="0 -0.045 0 0 0.045 0" size="0.045" material="arm_blue"/>
                  <body name="arm_link7" gravcomp="1">
                    <joint name="arm_joint7" class="arm" axis="0 0 1" range="-4.45 4.45" armature="0.2"/>
                    <geom name="arm_link7_col" class="collision" type="cylinder" fromto="0 0 0.03 0 0 0.07" size="0.04" mass="0.6"/>
                    <geom class="visual" type="cylinder" fromto="0 0 0.03 0 0 0.07" size="0.04" material="dark"/>

                    <!-- Barrett BH8-282-like hand; its frame is the flange: z out of the palm -->
                    <body name="hand" pos="0 0 0.07" gravcomp="1">
                      <site name="wrist" pos="0 0 0" size="0.01" group="4"/>
                      <site name="tcp" pos="0 0 0.175" size="0.008" rgba="0 1 0 0.5" group="4"/>
                      <geom name="hand_base_col" class="collision" type="cylinder" size="0.045 0.0375" pos="0 0 0.0375" mass="0.75"/>
                      <geom class="visual" type="cylinder" size="0.045 0.0375" pos="0 0 0.0375" material="light"/>
                      <geom name="palm_pad" class="pad" type="box" size="0.03 0.03 0.002" pos="0 0 0.077" mass="0.01"/>
                      <geom class="visual" type="box" size="0.03 0.03 0.002" pos="0 0 0.077" material="rubber"/>
                      <site name="touch_palm_0" class="touch" size="0.015 0.015 0.005" pos="0.015 0.015 0.079"/>
                      <site name="touch_palm_1" class="touch" size="0.015 0.015 0.005" pos="0.015 -0.015 0.079"/>
                      <site name="touch_palm_2" class="touch" size="0.015 0.015 0.005" pos="-0.015 0.015 0.079"/>
                      <site name="touch_palm_3" class="touch" size="0.015 0.015 0.005" pos="-0.015 -0.015 0.079"/>

          <body name="f1_knuckle" pos="0.025 0.025 0.075" gravcomp="1">
            <joint name="hand_f1_spread" axis="0 0 1" range="0 1.5708" armature="0.005" damping="0.02"/>
            <geom name="f1_knuckle_col" class="collision" type="box" size="0.0175 0.012 0.008" pos="0.0175 0 0.008" mass="0.05"/>
            <geom class="visual" type="box" size="0.0175 0.012 0.008" pos="0.0175 0 0.008" material="dark"/>
            <body name="f1_proximal" pos="0.035 0 0.01" gravcomp="1">
              <joint name="hand_f1_proximal" axis="0 -1 0" range="0 2.44" armature="0.005" damping="0.02"/>
              <geom name="f1_proximal_col" class="collision" type="box" size="0.01 0.012 0.035" pos="0 0 0.035" mass="0.08"/>
              <geom class="visual" type="box" size="0.01 0.012 0.035" pos="0 0 0.035" material="light"/>
              <body name="f1_distal" pos="0 0 0.07" gravcomp="1">
                <joint name="hand_f1_distal" axis="0 -1 0" range="0 0.84" armature="0.002" damping="0.01"/>
                <geom name="f1_distal_col" class="collision" type="box" size="0.008 0.011 0.028" pos="0 0 0.028" mass="0.04"/>
                <geom class="visual" type="box" size="0.008 0.011 0.028" pos="0 0 0.028" material="light"/>
                <geom name="f1_pad" class="pad" type="box" size="0.002 0.010 0.024" pos="-0.010 0 0.031" mass="0.005"/>
                <geom class="visual" type="box" size="0.002 0.010 0.024" pos="-0.010 0 0.031" material="rubber"/>
                  <site name="touch_f1_0" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 0.0055 0.0185"/>
                  <site name="touch_f1_1" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 -0.0055 0.0185"/>
                  <site name="touch_f1_2" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 0.0055 0.0435"/>
                  <site name="touch_f1_3" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 -0.0055 0.0435"/>
                <geom name="f1_tip_pad" class="tip_pad" type="box" size="0.008 0.011 0.0015" pos="0 0 0.0575" mass="0.002"/>
                <geom class="visual" type="box" size="0.008 0.011 0.0015" pos="0 0 0.0575" material="rubber"/>
                  <site name="touch_f1_4" class="touch" size="0.0085 0.0055 0.004" pos="0 0.0055 0.059"/>
                  <site name="touch_f1_5" class="touch" size="0.0085 0.0055 0.004" pos="0 -0.0055 0.059"/>
              </body>
            </body>
          </body>
          <body name="f2_knuckle" pos="0.025 -0.025 0.075" gravcomp="1">
            <joint name="hand_f2_spread" axis="0 0 -1" range="0 1.5708" armature="0.005" damping="0.02"/>
            <geom name="f2_knuckle_col" class="collision" type="box" size="0.0175 0.012 0.008" pos="0.0175 0 0.008" mass="0.05"/>
            <geom class="visual" type="box" size="0.0175 0.012 0.008" pos="0.0175 0 0.008" material="dark"/>
            <body name="f2_proximal" pos="0.035 0 0.01" gravcomp="1">
              <joint name="hand_f2_proximal" axis="0 -1 0" range="0 2.44" armature="0.005" damping="0.02"/>
              <geom name="f2_proximal_col" class="collision" type="box" size="0.01 0.012 0.035" pos="0 0 0.035" mass="0.08"/>
              <geom class="visual" type="box" size="0.01 0.012 0.035" pos="0 0 0.035" material="light"/>
              <body name="f2_distal" pos="0 0 0.07" gravcomp="1">
                <joint name="hand_f2_distal" axis="0 -1 0" range="0 0.84" armature="0.002" damping="0.01"/>
                <geom name="f2_distal_col" class="collision" type="box" size="0.008 0.011 0.028" pos="0 0 0.028" mass="0.04"/>
                <geom class="visual" type="box" size="0.008 0.011 0.028" pos="0 0 0.028" material="light"/>
                <geom name="f2_pad" class="pad" type="box" size="0.002 0.010 0.024" pos="-0.010 0 0.031" mass="0.005"/>
                <geom class="visual" type="box" size="0.002 0.010 0.024" pos="-0.010 0 0.031" material="rubber"/>
                  <site name="touch_f2_0" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 0.0055 0.0185"/>
                  <site name="touch_f2_1" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 -0.0055 0.0185"/>
                  <site name="touch_f2_2" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 0.0055 0.0435"/>
                  <site name="touch_f2_3" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 -0.0055 0.0435"/>
                <geom name="f2_tip_pad" class="tip_pad" type="box" size="0.008 0.011 0.0015" pos="0 0 0.0575" mass="0.002"/>
                <geom class="visual" type="box" size="0.008 0.011 0.0015" pos="0 0 0.0575" material="rubber"/>
                  <site name="touch_f2_4" class="touch" size="0.0085 0.0055 0.004" pos="0 0.0055 0.059"/>
                  <site name="touch_f2_5" class="touch" size="0.0085 0.0055 0.004" pos="0 -0.0055 0.059"/>
              </body>
            </body>
          </body>
          <body name="thumb_knuckle" pos="-0.025 0 0.075" quat="0 0 0 1" gravcomp="1">
            <geom name="thumb_knuckle_col" class="collision" type="box" size="0.0175 0.012 0.008" pos="0.0175 0 0.008" mass="0.05"/>
            <geom class="visual" type="box" size="0.0175 0.012 0.008" pos="0.0175 0 0.008" material="dark"/>
            <body name="thumb_proximal" pos="0.035 0 0.01" gravcomp="1">
              <joint name="hand_thumb_proximal" axis="0 -1 0" range="0 2.44" armature="0.005" damping="0.02"/>
              <geom name="thumb_proximal_col" class="collision" type="box" size="0.01 0.012 0.035" pos="0 0 0.035" mass="0.08"/>
              <geom class="visual" type="box" size="0.01 0.012 0.035" pos="0 0 0.035" material="light"/>
              <body name="thumb_distal" pos="0 0 0.07" gravcomp="1">
                <joint name="hand_thumb_distal" axis="0 -1 0" range="0 0.84" armature="0.002" damping="0.01"/>
                <geom name="thumb_distal_col" class="collision" type="box" size="0.008 0.011 0.028" pos="0 0 0.028" mass="0.04"/>
                <geom class="visual" type="box" size="0.008 0.011 0.028" pos="0 0 0.028" material="light"/>
                <geom name="thumb_pad" class="pad" type="box" size="0.002 0.010 0.024" pos="-0.010 0 0.031" mass="0.005"/>
                <geom class="visual" type="box" size="0.002 0.010 0.024" pos="-0.010 0 0.031" material="rubber"/>
                  <site name="touch_thumb_0" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 0.0055 0.0185"/>
                  <site name="touch_thumb_1" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 -0.0055 0.0185"/>
                  <site name="touch_thumb_2" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 0.0055 0.0435"/>
                  <site name="touch_thumb_3" class="touch" size="0.005 0.0055 0.0125" pos="-0.012 -0.0055 0.0435"/>
                <geom name="thumb_tip_pad" class="tip_pad" type="box" size="0.008 0.011 0.0015" pos="0 0 0.0575" mass="0.002"/>
                <geom class="visual" type="box" size="0.008 0.011 0.0015" pos="0 0 0.0575" material="rubber"/>
                  <site name="touch_thumb_4" class="touch" size="0.0085 0.0055 0.004" pos="0 0.0055 0.059"/>
                  <site name="touch_thumb_5" class="touch" size="0.0085 0.0055 0.004" pos="0 -0.0055 0.059"/>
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
    </body>
  </worldbody>

  <contact>
    <!-- self-contacts that cannot matter (neighbouring arm links, the hand and its fingers among
         themselves and with the wrist): a hand closing on nothing must not push on itself -->
    <exclude body1="arm_base" body2="arm_link1"/>
    <exclude body1="arm_base" body2="arm_link2"/>
    <exclude body1="arm_base" body2="arm_link3"/>
    <exclude body1="arm_base" body2="arm_link4"/>
    <exclude body1="arm_base" body2="arm_link5"/>
    <exclude body1="arm_base" body2="arm_link6"/>
    <exclude body1="arm_base" body2="arm_link7"/>
    <exclude body1="arm_link1" body2="arm_link2"/>
    <exclude body1="arm_link1" body2="arm_link3"/>
    <exclude body1="arm_link1" body2="arm_link4"/>
    <exclude body1="arm_link2" body2="arm_link3"/>
    <exclude body1="arm_link2" body2="arm_link4"/>
    <exclude body1="arm_link2" body2="arm_link5"/>
    <exclude body1="arm_link3" body2="arm_link4"/>
    <exclude body1="arm_link3" body2="arm_link5"/>
    <exclude body1="arm_link3" body2="arm_link6"/>
    <exclude body1="arm_link4" body2="arm_link5"/>
    <exclude body1="arm_link4" body2="arm_link6"/>
    <exclude body1="arm_link4" body2="arm_link7"/>
    <exclude body1="arm_link5" body2="arm_link6"/>
    <exclude body1="arm_link5" body2="arm_link7"/>
    <exclude body1="arm_link5" body2="f1_distal"/>
    <exclude body1="arm_link5" body2="f1_knuckle"/>
    <exclude body1="arm_link5" body2="f1_proximal"/>
    <exclude body1="arm_link5" body2="f2_distal"/>
    <exclude body1="arm_link5" body2="f2_knuckle"/>
    <exclude body1="arm_link5" body2="f2_proximal"/>
    <exclude body1="arm_link5" body2="hand"/>
    <exclude body1="arm_link5" body2="thumb_distal"/>
    <exclude body1="arm_link5" body2="thumb_knuckle"/>
    <exclude body1="arm_link5" body2="thumb_proximal"/>
    <exclude body1="arm_link6" body2="arm_link7"/>
    <exclude body1="arm_link6" body2="f1_distal"/>
    <exclude body1="arm_link6" body2="f1_knuckle"/>
    <exclude body1="arm_link6" body2="f1_proximal"/>
    <exclude body1="arm_link6" body2="f2_distal"/>
    <exclude body1="arm_link6" body2="f2_knuckle"/>
    <exclude body1="arm_link6" body2="f2_proximal"/>
    <exclude body1="arm_link6" body2="hand"/>
    <exclude body1="arm_link6" body2="thumb_distal"/>
    <exclude body1="arm_link6" body2="thumb_knuckle"/>
    <exclude body1="arm_link6" body2="thumb_proximal"/>
    <exclude body1="arm_link7" body2="f1_distal"/>
    <exclude body1="arm_link7" body2="f1_knuckle"/>
    <exclude body1="arm_link7" body2="f1_proximal"/>
    <exclude body1="arm_link7" body2="f2_distal"/>
    <exclude body1="arm_link7" body2="f2_knuckle"/>
    <exclude body1="arm_link7" body2="f2_proximal"/>
    <exclude body1="arm_link7" body2="hand"/>
    <exclude body1="arm_link7" body2="thumb_distal"/>
    <exclude body1="arm_link7" body2="thumb_knuckle"/>
    <exclude body1="arm_link7" body2="thumb_proximal"/>
    <exclude body1="f1_distal" body2="f2_distal"/>
    <exclude body1="f1_distal" body2="f2_knuckle"/>
    <exclude body1="f1_distal" body2="f2_proximal"/>
    <exclude body1="f1_distal" body2="thumb_distal"/>
    <exclude body1="f1_distal" body2="thumb_knuckle"/>
    <exclude body1="f1_distal" body2="thumb_proximal"/>
    <exclude body1="f1_knuckle" body2="f1_distal"/>
    <exclude body1="f1_knuckle" body2="f1_proximal"/>
    <exclude body1="f1_knuckle" body2="f2_distal"/>
    <exclude body1="f1_knuckle" body2="f2_knuckle"/>
    <exclude body1="f1_knuckle" body2="f2_proximal"/>
    <exclude body1="f1_knuckle" body2="thumb_distal"/>
    <exclude body1="f1_knuckle" body2="thumb_knuckle"/>
    <exclude body1="f1_knuckle" body2="thumb_proximal"/>
    <exclude body1="f1_proximal" body2="f1_distal"/>
    <exclude body1="f1_proximal" body2="f2_distal"/>
    <exclude body1="f1_proximal" body2="f2_knuckle"/>
    <exclude body1="f1_proximal" body2="f2_proximal"/>
    <exclude body1="f1_proximal" body2="thumb_distal"/>
    <exclude body1="f1_proximal" body2="thumb_knuckle"/>
    <exclude body1="f1_proximal" body2="thumb_proximal"/>
    <exclude body1="f2_distal" body2="thumb_distal"/>
    <exclude body1="f2_distal" body2="thumb_knuckle"/>
    <exclude body1="f2_distal" body2="thumb_proximal"/>
    <exclude body1="f2_knuckle" body2="f2_distal"/>
    <exclude body1="f2_knuckle" body2="f2_proximal"/>
    <exclude body1="f2_knuckle" body2="thumb_distal"/>
    <exclude body1="f2_knuckle" body2="thumb_knuckle"/>
    <exclude body1="f2_knuckle" body2="thumb_proximal"/>
    <exclude body1="f2_proximal" body2="f2_distal"/>
    <exclude body1="f2_proximal" body2="thumb_distal"/>
    <exclude body1="f2_proximal" body2="thumb_knuckle"/>
    <exclude body1="f2_proximal" body2="thumb_proximal"/>
    <exclude body1="hand" body2="f1_distal"/>
    <exclude body1="hand" body2="f1_knuckle"/>
    <exclude body1="hand" body2="f1_proximal"/>
    <exclude body1="hand" body2="f2_distal"/>
    <exclude body1="hand" body2="f2_knuckle"/>
    <exclude body1="hand" body2="f2_proximal"/>
    <exclude body1="hand" body2="thumb_distal"/>
    <exclude body1="hand" body2="thumb_knuckle"/>
    <exclude body1="hand" body2="thumb_proximal"/>
    <exclude body1="thumb_knuckle" body2="thumb_distal"/>
    <exclude body1="thumb_knuckle" body2="thumb_proximal"/>
    <exclude body1="thumb_proximal" body2="thumb_distal"/>
  </contact>

  <equality>
    <!-- Barrett couplings: F2 spreads with F1; each distal link follows its proximal link (~1:3) -->
    <joint name="spread_coupling" joint1="hand_f2_spread" joint2="hand_f1_spread" polycoef="0 1 0 0 0" solref="0.005 1"/>
    <joint name="f1_coupling" joint1="hand_f1_distal" joint2="hand_f1_proximal" polycoef="0 0.3333 0 0 0" solref="0.005 1"/>
    <joint name="f2_coupling" joint1="hand_f2_distal" joint2="hand_f2_proximal" polycoef="0 0.3333 0 0 0" solref="0.005 1"/>
    <joint name="thumb_coupling" joint1="hand_thumb_distal" joint2="hand_thumb_proximal" polycoef="0 0.3333 0 0 0" solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="arm_act1" class="arm" joint="arm_joint1" kp="3000" forcerange="-230 230" inheritrange="1"/>
    <position name="arm_act2" class="arm" joint="arm_joint2" kp="3000" forcerange="-230 230" inheritrange="1"/>
    <position name="arm_act3" class="arm" joint="arm_joint3" kp="2000" forcerange="-100 100" inheritrange="1"/>
    <position name="arm_act4" class="arm" joint="arm_joint4" kp="2000" forcerange="-100 100" inheritrange="1"/>
    <position name="arm_act5" class="arm" joint="arm_joint5" kp="600" forcerange="-30 30" inheritrange="1"/>
    <position name="arm_act6" class="arm" joint="arm_joint6" kp="600" forcerange="-30 30" inheritrange="1"/>
    <position name="arm_act7" class="arm" joint="arm_joint7" kp="600" forcerange="-30 30" inheritrange="1"/>
    <position name="hand_act_f1" class="finger" joint="hand_f1_proximal"/>
    <position name="hand_act_f2" class="finger" joint="hand_f2_proximal"/>
    <position name="hand_act_thumb" class="finger" joint="hand_thumb_proximal"/>
    <position name="hand_act_spread" class="finger" joint="hand_f1_spread"/>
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
    <touch name="touch_f2_0" site="touch_f2_0"/>
    <touch name="touch_f2_1" site="touch_f2_1"/>
    <touch name="touch_f2_2" site="touch_f2_2"/>
    <touch name="touch_f2_3" site="touch_f2_3"/>
    <touch name="touch_f2_4" site="touch_f2_4"/>
    <touch name="touch_f2_5" site="touch_f2_5"/>
    <touch name="touch_thumb_0" site="touch_thumb_0"/>
    <touch name="touch_thumb_1" site="touch_thumb_1"/>
    <touch name="touch_thumb_2" site="touch_thumb_2"/>
    <touch name="touch_thumb_3" site="touch_thumb_3"/>
    <touch name="touch_thumb_4" site="touch_thumb_4"/>
    <touch name="touch_thumb_5" site="touch_thumb_5"/>
    <touch name="touch_palm_0" site="touch_palm_0"/>
    <touch name="touch_palm_1" site="touch_palm_1"/>
    <touch name="touch_palm_2" site="touch_palm_2"/>
    <touch name="touch_palm_3" site="touch_palm_3"/>
  </sensor>
  <keyframe>
    <!-- tcp 0.30 m above the table centre, pointing down (tcp x axis towards the robot), hand open -->
    <key name="home" qpos="0 0.5261 0 1.6526 0 0.9629 0  0 0 0  0 0 0  0 0"
         ctrl="0 0.5261 0 1.6526 0 0.9629 0  0 0 0 0"/>
  </keyframe>
</mujoco>
