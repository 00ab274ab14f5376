"""Simulations diverge and hardware fails: real MuJoCo divergences (a huge velocity, a NaN
position or command, a negative gain, full contact and constraint buffers) end the primitive with
``hardware_failure`` naming the warning, observations and rewards stay finite, MuJoCo's silent
auto-reset is never taken for success, the next reset works; injected faults (mp_gym.faults)
surface as abstract events an ASM can handle, and leave nothing behind."""

import json
import pickle

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import mp_gym
from mp_gym import UnknownNameError, cli
from mp_gym.asm import ASM, Position, State, Transition
from mp_gym.envs.spaces import to_normalised
from mp_gym.execution import FSM, FsmState, FsmTransition, run_fsm
from mp_gym.faults import (
    LEVELS,
    DeadActuator,
    Divergence,
    FaultInjection,
    FaultInjector,
    LockedJoint,
    SensorDropout,
    SensorNoise,
    SlippingGrip,
    StuckSensor,
    WeakActuator,
)
from mp_gym.paths import asm_dir
from mp_gym.rollout import run_asm
from mp_gym.session import make_session
from mp_gym.translation import hardware_failure_condition, success_condition, translate
from mp_gym.vocabulary import Event, Movement

F32 = np.float32
WARNING_OF = {"qvel": "BADQVEL", "qpos": "BADQPOS", "ctrl": "BADCTRL", "gain": "BADQACC"}
MODEL_FIELDS = (
    "actuator_gainprm",
    "actuator_biasprm",
    "actuator_forcerange",
    "actuator_forcelimited",
    "actuator_group",
    "geom_friction",
    "dof_frictionloss",
)


@pytest.fixture(autouse=True)
def _no_mujoco_log_in_the_repository(tmp_path, monkeypatch):
    """MuJoCo appends its warnings to MUJOCO_LOG.TXT in the working directory."""
    monkeypatch.chdir(tmp_path)


def physics_state(owner) -> np.ndarray:
    """The full physics state of an env's (unwrapped) or a session's model and data."""
    model, data = owner.model, owner.data
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


def model_fields(model) -> dict:
    fields = {name: getattr(model, name).copy() for name in MODEL_FIELDS}
    fields["disableactuator"] = int(model.opt.disableactuator)
    return fields


def assert_same_model(a, b):
    for name, value in model_fields(a).items():
        np.testing.assert_array_equal(value, model_fields(b)[name], err_msg=name)


def approach(info) -> dict:
    target = np.array(info["approach"]["position"])
    return {"primitive": 0, "position": to_normalised(target), "movement": 0, "preshape": 2}


# -- real divergences, in an env ------------------------------------------------------------------


@pytest.mark.parametrize("kind", sorted(WARNING_OF))
@pytest.mark.parametrize("robot", ["Tombatossals", "Melfa"])
def test_a_divergence_ends_the_primitive_and_the_next_reset_works(robot, kind):
    env_id = f"GraspRobustness-{robot}-v0"
    env = gym.make(env_id)
    injector = FaultInjector([Divergence(kind=kind, start=0.2)])
    _, info = env.reset(seed=1)
    base = env.unwrapped
    injector.install(base.robot, base.plant, np.random.default_rng(0))
    obs, reward, terminated, truncated, info = env.step(approach(info))
    assert info["event"] == "hardware_failure"
    assert info["detail"].startswith(WARNING_OF[kind]), info["detail"]
    assert info["sim_time"] < 0.3  # ended at the fault, not run on to the target
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    # the hardware stays faulted until a reset: the next primitive ends at once
    obs, reward, *_, info = env.step({"primitive": 5})
    assert info["event"] == "hardware_failure" and np.all(np.isfinite(obs))
    injector.uninstall()
    fresh = gym.make(env_id)
    obs_fresh, _ = fresh.reset(seed=1)
    obs_again, info = env.reset(seed=1)
    np.testing.assert_array_equal(obs_again, obs_fresh)
    np.testing.assert_array_equal(physics_state(env.unwrapped), physics_state(fresh.unwrapped))
    assert_same_model(env.unwrapped.model, fresh.unwrapped.model)
    obs, reward, *_, info = env.step(approach(info))
    assert info["event"] == "success" and np.all(np.isfinite(obs))


