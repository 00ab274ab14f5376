"""The robot layer (mp_gym.robot): Robot, Arm, Hand, Sensors over a MuJoCo model and a RobotSpec.

Exercised on the Tombatossals model and on a minimal parallel-jaw model built here.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from mp_gym.embodiments.tombatossals import SPEC
from mp_gym.errors import MpGymError, ParameterError, UnknownNameError
from mp_gym.paths import asset_path
from mp_gym.robot.robot import (
    CapabilityError,
    Robot,
    SensorNoise,
    orientation_error,
    step_physics,
)
from mp_gym.robot.spec import CONTROL_PERIOD, FingerSpec, RobotSpec

DOWN = np.diag([-1.0, 1.0, -1.0])
QUIET = SensorNoise(0.0, 0.0, 0.0, 0.0)


def build(spec=SPEC, objects=(), **kwargs):
    s = mujoco.MjSpec.from_file(str(asset_path(SPEC.scene_xml)))
    for name, kind, size, mass, pos in objects:
        body = s.worldbody.add_body(name=name, pos=pos)
        body.add_freejoint()
        body.add_geom(type=kind, size=size, mass=mass, condim=3, friction=[0.5, 0.005, 0.0001])
    m = s.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return m, d, Robot(m, d, spec, **kwargs)


def run(robot, ticks):
    for _ in range(ticks):
        robot.step()


# -- Robot -------------------------------------------------------------------------------------


def test_robot_exposes_spec_and_capabilities():
    m, d, robot = build()
    assert robot.spec is SPEC and robot.model is m and robot.data is d
    assert {"wrist_ft", "tactile", "depth_camera"} <= robot.capabilities
    assert robot.control_period == pytest.approx(CONTROL_PERIOD)
    assert robot.physics_steps_per_tick == round(CONTROL_PERIOD / 0.002)


def test_control_period_is_a_whole_number_of_physics_steps():
    _, _, robot = build(control_period=0.0111)
    assert robot.physics_steps_per_tick == 6
    assert robot.control_period == pytest.approx(0.012)
    with pytest.raises(ParameterError):
        build(control_period=0.0)


def test_step_advances_one_control_period_or_n_steps():
    _, d, robot = build()
    robot.step()
    assert d.time == pytest.approx(CONTROL_PERIOD)
    robot.step(3)
    assert d.time == pytest.approx(CONTROL_PERIOD + 0.006)


def test_a_tick_computes_the_sensors_in_its_last_physics_step_only_and_changes_nothing():
    # a box dropped into the closing hand: contacts on the pads, the wrist F/T loaded
    m, d, robot = build(objects=[("box", mujoco.mjtGeom.mjGEOM_BOX, [0.02] * 3, 0.2, [0, 0, 0])])
    box = m.body("box").jntadr[0]
    d.qpos[m.jnt_qposadr[box] : m.jnt_qposadr[box] + 3] = robot.arm.tcp_pose()[0]
    mujoco.mj_forward(m, d)
    robot.hand.close()
    reference = mujoco.MjData(m)
    mujoco.mj_copyData(reference, m, d)
    touched = False
    n = robot.physics_steps_per_tick
    for _ in range(25):
        robot.arm.tick(n * m.opt.timestep)  # what Robot.step does before stepping
        robot.hand.tick(n * m.opt.timestep)
        reference.ctrl[:] = d.ctrl
        step_physics(m, d, n)
        mujoco.mj_step(m, reference, n)
        for field in ("qpos", "qvel", "act", "sensordata", "efc_force", "cfrc_ext"):
            assert np.array_equal(getattr(d, field), getattr(reference, field)), field
        touched = touched or bool(np.any(d.sensordata[: len(d.sensordata) - 6] > 0))
    assert touched and d.ncon > 0  # the sensors had something to read
    assert m.opt.disableflags == 0  # the flag is back
    # a model whose sensors are off keeps them off, and its readings stay as they were
    m.opt.disableflags = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    before = d.sensordata.copy()
    step_physics(m, d, 20)
    assert m.opt.disableflags == int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    assert np.array_equal(d.sensordata, before)


def test_reset_restores_controller_state_without_touching_physics():
    _, d, robot = build()
    robot.arm.set_twist(np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0]))
    robot.hand.close()
    run(robot, 20)
    qpos, qvel, t = d.qpos.copy(), d.qvel.copy(), d.time
    robot.reset()
    assert np.array_equal(d.qpos, qpos) and np.array_equal(d.qvel, qvel) and d.time == t
    assert not robot.arm.moving and not robot.hand.closing
    np.testing.assert_allclose(robot.arm.joint_targets(), robot.arm.joint_positions())


def test_unknown_names_in_a_spec_list_the_valid_ones():
    bad = dataclasses.replace(SPEC, tcp_site="tool")
    with pytest.raises(UnknownNameError, match="tcp"):
        build(bad)
    with pytest.raises(MpGymError):
        build(dataclasses.replace(SPEC, arm_actuators=SPEC.arm_actuators[:6]))


# -- Arm ---------------------------------------------------------------------------------------


def test_hand_frame_twist_follows_the_approach_axis():
    _, _, robot = build()
    p0, _ = robot.arm.tcp_pose()
    robot.arm.set_twist(np.array([0.0, 0.0, 0.05, 0.0, 0.0, 0.0]), frame="hand")
    run(robot, 60)
    p1, r1 = robot.arm.tcp_pose()
    step = p1 - p0
    assert step[2] < -0.015  # pointing down: +z of the hand is down
    assert np.linalg.norm(step[:2]) < 0.003
    assert r1[:, 2] @ np.array([0.0, 0.0, -1.0]) > 0.999


def test_twist_speed_is_bounded():
    _, _, robot = build()
    robot.arm.set_twist(np.array([0.0, 5.0, 0.0, 0.0, 0.0, 0.0]))
    p0, _ = robot.arm.tcp_pose()
    ticks = robot.ticks(0.2)
    run(robot, ticks)
    p1, _ = robot.arm.tcp_pose()
    elapsed = ticks * robot.control_period
    assert np.linalg.norm(p1 - p0) / elapsed <= robot.arm.max_linear_speed * 1.05


def test_twist_arguments_are_validated():
    _, _, robot = build()
    with pytest.raises(ParameterError, match="world"):
        robot.arm.set_twist(np.zeros(6), frame="tool")
    with pytest.raises(ParameterError):
        robot.arm.set_twist(np.zeros(5))
    with pytest.raises(ParameterError):
        robot.arm.set_twist(np.array([np.nan, 0, 0, 0, 0, 0]))


def test_targets_stay_inside_joint_ranges_and_near_the_joints():
    _, _, robot = build()
    robot.arm.set_twist(np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0]))  # out of reach: stretches
    for _ in range(400):
        robot.step()
        t, q = robot.arm.joint_targets(), robot.arm.joint_positions()
        lo, hi = robot.arm.joint_range.T
        assert np.all(t >= lo) and np.all(t <= hi)
        assert np.max(np.abs(t - q)) <= 0.05 + 1e-9
    assert robot.arm.joint_limit_margin() >= 0.0


def test_move_joints_arrives_and_clips_to_the_range():
    _, _, robot = build()
    q = robot.arm.joint_positions()
    goal = q + np.array([0.2, -0.1, 0.1, 0.1, 0.0, -0.1, 0.3])
    robot.arm.move_joints(goal)
    assert robot.arm.moving
    run(robot, 150)
    assert not robot.arm.moving
    np.testing.assert_allclose(robot.arm.joint_positions(), goal, atol=0.01)
    robot.arm.move_joints(np.full(7, 100.0))
    run(robot, 1)
    assert np.all(robot.arm.joint_targets() <= robot.arm.joint_range[:, 1])
    with pytest.raises(ParameterError):
        robot.arm.move_joints(np.zeros(3))


def test_stop_holds_the_pose():
    _, _, robot = build()
    robot.arm.set_twist(np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0]))
    run(robot, 30)
    robot.arm.stop()
    run(robot, 30)
    p0, _ = robot.arm.tcp_pose()
    run(robot, 50)
    p1, _ = robot.arm.tcp_pose()
    assert np.linalg.norm(p1 - p0) < 5e-4


def test_inverse_kinematics_solves_and_does_not_move_the_robot():
    _, d, robot = build()
    qpos = d.qpos.copy()
    rot = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    q = robot.arm.inverse_kinematics([0.1, 0.1, 0.2], rot)
    assert q is not None
    assert np.array_equal(d.qpos, qpos)
    robot.arm.move_joints(q)
    run(robot, 200)
    p, r = robot.arm.tcp_pose()
    np.testing.assert_allclose(p, [0.1, 0.1, 0.2], atol=0.004)
    assert np.linalg.norm(orientation_error(r, rot)) < 0.02


# -- Hand --------------------------------------------------------------------------------------


def test_unknown_preshape_lists_the_valid_names():
    _, _, robot = build()
    with pytest.raises(ParameterError, match="cylindrical"):
        robot.hand.preshape("fist")


def test_preshape_aliases_and_spherical_spread():
    _, d, robot = build()
    robot.hand.preshape("power")  # alias of cylindrical
    robot.hand.preshape("spherical")
    run(robot, 80)
    assert robot.hand.is_settled()
    spread = d.qpos[robot.model.joint("hand_f1_spread").qposadr[0]]
    assert spread == pytest.approx(np.radians(60), abs=0.02)
    assert d.qpos[robot.model.joint("hand_f2_spread").qposadr[0]] == pytest.approx(spread, abs=0.01)


@pytest.mark.parametrize("size", [0.03, 0.06, 0.09])
def test_preshape_size_sets_the_aperture(size):
    _, _, robot = build()
    robot.hand.preshape("cylindrical", size=size)
    run(robot, 80)
    assert robot.hand.is_settled()
    assert robot.hand.aperture() == pytest.approx(size, abs=0.003)
    lo, hi = robot.hand.aperture_range("cylindrical")
    assert lo < 0.03 and hi > 0.09


def test_closing_on_nothing_reaches_the_limit_without_contact_and_opens_again():
    _, _, robot = build()
    robot.hand.close()
    assert not robot.hand.is_settled()
    for _ in range(400):
        robot.step()
        if robot.hand.is_settled():
            break
    assert robot.hand.is_settled()
    assert not any(robot.hand.in_contact().values())
    angles = robot.hand.finger_angles()
    assert set(angles) == {"f1", "f2", "thumb"}
    for q in angles.values():
        assert q[0] > 2.3 and q[1] == pytest.approx(q[0] / 3, abs=0.02)  # distal coupled 1:3
    assert np.linalg.norm(robot.sensors.wrench()[:3]) < 2.0  # no fake wrench from self-contact
    robot.hand.open()
    run(robot, 200)
    assert robot.hand.is_settled()
    assert robot.hand.aperture() > 0.09


def test_grip_force_adaptation_squeezes_harder():
    objects = [("can", mujoco.mjtGeom.mjGEOM_CYLINDER, [0.033, 0.06, 0.0], 0.3, [0.0, 0.0, 0.06])]
    _, _, robot = build(objects=objects)
    for _ in range(200):  # straight down onto the can
        p, _ = robot.arm.tcp_pose()
        robot.arm.set_twist(np.concatenate([3.0 * (np.array([0.0, 0.0, 0.07]) - p), np.zeros(3)]))
        robot.step()
    robot.arm.stop()
    robot.hand.close(force=4.0)
    for _ in range(300):
        robot.step()
        if robot.hand.is_settled():
            break
    assert all(robot.hand.in_contact().values())
    soft = robot.hand.finger_forces()
    robot.hand.close(force=12.0)
    run(robot, 30)
    hard = robot.hand.finger_forces()
    for f in soft:
        assert hard[f] > 1.5 * soft[f]
    with pytest.raises(ParameterError):
        robot.hand.close(force=-1.0)


# -- Sensors -----------------------------------------------------------------------------------


def test_sensor_noise_is_validated_and_applied():
    with pytest.raises(ParameterError):
        SensorNoise(force_std=-1.0)
    _, _, quiet = build(noise=QUIET)
    assert np.array_equal(quiet.sensors.wrench(), quiet.sensors.wrench())
    _, d, noisy = build(noise=SensorNoise(force_std=0.5), rng=np.random.default_rng(3))
    # one reading per instant: read again at the same time, the same noise
    assert np.array_equal(noisy.sensors.wrench(), noisy.sensors.wrench())
    samples = []
    for _ in range(400):  # 400 control instants (the clock alone moves: the wrench is constant)
        d.time += noisy.control_period
        samples.append(noisy.sensors.wrench()[:3])
    assert np.std(samples, axis=0) == pytest.approx([0.5, 0.5, 0.5], rel=0.2)


def test_wrench_reports_an_external_force_about_the_tcp():
    m, d, robot = build(noise=QUIET)
    run(robot, 30)
    w0 = robot.sensors.wrench("world")
    hand = m.body("hand").id
    force, torque = np.array([1.0, -2.0, 3.0]), np.array([0.1, 0.2, -0.3])
    d.xfrc_applied[hand] = np.concatenate([force, torque])
    run(robot, 100)
    w = robot.sensors.wrench("world") - w0
    tcp, rot = robot.arm.tcp_pose()
    np.testing.assert_allclose(w[:3], force, atol=0.15)
    np.testing.assert_allclose(w[3:], torque + np.cross(d.xipos[hand] - tcp, force), atol=0.02)
    wh = robot.sensors.wrench("hand") - np.concatenate([rot.T @ w0[:3], rot.T @ w0[3:]])
    np.testing.assert_allclose(wh[:3], rot.T @ force, atol=0.15)
    with pytest.raises(ParameterError):
        robot.sensors.wrench("tool")


def test_missing_hardware():
    bare = dataclasses.replace(SPEC, force_sensor=None, torque_sensor=None, depth_camera=None)
    _, _, robot = build(bare)
    assert np.array_equal(robot.sensors.wrench(), np.zeros(6))
    with pytest.raises(CapabilityError):
        robot.sensors.depth_image()
    with pytest.raises(CapabilityError):
        robot.sensors.point_cloud()


def test_tactile_without_contact_has_no_centroid():
    _, _, robot = build(noise=QUIET)
    tactile = robot.sensors.tactile()
    assert set(tactile) == {"f1", "f2", "thumb"}
    for total, centroid in tactile.values():
        assert total == 0.0 and np.all(np.isnan(centroid))
    raw = robot.sensors.tactile_raw()
    assert all(len(r) == 6 for r in raw.values())


# -- a parallel-jaw hand (the Melfa kind), on a minimal model ----------------------------------

JAW_XML = """
<mujoco>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="50"/>
  <worldbody>
    <geom name="table" type="box" size="0.3 0.3 0.02" pos="0 0 -0.02"/>
    <body name="base" pos="0 0 0.3">
      <joint name="lift" type="slide" axis="0 0 1" range="-0.2 0.2" armature="1"/>
      <geom type="box" size="0.05 0.02 0.02" mass="1"/>
      <site name="tcp" pos="0 0 -0.1" quat="0 1 0 0"/>
      <site name="wrist"/>
      <body name="left" pos="0 0.04 -0.08">
        <joint name="jaw_left" type="slide" axis="0 -1 0" range="0 0.035" armature="0.1"/>
        <geom type="box" size="0.01 0.004 0.03" condim="4" friction="1 0.005 0.0001" mass="0.05"/>
        <site name="touch_left_0" type="box" size="0.012 0.008 0.032" pos="0 -0.002 0"/>
      </body>
      <body name="right" pos="0 -0.04 -0.08">
        <joint name="jaw_right" type="slide" axis="0 1 0" range="0 0.035" armature="0.1"/>
        <geom type="box" size="0.01 0.004 0.03" condim="4" friction="1 0.005 0.0001" mass="0.05"/>
        <site name="touch_right_0" type="box" size="0.012 0.008 0.032" pos="0 0.002 0"/>
      </body>
    </body>
    <body name="block" pos="0 0 0.21">
      <freejoint/>
      <geom type="box" size="0.02 0.02 0.02" mass="0.1" condim="3" friction="0.5 0.005 0.0001"/>
    </body>
  </worldbody>
  <equality><joint joint1="jaw_right" joint2="jaw_left" solref="0.005 1"/></equality>
  <actuator>
    <position name="arm_act1" joint="lift" kp="2000" dampratio="1"/>
    <position name="gripper" joint="jaw_left" kp="1000" dampratio="1" ctrlrange="0 0.04"
              forcerange="-20 20"/>
  </actuator>
  <sensor>
    <touch name="touch_left_0" site="touch_left_0"/>
    <touch name="touch_right_0" site="touch_right_0"/>
  </sensor>
