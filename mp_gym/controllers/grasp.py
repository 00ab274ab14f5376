"""What the grasp controllers share, and the naive grasp of Sec. 5.1.

The robust grasp of Sec. 4.1 is in :mod:`mp_gym.controllers.robust_grasp`, Melfa's parallel-jaw
grasp in :mod:`mp_gym.controllers.parallel_grasp`, the grasp-state detector in
:mod:`mp_gym.controllers.detector`.

Hand frame (the ``tcp`` site): z is the approach direction, x the axis along which the fingers
oppose each other. Wrenches are the external wrench on the hand, tared at the start of the state.
"""

from __future__ import annotations

import numpy as np

from mp_gym.controllers.base import BlockWatch, Controller, ForceWatch
from mp_gym.vocabulary import Preshape


class GraspBase(Controller):
    """A grasp: preshape the hand, move forward along the approach axis, close.

    The approach starts where the state begins (``forward_travel`` is measured from there);
    contact is a finger's touch (``contact_force`` N), else the wrist's force, else the arm
    blocked (proprioception).
    """

    #: wrist force (N, tared) that counts as a contact
    WRIST_CONTACT_FORCE = 2.0
    #: grip after force adaptation, as a multiple of the hand's default grip force
    ADAPTED_GRIP_RATIO = 1.5

    def __init__(
        self,
        robot,
        *,
        preshape: Preshape = Preshape.PARALLEL,
        pregrasp_size: float | None = None,
        grip_force: float | None = None,
        approach_speed: float = 0.05,
        max_forward: float = 0.10,
        contact_force: float = 0.5,
    ) -> None:
        super().__init__(robot)
        self.preshape = preshape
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
        self.robot.hand.preshape(self.preshape, self.pregrasp_size)
        self.phase = "preshape"

    def forward_travel(self) -> float:
        pos, _ = self.robot.arm.tcp_pose_views()  # read at once: no copy
        return float(np.dot(pos - self._start, self._axis))

    def touching(self) -> bool:
        for value in self.robot.hand.finger_forces().values():  # any(), without a generator
            if value >= self.contact_force:
                return True
        if self.force.available:
            return self.force.force() >= self.WRIST_CONTACT_FORCE
        return self.block.blocked(self.approach_speed)

    def adapted_force(self) -> float:
        """Grip force after force adaptation: the state's, else ``ADAPTED_GRIP_RATIO`` x the
        hand's default."""
        return self.grip_force or self.ADAPTED_GRIP_RATIO * self.robot.hand.grip_force

    def hand_ready(self) -> bool:
        if self.robot.hand.is_settled():
            self.force.reset()
            self.block.reset()
            return True
        return False


class NaiveGrasp(GraspBase):
    """Sec. 5.1: move forward 10 cm or until contact, close each finger until it touches, squeeze
    slightly. No other reaction."""

    kind = "naive_grasp"

    #: the slight extra squeeze: grip as a multiple of the hand's default grip force
    SQUEEZE_RATIO = 1.2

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
            hand.close(self.grip_force or self.SQUEEZE_RATIO * hand.grip_force)
            self.phase = "squeeze"
            return
        if self.phase == "squeeze" and hand.is_settled():
            self.finish()
