"""Primitives executed in physics through the translator and the factories (issue 4's evidence).

Each check reads the physics (object poses) or the trace, never a flag the controller sets for
itself: a grasp that "succeeded" but left the object on the table fails here.
"""

import itertools

import numpy as np
import pytest

from mp_gym import load_asm
from mp_gym.paths import asm_dir, library_asms
from mp_gym.rollout import run_asm

ROBOTS = ("tombatossals", "melfa")
# library object, its ASM shape, size (MuJoCo half sizes) and body height above the table
OBJECTS = {
    "can": ('shape="cylinder" size="0.029 0.06"', 0.06),
    "juice_box": ('shape="box" size="0.032 0.022 0.055"', 0.055),
    "ball": ('shape="sphere" size="0.03"', 0.03),
}


def grasp_lift_for(model: str) -> str:
    """grasp_lift.xml with its can replaced by another library object."""
    text = (asm_dir() / "grasp_lift.xml").read_text()
    shape, z = OBJECTS[model]
    text = text.replace(
        'shape="cylinder" size="0.033 0.06" mass="0.35" model="can"',
        f'{shape} mass="0.3" model="{model}"',
    )
    return text.replace("<position>0.05 0.0 0.06</position>", f"<position>0.05 0.0 {z}</position>")


def _final_height(source, robot, seed, body):
    last = {}

    def on_tick(context, state):
        last["z"] = float(context.controller.robot.data.body(body).xpos[2])

    trace = run_asm(source, robot, seed=seed, on_tick=on_tick)
    return trace, last.get("z", 0.0)


@pytest.mark.parametrize("path", library_asms(), ids=lambda p: p.stem)
@pytest.mark.parametrize("robot", ROBOTS)
def test_every_library_asm_runs_or_is_refused_at_translation(path, robot):
    trace = run_asm(path, robot, seed=0)
    if path.stem == "slide_flat" and robot == "melfa":
        assert trace.outcome == "error" and trace.error["kind"] == "translation"
        assert "slide_object" in trace.error["message"] and trace.steps == []
    else:
        assert trace.outcome == "success", [(s.state, s.event, s.detail) for s in trace.steps]


@pytest.mark.parametrize("model", sorted(OBJECTS))
@pytest.mark.parametrize("robot", ROBOTS)
def test_grasp_lift_holds_the_object_up_on_nine_of_ten_seeds(model, robot):
    source = grasp_lift_for(model)
    rest = OBJECTS[model][1]
    lifted = 0
    for seed in range(10):
        trace, z = _final_height(source, robot, seed, "can")
        lifted += trace.outcome == "success" and z > rest + 0.12
    assert lifted >= 9, f"{model} on {robot}: {lifted}/10"


OBSTACLE = """<statemachine name="blocked">
  <environment>
    <obstacle name="wall" shape="box" size="0.06 0.015 0.08"><position>0.05 0.0 0.08</position>
    </obstacle>
  </environment>
  <state name="start" type="move">
    <path><position>0.05 -0.12 0.10</position></path><movement>guarded</movement>
  </state>
  <state name="through" type="transport">
    <path><position>0.05 0.12 0.10</position></path><movement>guarded</movement>
  </state>
  <state name="ok" type="success"/><state name="fail" type="failure"/>
  <transition origin="start" destination="through"><success/></transition>
  <transition origin="through" destination="ok"><success/></transition>
</statemachine>"""


@pytest.mark.parametrize("robot", ROBOTS)
def test_transport_stops_on_a_collision_with_an_obstacle_in_its_way(robot):
    trace = run_asm(load_asm(OBSTACLE), robot, seed=0)
    last = trace.steps[-1]
    assert trace.outcome == "failure" and last.state == "through"
    assert last.event == "hardware_failure" and last.next == "fail"
    # Tombatossals feels it at the wrist; Melfa (no F/T) from its arm stalling
    assert ("collision" if robot == "tombatossals" else "stuck") in last.detail


