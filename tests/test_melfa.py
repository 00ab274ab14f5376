"""The Melfa model: loads, idles without warnings, senses touch, reaches the workspace pointing
down, and holds objects in a top grasp by friction alone."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from mp_gym.embodiments.melfa import SPEC
from mp_gym.paths import asset_path
from mp_gym.robot.robot import Robot, orientation_error
from mp_gym.world import ObjectPlacement, PrimitiveObject, build_world

SCENE = asset_path("melfa/scene.xml")
TOUCH = [f"touch_{side}_{i}" for side in ("left", "right") for i in range(9)]


def down(yaw: float = 0.0) -> np.ndarray:
    """Rotation of a tcp pointing down (-z) with its x axis turned ``yaw`` from world +x."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([1.0, -1.0, -1.0])


def warnings(data: mujoco.MjData) -> dict[str, int]:
    return {
        mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number
    }


def touch(model: mujoco.MjModel, data: mujoco.MjData, side: str) -> float:
    return float(sum(data.sensor(f"touch_{side}_{i}").data[0] for i in range(9)))


def home(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return data


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(SCENE))


def test_scene_idles_two_seconds_without_warnings(model: mujoco.MjModel) -> None:
    data = home(model)
    tcp0 = data.site("tcp").xpos.copy()
    mujoco.mj_step(model, data, 1000)
    assert warnings(data) == {}
    assert np.linalg.norm(data.site("tcp").xpos - tcp0) < 1e-3
    assert np.all(np.isfinite(data.qpos))


def test_counts_names_and_options(model: mujoco.MjModel) -> None:
    assert (model.nq, model.nv, model.nu) == (8, 8, 7)  # 6 arm hinges + 2 coupled jaw slides
    assert model.nsensor == 18
    assert [model.sensor(i).name for i in range(model.nsensor)] == TOUCH
    assert all(model.sensor(i).type[0] == mujoco.mjtSensor.mjSENS_TOUCH for i in range(18))
    for i in range(1, 7):
        assert model.joint(f"arm_joint{i}").jntid[0] >= 0
        assert model.actuator(f"arm_act{i}").trnid[0] == model.joint(f"arm_joint{i}").id
    assert model.actuator("hand_act_jaws").trnid[0] == model.joint("hand_jaw_left").id
    assert model.nmocap == 0
    # the only equality couples the jaws; nothing welds an object to the hand
    assert model.neq == 1 and int(model.eq_type[0]) == int(mujoco.mjtEq.mjEQ_JOINT)
    opt = model.opt
    assert opt.timestep == pytest.approx(0.002)
    assert int(opt.integrator) == int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    assert int(opt.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)
    assert opt.impratio == pytest.approx(50.0)
    assert opt.noslip_iterations == 0
    lo = model.actuator("hand_act_jaws").ctrlrange[0]
    assert lo < model.joint("hand_jaw_left").range[0]  # closed target past the closed stop
    assert model.actuator("hand_act_jaws").forcerange[1] == pytest.approx(200.0)


def test_home_is_above_the_table_centre_pointing_down_and_open(model: mujoco.MjModel) -> None:
    data = home(model)
    assert np.allclose(data.site("tcp").xpos, [0.0, 0.0, 0.30], atol=0.005)
    assert np.linalg.norm(orientation_error(data.site("tcp").xmat.reshape(3, 3), down())) < 0.01
    gap = np.linalg.norm(data.geom("pad_left").xpos - data.geom("pad_right").xpos) - 2 * 0.0015
    assert gap >= 0.080  # opens beyond the largest object (60 mm)


def test_spec_names_exist(model: mujoco.MjModel) -> None:
    robot = Robot(model, home(model), SPEC)
    assert robot.hand.kind == "parallel_jaw"
    assert not robot.sensors.has_wrench
    assert "slide" not in SPEC.capabilities and "wrist_ft" not in SPEC.capabilities
    assert robot.hand.aperture_range("open")[1] >= 0.080


def test_pressing_a_jaw_pad_raises_its_touch() -> None:
    # A fixed block stands inside the open jaws, 5 mm from the left pad (at x = +44 mm: the jaws
    # close along world x at home) and clear of the right one. The pads face each other, so a
    # pad face cannot be pressed onto the table top; a fixed block is the table's stand-in.
    # Closing presses the left pad onto it.
    block = PrimitiveObject("block", "box", (0.01, 0.03, 0.01), pos=(0.029, 0.0, 0.31), static=True)
    model, _ = build_world(SCENE, primitives=[block])
    data = home(model)
    assert touch(model, data, "left") == 0.0
    # jaw target 3 mm past the block face: kp = 4000 N/m presses with about 12 N (a saturated
    # 200 N close would push the compliant arm aside until the right pad touches the block too)
    data.ctrl[model.actuator("hand_act_jaws").id] = 0.034
    mujoco.mj_step(model, data, 300)
    assert touch(model, data, "left") > 5.0
    assert touch(model, data, "right") == 0.0
    # the block covers the pad's base half (rows 0-1; the tcp is at the pad's middle): the tip
    # row (sites 6-8) stays silent
    cells = [data.sensor(f"touch_left_{i}").data[0] for i in range(9)]
    assert sum(cells[6:]) == 0.0 and sum(cells[:3]) > 0.0
    assert warnings(data) == {}


