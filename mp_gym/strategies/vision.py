"""The vision strategy of the box-emptying task (Sec. 5.2).

The head depth camera's cloud, a pass-through filter on the box bounds, the background (box floor
and walls) removed, segments (:func:`mp_gym.perception.box_segments`); the centroid of a random
segment approached from the top, the hand's roll across the segment's narrow axis. Ends when no
segment is left. Beyond the paper, the random segment is drawn among those the open hand can
grasp with its fingers inside the walls and landing beside it, not on a neighbour's top (the
cloud's height map, :class:`mp_gym.perception.HeightMap`, and
:func:`~mp_gym.strategies.footprint.fingers_clear`), so an object lying against a wall or hemmed
in waits until the others are out or it has moved; when none can be, a low one is slid off the
wall with the slide primitive (the hook pressing its top, Eq. 6) and the box looked at again.
Segments are split where two objects' tops meet in a valley (a watershed on the height map), not
only where heights step.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mp_gym.geometry import wrap_roll_deg
from mp_gym.perception import HeightMap, Segment, box_segments, point_cloud
from mp_gym.seeding import stream
from mp_gym.strategies.actions import Approach, Arm, Outcome
from mp_gym.strategies.base import Strategy
from mp_gym.strategies.blind import BlindExploration
from mp_gym.strategies.footprint import (
    FINGER_REACH,
    PAD_HALF_OPENING,
    SLIDE_MAX_HEIGHT,
    clear_of_walls,
    fingers_clear,
    slide_off_walls,
    wall_drag,
)


class Vision(Strategy):
    """The depth cloud segmented inside the box; a random object's centroid from the top.

    Beyond the paper, it remembers where its grasps failed (what it sensed: not lifted): a
    segment grasped in vain before is grasped differently next time, the hand turned 90 degrees
    where the segment's length fits between the pads, else the grasp moved along its length
    (``shift`` m, alternately either way), so that one bad grasp of an object is not repeated.

    The head camera cannot see a low object lying against the near walls (an 18 mm marker
    behind a 7 cm wall). So when the cloud shows no segment, the box is felt for what the
    camera misses before it is called empty (``feel_hidden``): a probe-only pass of the blind
    exploration's raster (moves down to contact), an object it touches grasped over the contact.

    When no segment can be grasped with the open fingers inside the walls (``slide_walls``), a
    low one (top at most SLIDE_MAX_HEIGHT above the floor) is slid off the walls instead
    (:func:`~mp_gym.strategies.footprint.slide_off_walls`, twice at most at one place; the
    slide counts as an attempt): a speaker lying flat 1 cm from a wall has no grasp a finger
    fits beside. One whose top the palm cannot reach there (an 18 mm marker along a wall) is
    dragged off the wall instead (:func:`~mp_gym.strategies.footprint.wall_drag`, four times
    at most at one place). The counts start again whenever an object is lifted out: a slide
    another object blocked may go through now.
    """

    name = "vision"

    def __init__(
        self,
        rng,
        *,
        clearance: float = 0.015,
        shift: float = 0.025,
        feel_hidden: bool = True,
        slide_walls: bool = True,
    ) -> None:
        super().__init__(rng)
        self.clearance = clearance
        self.shift = shift
        self.feel_hidden = feel_hidden
        self.slide_walls = slide_walls
        self._slid: list[tuple[float, float]] = []  # segment centres (m) slid off the walls
        self.last_segments: list[Segment] = []
        self._failed: list[tuple[float, float]] = []  # segment centres (m) not lifted
        self._centre = (0.0, 0.0)  # the segment of the last approach
        self._touch: BlindExploration | None = None
        self._feeling = False  # the last approach came from the touch pass

    def next_approach(self, arm: Arm) -> Approach | None:
        def look() -> Approach | None:
            arm.view()
            return self.choose(point_cloud(arm.u.robot), arm.u.world.box)

        self._feeling = False
        approach = look()
        if approach is not None or not self.feel_hidden:
            return approach
        if self._touch is None:
            # a stream of its own: the touch pass's draws never shift the segment choices
            self._touch = BlindExploration(
                stream(self.rng, "strategy.vision.touch"), sweep_bottom=False
            )
        approach = self._touch.next_approach(arm)
        self._feeling = approach is not None
        if approach is None:  # nothing felt; the probes may have moved an object into view
            approach = look()
            if approach is not None:
                self._touch.restart()
        self.gave_up = approach is None and self._touch.gave_up
        return approach

    def choose(self, points: np.ndarray, box) -> Approach | None:
        """The approach from a depth cloud taken at the view pose (None: no segment left).
        A random segment among those whose grasp keeps the open fingers inside the walls and
        off the neighbours' tops; else among those inside the walls; else any segment, and
        then a low one is slid off the walls first."""
        segments = box_segments(points, box)
        self.last_segments = segments
        if not segments:
            return None
        grasps = [self._grasp_of(s, box) for s in segments]
        heights = HeightMap(points, box)
        clear = [g for g in grasps if g[3] and fingers_clear(heights, g[1], g[2], box)]
        pool = clear or [g for g in grasps if g[3]] or grasps
        centre, chosen, (x, y), fits = pool[int(self.rng.integers(len(pool)))]
        self._centre = centre
        if not fits and self.slide_walls:
            # no segment the open hand fits beside: slide a low one off the walls it lies
            # against (the hook on its top), then look again; twice at most at one place
            move, limit = slide_off_walls(chosen, box), 2
            low = chosen.top - box.lower[2] <= SLIDE_MAX_HEIGHT
            if move is None:
                # too near a wall for the palm to press its top: drag it off with the folded
                # fingers, a few cm a drag
                move, limit = wall_drag(chosen.centroid[:2], box), 4
            if move is not None and low and self._near(self._slid, centre) < limit:
                (px, py), target, roll = move
                self._slid.append(centre)
                return Approach(
                    (px, py, chosen.top),
                    roll,
                    mode="slide",
                    source="slide",
                    slide_to=target,
                )
        z = chosen.top + FINGER_REACH + self.clearance
        return Approach((x, y, float(z)), chosen.yaw, source="cluster")

    def _grasp_of(self, segment: Segment, box):
        """(segment centre, the segment as grasped, grasp centre xy, whether the open fingers
        fit inside the walls): turned or moved along its length after misses there; turned
        90 degrees when only that fits."""
        centre = (float(segment.centroid[0]), float(segment.centroid[1]))
        misses = self._misses_near(centre)
        turnable = segment.length < 2 * PAD_HALF_OPENING - 0.01
        chosen = segment
        if misses and misses % 2 == 1 and turnable:
            chosen = _turned(segment)
        elif misses:
            a = np.radians(segment.yaw + 90.0)  # along the length
            k = (misses + 1) // 2
            offset = (1 if k % 2 else -1) * min(self.shift * k, segment.length / 4)
            moved = segment.centroid + offset * np.array([np.cos(a), np.sin(a), 0.0])
            chosen = replace(segment, centroid=moved)
        xy, fits = clear_of_walls(chosen, box)
        if not fits and not misses and turnable:
            turned = _turned(segment)
            xy_t, fits_t = clear_of_walls(turned, box)
            if fits_t:
                chosen, xy, fits = turned, xy_t, True
        return centre, chosen, xy, fits

    def _misses_near(self, xy) -> int:
        return self._near(self._failed, xy)

    @staticmethod
    def _near(places, xy, radius: float = 0.03) -> int:
        return sum(np.hypot(xy[0] - fx, xy[1] - fy) < radius for fx, fy in places)

    def feedback(self, approach: Approach, outcome: Outcome) -> None:
        if self._feeling:
            self._touch.feedback(approach, outcome)
        elif outcome.lifted:
            # a slide another object blocked may go through now (vision's seed 1 run 1 spent
            # its four drags at the marker with the can under the hook's far fingers, then
            # grasped at the marker in vain until the attempt bound)
            self._slid.clear()
        elif approach.mode != "slide":
            self._failed.append(self._centre)


def _turned(segment: Segment) -> Segment:
    """The segment grasped across its length (the hand turned 90 degrees)."""
    return replace(segment, yaw=wrap_roll_deg(segment.yaw + 90.0), width=segment.length)
