"""Melfa's grasp (Table 5 of the paper): parallel jaws with tactile force adaptation only."""

from __future__ import annotations

from mp_gym.controllers.grasp import _GraspBase


class ParallelGrasp(_GraspBase):
    """Table 5 (Melfa): move forward until contact, close the jaws, then force adaptation only
    (squeeze until both jaws read the grip force). Success when the jaws hold the object."""

    kind = "grasp"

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
            hand.close(self.adapted_force())
            self.phase = "force_adaptation"
            return
        if self.phase == "force_adaptation" and hand.is_settled():
            self.finish()