def _ik(model: mujoco.MjModel, data: mujoco.MjData, pos: np.ndarray, rot: np.ndarray) -> bool:
    """Damped least squares on mj_jacSite from the current joints, joint ranges respected."""
    site = model.site("tcp").id
    jnt = [model.joint(f"arm_joint{i}").id for i in range(1, 7)]
    qadr, dadr = model.jnt_qposadr[jnt], model.jnt_dofadr[jnt]
    lo, hi = model.jnt_range[jnt].T
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    for _ in range(300):
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        err = np.concatenate(
            [pos - data.site_xpos[site], orientation_error(data.site_xmat[site].reshape(3, 3), rot)]
        )
        if np.linalg.norm(err[:3]) < 1e-3 and np.linalg.norm(err[3:]) < 1e-2:
            return True
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        jac = np.vstack([jacp[:, dadr], jacr[:, dadr]])
        dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), err)
        data.qpos[qadr] = np.clip(data.qpos[qadr] + np.clip(dq, -0.2, 0.2), lo, hi)
    return False


def test_workspace_is_reachable_pointing_down_with_yaw_90(model: mujoco.MjModel) -> None:
    data = home(model)
    q_home = data.qpos.copy()
    rng = np.random.default_rng(0)
    jnt = [model.joint(f"arm_joint{i}").id for i in range(1, 7)]
    lo, hi = model.jnt_range[jnt].T
    missed = []
    grid = itertools.product(
        np.linspace(-0.25, 0.25, 5), np.linspace(-0.2, 0.2, 5), (0.0, 0.35), (-90, 0, 90)
    )
    for x, y, z, yaw in grid:
        target, rot = np.array([x, y, z]), down(np.radians(yaw))
        data.qpos[:] = q_home
        ok = _ik(model, data, target, rot)
        for _ in range(10 if not ok else 0):  # a few random starts where home's basin fails
            data.qpos[model.jnt_qposadr[jnt]] = rng.uniform(np.maximum(lo, -2), np.minimum(hi, 2))
            if ok := _ik(model, data, target, rot):
                break
        if not ok:
            missed.append((x, y, z, yaw))
    assert missed == []


def _move(robot: Robot, pos: np.ndarray, rot: np.ndarray, timeout: float = 3.0) -> None:
    """Straight-line tcp motion by a proportional twist through the robot's Cartesian control."""
    for _ in range(int(timeout / robot.control_period)):
        p, r = robot.arm.tcp_pose()
        e, w = pos - p, orientation_error(r, rot)
        if np.linalg.norm(e) < 1e-3 and np.linalg.norm(w) < 0.01:
            break
        robot.arm.set_twist(np.concatenate([4.0 * e, 4.0 * w]))
        robot.step()
    robot.arm.stop()


def _run(robot: Robot, seconds: float) -> None:
    for _ in range(int(seconds / robot.control_period)):
        robot.step()


@pytest.mark.parametrize("kind", ["can", "juice_box", "ball"])
def test_top_grasp_lifts_20cm_by_friction(kind: str) -> None:
    model, info = build_world(SCENE, [ObjectPlacement(kind, (0.05, 0.05))])
    data = home(model)
    robot = Robot(model, data, SPEC)
    robot.reset()
    obj = info.object(kind)
    centre = data.site_xpos[obj.site_id].copy()
    top = centre[2] + obj.extent_upper[2]
    grasp = np.array([centre[0], centre[1], max(centre[2], top - 0.06, 0.02)])
    rot = down()

    robot.hand.preshape("open")
    _move(robot, grasp + np.array([0.0, 0.0, 0.12]), rot)
    _move(robot, grasp, rot)
    robot.hand.close()
    for _ in range(200):
        robot.step()
        if robot.hand.is_settled():
            break
    assert all(robot.hand.in_contact().values())
    z0 = data.site_xpos[obj.site_id][2]
    _move(robot, grasp + np.array([0.0, 0.0, 0.20]), rot)
    _run(robot, 1.0)  # hold it up for a second

    lifted = data.site_xpos[obj.site_id][2] - z0
    slip = data.site_xpos[obj.site_id] - robot.arm.tcp_pose()[0] - (centre - grasp)
    assert lifted > 0.19
    assert np.linalg.norm(slip) < 0.01
    assert min(touch(model, data, "left"), touch(model, data, "right")) > 10.0
    assert warnings(data) == {}
