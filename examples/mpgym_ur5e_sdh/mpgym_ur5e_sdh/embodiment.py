"""The UR5e-SDH embodiment: its name map (``SPEC``) and its factory table (``Factory``).

The model is ``assets/ur5e_sdh/scene.xml`` beside this file; its README gives the sources of the
dimensions. The factory maps the abstract primitives onto mp-gym's controllers, as Tombatossals'
does (the same sensors: wrist F/T, tactile fingers): the robust grasp of the paper's Sec. 4.1,
the transport controller for move, push and transport, place and slide read from the F/T sensor,
release.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import MappingProxyType

from mp_gym.controllers.robust_grasp import RobustGrasp
from mp_gym.embodiments.base import (
    BaseFactory,
    build_place,
    build_release,
    build_slide,
    build_transport,
    grasp_kwargs,
)
from mp_gym.robot.spec import FingerSpec, RobotSpec
from mp_gym.vocabulary import Preshape, Primitive

SCENE = Path(__file__).resolve().parent / "assets" / "ur5e_sdh" / "scene.xml"
#: The robust grasp's state timeout when a state sets none (as Tombatossals': it retries up to 4
#: times); its own budget ends 1 s earlier.
ROBUST_GRASP_TIMEOUT = 25.0
#: Proximal joint angles (rad; the distal joints follow at 0.45 rad - 0.25 x it, the model's
#: curl synergy). Grasp preshapes: the proximal links turned 0.45 outwards, 120 mm between the
#: fingertip pads. Open: turned 0.6 outwards, so the distal links hang straight down, a paddle
#: that pushes an object square on (the grasp preshape's inclined fingertips pressed a pushed box
#: down into the table, up to the 40 N collision limit). Hook: the fingers folded in (the hook
#: that presses an object's top, slide).
_GRASP = -0.45
_OPEN = -0.6
_HOOK = 0.37
_SPREAD_SPHERICAL = math.radians(60.0)  # SDH2 "centrical": fingers 120 degrees apart


def _finger(name: str) -> FingerSpec:
    # touch sites 0-3: the 2 x 2 grid of the distal inner pad, 6-7 the proximal inner pad (the
    # grasping surfaces, which stop the finger on contact); 4-5 the pad over the tip (senses the
    # support, does not stop the finger)
    return FingerSpec(
        name=name,
        actuator=f"hand_act_{name}",
        joints=(f"hand_{name}_proximal", f"hand_{name}_distal"),
        touch_sensors=tuple(f"touch_{name}_{i}" for i in range(8)),
        grasp_sensors=tuple(f"touch_{name}_{i}" for i in (0, 1, 2, 3, 6, 7)),
    )


def _shape(spread: float, proximal: float) -> dict[str, float]:
    return {"hand_act_spread": spread, **{f"hand_act_{f}": proximal for f in ("f1", "f2", "thumb")}}


SPEC = RobotSpec(
    name="ur5e_sdh",
    scene_xml=str(SCENE),
    arm_joints=tuple(f"arm_joint{i}" for i in range(1, 7)),
    arm_actuators=tuple(f"arm_act{i}" for i in range(1, 7)),
    tcp_site="tcp",
    wrist_site="wrist",
    force_sensor="wrist_force",
    torque_sensor="wrist_torque",
    # the thumb last: the hand's aperture is measured from it to the other two
    fingers=(_finger("f1"), _finger("f2"), _finger("thumb")),
    hand_kind="three_finger",
    preshapes={
        Preshape.OPEN: _shape(0.0, _OPEN),
        Preshape.PARALLEL: _shape(0.0, _GRASP),
        Preshape.CYLINDRICAL: _shape(0.0, _GRASP),
        Preshape.SPHERICAL: _shape(_SPREAD_SPHERICAL, _GRASP),
        Preshape.HOOK: _shape(0.0, _HOOK),
    },
    depth_camera=None,
    capabilities=frozenset({"wrist_ft", "tactile", "slide", "three_finger"}),
    home_key="home",
)


class Factory(BaseFactory):
    """The UR5e-SDH factory: the robust grasp (F/T and tactile), the transport controller for
    move, push and transport, place and slide with the flange F/T sensor, release."""

    embodiment = SPEC.name
    capabilities = SPEC.capabilities
    sides = (("thumb",), ("f1", "f2"))
    requires = MappingProxyType({Primitive.SLIDE: "wrist_ft", Primitive.PLACE: "wrist_ft"})

    def _build_table(self):
        def transport(kind, preshape=None):
            return lambda s: build_transport(self.robot, s, kind, preshape)

        return {
            Primitive.MOVE: ("transport", transport("transport")),
            # the open hand's straight distal links: a paddle
            Primitive.PUSH: ("transport", transport("transport", Preshape.OPEN)),
            Primitive.TRANSPORT: ("transport", transport("transport")),
            Primitive.PLACE: ("place", lambda s: build_place(self.robot, s)),
            Primitive.SLIDE: ("slide", lambda s: build_slide(self.robot, s)),
            Primitive.GRASP: ("robust_grasp", lambda s: self._grasp(s)),
            Primitive.RELEASE: ("release", lambda s: build_release(self.robot, s)),
        }

    def default_timeout(self, state):
        if state.primitive is Primitive.GRASP:
            return ROBUST_GRASP_TIMEOUT
        return super().default_timeout(state)

    def _grasp(self, state):
        timeout = state.params.get("timeout") or ROBUST_GRASP_TIMEOUT
        return RobustGrasp(
            self.robot,
            detector=self.detector,
            time_budget=max(1.0, timeout - 1.0),
            **grasp_kwargs(state, Preshape.CYLINDRICAL),
        )