class _ArrivesOnTick:
    """A controller that reports completion at its second tick."""

    name = "arrives"
    fault = None

    def __init__(self, ticks: int = 2) -> None:
        self.ticks, self.left = ticks, ticks

    def start(self) -> None:
        pass

    def tick(self) -> None:
        self.left -= 1

    @property
    def completed(self) -> bool:
        return self.left <= 0

    def end(self) -> None:
        pass


def test_mujocos_silent_auto_reset_is_not_mistaken_for_success():
    """The velocity blow-up lands on the tick at which the controller says it arrived: MuJoCo
    resets the data by itself and goes on, the success transition comes first in document order,
    and still the state ends with hardware_failure."""
    session = make_session("melfa")
    injector = FaultInjector([Divergence(kind="qvel", start=0.005)])  # set after tick 1
    injector.install(session.robot, session.plant, np.random.default_rng(0))
    state = FsmState(
        "go",
        "move",
        _ArrivesOnTick,
        "fake.arrives",
        (
            FsmTransition("ok", (Event.SUCCESS,), ((success_condition,),)),
            FsmTransition(
                "no", (Event.HARDWARE_FAILURE,), ((hardware_failure_condition,),), default=True
            ),
        ),
        5.0,
    )
    fsm = FSM(
        "auto_reset",
        "melfa",
        {
            "go": state,
            "ok": FsmState("ok", "success", None, "success", (), 0.0),
            "no": FsmState("no", "failure", None, "failure", (), 0.0),
        },
        "go",
    )
    trace = run_fsm(fsm, session.plant)
    step = trace.steps[0]
    assert trace.outcome == "failure" and step.event == "hardware_failure"
    # found after the second tick, the one that diverged
    ticks = 2 * session.robot.physics_steps_per_tick
    assert step.detail.startswith("BADQVEL") and step.physics_steps == ticks
    # MuJoCo did reset the data to the model's defaults, silently
    np.testing.assert_allclose(session.data.qpos, session.model.qpos0)
    injector.uninstall()


MOVE = ASM(
    "move",
    (
        State(
            "go", "move", {"path": (Position(xyz=(0.05, 0.0, 0.25)),), "movement": Movement.FREE}
        ),
        State("ok", "success"),
        State("no", "failure"),
    ),
    (Transition("go", "ok", (Event.SUCCESS,)),),
)


def test_full_contact_and_constraint_buffers_are_hardware_failures(monkeypatch):
    """A copy of the world compiled with a tiny arena (``<size memory>``): contacts and
    constraints no longer fit. Each run ends with hardware_failure naming CONTACTFULL /
    CNSTRFULL, or MuJoCo's own error when its stack overflows mid-step; never an exception."""
    from mp_gym.world import ObjectPlacement

    objects = [
        ObjectPlacement(kind, xy)
        for kind, xy in zip(
            ["can", "ball", "juice_box", "sponge", "mug", "weight"],
            [(0.05, 0), (-0.1, 0), (0.1, 0.1), (-0.1, -0.1), (0, 0.12), (0.12, -0.1)],
            strict=True,
        )
    ]
    original = mujoco.MjSpec.from_file
    details = []
    for memory in (24_000, 28_000, 50_000, 70_000, 100_000):

        def tiny(*args, memory=memory, **kwargs):
            spec = original(*args, **kwargs)
            spec.memory = memory
            return spec

        monkeypatch.setattr(mujoco.MjSpec, "from_file", staticmethod(tiny))
        try:
            session = make_session("tombatossals", objects=objects)
        except mujoco.FatalError:  # too small even to compile: nothing to test
            continue
        finally:
            monkeypatch.setattr(mujoco.MjSpec, "from_file", original)
        trace = run_fsm(translate(MOVE, session.factory()), session.plant)
        step = trace.steps[0]
        assert trace.outcome == "failure" and step.event == "hardware_failure", step
        details.append(step.detail)
    assert details and all(
        d.startswith(("CONTACTFULL", "CNSTRFULL", "MuJoCo error")) for d in details
    ), details
    assert any(d.startswith(("CONTACTFULL", "CNSTRFULL")) for d in details), details


