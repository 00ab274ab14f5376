"""Arm controllers of Sec. 4.2-4.5: transport (Eq. 3), place (Eq. 4), release (Eq. 5) and
slide (Eq. 6).

On Tombatossals move, push and transport are all the transport controller (Table 3); Melfa uses the
same Cartesian controllers without the wrist sensor (Table 5), its place reading the support from
the arm's servos (:class:`ProprioPlace`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mp_gym.controllers.base import (
    ArmEffortWatch,
    BlockWatch,
    Controller,
    ForceWatch,
    hand_rotation,
)
from mp_gym.vocabulary import Movement, Preshape


@dataclass(frozen=True)
class Obstacle:
    """An axis-aligned box the transport keeps away from (centre and half-extents, metres)."""

    centre: tuple[float, float, float]
    half: tuple[float, float, float]


#: Speeds per motion type (m/s): free moves fast, guarded and constrained carefully.
SPEEDS = {Movement.FREE: 0.30, Movement.GUARDED: 0.15, Movement.CONSTRAINED: 0.10}
#: Wrist force (N) beyond which a motion stops as a collision when the state names no threshold.
SAFETY_FORCE = 40.0
_DOWN = np.array([0.0, 0.0, -1.0])


class Transport(Controller):
    """Eq. 3: v = x_target - x_current (6-D) while ||F|| < F_t, else 0; through waypoints.

    - free: fastest, orientation blends towards the target's;
    - guarded: a Cartesian straight line, slower;
    - constrained: straight line with the start orientation held, speed and acceleration bounded;
      a target unreachable within the constraints ends in a fault before moving.

    A stop on force ends the motion as completed when the state asked for it (an explicit
    ``force_threshold``: move until contact), and as a fault (a collision) at the safety force.
    Obstacles of the environment push the hand away with a repulsive field (Khatib's potential
    field, the paper's ref. [35]), the hand orientation kept.
    """

    kind = "transport"

    def __init__(
        self,
        robot,
        waypoints: Sequence[Sequence[float]],
        movement: Movement = Movement.GUARDED,
        *,
        approach=None,
        yaw: float | None = None,
        max_speed: float | None = None,
        force_threshold: float | None = None,
        obstacles: Sequence[Obstacle] = (),
        hand_shape=None,
        hand_first: bool = False,
        kind: str | None = None,
        tolerance: float = 0.004,
        accel: float = 1.0,
    ) -> None:
        if kind:
            self.kind = kind
        super().__init__(robot)
        self.waypoints = [np.asarray(w, dtype=float) for w in waypoints]
        self.movement = movement
        self.approach = approach
        self.yaw = yaw
        self.max_speed = max_speed or SPEEDS[movement]
        self.stop_on_contact = force_threshold is not None
        self.force_threshold = force_threshold or SAFETY_FORCE
        self.obstacles = obstacles
        self.hand_shape = hand_shape
        self.hand_first = hand_first
        self.tolerance = tolerance
        self.accel = accel
        self.force = ForceWatch(robot)
        self.block = BlockWatch(robot, duration=0.51)
        self._index = 0
        self._rot = None
        self._speed = 0.0
        self._best = np.inf
        self._stall = 0

    def start(self) -> None:
        _, rot = self.robot.arm.tcp_pose()
        if self.movement is Movement.CONSTRAINED:
            self._rot = rot.copy()
        else:
            self._rot = hand_rotation(self.approach, self.yaw, rot)
        for point in self.waypoints:
            if not self.robot.arm.reachable(point, self._rot):
                what = "within the constraints" if self.movement is Movement.CONSTRAINED else ""
                self.give_up(f"target {np.round(point, 3).tolist()} is unreachable {what}".strip())
                return
        if self.hand_shape is not None:
            self.robot.hand.preshape(self.hand_shape)
        self.force.reset()
        self.block.reset()
        self.phase = "transport"
        if self.hand_first and self.hand_shape is not None:  # e.g. a push: shape, then move
            self.phase = "hand"

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        if self.phase == "hand":
            if self.robot.hand.is_settled():
                self.force.reset()
                self.block.reset()
                self.phase = "transport"
            return
        if self.force.available and self.force.force() >= self.force_threshold:
            if self.stop_on_contact:
                self.phase = "contact"
                self.finish()
                return
            if self.force.pressing_harder():
                self.give_up(
                    f"collision: wrist force {self.force.force():.1f} N >= "
                    f"{self.force_threshold:g} N"
                )
                return
            # else the press the motion began with is easing off: no collision
        target = self.waypoints[self._index]
        last = self._index == len(self.waypoints) - 1
        # Acceleration bound: the speed limit ramps up from rest.
        self._speed = min(self.max_speed, self._speed + self.accel * self.robot.control_period)
        dist, ang = self.servo_to(target, self._rot, self._speed, extra=self._repulsion())
        if dist < (self.tolerance if last else 0.01) and (not last or ang < 0.05):
            if last:
                if self.hand_shape is None or self.robot.hand.is_settled():
                    self.finish()
                return
            self._index += 1
            self._best = np.inf
            return
        if self.stop_on_contact and not self.force.available and self.block.blocked(self._speed):
            self.phase = "contact"
            self.finish()
            return
        # No progress for 1.5 s (position, and orientation weighted 5 cm/rad): the arm is
        # blocked or at its limits.
        progress = dist + 0.05 * ang
        if progress < self._best - 1e-4:
            self._best, self._stall = progress, 0
        else:
            self._stall += 1
            if self._stall * self.robot.control_period > 1.5:
                self.give_up(f"target not reached: stuck {dist * 100:.1f} cm away")

    def _repulsion(self) -> np.ndarray | None:
        if not self.obstacles:
            return None
        pos, _ = self.robot.arm.tcp_pose()
        push = np.zeros(3)
        influence = 0.08
        for obstacle in self.obstacles:
            centre, half = np.asarray(obstacle.centre), np.asarray(obstacle.half)
            closest = np.clip(pos, centre - half, centre + half)
            away = pos - closest
            d = float(np.linalg.norm(away))
            if 1e-6 < d < influence:
                push += 0.05 * (1.0 / d - 1.0 / influence) * away / d
        return push


class Place(Transport):
    """Eq. 4: over the target, then v = -z (world, constant speed) while ||F|| < F_t.

    The target's height is where the support is expected: the descent runs at ``approach_speed``
    down to ``slow_margin`` above it, then at Eq. 4's constant ``descent_speed``, sensing for
    contact all the way (a support met higher up stops it as well, at the faster speed).
    Contact is read from the wrist F/T where the robot has one, otherwise from the arm's
    proprioception (the descent is blocked). Going more than ``max_extra`` below the expected
    height without contact is a fault.
    """

    kind = "place"

    def __init__(
        self,
        robot,
        waypoints,
        movement=Movement.GUARDED,
        *,
        descent_speed=0.04,
        approach_speed=0.10,
        slow_margin=0.04,
        max_extra=0.10,
        force_threshold=None,
        **kwargs,
    ) -> None:
        super().__init__(robot, waypoints, movement, force_threshold=None, **kwargs)
        self.contact_force = force_threshold or 5.0
        self.descent_speed = descent_speed
        self.approach_speed = max(approach_speed, descent_speed)
        self.slow_margin = slow_margin
        self.max_extra = max_extra
        self._floor = 0.0
        self._slow_from = 0.0
        self._speed_now = descent_speed
        self._down = np.array([0.0, 0.0, -1.0])

    def start(self) -> None:
        target = self.waypoints[-1]
        pos, _ = self.robot.arm.tcp_pose()
        self._floor = float(target[2]) - self.max_extra
        self._slow_from = float(target[2]) + self.slow_margin
        # Go over the target at the present height (or the target's, if higher), then descend.
        self.waypoints = [np.array([target[0], target[1], max(pos[2], target[2])])]
        super().start()
        self.phase = "align"

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        if self.phase != "descend":
            super().tick()
            if self.completed:  # over the target: now Eq. 4
                self.completed = False
                self.phase = "descend"
                self._begin_descent()
            return
        if self._touched():
            self._stop_on_support()
            return
        z = float(self.robot.arm.tcp_pose_views()[0][2])
        if z < self._floor:
            self.give_up("no contact with a support below the place position")
            return
        self._speed_now = self.approach_speed if z > self._slow_from else self.descent_speed
        self.move_along(self._down, self._speed_now)

    # -- how the descent senses the support (Melfa's place reads it otherwise) ----------------

    def _begin_descent(self) -> None:
        """Tare the contact sensing where the descent begins."""
        self.force.reset()
        self.block.reset()

    def _touched(self) -> bool:
        """Whether the descent has met the support: the wrist force, else the arm blocked."""
        if self.force.available:
            return self.force.force() >= self.contact_force
        return self.block.blocked(self._speed_now)

    def _stop_on_support(self) -> None:
        self.finish()


class ProprioPlace(Place):
    """Eq. 4 without a wrist F/T (Melfa): over the target, then v = -z at constant speed while
    the support's push, estimated from the arm's servo efforts (:class:`ArmEffortWatch`), stays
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

    def _begin_descent(self) -> None:
        super()._begin_descent()
        self.effort.reset()
        self._ticks = self._over = 0

    def _touched(self) -> bool:
        """The estimated push over the threshold two ticks in a row, or the descent blocked;
        not read for ``ignore_time`` after the descent begins."""
        self._ticks += 1
        if self._ticks * self.robot.control_period > self.ignore_time:
            push = float(np.dot(self.effort.force(), -self._down))
            self._over = self._over + 1 if push >= self.contact_force else 0
            return self._over >= 2 or self.block.blocked(self._speed_now)
        return False

    def _stop_on_support(self) -> None:
        self.phase = "contact"
        self.robot.arm.reset()  # stop pressing: hold where the arm is
        self.finish()


class Release(Controller):
    """Eq. 5: open the hand slowly; v = -v_z while the opening fingers are pushed back by the
    surface (|F_z| > F_t); then back off to the hand position after release."""

    kind = "release"

    def __init__(
        self,
        robot,
        *,
        retreat: float = 0.10,
        force_threshold: float = 3.0,
        back_speed: float = 0.02,
        open_speed: float | None = None,
    ) -> None:
        super().__init__(robot)
        self.retreat = retreat
        self.force_threshold = force_threshold
        self.back_speed = back_speed
        self.open_speed = open_speed
        self.force = ForceWatch(robot)
        self._back = np.zeros(3)
        self._goal = np.zeros(3)
        self._rot = None

    def start(self) -> None:
        pos, rot = self.robot.arm.tcp_pose()
        self._back[:] = -rot[:, 2]  # against the approach direction
        self._goal[:] = pos + self.retreat * self._back
        self._rot = rot.copy()
        self.force.reset()
        self.robot.hand.open(self.open_speed)
        self.phase = "open"

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        if self.phase == "open":
            if self.force.available and abs(self.force.read()[2]) > self.force_threshold:
                self.move_along(self._back, self.back_speed)
            else:
                self.robot.arm.stop()
            if self.robot.hand.is_settled():
                pos, _ = self.robot.arm.tcp_pose()
                self._goal[:] = pos + self.retreat * self._back
                self.phase = "retreat"
            return
        dist, _ = self.servo_to(self._goal, self._rot, 0.15)
        if dist < 0.005:
            self.finish()


class Slide(Controller):
    """Eq. 6: from a hook preshape, move down onto the object, then towards the target while
    keeping the normal force within [F_min, F_max]:
    v = x_target - x if F_min < ||F|| < F_max; -z if ||F|| <= F_min; +z if ||F|| >= F_max.
    A lateral force of ``force_block`` N or more (the hand frame's x-y: the object is jammed
    against a wall or another object, where sliding friction alone stays below ``force_max``)
    ends the slide as a fault where it is."""

    kind = "slide"

    def __init__(
        self,
        robot,
        target,
        *,
        force_min: float = 2.0,
        force_max: float = 12.0,
        max_speed: float = 0.05,
        approach=None,
        max_descent: float = 0.25,
        force_block: float = 25.0,
    ) -> None:
        super().__init__(robot)
        self.target = np.asarray(target, dtype=float)
        self.force_block = force_block
        self.force_min = force_min
        self.force_max = max(force_max, force_min + 0.5)
        self.max_speed = max_speed
        self.approach = approach
        self.max_descent = max_descent
        self.force = ForceWatch(robot)
        self._v = np.zeros(3)
        self._rot = None
        self._start_z = 0.0
        self._lost = 0

    def start(self) -> None:
        pos, rot = self.robot.arm.tcp_pose()
        self._rot = hand_rotation(self.approach, None, rot)
        self._start_z = float(pos[2])
        self.robot.hand.preshape(Preshape.HOOK)
        self.force.reset()
        self.phase = "descend"

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        pos, _ = self.robot.arm.tcp_pose()
        force = self.force.force()
        if self.phase == "descend":
            if force > self.force_min:
                self.phase = "slide"
            elif self._start_z - pos[2] > self.max_descent:
                self.give_up("slide: found no object below the hand")
                return
            else:
                self.move_along(_DOWN, 0.03)
                return
        self._v[:2] = self.target[:2] - pos[:2]
        dist = float(np.linalg.norm(self._v[:2]))
        if dist < 0.01:
            self.finish()
            return
        f = self.force.value  # read by force() above
        lateral = math.hypot(f[0], f[1])
        if lateral >= self.force_block:
            # the object (or the hook) is jammed against a wall or another object: pressing on
            # only winds the arm's servos up (200 N measured) until the hook slips and flings it
            self.robot.arm.stop()
            self.give_up(
                f"slide: blocked, lateral force {lateral:.0f} N >= {self.force_block:g} N "
                "(the object is against something)"
            )
            return
        vz = 0.0
        if force <= self.force_min:
            vz = -0.02
            self._lost += 1
            if self._lost * self.robot.control_period > 2.0:
                self.give_up("slide: lost contact with the object")
                return
        else:
            self._lost = 0
            if force >= self.force_max:
                vz = 0.02
        speed = min(self.max_speed, 3.0 * dist)
        self._v[:2] *= speed / max(dist, 1e-9)
        self._v[2] = vz
        self._twist[:3] = self._v
        self._twist[3:] = 0.0
        self.robot.arm.set_twist(self._twist, "world")