PLACE = """<statemachine name="place_on_table">
  <environment>
    <object name="can" shape="cylinder" size="0.029 0.06" mass="0.35" model="can">
      <position>0.05 0.0 0.06</position></object>
  </environment>
  <state name="approach" type="move"><path><position object="can" offset="0 0 0.18"/></path>
    <movement>free</movement><hand_shape>open</hand_shape></state>
  <state name="pregrasp" type="move"><path><position object="can" offset="0 0 0.11"/></path>
    <movement>guarded</movement></state>
  <state name="grasp" type="grasp"><hand_shape>cylindrical</hand_shape></state>
  <state name="lift" type="transport"><path><position object="can" offset="0 0 0.15"/></path>
    <movement>guarded</movement></state>
  <state name="put_down" type="place"><path><position>-0.05 0.0 0.07</position></path>
    <movement>guarded</movement></state>
  <state name="ok" type="success"/><state name="fail" type="failure"/>
  <transition origin="approach" destination="pregrasp"><success/></transition>
  <transition origin="pregrasp" destination="grasp"><success/></transition>
  <transition origin="grasp" destination="lift"><success/><grasp_stable/></transition>
  <transition origin="lift" destination="put_down"><success/><grasp_stable/></transition>
  <transition origin="put_down" destination="ok"><success/></transition>
</statemachine>"""


@pytest.mark.parametrize("robot", ROBOTS)
def test_place_stops_on_contact_with_the_table(robot):
    trace, z = _final_height(load_asm(PLACE), robot, 0, "can")
    assert trace.outcome == "success", [(s.state, s.event, s.detail) for s in trace.steps]
    assert trace.steps[-1].type == "place"
    assert z == pytest.approx(0.06, abs=0.01)  # standing on the table, still in the hand


@pytest.mark.parametrize("robot", ROBOTS)
def test_a_place_descends_fast_to_near_its_target_then_at_eq_4s_constant_speed(robot):
    """A place runs at the approach speed down to ``slow_margin`` above the target's height,
    at the descent speed below it, until the contact ends it (the tcp's speed per tick, any
    trajectory; Melfa senses the contact from its servo efforts)."""
    from mp_gym.controllers.motion import Place

    samples = []  # (tcp z, the place controller) per control tick of its descent

    def on_tick(context, state):
        controller = context.controller
        if isinstance(controller, Place) and controller.phase == "descend":
            z = float(controller.robot.arm.tcp_pose()[0][2])
            samples.append((z, controller))

    trace = run_asm(load_asm(PLACE), robot, seed=0, on_tick=on_tick)
    assert trace.outcome == "success", [(s.state, s.event, s.detail) for s in trace.steps]
    place = samples[-1][1]
    period = place.robot.control_period
    speeds = [(a[0], (a[0] - b[0]) / period) for a, b in itertools.pairwise(samples)]
    target_z = place._slow_from - place.slow_margin
    high = [v for z, v in speeds if z > place._slow_from + 0.02]
    low = [v for z, v in speeds if z < place._slow_from - 0.01]
    assert high and low, (target_z, [round(z, 3) for z, _ in speeds])
    assert max(high) > 0.8 * place.approach_speed > 1.5 * place.descent_speed
    assert max(low) < 1.25 * place.descent_speed


def test_same_pick_and_place_file_succeeds_on_both_robots():
    for robot in ROBOTS:
        last = {}

        def on_tick(context, state, last=last):
            last["pos"] = context.controller.robot.data.body("can").xpos.copy()

        trace = run_asm(asm_dir() / "pick_and_place.xml", robot, seed=0, on_tick=on_tick)
        assert trace.outcome == "success"
        assert np.linalg.norm(last["pos"][:2] - (0.0, 0.14)) < 0.04, (robot, last["pos"])


PRESS_THEN_LIFT = """<statemachine name="press_then_lift">
  <state name="above" type="move"><path><position>0.05 0.0 0.15</position></path>
    <movement>free</movement><hand_shape>open</hand_shape></state>
  <state name="into_table" type="move"><path><position>0.05 0.0 -0.05</position></path>
    <movement>guarded</movement></state>
  <state name="lift" type="transport"><path><position>0.05 0.0 0.20</position></path>
    <movement>guarded</movement></state>
  <state name="ok" type="success"/><state name="fail" type="failure"/>
  <transition origin="above" destination="into_table"><success/></transition>
  <transition origin="into_table" destination="lift"><hardware_failure/></transition>
  <transition origin="lift" destination="ok"><success/></transition>
  <transition origin="lift" destination="fail"><hardware_failure/></transition>
</statemachine>"""


def test_lifting_off_a_press_is_not_a_collision():
    """A guarded move into the table stops at the safety force (a collision); the motion that
    follows starts with that press on the wrist and eases it off: the tared force change is as
    large as a collision's, but the contact force falls, so the lift runs to its target."""
    trace = run_asm(load_asm(PRESS_THEN_LIFT), "tombatossals", seed=0)
    steps = {s.state: s for s in trace.steps}
    assert "collision" in steps["into_table"].detail
    assert trace.outcome == "success", [(s.state, s.event, s.detail) for s in trace.steps]