def test_mp_gym_run_reports_a_divergence_as_a_failure_not_a_traceback(capsys):
    code = cli.main(
        ["run", asm_dir().joinpath("grasp_lift.xml").as_posix(),
         "--embodiment", "melfa", "--faults", "diverge", "--json"]
    )  # fmt: skip
    trace = json.loads(capsys.readouterr().out)
    assert code == 1 and trace["outcome"] == "failure" and trace["final_state"] == "fail_end"
    last = trace["steps"][-1]
    assert last["event"] == "hardware_failure" and last["detail"].startswith("BADQVEL")
    trace = run_asm(asm_dir() / "grasp_lift.xml", "melfa", faults=[Divergence(kind="gain")])
    assert trace.outcome == "failure" and trace.steps[0].detail.startswith("BADQACC")
    assert run_asm(asm_dir() / "grasp_lift.xml", "melfa", faults="bogus").error["kind"] == "input"


# -- injected hardware faults surface as abstract events ------------------------------------------

RETRY = """<statemachine name="grasp_with_retry">
  <environment>
    <object name="can" shape="cylinder" size="0.033 0.06" mass="0.35" model="can">
      <position>0.05 0.0 0.06</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="can" offset="0 0 0.18"/></path>
    <movement>free</movement><hand_shape>open</hand_shape>
  </state>
  <state name="pregrasp" type="move">
    <path><position object="can" offset="0 0 0.11"/></path>
    <movement>guarded</movement><hand_shape>cylindrical</hand_shape>
  </state>
  <state name="grasp" type="grasp"><hand_shape>cylindrical</hand_shape></state>
  <state name="lift" type="transport">
    <path><position object="can" offset="0 0 0.20"/></path><movement>guarded</movement>
  </state>
  <state name="lifted" type="success"/>
  <state name="gave_up" type="failure"/>
  <transition origin="approach" destination="pregrasp"><success/></transition>
  <transition origin="pregrasp" destination="grasp"><success/></transition>
  <transition origin="grasp" destination="lift"><success/><grasp_stable/></transition>
  <transition origin="grasp" destination="approach"><success/></transition>
  <transition origin="lift" destination="lifted"><success/><grasp_stable/></transition>
  <transition origin="lift" destination="approach"><grasp_lost/></transition>
</statemachine>"""


def _visits(trace):
    return [(step.state, step.event) for step in trace.steps]


@pytest.mark.parametrize(
    "fault",
    [
        SlippingGrip(friction_scale=0.0, when="holding", start=1.0, duration=0.6),
        SensorDropout(
            probability=1.0, ticks=5, channels=("tactile",), when="holding", start=1.0,
            duration=0.3,
        ),
    ],
    ids=["slipping grip", "tactile dropout"],
)  # fmt: skip
def test_an_asm_recovers_through_its_grasp_lost_transition(fault):
    """The grip slips (or the pads go silent) during the lift: grasp_lost fires, the ASM's
    retry loop approaches again, and the second attempt lifts the can."""
    clean = run_asm(RETRY, "melfa")
    assert clean.outcome == "success" and ("lift", "grasp_lost") not in _visits(clean)
    trace = run_asm(RETRY, "melfa", faults=[fault])
    visits = _visits(trace)
    assert ("lift", "grasp_lost") in visits, visits
    lost = visits.index(("lift", "grasp_lost"))
    assert visits[lost + 1][0] == "approach" and trace.steps[lost].next == "approach"
    assert trace.outcome == "success" and trace.final_state == "lifted", visits


def _move_far(env):
    return env.step({"primitive": 0, "position": np.array([1, 1, 0.5], F32), "movement": 0})


def test_a_dead_actuator_is_announced_as_hardware_failure():
    env = FaultInjection(gym.make("GraspRobustness-Melfa-v0"), DeadActuator(actuator=1, start=0.1))
    _, info = env.reset(seed=1)
    assert info["faults"] == ["DeadActuator(arm_act2)"]
    base = env.unwrapped
    actuator = mujoco.mj_name2id(base.model, mujoco.mjtObj.mjOBJ_ACTUATOR, "arm_act2")
    obs, reward, *_, info = _move_far(env)
    assert info["event"] == "hardware_failure" and "DeadActuator(arm_act2)" in info["detail"]
    assert info["faults"] == ["DeadActuator(arm_act2)"] and info["fault_log"][0][1] == "start"
    mujoco.mj_forward(base.model, base.data)
    assert base.data.actuator_force[actuator] == 0.0  # switched off in MuJoCo itself
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    env.close()
    assert_same_model(base.model, gym.make("GraspRobustness-Melfa-v0").unwrapped.model)


