"""Melfa's grasp (Table 5 of the paper): parallel jaws with tactile force adaptation only, and
the arm's proprioceptive contact sensing it shares with Melfa's place (no wrist F/T)."""

from __future__ import annotations

import numpy as np

from mp_gym.controllers.base import ArmEffortWatch
from mp_gym.controllers.grasp import GraspBase


class ParallelGrasp(GraspBase):
    """Table 5 (Melfa): move forward until contact, close the jaws, force adaptation. Success
    when the jaws have settled on the object with the adapted grip.

    Phases (``phase``; the sequence is kept in ``phase_log``):
      - approach: move along the approach axis until a jaw touches, something pushes back on the
        hand (the palm on the object's top: ``palm_force`` read from the arm's servos, as
        Melfa's place does; then back off ``palm_clearance`` and close), the arm is blocked, or
        ``max_forward`` is travelled. Its default, 15 cm, is longer than the paper's 10 cm:
        Melfa's palm is 70 mm above its tcp, so from an approach 10 cm above an object's top
        the jaws would end up holding only its top 2 cm (a bottle by its cap: 10 of 20 lost).
      - probe: one jaw pressed (``landing_force``) while the other feels nothing, the jaws still
        open: either that jaw's tip came down on the object's top (the object lies under it), or
        the fingertips reached the support with the hand slightly tilted. Press on slowly for
        ``probe_depth``: if the other jaw touches too, it is the support (``clear``); if not, the
        jaw is on the object (``recentre``).
      - recentre: back off ``lift`` and shift ``recentre_step`` along the jaw axis towards the
        landed jaw, then approach again (at most ``max_retries`` times). Closing on the rim would
        pinch nothing. This reaction to a landed jaw is the grasp's only arm correction: Melfa
        has no alignment (Eq. 1) and no sliding grasp (Eq. 2), which need the wrist F/T.
      - clear: the fingertips are on the support: back off ``clearance`` so they do not drag on
        it while closing.
      - close: close the jaws with the saturated servo (the PG70's rated 200 N, 100 N per jaw),
        or with the state's ``grip_force`` N per jaw; the coupled jaws centre the object.
      - force_adaptation: hold the grip ``hold_time`` with the jaws settled (the readings settle
        after the object is pushed into place), then finish; the grasp-stable condition (both
        jaws in contact, the jaws not closed on themselves) decides the transition.

    The grip is never lowered after the saturated close: dropping from 200 N to a light grip
    made one jaw lose contact for a few ticks just as the grasp ended (measured: 2 of 10
    pick-and-place seeds and 3 of 10 grasp-robustness seeds failed that way).
    """

    kind = "grasp"

    def __init__(
        self,
        robot,
        *,
        landing_force: float = 3.0,
        quiet_force: float = 0.3,
        probe_depth: float = 0.004,
        probe_speed: float = 0.01,
        recentre_step: float = 0.015,
        lift: float = 0.02,
        clearance: float = 0.003,
        max_retries: int = 2,
        hold_time: float = 0.1,
        palm_force: float = 5.0,
        palm_clearance: float = 0.005,
        ignore_time: float = 0.15,
        max_forward: float = 0.15,
        **kwargs,
    ) -> None:
        super().__init__(robot, max_forward=max_forward, **kwargs)
        self.palm_force = palm_force
        self.palm_clearance = palm_clearance
        self.ignore_time = ignore_time
        self.effort = ArmEffortWatch(robot) if robot is not None else None
        self._pushed = 0
        self.landing_force = landing_force
        self.quiet_force = quiet_force
        self.probe_depth = probe_depth
        self.probe_speed = probe_speed
        self.recentre_step = recentre_step
        self.lift = lift
        self.clearance = clearance
        self.max_retries = max_retries
        self.hold_time = hold_time
        self.retries = 0
        self.phase_log: list[str] = []
        self._goal = np.zeros(3)
        self._hold = 0
        self._open_aperture = 0.0
        self._landed: str | None = None
        self._probe_from = 0.0
        self._phase_ticks = 0

    def _enter(self, phase: str) -> None:
        self.phase = phase
        self.phase_log.append(phase)
        self._phase_ticks = 0
        if phase == "approach":
            self.effort.reset()
            self._pushed = 0

    def start(self) -> None:
        super().start()
        self.retries = 0
        self.phase_log[:] = ["preshape"]

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        hand = self.robot.hand
        self._phase_ticks += 1
        if self.phase == "preshape":
            if self.hand_ready():
                self._open_aperture = hand.aperture()
                self._enter("approach")
            return
        if self.phase == "approach":
            landed = self._landed_jaw()
            if landed is not None and self.retries < self.max_retries:
                self._landed = landed
                self._probe_from = self.forward_travel()
                self._enter("probe")
            elif self._palm_pushed():
                self._back_off(self.palm_clearance)
            elif self.touching() or self.forward_travel() >= self.max_forward:
                self._close()
            else:
                self.move_along(self._axis, self.approach_speed)
            return
        if self.phase == "probe":
            forces = hand.finger_forces()
            others = [v for f, v in forces.items() if f != self._landed]
            if any(v >= self.quiet_force for v in others):  # on the support
                self._back_off(self.clearance)
            elif self.forward_travel() - self._probe_from >= self.probe_depth:
                self._recentre(self._landed)
            else:
                self.move_along(self._axis, self.probe_speed)
            return
        if self.phase in ("recentre", "clear"):
            dist, _ = self.servo_to(self._goal, None, 0.05)
            if dist < 0.001 or self._phase_ticks * self.robot.control_period > 1.5:
                self.robot.arm.stop()
                if self.phase == "clear":
                    self._close()
                else:
                    self.block.reset()
                    self._enter("approach")
            return
        if self.phase == "close" and hand.is_settled():
            self._hold = 0
            self._enter("force_adaptation")
            return
        if self.phase == "force_adaptation" and hand.is_settled():
            self._hold += 1
            if self._hold * self.robot.control_period >= self.hold_time:
                self.finish()

    def _palm_pushed(self) -> bool:
        """Something pushes the hand back along the approach (2 ticks over ``palm_force``)."""
        if self._phase_ticks * self.robot.control_period <= self.ignore_time:
            return False
        push = -float(np.dot(self.effort.force(), self._axis))
        self._pushed = self._pushed + 1 if push >= self.palm_force else 0
        return self._pushed >= 2

    def _back_off(self, distance: float) -> None:
        self.robot.arm.stop()
        pos, _ = self.robot.arm.tcp_pose()
        self._goal[:] = pos - distance * self._axis
        self._enter("clear")

    def _close(self) -> None:
        self.robot.arm.stop()
        # hand.close takes the jaw servo's force, the sum of both jaws' on Melfa; None
        # saturates the servo: the rated grip
        grip = self.grip_force
        self.robot.hand.close(2.0 * grip if grip else None)
        self._enter("close")

    # -- a jaw landing on the object ---------------------------------------------------------

    def _landed_jaw(self) -> str | None:
        """The jaw pressed on something while the other feels nothing, the jaws still open."""
        if self.robot.hand.aperture() < 0.9 * self._open_aperture:
            return None
        forces = self.robot.hand.finger_forces()
        hard = [f for f, v in forces.items() if v >= self.landing_force]
        quiet = [f for f, v in forces.items() if v < self.quiet_force]
        if len(hard) == 1 and len(quiet) == len(forces) - 1:
            return hard[0]
        return None

    def _recentre(self, jaw: str) -> None:
        """Back off and shift along the jaw axis towards ``jaw`` (the object lies under it)."""
        self.retries += 1
        self.robot.arm.stop()
        pos, _ = self.robot.arm.tcp_pose()
        pads = self.robot.hand.pad_centres()
        mine = pads[jaw]
        others = [centre for f, centre in pads.items() if f != jaw]
        towards = mine - np.mean(others, axis=0) if others else mine - pos
        towards -= np.dot(towards, self._axis) * self._axis
        norm = float(np.linalg.norm(towards))
        towards = towards / norm if norm > 1e-6 else np.zeros(3)
        self._goal[:] = pos - self.lift * self._axis + self.recentre_step * towards
        self._enter("recentre")
