"""The grasp-state detector: is an object held, read from the hand's tactile pads and finger
joints (Sec. 4.1). The factories' ``grasp_stable`` / ``grasp_lost`` conditions read it, and the
robust grasp asks it whether its fingers hold the object.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np


class GraspDetector:
    """Is an object held? Read from tactile contacts and finger joint angles (Sec. 4.1).

    Stable: at least one finger on each side of the opposition in contact with at least
    ``min_force`` N, and the hand not closed on itself (aperture above ``min_aperture``).

    ``grasp_lost`` is a detected loss: it holds once a grasp that the detector read as stable
    since the hand last opened (or was preshaped) has not been stable for ``debounce_time``
    seconds, so one noisy tick does not end a transport, and a hand that never held anything
    loses nothing. The memory spans states and ``env.step`` calls; :meth:`reset` clears it.
    """

    #: What the detector remembers between ticks (:mod:`mp_gym.robot.state`)
    EPISODE_STATE: ClassVar[tuple[str, ...]] = ("_misses", "_tick_time", "_stable", "_held_since")

    def __init__(
        self,
        robot,
        sides: Sequence[Sequence[str]],
        *,
        min_force: float = 0.3,
        min_aperture: float = 0.004,
        debounce_time: float = 0.03,
    ) -> None:
        self.robot = robot
        self.sides = tuple(tuple(side) for side in sides)
        self.min_force = min_force
        self.min_aperture = min_aperture
        self.debounce_ticks = robot.ticks(debounce_time)
        # each finger's grasping-pad sensors among its touch sensors (the rest: fingertip pads)
        self._grip_mask = {
            f.name: np.array(
                [not f.grasp_sensors or s in f.grasp_sensors for s in f.touch_sensors], dtype=bool
            )
            for f in robot.spec.fingers
        }
        self.reset()

    def reset(self) -> None:
        """Forget what was read (a new episode: the hand holds nothing)."""
        self._misses = 0
        self._tick_time = -1.0
        self._stable = False
        self._held_since: int | None = None  # the hand's opening count when it last held

    def pads(self) -> dict[str, tuple[float, float]]:
        """Finger -> (grasping-pad force, fingertip-pad force), N, from the tactile sensors."""
        out = {}
        for name, raw in self.robot.sensors.tactile_raw().items():
            mask = self._grip_mask[name]
            out[name] = (float(raw[mask].sum()), float(raw[~mask].sum()))
        return out

    def grip_contacts(self) -> list[np.ndarray]:
        """World tactile centroids of the fingers whose grasping (inner) pads feel something:
        where the closed fingers met an object, held or not (fingertips on a support do not
        count)."""
        tactile = self.robot.sensors.tactile()
        return [
            tactile[name][1]
            for name, (grip, _) in self.pads().items()
            if grip >= self.min_force and np.all(np.isfinite(tactile[name][1]))
        ]

    def stable(self) -> bool:
        # Cached per control tick: several conditions may ask within one tick.
        now = self.robot.data.time
        if now != self._tick_time:
            self._tick_time = now
            hand = self.robot.hand
            self._stable = (
                self._every_side_pressed(hand.finger_forces())
                and hand.aperture() > self.min_aperture
            )
            self._misses = 0 if self._stable else self._misses + 1
            # the contacts outlast an opening for a few ticks: held again only once it is done
            # (else a release's first ticks re-armed the loss that its opening then fired)
            if self._stable and not hand.opening():
                self._held_since = hand.openings
        return self._stable

    def _every_side_pressed(self, forces: dict[str, float]) -> bool:
        """Whether a finger on each side presses with ``min_force`` or more: all(any(...)) as
        loops, without the three generators a tick would make (1.1 -> 0.2 us)."""
        for side in self.sides:
            for finger in side:
                if forces[finger] >= self.min_force:
                    break
            else:
                return False
        return True

    def held(self) -> bool:
        """Whether a stable grasp was read since the hand last opened."""
        self.stable()
        return self._held_since == self.robot.hand.openings

    def lost(self) -> bool:
        """The abstract ``grasp_lost`` outside a grasp state (see the class docstring)."""
        return self.held() and self._misses >= self.debounce_ticks