def test_a_locked_joint_holds_still_and_the_motion_fails():
    env = FaultInjection(gym.make("GraspRobustness-Melfa-v0"), LockedJoint(joint="arm_joint1"))
    env.reset(seed=1)
    base = env.unwrapped
    joints = [
        mujoco.mj_name2id(base.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        for name in base.robot.spec.arm_joints
    ]
    qadr = base.model.jnt_qposadr[joints]
    q0 = base.data.qpos[qadr].copy()
    obs, reward, *_, info = _move_far(env)
    q1 = base.data.qpos[qadr]
    assert abs(q1[0] - q0[0]) < 1e-3 < np.abs(q1[1:] - q0[1:]).max()
    assert info["event"] in ("hardware_failure", "timeout") and info["event"] != "success"
    assert np.all(np.isfinite(obs))


def test_a_weak_actuator_changes_only_its_own_model_rows_and_only_while_active():
    env = FaultInjection(gym.make("GraspRobustness-Tombatossals-v0"), WeakActuator(scale=0.25))
    _, info = env.reset(seed=3)
    (description,) = info["faults"]
    name = description.split("(")[1].split(" ")[0]
    base = env.unwrapped
    pristine = gym.make("GraspRobustness-Tombatossals-v0").unwrapped.model
    a = mujoco.mj_name2id(base.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
    np.testing.assert_allclose(
        base.model.actuator_forcerange[a], pristine.actuator_forcerange[a] / 4
    )
    others = np.arange(base.model.nu) != a
    np.testing.assert_array_equal(
        base.model.actuator_gainprm[others], pristine.actuator_gainprm[others]
    )
    obs, reward, *_, info = _move_far(env)
    assert np.all(np.isfinite(obs)) and info["event"] in (e.value for e in Event)
    env.injector.uninstall()
    assert_same_model(base.model, pristine)


# -- sensor faults, read by read ------------------------------------------------------------------


def test_dropout_reads_zero_stuck_repeats_and_noise_has_its_deviation():
    session = make_session("tombatossals")
    robot, plant = session.robot, session.plant
    injector = FaultInjector([SensorDropout(probability=1.0, ticks=1000, channels=("wrench",))])
    injector.install(robot, plant, np.random.default_rng(0))
    plant.step()
    assert not robot.sensors.wrench("hand").any()
    assert robot.hand.finger_forces() == robot.hand.finger_forces(filtered=False)
    injector.faults = (StuckSensor(probability=1.0, ticks=1000),)
    injector.install(robot, plant, np.random.default_rng(0))
    plant.step()
    first = robot.sensors.wrench("hand")
    robot.arm.set_twist(np.array([0.0, 0.0, 0.1, 0.0, 0.0, 0.0]))
    for _ in range(20):
        plant.step()
    np.testing.assert_array_equal(robot.sensors.wrench("hand"), first)
    assert robot.hand.finger_forces() == robot.hand.finger_forces()
    injector.faults = (SensorNoise(force_std=2.0, torque_std=0.0, tactile_std=0.0),)
    injector.install(robot, plant, np.random.default_rng(0))
    true = robot.sensors.wrench("hand", filtered=False)
    reads = np.array([robot.sensors.wrench("hand") for _ in range(2000)])
    noise = reads[:, :3] - true[:3]
    own = robot.sensors.noise.force_std  # the robot's own sensor noise adds in quadrature
    assert np.std(noise) == pytest.approx(np.hypot(2.0, own), rel=0.1)
    injector.uninstall()
    assert not robot.sensors.read_filters and not robot.hand.read_filters
    assert plant.step_hooks == []


def test_faults_are_seeded_from_the_env_and_repeat_with_the_seed():
    def episode(seed):
        env = FaultInjection(gym.make("GraspRobustness-Melfa-v0"), "hard")
        obs, info = env.reset(seed=seed)
        out = [obs, info["faults"]]
        for action in [approach(info), {"primitive": 5, "preshape": 2}]:
            obs, reward, _, _, info = env.step(action)
            out += [obs, reward, info["event"], info["fault_log"]]
        return out

    a, b, c = episode(7), episode(7), episode(8)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(np.asarray(x, dtype=object), np.asarray(y, dtype=object))
    assert a[1] != c[1] or not np.array_equal(a[2], c[2])


@pytest.mark.parametrize("level", sorted(LEVELS))
def test_every_level_runs_an_episode_and_restores_the_model(level):
    env = FaultInjection(gym.make("GraspRobustness-Tombatossals-v0"), level)
    pristine = gym.make("GraspRobustness-Tombatossals-v0").unwrapped.model
    for seed in (0, 1):
        obs, info = env.reset(seed=seed)
        for action in [approach(info), {"primitive": 5, "preshape": 2}]:
            obs, reward, terminated, truncated, info = env.step(action)
            assert np.all(np.isfinite(obs)) and np.isfinite(reward)
            assert info["event"] in (e.value for e in Event)
    clone = pickle.loads(pickle.dumps(env))  # pickles without its installation
    clone.reset(seed=0)
    env.close()
    assert_same_model(env.unwrapped.model, pristine)


def test_bad_fault_arguments_are_mp_gym_errors():
    with pytest.raises(UnknownNameError, match="fault level"):
        FaultInjector("catastrophic")
    for bad in (
        lambda: SensorDropout(probability=2.0),
        lambda: Divergence(kind="explode"),
        lambda: SlippingGrip(friction_scale=float("nan")),
        lambda: SensorNoise(start=-1.0),
        lambda: StuckSensor(when="sometimes"),
        lambda: FaultInjector([object()]),
    ):
        with pytest.raises(mp_gym.MpGymError):
            bad()
    env = FaultInjection(gym.make("GraspRobustness-Melfa-v0"), LockedJoint(joint="elbow"))
    with pytest.raises(UnknownNameError, match="arm_joint1"):
        env.reset(seed=0)


# -- the hooks the injector goes through -----------------------------------------------------------

SENSOR_FAULTS = (
    SensorNoise(force_std=1.0, torque_std=0.05, tactile_std=0.3),
    SensorDropout(probability=0.2, ticks=3),
    StuckSensor(probability=0.2, ticks=4),
)
MODEL_FAULTS = (
    LockedJoint(joint=1),
    WeakActuator(actuator=0, scale=0.5),
    DeadActuator(actuator=2, announce=False),
    SlippingGrip(friction_scale=0.5),
)


def readings(robot) -> list:
    """Every reading a fault can change, filtered (as the controllers read them) or not."""
    sensors, hand = robot.sensors, robot.hand
    out = [sensors.wrench("hand"), sensors.wrench("world"), sensors.tactile_raw()]
    out += [{name: total for name, (total, _) in sensors.tactile().items()}]
    out += [hand.finger_forces(), hand.in_contact()]
    return out + [sensors.wrench("hand", filtered=False), hand.finger_forces(filtered=False)]


def same_reading(x, y) -> bool:
    if isinstance(x, dict):
        return list(x) == list(y) and all(np.array_equal(x[name], y[name]) for name in x)
    return np.array_equal(x, y)


def assert_same_readings(a: list, b: list) -> None:
    for i, (x, y) in enumerate(zip(a, b, strict=True)):
        assert same_reading(x, y), (i, x, y)


def drive(session) -> None:
    """Close the hand while the arm moves down: readings that change tick by tick."""
    session.robot.arm.set_twist(np.array([0.0, 0.0, -0.05, 0.0, 0.0, 0.0]))
    session.robot.hand.close()


def test_read_filters_change_a_reading_where_it_is_produced_and_in_order():
    robot = make_session("tombatossals").robot
    sensors, hand = robot.sensors, robot.hand
    frames = []

    def shift(wrench, frame):
        frames.append(frame)
        return wrench + 1.0

    def zero(forces):
        return dict.fromkeys(forces, 0.0)

    produced = sensors.wrench("world")
    sensors.read_filters.add("wrench", shift)
    sensors.read_filters.add("wrench", lambda wrench, frame: 2.0 * wrench)
    np.testing.assert_array_equal(sensors.wrench("world"), 2.0 * (produced + 1.0))
    np.testing.assert_array_equal(sensors.wrench("world", filtered=False), produced)
    assert frames == ["world"]
    hand.read_filters.add("finger_forces", zero)
    assert set(hand.finger_forces().values()) == {0.0} and not any(hand.in_contact().values())
    hand.read_filters.remove("finger_forces", zero)
    with pytest.raises(mp_gym.MpGymError, match="read channel"):
        sensors.read_filters.add("depth_image", zero)
    with pytest.raises(ValueError):
        hand.read_filters.remove("finger_forces", zero)
    for fn in sensors.read_filters.installed("wrench"):
        sensors.read_filters.remove("wrench", fn)
    assert not sensors.read_filters and not hand.read_filters
    np.testing.assert_array_equal(sensors.wrench("world"), produced)


@pytest.mark.parametrize("faults", [SENSOR_FAULTS, MODEL_FAULTS], ids=["sensor", "model"])
def test_the_injector_changes_no_class_and_no_method_of_the_robot_parts(faults):
    session = make_session("tombatossals")
    robot, plant = session.robot, session.plant
    parts = [robot, robot.arm, robot.hand, robot.sensors, plant]
    classes = {type(part): dict(vars(type(part))) for part in parts}
    attributes = [set(vars(part)) for part in parts]

    def unchanged():
        assert {cls: dict(vars(cls)) for cls in classes} == classes
        assert [set(vars(part)) for part in parts] == attributes
        for part in parts:  # no instance attribute shadows one of its class
            assert not set(vars(part)) & set(vars(type(part)))

    injector = FaultInjector(faults)
    drive(session)
    injector.install(robot, plant, np.random.default_rng(0))
    assert plant.step_hooks == [injector.on_step]
    sensor_faults = faults is SENSOR_FAULTS
    assert bool(robot.sensors.read_filters) == bool(robot.hand.read_filters) == sensor_faults
    for _ in range(10):
        plant.step()
        readings(robot)
    assert len(injector.active()) == len(faults)
    unchanged()
    injector.uninstall()
    unchanged()
    assert plant.step_hooks == [] and not robot.sensors.read_filters and not robot.hand.read_filters


def test_sensor_faults_change_what_is_read_never_the_physics_nor_the_true_readings():
    """Side by side with a never-faulted twin: while sensor faults act, the filtered readings
    differ and everything else is bitwise the twin's; once uninstalled, every reading is too."""
    faulted, twin = make_session("tombatossals"), make_session("tombatossals")
    for session in (faulted, twin):
        drive(session)
    injector = FaultInjector(SENSOR_FAULTS)
    injector.install(faulted.robot, faulted.plant, np.random.default_rng(0))
    changed = set()
    for _ in range(40):
        faulted.plant.step()
        twin.plant.step()
        read, clean = readings(faulted.robot), readings(twin.robot)
        changed |= {i for i, x in enumerate(read) if not same_reading(x, clean[i])}
        assert_same_readings(read[-2:], clean[-2:])  # the true readings
        np.testing.assert_array_equal(physics_state(faulted), physics_state(twin))
    assert changed == {0, 1, 2, 3, 4, 5}, changed  # at some tick, every filtered reading
    injector.uninstall()
    assert_same_readings(readings(faulted.robot), readings(twin.robot))
    for _ in range(5):
        faulted.plant.step()
        twin.plant.step()
        assert_same_readings(readings(faulted.robot), readings(twin.robot))


def test_model_faults_are_undone_to_the_last_bit_and_the_run_goes_on_as_never_faulted():
    faulted, twin = make_session("tombatossals"), make_session("tombatossals")
    pristine = model_fields(faulted.model)
    injector = FaultInjector(MODEL_FAULTS)
    injector.install(faulted.robot, faulted.plant, np.random.default_rng(0))
    changed = model_fields(faulted.model)
    assert {n for n in pristine if not np.array_equal(pristine[n], changed[n])} == {
        "actuator_gainprm",
        "actuator_biasprm",
        "actuator_forcerange",
        "actuator_group",
        "geom_friction",
        "dof_frictionloss",
        "disableactuator",
    }
    injector.uninstall()
    assert_same_model(faulted.model, twin.model)
    assert_same_readings(readings(faulted.robot), readings(twin.robot))
    for session in (faulted, twin):
        drive(session)
    for _ in range(20):
        faulted.plant.step()
        twin.plant.step()
    assert_same_readings(readings(faulted.robot), readings(twin.robot))
    np.testing.assert_array_equal(physics_state(faulted), physics_state(twin))
