"""The abstract events as a plan author reads them (DESIGN.md, "ASM XML"), in physics on both
robots: ``grasp_lost`` is a detected loss, never a grasp that has not closed yet; one hand frame
for ``yaw``; run-time parameters; a place's success is its contact."""

from __future__ import annotations

import numpy as np
import pytest

from mp_gym import load_asm
from mp_gym.cli import main
from mp_gym.paths import asm_dir
from mp_gym.rollout import run_asm
from mp_gym.session import make_session
from mp_gym.vocabulary import Event

ROBOTS = ("tombatossals", "melfa")
GRASP_TO_FAILURE = (
    '<transition origin="grasp_object" destination="fail_end"><grasp_lost/></transition>'
)


def fig2(on: str = "grasp_lost") -> str:
    """The paper's Fig. 2 (``asm/grasp_lift.xml``, whose grasp fails on ``grasp_lost``) with the
    grasp's failure transition on ``on``."""
    text = (asm_dir() / "grasp_lift.xml").read_text()
    assert GRASP_TO_FAILURE in text
    return text.replace(
        GRASP_TO_FAILURE,
        f'<transition origin="grasp_object" destination="fail_end"><{on}/></transition>',
    )


def _grasp_lost_watch():
    """An on_tick that records, for every tick at which grasp_lost held in a grasp state, whether
    the hand was closing and the grasp controller had finished."""
    seen = []

    def on_tick(context, state):
        if state.type != "grasp":
            return
        lost = next(conds for event, conds in state.probes if event is Event.GRASP_LOST)
        if all(c(context) for c in lost):
            controller = context.controller
            seen.append((controller.completed or bool(controller.fault), context.elapsed))

    return seen, on_tick


@pytest.mark.parametrize("robot", ROBOTS)
def test_fig2_with_grasp_to_failure_on_grasp_lost_succeeds(robot):
    # the natural plan of Table 2 ("grasp loss detected" -> failure): grasp_lost must not hold
    # while the hand is still closing, so the plan runs exactly as the one whose grasp fails on
    # a bare success (the same seed, the same machine: the sensors give one reading per instant,
    # however often a condition reads them), and succeeds on most seeds
    outcomes = {"grasp_lost": [], "success": []}
    for seed in range(3):
        for on in outcomes:
            seen, on_tick = _grasp_lost_watch()
            trace = run_asm(fig2(on), robot, seed=seed, on_tick=on_tick)
            outcomes[on].append((trace.outcome, [s.physics_steps for s in trace.steps]))
            assert all(finished for finished, _ in seen), (robot, seed, on, seen)
    assert outcomes["grasp_lost"] == outcomes["success"]
    assert [o for o, _ in outcomes["grasp_lost"]].count("success") >= 2, outcomes


@pytest.mark.parametrize("robot", ROBOTS)
def test_a_grasp_of_nothing_ends_in_grasp_lost_once_the_grasp_has_finished(robot):
    xml = """<statemachine name="grasp_air">
      <state name="grasp_object" type="grasp"><hand_shape>parallel</hand_shape></state>
      <state name="held" type="success"/><state name="fail_end" type="failure"/>
      <transition origin="grasp_object" destination="held"><success/><grasp_stable/></transition>
      <transition origin="grasp_object" destination="fail_end"><grasp_lost/></transition>
    </statemachine>"""
    seen, on_tick = _grasp_lost_watch()
    trace = run_asm(xml, robot, seed=0, on_tick=on_tick)
    (step,) = trace.steps
    assert trace.outcome == "failure" and step.event == "grasp_lost", step
    assert seen and all(finished for finished, _ in seen)
    # the hand closed on nothing first: far more than the first control tick (0.04 s)
    assert step.sim_time > 0.3, step


