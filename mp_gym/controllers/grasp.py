"""Grasp controllers: the robust grasp of Sec. 4.1, the naive grasp of Sec. 5.1 and the
grasp-state detector (Melfa's parallel-jaw grasp is in :mod:`mp_gym.controllers.parallel_grasp`).

Hand frame (the ``tcp`` site): z is the approach direction, x the axis along which the fingers
oppose each other. Wrenches are the external wrench on the hand, tared at the start of the state.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mp_gym.controllers.base import BlockWatch, Controller, ForceWatch


class GraspDetector:
    """Is an object held? Read from tactile contacts and finger joint angles (Sec. 4.1).

    Stable: at least one finger on each side of the opposition in contact with at least
    ``min_force`` N, and the hand not closed on itself (aperture above ``min_aperture``).
    ``grasp_lost`` is the debounced negation, so one noisy tick does not end a transport.
    """

    def __init__(
        self,
        robot,
        sides: Sequence[Sequence[str]],
        *,
        min_force: float = 0.3,
        min_aperture: float = 0.004,
        debounce: int = 3,
    ) -> None:
        self.robot = robot
        self.sides = tuple(tuple(side) for side in sides)
        self.min_force = min_force
        self.min_aperture = min_aperture
        self.debounce = debounce
        self._misses = 0
        self._tick_time = -1.0
        self._stable = False

    def stable(self) -> bool:
        # Cached per control tick: several conditions may ask within one tick.
        now = self.robot.data.time
        if now != self._tick_time:
            self._tick_time = now
            forces = self.robot.hand.finger_forces()
            self._stable = (
                all(any(forces[f] >= self.min_force for f in side) for side in self.sides)
                and self.robot.hand.aperture() > self.min_aperture
            )
            self._misses = 0 if self._stable else self._misses + 1
        return self._stable

    def lost(self) -> bool:
        self.stable()
        return self._misses >= self.debounce


class _GraspBase(Controller):
    def __init__(
        self,
        robot,
        *,
        preshape: str = "parallel",
        pregrasp_size: float | None = None,
        grip_force: float | None = None,
        approach_speed: float = 0.05,
        max_forward: float = 0.10,
        contact_force: float = 0.5,
    ) -> None:
        super().__init__(robot)
        self.preshape_name = preshape
        self.pregrasp_size = pregrasp_size
        self.grip_force = grip_force
        self.approach_speed = approach_speed
        self.max_forward = max_forward
        self.contact_force = contact_force
        self.force = ForceWatch(robot)
        self.block = BlockWatch(robot)
        self._start = np.zeros(3)
        self._axis = np.zeros(3)  # approach direction, world

    def start(self) -> None:
        pos, rot = self.robot.arm.tcp_pose()
        self._start[:] = pos
        self._axis[:] = rot[:, 2]
        self.robot.hand.preshape(self.preshape_name, self.pregrasp_size)
        self.phase = "preshape"

    def forward_travel(self) -> float:
        return float(np.dot(self.robot.arm.tcp_pose()[0] - self._start, self._axis))

    def touching(self) -> bool:
        forces = self.robot.hand.finger_forces()
        if any(value >= self.contact_force for value in forces.values()):
            return True
        if self.force.available:
            return self.force.force() >= 2.0
        return self.block.blocked(self.approach_speed)

    def adapted_force(self) -> float:
        """Grip force after force adaptation: the state's, else 1.5 x the hand's default."""
        return self.grip_force or 1.5 * self.robot.hand.grip_force

    def hand_ready(self) -> bool:
        if self.robot.hand.is_settled():
            self.force.reset()
            self.block.reset()
            return True
        return False


class NaiveGrasp(_GraspBase):
    """Sec. 5.1: move forward 10 cm or until contact, close each finger until it touches, squeeze
    slightly. No other reaction."""

    kind = "naive_grasp"

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        hand = self.robot.hand
        if self.phase == "preshape":
            if self.hand_ready():
                self.phase = "approach"
            return
        if self.phase == "approach":
            if self.touching() or self.forward_travel() >= self.max_forward:
                self.robot.arm.stop()
                hand.close()
                self.phase = "close"
            else:
                self.move_along(self._axis, self.approach_speed)
            return
        if self.phase == "close" and hand.is_settled():
            hand.close(self.grip_force or 1.2 * hand.grip_force)  # the slight extra squeeze
            self.phase = "squeeze"
            return
        if self.phase == "squeeze" and hand.is_settled():
            self.finish()


class RobustGrasp(_GraspBase):
    """Sec. 4.1: the reactive grasp of Tombatossals (arm, wrist F/T, tactile).

    Phases:
      - alignment (Eq. 1): move forward; on a contact with a torque about the hand's y axis above
        T_t, back off and move sideways towards the contact (v = +-v_x - v_z), until the contact
        is balanced (|T_y| <= T_t). The same law on T_x corrects along y (the paper's Eq. 1 only
        names y; the hand's x axis is the opposition axis).
      - sliding grasp (Eq. 2): close the fingers while keeping light contact with the support:
        v = -v_z if F_z <= -F_t, 0 if |F_z| < F_t, v_z if F_z >= F_t.
      - finger lost: if only one side of the hand touches when the fingers stop, open, shift
        towards the contacts and retry.
      - force adaptation: squeeze harder; success when the object is still held.
    """

    kind = "robust_grasp"

    def __init__(
        self,
        robot,
        *,
        detector: GraspDetector,
        torque_threshold: float = 0.08,
        force_z_threshold: float = 2.0,
        lateral_speed: float = 0.03,
        max_retries: int = 2,
        **kwargs,
    ) -> None:
        super().__init__(robot, **kwargs)
        self.detector = detector
        self.torque_threshold = torque_threshold
        self.force_z_threshold = force_z_threshold
        self.lateral_speed = lateral_speed
        self.max_retries = max_retries
        self.retries = 0
        self.alignments = 0  # control ticks spent correcting (read by tests and timelines)
        self._v = np.zeros(6)
        self._phase_ticks = 0

    def _hand_twist(self, vx: float, vy: float, vz: float) -> None:
        self._v[:] = (vx, vy, vz, 0.0, 0.0, 0.0)
        self.robot.arm.set_twist(self._v, "hand")

    def _enter(self, phase: str) -> None:
        self.phase = phase
        self._phase_ticks = 0

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        self._phase_ticks += 1
        hand = self.robot.hand
        period = self.robot.control_period
        if self.phase == "preshape":
            if self.hand_ready():
                self._enter("alignment")
            return
        if self.phase == "alignment":
            wrench = self.force.read()
            t_x, t_y = wrench[3], wrench[4]
            if not self.touching():
                if self.forward_travel() >= self.max_forward:
                    self._close()
                else:
                    self._hand_twist(0.0, 0.0, self.approach_speed)
                return
            big_y = abs(t_y) > self.torque_threshold
            big_x = abs(t_x) > self.torque_threshold
            if (big_x or big_y) and self._phase_ticks * period < 4.0:
                self.alignments += 1
                vx = np.sign(t_y) * self.lateral_speed if big_y else 0.0
                vy = -np.sign(t_x) * self.lateral_speed if big_x else 0.0
                self._hand_twist(vx, vy, -0.5 * self.approach_speed)
                return
            self._close()
            return
        if self.phase == "sliding_grasp":
            f_z = self.force.read()[2]
            if f_z <= -self.force_z_threshold:
                self._hand_twist(0.0, 0.0, -0.02)
            elif f_z >= self.force_z_threshold:
                self._hand_twist(0.0, 0.0, 0.02)
            else:
                self.robot.arm.stop()
            if hand.is_settled() and self._phase_ticks > 2:
                self.robot.arm.stop()
                self._check_fingers()
            return
        if self.phase == "finger_lost":
            dist, _ = self.servo_to(self._shift_goal, None, 0.05)
            if hand.is_settled() and dist < 0.003:
                self.force.reset()
                self.block.reset()
                self._start[:] = self.robot.arm.tcp_pose()[0]
                self._enter("alignment")
            return
        if self.phase == "force_adaptation" and hand.is_settled() and self._phase_ticks > 2:
            self.finish()

    def _close(self) -> None:
        self.robot.arm.stop()
        self.robot.hand.close()
        self._enter("sliding_grasp")

    def _check_fingers(self) -> None:
        forces = self.robot.hand.finger_forces()
        touching = [
            any(forces[f] >= self.detector.min_force for f in side) for side in self.detector.sides
        ]
        if all(touching) or not any(touching) or self.retries >= self.max_retries:
            self.robot.hand.close(self.adapted_force())
            self._enter("force_adaptation")
            return
        # Finger lost: only one side holds. Open, shift towards the contacts, retry.
        self.retries += 1
        tactile = self.robot.sensors.tactile()
        points = [
            c
            for f, (force, c) in tactile.items()
            if force >= self.detector.min_force and np.all(np.isfinite(c))
        ]
        pos, rot = self.robot.arm.tcp_pose()
        shift = np.zeros(3)
        if points:
            offset = np.mean(points, axis=0) - pos
            lateral = offset - np.dot(offset, rot[:, 2]) * rot[:, 2]
            norm = float(np.linalg.norm(lateral))
            shift = lateral / norm * min(norm, 0.03) if norm > 1e-6 else shift
        self._shift_goal = pos + shift - 0.02 * rot[:, 2]
        self.robot.hand.preshape(self.preshape_name, self.pregrasp_size)
        self._enter("finger_lost")
