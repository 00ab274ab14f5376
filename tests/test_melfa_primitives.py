"""Melfa's primitives in physics (Table 5): the parallel-jaw grasp, the proprioceptive place and
the release leave the object where the plan says, read from the physics (not from the trace)."""

from __future__ import annotations

import numpy as np
import pytest

from mp_gym.asm import load_asm
from mp_gym.execution import run_fsm
from mp_gym.paths import asm_dir
from mp_gym.rollout import world_of
from mp_gym.session import make_session
from mp_gym.translation import translate
from mp_gym.world import ObjectPlacement

SEEDS = (0, 1, 2)


def run(asm_name, *, seed: int = 0, objects=None, tray: bool = False):
    """Run an ASM (a library name or a path) on Melfa; the real objects from ``objects`` or the
    ASM's environment with the rollout's 1 cm perception error. Returns the trace, the session
    and the grasp controllers."""
    asm = load_asm(asm_dir() / f"{asm_name}.xml" if isinstance(asm_name, str) else asm_name)
    primitives = ()
    if objects is None:
        objects, primitives = world_of(asm, np.random.default_rng(seed), 0.01)
    session = make_session("melfa", objects=objects, primitives=primitives, tray=tray, seed=seed)
    grasps = []

    def on_tick(context, state) -> None:
        c = context.controller
        if c is not None and c.kind == "grasp" and c not in grasps:
            grasps.append(c)

    trace = run_fsm(translate(asm, session.factory()), session.plant, on_tick=on_tick)
    return trace, session, grasps


def can_pose(session) -> tuple[np.ndarray, float]:
    """The can's position and the world z of its axis (1 = upright)."""
    body = session.data.body("can")
    return body.xpos.copy(), float(body.xmat.reshape(3, 3)[2, 2])


@pytest.mark.parametrize("seed", SEEDS)
def test_grasp_lift_holds_the_can_up(seed: int) -> None:
    trace, session, _ = run("grasp_lift", seed=seed)
    assert trace.outcome == "success", trace.to_json()
    pos, up = can_pose(session)
    tcp = session.robot.arm.tcp_pose()[0]
    assert pos[2] > 0.06 + 0.15  # lifted most of the 20 cm (resting centre at z = 0.06)
    assert up > 0.99
    assert np.linalg.norm(pos[:2] - tcp[:2]) < 0.02  # between the jaws
    forces = session.robot.hand.finger_forces()
    assert min(forces.values()) > 50.0  # force adaptation: the rated grip, not a light one


@pytest.mark.parametrize("seed", SEEDS)
def test_pick_and_place_leaves_the_can_upright_in_the_tray(seed: int) -> None:
    trace, session, _ = run("pick_and_place", seed=seed, tray=True)
    assert trace.outcome == "success", trace.to_json()
    assert [s.state for s in trace.steps][-1] == "let_go"
    for _ in range(50):  # 0.5 s more: it rests where it was put
        session.plant.step()
    pos, up = can_pose(session)
    tray = session.info.tray
    assert tray.contains(pos, xy_only=True)
    assert np.hypot(pos[0] - 0.0, pos[1] - 0.14) < 0.025  # the plan's place position
    assert up > 0.99
    assert pos[2] == pytest.approx(tray.lower[2] + 0.06, abs=0.003)  # on the tray's bottom
    assert max(session.robot.hand.finger_forces().values()) < 0.1  # out of the hand
    assert session.robot.arm.tcp_pose()[0][2] > pos[2] + 0.1  # backed off (retreat 12 cm)


def test_place_stops_on_contact_without_pressing_the_can_through_the_grip() -> None:
    """The descent stops within a few newtons of the support's push (read from the servos): the
    can does not slide up the pads, so it sits in the hand where the grasp put it."""
    offsets = {}

    def on_tick(context, state) -> None:
        c = context.controller
        if state.name == "put_down":
            offset = c.robot.arm.tcp_pose()[0][2] - c.robot.data.body("can").xpos[2]
            offsets.setdefault("carried", offset)
            if c.completed:
                offsets["placed"] = offset

    asm = load_asm(asm_dir() / "pick_and_place.xml")
    objects, primitives = world_of(asm, np.random.default_rng(0), 0.01)
    session = make_session("melfa", objects=objects, primitives=primitives, seed=0)
    trace = run_fsm(translate(asm, session.factory()), session.plant, on_tick=on_tick)
    assert trace.outcome == "success"
    assert offsets["placed"] == pytest.approx(offsets["carried"], abs=0.002)


def test_a_jaw_landing_on_the_can_recentres_the_grasp() -> None:
    """The can stands 1.8 cm off the believed pose along the jaw axis (world x at the plan's
    yaw, none: the home's 0): a jaw tip comes down on its top (the open jaws clear a 58 mm can
    by 15 mm a side); the grasp backs off, shifts towards that jaw and holds the can."""
    trace, session, grasps = run("grasp_lift", objects=[ObjectPlacement("can", (0.068, 0.0))])
    assert trace.outcome == "success", trace.to_json()
    assert "recentre" in grasps[0].phase_log
    pos, up = can_pose(session)
    assert pos[2] > 0.2 and up > 0.99


MARKER_ASM = """<?xml version="1.0" encoding="UTF-8"?>
<statemachine name="marker_lift">
  <environment>
    <object name="marker" shape="cylinder" size="0.009 0.065" mass="0.015" model="marker">
      <position>0.05 0.0 0.009</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="marker" offset="0 0 0.15"/></path>
    <movement>free</movement>
    <yaw>90</yaw>
    <hand_shape>open</hand_shape>
  </state>
  <state name="pregrasp" type="move">
    <path><position object="marker" offset="0 0 0.07"/></path>
    <movement>guarded</movement>
    <yaw>90</yaw>
  </state>
  <state name="grasp" type="grasp"/>
  <state name="lift" type="transport">
    <path><position object="marker" offset="0 0 0.15"/></path>
    <movement>guarded</movement>
  </state>
  <state name="success_end" type="success"/>
  <state name="fail_end" type="failure"/>
  <transition origin="approach" destination="pregrasp"><success/></transition>
  <transition origin="pregrasp" destination="grasp"><success/></transition>
  <transition origin="grasp" destination="lift"><success/><grasp_stable/></transition>
  <transition origin="grasp" destination="fail_end"><success/></transition>
  <transition origin="lift" destination="success_end"><success/><grasp_stable/></transition>
  <transition origin="lift" destination="fail_end"><grasp_lost/></transition>
</statemachine>
"""


def test_fingertips_on_the_table_are_not_taken_for_the_object(tmp_path) -> None:
    """A marker (18 mm) lying on the table: the fingertips reach the table, one jaw first (the
    hand is not perfectly level); the probe feels the other jaw on it too, backs off and closes
    there instead of shifting the hand away from the marker."""
    path = tmp_path / "marker_lift.xml"
    path.write_text(MARKER_ASM)
    for seed in (0, 1):
        trace, session, grasps = run(path, seed=seed)
        assert trace.outcome == "success", trace.to_json()
        assert "recentre" not in grasps[0].phase_log
        assert session.data.body("marker").xpos[2] > 0.1