@pytest.mark.parametrize("robot", ROBOTS)
def test_a_grip_made_to_slip_in_a_transport_ends_it_with_grasp_lost(robot):
    # Fig. 2 on the can; half a second into the lift the can is pulled down with 100 times its
    # weight, 343 N (a referee's disturbance, more than either grip's friction holds): the
    # transport ends with grasp_lost, in the failure state, while the lift is under way
    session_objects = {}

    def on_tick(context, state):
        if state.name != "lift_object":
            return
        session = session_objects.setdefault("s", context.plant)
        robot_ = session.robot
        if context.elapsed > 0.5:
            body = robot_.model.body("can").id
            mass = float(robot_.model.body_mass[body])
            robot_.data.xfrc_applied[body, 2] = -100.0 * 9.81 * mass

    results = []
    for seed in range(3):
        session_objects.clear()
        trace = run_asm(fig2(), robot, seed=seed, on_tick=on_tick)
        lift = [s for s in trace.steps if s.state == "lift_object"]
        if lift:
            results.append((trace.final_state, lift[-1].event))
    assert results, "no run reached the lift"
    assert all(r == ("fail_end", "grasp_lost") for r in results), results


@pytest.mark.parametrize("robot", ROBOTS)
def test_a_release_lets_go_without_a_grasp_lost_and_retreats(robot):
    # Fig. 14's pick and place, its release failing on grasp_lost as every other state that
    # holds does: letting go is what a release is for, so it succeeds, after its retreat (the
    # contacts outlast the opening for a few ticks; they once re-armed the detector, and the
    # release ended within 0.1 s on grasp_lost, the hand still around the object)
    text = (asm_dir() / "pick_and_place.xml").read_text()
    last = '<transition origin="let_go" destination="success_end"><success/></transition>'
    assert last in text
    text = text.replace(
        last, last + '<transition origin="let_go" destination="fail_end"><grasp_lost/></transition>'
    )
    heights = []

    def on_tick(context, state):
        if state.name == "let_go":
            heights.append(float(context.plant.robot.arm.tcp_pose()[0][2]))

    trace = run_asm(text, robot, seed=0, on_tick=on_tick)
    let_go = [s for s in trace.steps if s.state == "let_go"]
    assert let_go, trace.steps  # the can was carried and put down
    assert trace.outcome == "success" and let_go[-1].event == "success", trace.steps
    assert heights[-1] - heights[0] > 0.10, (heights[0], heights[-1])  # retreat="0.12"


def test_a_run_time_parameter_without_default_runs_when_bound(tmp_path):
    xml = """<statemachine name="reach">
      <parameters><parameter name="pick" type="position"/></parameters>
      <state name="go" type="move"><path><position param="pick"/></path>
        <movement>guarded</movement></state>
      <state name="ok" type="success"/><state name="fail_end" type="failure"/>
      <transition origin="go" destination="ok"><success/></transition>
    </statemachine>"""
    path = tmp_path / "reach.xml"
    path.write_text(xml)
    for robot in ROBOTS:
        trace = run_asm(xml, robot, bindings={"pick": (0.05, 0.02, 0.2)})
        assert trace.outcome == "success", (robot, trace.error, trace.steps)
        unbound = run_asm(xml, robot)
        assert unbound.outcome == "error" and unbound.error["kind"] == "binding"
        assert "--set pick=x,y,z" in unbound.error["message"]
    assert main(["run", str(path), "--embodiment", "melfa", "--set", "pick=0.05,0.02,0.2"]) == 0
    assert main(["check", str(path), "--embodiment", "melfa"]) == 0
    assert main(["check", str(path), "--embodiment", "melfa", "--set", "pick=0,0,nan"]) == 2


BAR = """<statemachine name="bar_across">
  <environment>
    <object name="bar" shape="box" size="0.06 0.02 0.02" mass="0.1">
      <position>0.05 0.0 0.02</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="bar" offset="0 0 0.15"/></path>
    <movement>free</movement><yaw>{yaw}</yaw><hand_shape>open</hand_shape>
  </state>
  <state name="down" type="move">
    <path><position object="bar" offset="0 0 0.07"/></path>
    <movement>guarded</movement><yaw>{yaw}</yaw>
  </state>
  <state name="grasp_object" type="grasp"><hand_shape>parallel</hand_shape></state>
  <state name="lift" type="transport">
    <path><position object="bar" offset="0 0 0.20"/></path>
    <movement>guarded</movement><yaw>{yaw}</yaw>
  </state>
  <state name="success_end" type="success"/>
  <state name="fail_end" type="failure"/>
  <transition origin="approach" destination="down"><success/></transition>
  <transition origin="down" destination="grasp_object"><success/></transition>
  <transition origin="grasp_object" destination="lift"><success/><grasp_stable/></transition>
  <transition origin="grasp_object" destination="fail_end"><grasp_lost/></transition>
  <transition origin="lift" destination="success_end"><success/><grasp_stable/></transition>
  <transition origin="lift" destination="fail_end"><grasp_lost/></transition>
</statemachine>"""