</mujoco>
"""

JAW_SPEC = RobotSpec(
    name="jaw",
    scene_xml="",
    arm_joints=("lift",),
    arm_actuators=("arm_act1",),
    tcp_site="tcp",
    wrist_site="wrist",
    force_sensor=None,
    torque_sensor=None,
    fingers=(
        FingerSpec("left", "gripper", ("jaw_left",), ("touch_left_0",)),
        FingerSpec("right", "gripper", ("jaw_right",), ("touch_right_0",)),
    ),
    hand_kind="parallel_jaw",
    preshapes={"open": {"gripper": 0.0}},
)


def test_parallel_jaw_grip_saturates_at_the_force_range():
    m = mujoco.MjModel.from_xml_string(JAW_XML)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    robot = Robot(m, d, JAW_SPEC, noise=QUIET)
    open_width = robot.hand.aperture()
    robot.hand.close()
    for _ in range(200):
        robot.step()
        if robot.hand.is_settled():
            break
    assert robot.hand.is_settled()
    assert all(robot.hand.in_contact().values())
    assert abs(d.actuator_force[m.actuator("gripper").id]) == pytest.approx(20.0, rel=0.01)
    assert robot.hand.aperture() < open_width
    robot.hand.open()
    run(robot, 100)
    assert robot.hand.aperture() == pytest.approx(open_width, abs=1e-3)
