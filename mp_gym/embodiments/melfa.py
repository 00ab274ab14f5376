"""Melfa (paper Sec. 5): Mitsubishi Melfa RV-3SB-like 6-DOF arm with a Weiss WRT-102 / Schunk
PG70-like parallel-jaw gripper with tactile jaws; no wrist F/T in its primitives, no slide.

The model is ``envs/assets/melfa/scene.xml``; see its README for the dimensions.
"""

from __future__ import annotations

from mp_gym.controllers.motion import ProprioPlace
from mp_gym.controllers.parallel_grasp import ParallelGrasp
from mp_gym.embodiments.base import (
    BaseFactory,
    build_release,
    build_transport,
    grasp_kwargs,
    motion_kwargs,
)
from mp_gym.robot.spec import FingerSpec, RobotSpec
from mp_gym.vocabulary import Preshape, Primitive

_OPEN = 0.042  # per-jaw opening (m) of the jaw servo: 88 mm between the pads
_CLOSED = 0.0  # the closed stop: pads 4 mm apart


def _jaw(side: str) -> FingerSpec:
    # touch sites: a 3 x 3 grid over the pad, i = 3 * row + column, row 0 at the jaw base
    return FingerSpec(
        name=side,
        actuator="hand_act_jaws",
        joints=(f"hand_jaw_{side}",),
        touch_sensors=tuple(f"touch_{side}_{i}" for i in range(9)),
    )


SPEC = RobotSpec(
    name="melfa",
    scene_xml="melfa/scene.xml",
    arm_joints=tuple(f"arm_joint{i}" for i in range(1, 7)),
    arm_actuators=tuple(f"arm_act{i}" for i in range(1, 7)),
    tcp_site="tcp",
    wrist_site="wrist",
    force_sensor=None,
    torque_sensor=None,
    fingers=(_jaw("left"), _jaw("right")),
    hand_kind="parallel_jaw",
    # a parallel jaw has one grasp: every preshape opens it (the pregrasp size narrows it),
    # except the hook, for which the closed jaws are the closest shape
    preshapes={
        Preshape.OPEN: {"hand_act_jaws": _OPEN},
        Preshape.PARALLEL: {"hand_act_jaws": _OPEN},
        Preshape.CYLINDRICAL: {"hand_act_jaws": _OPEN},
        Preshape.SPHERICAL: {"hand_act_jaws": _OPEN},
        Preshape.HOOK: {"hand_act_jaws": _CLOSED},
    },
    depth_camera=None,
    capabilities=frozenset({"tactile", "parallel_jaw"}),
    home_key="home",
)


# -- the factory: Table 5 of the paper ------------------------------------------------------------


def build_proprio_place(robot, state):
    p = state.params
    return ProprioPlace(robot, p["path"], p["movement"], **motion_kwargs(state))


class Factory(BaseFactory):
    """Melfa's factory (Table 5): grasp with tactile force adaptation only; the same Cartesian
    controllers for move, push and transport; place as a guarded descent read from the arm's
    proprioception (no wrist F/T in its primitives); release. No slide."""

    embodiment = SPEC.name
    capabilities = SPEC.capabilities
    sides = (("left",), ("right",))

    def _build_table(self):
        return {
            Primitive.MOVE: ("move", lambda s: build_transport(self.robot, s, "move")),
            # open jaws would straddle the object: push with them closed (the "hook" shape)
            Primitive.PUSH: (
                "move",
                lambda s: build_transport(self.robot, s, "move", Preshape.HOOK),
            ),
            Primitive.TRANSPORT: (
                "transport",
                lambda s: build_transport(self.robot, s, "transport"),
            ),
            Primitive.PLACE: ("place", lambda s: build_proprio_place(self.robot, s)),
            # late-bound: a ``_grasp`` wrapped once the table is built (the grasp tests do) is used
            Primitive.GRASP: ("grasp", lambda s: self._grasp(s)),
            Primitive.RELEASE: ("release", lambda s: build_release(self.robot, s)),
        }

    def _grasp(self, state):
        return ParallelGrasp(self.robot, **grasp_kwargs(state, Preshape.PARALLEL))