@pytest.mark.parametrize("robot", ROBOTS)
def test_at_yaw_zero_every_hand_closes_along_world_x(robot):
    # one hand frame (envs/assets/CONVENTIONS.md): the tcp's x axis is the closing axis; at home
    # (top-down) it lies along world x, and the opposing pads lie apart along it
    session = make_session(robot)
    _, rot = session.robot.arm.tcp_pose()
    assert abs(rot[0, 0]) > 0.999 and rot[2, 2] < -0.999, rot
    centres = session.robot.hand.pad_centres()
    sides = session.factory().sides
    a = np.mean([centres[f] for f in sides[0]], axis=0)
    b = np.mean([centres[f] for f in sides[1]], axis=0)
    across = (a - b) / np.linalg.norm(a - b)
    assert abs(across[0]) > 0.95, (robot, across)


@pytest.mark.parametrize("robot", ROBOTS)
def test_one_file_grasps_a_bar_across_its_narrow_side_on_every_robot(robot):
    # a 12 x 4 x 4 cm bar along x: yaw 90 turns the closing axis to world y, across the bar
    outcomes = [run_asm(BAR.format(yaw=90), robot, seed=seed).outcome for seed in range(3)]
    assert outcomes.count("success") >= 2, outcomes


@pytest.mark.parametrize("robot", ROBOTS)
def test_a_place_succeeds_only_on_contact(robot):
    def place(z, threshold):
        return f"""<statemachine name="put">
          <state name="down" type="place"><path><position>0.05 0.05 {z}</position></path>
            <movement>guarded</movement><force_threshold>{threshold}</force_threshold></state>
          <state name="ok" type="success"/><state name="fail_end" type="failure"/>
          <transition origin="down" destination="ok"><success/></transition>
        </statemachine>"""

    # in free air, 18 cm above the table: no contact within the descent, no success
    air = run_asm(place(0.28, 1.5), robot, seed=0)
    assert air.outcome == "failure" and "no contact" in air.steps[0].detail
    # onto the table: success with the tool centre down at the table's height
    heights = []

    def on_tick(context, state):
        heights.append(float(context.plant.robot.arm.tcp_pose()[0][2]))

    table = run_asm(place(0.05, 4.0), robot, seed=0, on_tick=on_tick)
    assert table.outcome == "success", table.steps
    assert heights[-1] < 0.06, heights[-1]


def test_a_force_below_the_sensors_floor_or_an_inverted_band_is_refused(capsys):
    from mp_gym.errors import ASMError

    slide = """<statemachine name="s">
      <state name="a" type="slide"><path><position>0 0 0.1</position></path>
        <force_min>{lo}</force_min><force_max>{hi}</force_max></state>
      <state name="ok" type="success"/>
      <transition origin="a" destination="ok"><success/></transition>
    </statemachine>"""
    with pytest.raises(ASMError, match="floor"):
        load_asm(slide.format(lo=0.1, hi=0.2))
    with pytest.raises(ASMError, match="force_min 200 N is above force_max 20 N"):
        load_asm(slide.format(lo=200, hi=20))
    load_asm(slide.format(lo=2, hi=12))


def test_a_parameter_of_another_primitive_names_the_primitives_that_take_it():
    from mp_gym.errors import ASMError

    xml = """<statemachine name="r">
      <state name="let_go" type="release"><hand_shape>open</hand_shape></state>
      <state name="ok" type="success"/>
      <transition origin="let_go" destination="ok"><success/></transition>
    </statemachine>"""
    with pytest.raises(ASMError) as info:
        load_asm(xml)
    assert (
        "'hand_shape' is a parameter of move and grasp; release takes retreat, "
        "force_threshold, timeout" in str(info.value)
    )
