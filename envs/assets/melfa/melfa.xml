<!--
  Melfa RV-3SB-like 6-DOF arm with a PG70 / WRT-102-like parallel-jaw gripper (mp-gym).
  See README.md for the dimensions, where they come from and where they deviate.
  Names follow envs/assets/CONVENTIONS.md.
-->
<mujoco model="melfa">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="50"/>

  <default>
    <default class="melfa">
      <joint armature="0.05" damping="0.5"/>
      <site group="4" rgba="1 0 0 0.4"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <!-- Robot geoms: contype 2 / conaffinity 1, so they touch the world and objects but never
           each other (no self-collision pairs to test). -->
      <default class="collision">
        <geom contype="2" conaffinity="1" group="3" condim="3" density="0"/>
      </default>
      <default class="pad">
        <geom type="box" contype="2" conaffinity="1" group="3" density="0" condim="4"
              friction="1 0.005 0.0001" priority="1" solref="0.005 1" solimp="0.95 0.99 0.001"/>
      </default>
      <default class="touch">
        <!-- a 3 x 3 grid tiling the pad face without overlap (a contact counts once), its outer
             cells 0.5 mm beyond the pad's edges so that edge contacts count -->
        <site type="box" group="4" rgba="0 1 0 0.3"/>
      </default>
      <default class="arm_servo">
        <position forcerange="-150 150"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="melfa_base" pos="-0.38 0 0" childclass="melfa">
      <geom class="collision" type="cylinder" size="0.09 0.05" pos="0 0 0.05"/>
      <geom class="visual" type="cylinder" size="0.09 0.05" pos="0 0 0.05" rgba="0.85 0.85 0.82 1"/>
      <body name="arm_link1" pos="0 0 0.1" gravcomp="1">
        <inertial pos="0 0 0.12" mass="6" diaginertia="0.06 0.06 0.03"/>
        <joint name="arm_joint1" axis="0 0 1" range="-2.967 2.967" actuatorgravcomp="true"/>
        <geom class="collision" type="cylinder" size="0.07 0.11" pos="0 0 0.13"/>
        <geom class="visual" type="cylinder" size="0.07 0.11" pos="0 0 0.13" rgba="0.85 0.85 0.82 1"/>
        <body name="arm_link2" pos="0 0 0.25" gravcomp="1">
          <inertial pos="0 0 0.175" mass="5" diaginertia="0.06 0.06 0.01"/>
          <joint name="arm_joint2" axis="0 1 0" range="-1.571 2.356" actuatorgravcomp="true"/>
          <geom class="collision" type="capsule" size="0.05" fromto="0 0 0 0 0 0.35"/>
          <geom class="visual" type="capsule" size="0.05" fromto="0 0 0 0 0 0.35" rgba="0.85 0.85 0.82 1"/>
          <body name="arm_link3" pos="0 0 0.35" gravcomp="1">
            <inertial pos="0 0 0.06" mass="2" diaginertia="0.006 0.006 0.003"/>
            <joint name="arm_joint3" axis="0 1 0" range="-1.2 2.9" actuatorgravcomp="true"/>
            <geom class="collision" type="capsule" size="0.045" fromto="0 0 0 0 0 0.12"/>
            <geom class="visual" type="capsule" size="0.045" fromto="0 0 0 0 0 0.12" rgba="0.85 0.85 0.82 1"/>
            <body name="arm_link4" pos="0 0 0.12" gravcomp="1">
              <inertial pos="0 0 0.13" mass="1.5" diaginertia="0.01 0.01 0.001"/>
              <joint name="arm_joint4" axis="0 0 1" range="-2.793 2.793" actuatorgravcomp="true"/>
              <geom class="collision" type="capsule" size="0.038" fromto="0 0 0 0 0 0.27"/>
              <geom class="visual" type="capsule" size="0.038" fromto="0 0 0 0 0 0.27" rgba="0.3 0.3 0.32 1"/>
              <body name="arm_link5" pos="0 0 0.27" gravcomp="1">
                <inertial pos="0 0 0.04" mass="0.8" diaginertia="0.001 0.001 0.0006"/>
                <joint name="arm_joint5" axis="0 1 0" range="-2.094 2.094" actuatorgravcomp="true"/>
                <geom class="collision" type="cylinder" size="0.035 0.0425" pos="0 0 0.0425"/>
                <geom class="visual" type="cylinder" size="0.035 0.0425" pos="0 0 0.0425" rgba="0.85 0.85 0.82 1"/>
                <body name="arm_link6" pos="0 0 0.085" gravcomp="1">
                  <!-- link6 carries the gripper housing (PG70-like, about 1.2 kg) -->
                  <inertial pos="0 0 0.035" mass="1.3" diaginertia="0.0012 0.0012 0.0008"/>
                  <joint name="arm_joint6" axis="0 0 1" range="-6.283 6.283" actuatorgravcomp="true"/>
                  <site name="wrist" pos="0 0 0" size="0.01"/>
                  <geom class="collision" type="box" size="0.03 0.045 0.035" pos="0 0 0.035"/>
                  <geom class="visual" type="box" size="0.03 0.045 0.035" pos="0 0 0.035" rgba="0.25 0.35 0.6 1"/>
                  <!-- tcp: centre of the pads, z along the approach (out of the palm), x along the jaws'
                       closing axis (CONVENTIONS.md: one hand frame for every robot); turned 90 deg about z,
                       so that at arm_joint6 = pi/2 (home) it points down with x along world +x -->
                  <site name="tcp" pos="0 0 0.14" quat="0.7071068 0 0 0.7071068" size="0.006"/>
                  <body name="hand_jaw_left_link" pos="0 0.002 0.07" gravcomp="1">
                    <inertial pos="0 0.008 0.045" mass="0.12" diaginertia="3e-5 3e-5 1e-5"/>
                    <joint name="hand_jaw_left" type="slide" axis="0 1 0" range="0 0.042" armature="0.01" damping="2"
                           solreflimit="0.004 1" solimplimit="0.95 0.99 0.001"/>
                    <geom class="collision" type="box" size="0.012 0.004 0.045" pos="0 0.007 0.045"/>
                    <geom class="visual" type="box" size="0.012 0.004 0.045" pos="0 0.007 0.045" rgba="0.6 0.6 0.6 1"/>
                    <geom name="pad_left" class="pad" size="0.011 0.0015 0.02" pos="0 0.0015 0.07"/>
                    <geom class="visual" type="box" size="0.011 0.0015 0.02" pos="0 0.0015 0.07" rgba="0.1 0.1 0.1 1"/>
                    <!-- touch grid: i = 3 * row + column, row 0 at the jaw base, column 0 at -x -->
                    <site name="touch_left_0" class="touch" pos="-0.007583 0 0.05642" size="0.003917 0.004 0.00692"/>
                    <site name="touch_left_1" class="touch" pos="0 0 0.05642" size="0.003667 0.004 0.00692"/>
                    <site name="touch_left_2" class="touch" pos="0.007583 0 0.05642" size="0.003917 0.004 0.00692"/>
                    <site name="touch_left_3" class="touch" pos="-0.007583 0 0.07" size="0.003917 0.004 0.006667"/>
                    <site name="touch_left_4" class="touch" pos="0 0 0.07" size="0.003667 0.004 0.006667"/>
                    <site name="touch_left_5" class="touch" pos="0.007583 0 0.07" size="0.003917 0.004 0.006667"/>
                    <site name="touch_left_6" class="touch" pos="-0.007583 0 0.08358" size="0.003917 0.004 0.00692"/>
                    <site name="touch_left_7" class="touch" pos="0 0 0.08358" size="0.003667 0.004 0.00692"/>
                    <site name="touch_left_8" class="touch" pos="0.007583 0 0.08358" size="0.003917 0.004 0.00692"/>
                  </body>
                  <body name="hand_jaw_right_link" pos="0 -0.002 0.07" gravcomp="1">
                    <inertial pos="0 -0.008 0.045" mass="0.12" diaginertia="3e-5 3e-5 1e-5"/>
                    <joint name="hand_jaw_right" type="slide" axis="0 -1 0" range="0 0.042" armature="0.01" damping="2"
                           solreflimit="0.004 1" solimplimit="0.95 0.99 0.001"/>
                    <geom class="collision" type="box" size="0.012 0.004 0.045" pos="0 -0.007 0.045"/>
                    <geom class="visual" type="box" size="0.012 0.004 0.045" pos="0 -0.007 0.045" rgba="0.6 0.6 0.6 1"/>
                    <geom name="pad_right" class="pad" size="0.011 0.0015 0.02" pos="0 -0.0015 0.07"/>
                    <geom class="visual" type="box" size="0.011 0.0015 0.02" pos="0 -0.0015 0.07" rgba="0.1 0.1 0.1 1"/>
                    <!-- touch grid: i = 3 * row + column, row 0 at the jaw base, column 0 at -x -->
                    <site name="touch_right_0" class="touch" pos="-0.007583 0 0.05642" size="0.003917 0.004 0.00692"/>
                    <site name="touch_right_1" class="touch" pos="0 0 0.05642" size="0.003667 0.004 0.00692"/>
                    <site name="touch_right_2" class="touch" pos="0.007583 0 0.05642" size="0.003917 0.004 0.00692"/>
                    <site name="touch_right_3" class="touch" pos="-0.007583 0 0.07" size="0.003917 0.004 0.006667"/>
                    <site name="touch_right_4" class="touch" pos="0 0 0.07" size="0.003667 0.004 0.006667"/>
                    <site name="touch_right_5" class="touch" pos="0.007583 0 0.07" size="0.003917 0.004 0.006667"/>
                    <site name="touch_right_6" class="touch" pos="-0.007583 0 0.08358" size="0.003917 0.004 0.00692"/>
                    <site name="touch_right_7" class="touch" pos="0 0 0.08358" size="0.003667 0.004 0.00692"/>
                    <site name="touch_right_8" class="touch" pos="0.007583 0 0.08358" size="0.003917 0.004 0.00692"/>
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
    <!-- the right jaw mirrors the left one (one motor, two jaws) -->
    <joint name="hand_jaw_coupling" joint1="hand_jaw_right" joint2="hand_jaw_left" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="arm_act1" class="arm_servo" joint="arm_joint1" kp="1500" kv="80" inheritrange="1"/>
    <position name="arm_act2" class="arm_servo" joint="arm_joint2" kp="1500" kv="80" inheritrange="1"/>
    <position name="arm_act3" class="arm_servo" joint="arm_joint3" kp="1000" kv="40" inheritrange="1"/>
    <position name="arm_act4" class="arm_servo" joint="arm_joint4" kp="300" kv="10" inheritrange="1" forcerange="-30 30"/>
    <position name="arm_act5" class="arm_servo" joint="arm_joint5" kp="300" kv="10" inheritrange="1" forcerange="-30 30"/>
    <position name="arm_act6" class="arm_servo" joint="arm_joint6" kp="150" kv="5" inheritrange="1" forcerange="-20 20"/>
    <!-- Jaw servo: q = per-jaw opening (0 closed stop .. 0.042 fully open, 88 mm between pads).
         The closed target -0.1 lies past the stop, so the grip force saturates at forcerange:
         200 N actuator force = 2 x 100 N pad force, the PG70's rated gripping force (sum of jaws).
         The jaw limits are stiff (solreflimit/solimplimit): with MuJoCo's default soft limits the
         saturated servo pushed light jaws closing on nothing 16 mm through the closed stop. -->
    <position name="hand_act_jaws" joint="hand_jaw_left" kp="4000" kv="1000" ctrlrange="-0.1 0.042"
              forcerange="-200 200"/>
  </actuator>

  <sensor>
    <touch name="touch_left_0" site="touch_left_0"/>
    <touch name="touch_left_1" site="touch_left_1"/>
    <touch name="touch_left_2" site="touch_left_2"/>
    <touch name="touch_left_3" site="touch_left_3"/>
    <touch name="touch_left_4" site="touch_left_4"/>
    <touch name="touch_left_5" site="touch_left_5"/>
    <touch name="touch_left_6" site="touch_left_6"/>
    <touch name="touch_left_7" site="touch_left_7"/>
    <touch name="touch_left_8" site="touch_left_8"/>
    <touch name="touch_right_0" site="touch_right_0"/>
    <touch name="touch_right_1" site="touch_right_1"/>
    <touch name="touch_right_2" site="touch_right_2"/>
    <touch name="touch_right_3" site="touch_right_3"/>
    <touch name="touch_right_4" site="touch_right_4"/>
    <touch name="touch_right_5" site="touch_right_5"/>
    <touch name="touch_right_6" site="touch_right_6"/>
    <touch name="touch_right_7" site="touch_right_7"/>
    <touch name="touch_right_8" site="touch_right_8"/>
  </sensor>

  <keyframe>
    <!-- TCP at (0, 0, 0.30), pointing down, x along world +x, jaws open (88 mm) -->
    <key name="home" qpos="0 0.0881 1.9442 0 1.1094 1.5707963 0.042 0.042" ctrl="0 0.0881 1.9442 0 1.1094 1.5707963 0.042"/>
  </keyframe>
</mujoco>
