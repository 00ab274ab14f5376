"""The Tombatossals model: it loads and idles cleanly, and its physics and sensors behave as the
real robot's do (touch, wrist F/T, Cartesian reach, friction grasps, depth camera)."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from mp_gym.embodiments.tombatossals import SPEC
from mp_gym.paths import asset_path
from mp_gym.robot.robot import Robot, orientation_error

SCENE = asset_path(SPEC.scene_xml)
DOWN = np.diag([-1.0, 1.0, -1.0])  # tcp pointing down, its x axis towards the robot
G = mujoco.mjtGeom

# name: (geom type, size, mass kg, half height m, preshape)
OBJECTS = {
    "can": (G.mjGEOM_CYLINDER, [0.033, 0.06, 0.0], 0.35, 0.06, "cylindrical"),
    "box": (G.mjGEOM_BOX, [0.025, 0.03, 0.04], 0.2, 0.04, "parallel"),
    "ball": (G.mjGEOM_SPHERE, [0.035, 0.0, 0.0], 0.15, 0.035, "spherical"),
}


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def build(objects=()):
    """Scene + free objects ``(name, type, size, mass, pos)``, at ``home``, with its Robot."""
    spec = mujoco.MjSpec.from_file(str(SCENE))
    for name, kind, size, mass, pos in objects:
        body = spec.worldbody.add_body(name=name, pos=pos)
        body.add_freejoint()
        body.add_geom(type=kind, size=size, mass=mass, condim=3, friction=[0.5, 0.005, 0.0001])
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return m, d, Robot(m, d, SPEC)


def move_to(robot, pos, rot, *, tol=0.002, max_ticks=800, gain=4.0):
    """P-control of the tcp pose through ``set_twist``; returns (position, rotation) errors."""
    pos = np.asarray(pos, dtype=float)
    for _ in range(max_ticks):
        p, r = robot.arm.tcp_pose()
        e, w = pos - p, orientation_error(r, rot)
        if np.linalg.norm(e) < tol and np.linalg.norm(w) < 0.005:
            break
        robot.arm.set_twist(np.concatenate([gain * e, gain * w]))
        robot.step()
    robot.arm.stop()
    for _ in range(20):
        robot.step()
    p, r = robot.arm.tcp_pose()
    return float(np.linalg.norm(pos - p)), float(np.linalg.norm(orientation_error(r, rot)))


def settle_hand(robot, ticks=300):
    for i in range(ticks):
        robot.step()
        if robot.hand.is_settled():
            return i
    return ticks


# -- the model ---------------------------------------------------------------------------------


def test_scene_loads_and_idles_without_warnings():
    m = mujoco.MjModel.from_xml_path(str(SCENE))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    assert (m.nq, m.nv, m.nu) == (15, 15, 11)  # 7 arm + 2 spread + 6 flexion; 7 + 4 servos
    assert m.nsensor == 2 + 3 * 6 + 4  # F/T, 6 touch per fingertip, 4 on the palm
    q0 = d.qpos.copy()
    mujoco.mj_step(m, d, int(2.0 / m.opt.timestep))
    assert all(w.number == 0 for w in d.warning)
    assert np.max(np.abs(d.qpos - q0)) < 1e-3  # servos + gravcomp hold the home pose


def test_option_line_is_the_convention():
    m = mujoco.MjModel.from_xml_path(str(SCENE))
    o = m.opt
    assert o.timestep == 0.002 and o.impratio == 50 and o.noslip_iterations == 0
    assert int(o.integrator) == int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    assert int(o.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)


def test_names_of_the_contract_exist():
    m = mujoco.MjModel.from_xml_path(str(SCENE))
    for i in range(1, 8):
        m.joint(f"arm_joint{i}")
        m.actuator(f"arm_act{i}")
    for name in ("hand_act_f1", "hand_act_f2", "hand_act_thumb", "hand_act_spread"):
        m.actuator(name)
    for f in ("f1", "f2", "thumb"):
        for i in range(6):
            m.sensor(f"touch_{f}_{i}")
            m.site(f"touch_{f}_{i}")
    m.site("tcp")
    m.site("wrist")
    m.sensor("wrist_force")
    m.sensor("wrist_torque")
    m.camera("head_depth")
    assert m.geom("table").size[2] + m.geom("table").pos[2] == pytest.approx(0.0)  # top face z = 0
    arm_bodies = [m.body(f"arm_link{i}").id for i in range(1, 8)] + [m.body("hand").id]
    assert all(m.body_gravcomp[b] == 1 for b in arm_bodies)
    assert all(m.jnt_actgravcomp[m.joint(f"arm_joint{i}").id] for i in range(1, 8))


def test_home_puts_the_tcp_above_the_table_centre_pointing_down():
    _, _, robot = build()
    p, r = robot.arm.tcp_pose()
    np.testing.assert_allclose(p, [0.0, 0.0, 0.30], atol=0.005)
    assert r[:, 2] @ np.array([0.0, 0.0, -1.0]) > 0.999
    assert robot.hand.aperture() > 0.09  # open


def test_noisy_controls_raise_no_warnings():
    m, d, _ = build()
    rng = np.random.default_rng(0)
    lo, hi = m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]
    home = d.ctrl.copy()
    for _ in range(100):
        d.ctrl[:] = np.clip(home + rng.normal(0.0, 0.05, m.nu), lo, hi)
        mujoco.mj_step(m, d, 5)
    assert all(w.number == 0 for w in d.warning)


# -- sensors -----------------------------------------------------------------------------------


def test_pressing_a_fingertip_on_the_table_raises_its_touch_reading():
    _, _, robot = build()
    move_to(robot, [0.0, 0.0, 0.08], DOWN)
    assert not any(robot.hand.in_contact().values())
    before = robot.hand.finger_forces()
    robot.arm.set_twist(np.array([0.0, 0.0, -0.02, 0.0, 0.0, 0.0]))
    for _ in range(robot.ticks(4.0)):
        robot.step()
        if any(robot.hand.in_contact().values()):
            break
    for _ in range(robot.ticks(0.1)):  # press on 2 mm, then hold
        robot.step()
    robot.arm.stop()
    for _ in range(robot.ticks(0.2)):
        robot.step()
    after = robot.hand.finger_forces()
    pressed = [f for f in after if after[f] > 1.0]
    assert pressed, after
    for f in pressed:
        assert after[f] > before[f] + 1.0
        total, centroid = robot.sensors.tactile()[f]
        assert total > 1.0
        assert abs(centroid[2]) < 0.005  # the contact lies on the table top
    # the F/T feels the push from below: negative along the approach axis
    assert robot.sensors.wrench()[2] < -1.0


def test_wrist_force_changes_by_the_held_weight():
    name = "can"
    kind, size, mass, hz, preshape = OBJECTS[name]
    _, _, robot = build([(name, kind, size, mass, [0.05, 0.0, hz])])
    grasp_z = 2 * hz - 0.05
    robot.hand.preshape(preshape)
    move_to(robot, [0.05, 0.0, grasp_z + 0.2], DOWN)
    ref = np.mean([robot.sensors.wrench() for _ in range(10)], axis=0)
    move_to(robot, [0.05, 0.0, grasp_z], DOWN, gain=3.0)
    robot.hand.close()
    settle_hand(robot)
    move_to(robot, [0.05, 0.0, grasp_z + 0.2], DOWN, gain=3.0)
    for _ in range(50):
        robot.step()
    held = np.mean([robot.sensors.wrench() for _ in range(10)], axis=0)
    df = held[:3] - ref[:3]
    assert df[2] == pytest.approx(mass * 9.81, rel=0.1)  # +z: the tcp z axis points down
    assert np.linalg.norm(df[:2]) < 0.1 * mass * 9.81


def test_depth_point_cloud_lies_on_the_object_surfaces():
    objs = [
        ("ball", G.mjGEOM_SPHERE, [0.035, 0, 0], 0.1, [0.1, 0.12, 0.035]),
        ("box", G.mjGEOM_BOX, [0.025, 0.03, 0.04], 0.2, [-0.1, -0.1, 0.04]),
    ]
    m, d, robot = build(objs)
    for _ in range(20):
        robot.step()
    img = robot.sensors.depth_image()
    w, h = m.cam_resolution[m.camera("head_depth").id]
    assert img.shape == (h, w)
    assert np.all(img >= 0.0) and np.any(img > 0.0)
    pc = robot.sensors.point_cloud()
    assert pc.shape[1] == 3 and len(pc) == np.count_nonzero(img)

    c = d.xpos[m.body("ball").id]
    near = (np.linalg.norm(pc - c, axis=1) < 0.06) & (pc[:, 2] > 0.004)
    assert near.sum() > 20
    assert np.max(np.abs(np.linalg.norm(pc[near] - c, axis=1) - 0.035)) < 0.01

    c = d.xpos[m.body("box").id]
    q = np.abs(pc - c) - np.array([0.025, 0.03, 0.04])
    near = np.all(q < 0.02, axis=1) & (pc[:, 2] > 0.004)
    assert near.sum() > 20
    qq = q[near]
    dist = np.where(
        np.all(qq < 0, axis=1), qq.max(axis=1), np.linalg.norm(np.maximum(qq, 0), axis=1)
    )
    assert np.max(np.abs(dist)) < 0.01

    table = pc[(np.abs(pc[:, 0]) < 0.5) & (np.abs(pc[:, 1]) < 0.4) & (pc[:, 2] < 0.01)]
    assert len(table) > 1000 and np.max(np.abs(table[:, 2])) < 0.01


# -- arm -----------------------------------------------------------------------------------------


def test_cartesian_control_reaches_the_workspace_and_holds_orientation():
    _, _, robot = build()
    corners = list(itertools.product([-0.25, 0.25], [-0.2, 0.2], [0.05, 0.35]))
    targets = [*corners, (0.0, 0.0, 0.15), (0.15, -0.1, 0.25)]
    yaws = [0.0, np.pi / 2, -np.pi / 2, 0.8, -0.8]
    errors = []
    for k, target in enumerate(targets):
        rot = rot_z(yaws[k % len(yaws)]) @ DOWN
        assert robot.arm.reachable(target, rot)
        errors.append(move_to(robot, target, rot))
    errors = np.array(errors)
    assert len(errors) >= 8
    assert errors[:, 0].max() < 0.005, errors
    assert errors[:, 1].max() < 0.02, errors  # rad


def test_unreachable_targets_are_refused():
    _, _, robot = build()
    assert robot.arm.reachable([0.0, 0.0, 0.3], DOWN)
    assert not robot.arm.reachable([1.2, 0.0, 0.3], DOWN)
    assert not robot.arm.reachable([0.0, 0.0, -0.9], DOWN)


# -- grasps ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(OBJECTS))
def test_closed_hand_lifts_object_by_friction(name):
    kind, size, mass, hz, preshape = OBJECTS[name]
    x, y = 0.05, 0.0
    m, d, robot = build([(name, kind, size, mass, [x, y, hz])])
    body = m.body(name).id
    grasp_z = max(2 * hz - 0.05, 0.045)  # fingertips a few cm above the table
    robot.hand.preshape(preshape)
    move_to(robot, [x, y, 2 * hz + 0.12], DOWN)
    move_to(robot, [x, y, grasp_z], DOWN, gain=3.0)
    z0 = d.xpos[body][2]
    robot.hand.close()
    assert settle_hand(robot) < 300
    # every finger's pad presses on it (on the ball the thumb's pad reads 0.37 N, below the
    # hand's 0.5 N contact flag, while f1 and f2 read 8.8 N: the thumb's phalanx bears the rest)
    assert min(robot.hand.finger_forces().values()) > 0.2
    move_to(robot, [x, y, grasp_z + 0.2], DOWN, gain=3.0)
    for _ in range(100):  # hold for a second
        robot.step()
    assert d.xpos[body][2] - z0 == pytest.approx(0.2, abs=0.01)
    tcp, _ = robot.arm.tcp_pose()
    assert np.linalg.norm(d.xpos[body][:2] - tcp[:2]) < 0.01
    assert m.neq == 4 and m.nmocap == 0  # only the hand's couplings: no weld holds it
