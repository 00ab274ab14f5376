"""Melfa (paper Sec. 5): Mitsubishi Melfa RV-3SB-like 6-DOF arm with a Weiss WRT-102 / Schunk
PG70-like parallel-jaw gripper with tactile jaws; no wrist F/T in its primitives, no slide.

The model is ``envs/assets/melfa/scene.xml``; see its README for the dimensions.
"""

from __future__ import annotations

import numpy as np

from mp_gym.controllers.base import ArmEffortWatch
from mp_gym.controllers.motion import Place
from mp_gym.controllers.parallel_grasp import ParallelGrasp
from mp_gym.embodiments.base import (
    BaseFactory,
    build_release,
    build_transport,
    grasp_kwargs,
    motion_kwargs,
)
from mp_gym.robot.spec import FingerSpec, RobotSpec
from mp_gym.vocabulary import Movement, Preshape, Primitive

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
        "open": {"hand_act_jaws": _OPEN},
        "parallel": {"hand_act_jaws": _OPEN},
        "pinch": {"hand_act_jaws": _OPEN},
        "cylindrical": {"hand_act_jaws": _OPEN},
        "spherical": {"hand_act_jaws": _OPEN},
        "hook": {"hand_act_jaws": _CLOSED},
    },
    depth_camera=None,
    capabilities=frozenset({"tactile", "parallel_jaw"}),
    home_key="home",
)


# -- place: a guarded descent felt through the arm's servos --------------------------------------


class ProprioPlace(Place):
    """Eq. 4 without a wrist F/T: over the target, then v = -z at constant speed while the
    support's push, estimated from the arm's servo efforts (:class:`ArmEffortWatch`), stays
    below the state's contact force threshold; a blocked descent counts as contact too.

    On contact the servo targets are brought back to the measured joints, so the arm stops
    pressing the object on the support before the release opens the jaws (position servos
    otherwise keep the force of their lead). Measured on the can (Melfa's 200 N grip): the old
    stop on a blocked descent pressed the can 1.7 s with over 200 N, the can slid 2 cm up the
    pads and the arm drifted 2 cm sideways, then the release knocked it over (3 / 10 seeds).
    """

    def __init__(
        self, robot, waypoints, movement=Movement.GUARDED, *, ignore_time=0.15, **kwargs
    ) -> None:
        super().__init__(robot, waypoints, movement, **kwargs)
        self.effort = ArmEffortWatch(robot)
        self.ignore_time = ignore_time
        self._ticks = 0
        self._over = 0

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        if self.phase != "descend":
            super().tick()
            if self.phase == "descend":
                self.effort.reset()
                self._ticks = self._over = 0
            return
        self._ticks += 1
        if self._ticks * self.robot.control_period > self.ignore_time:
            push = float(np.dot(self.effort.force(), -self._down))
            self._over = self._over + 1 if push >= self.contact_force else 0
            if self._over >= 2 or self.block.blocked(self.descent_speed):
                self.phase = "contact"
                self.robot.arm.reset()  # stop pressing: hold where the arm is
                self.finish()
                return
        if self.robot.arm.tcp_pose()[0][2] < self._floor:
            self.give_up("no contact with a support below the place position")
            return
        self.move_along(self._down, self.descent_speed)


def build_proprio_place(robot, state):
    p = state.params
    return ProprioPlace(robot, p["path"], p["movement"], **motion_kwargs(state))


# -- the factory: Table 5 of the paper ------------------------------------------------------------


class Factory(BaseFactory):
    """Melfa's factory (Table 5): grasp with tactile force adaptation only; the same Cartesian
    controllers for move, push and transport; place as a guarded descent read from the arm's
    proprioception (no wrist F/T in its primitives); release. No slide."""

    embodiment = SPEC.name
    capabilities = SPEC.capabilities
    sides = (("left",), ("right",))

    def table(self):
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
            Primitive.GRASP: ("grasp", self._grasp),
            Primitive.RELEASE: ("release", lambda s: build_release(self.robot, s)),
        }

    def _grasp(self, state):
        return ParallelGrasp(self.robot, **grasp_kwargs(state, default_preshape="parallel"))
