"""The blind strategies of the box-emptying task (Sec. 5.2, Fig. 16(a)): they sense no cloud.

- :class:`RandomBlind`: top grasps uniformly at random inside the known box, where the open
  hand fits, and drags off a random wall after every few grasps that lifted nothing. It senses
  nothing, so it cannot tell when the box is empty: as in the paper, "a person" decides the
  end; here that person is the simulator's ground truth (no object in the box), the only
  ground truth any strategy reads.
- :class:`BlindExploration`: a raster over the known box of moves down until contact (the place
  primitive: F/T contact). Proprioception tells the box bottom from an object, since the box
  pose is known: a contact above the bottom is an object, and the approach is generated over the
  contact (the tactile centroid of the touching finger, or the palm). On the bottom, the hand
  moves along the bottom with its fingers (the robust grasp's sliding close) until the tactile
  sensors feel an object. The task ends after a whole pass over the box finds nothing: no grasp
  whose grasping pads met anything but the known bottom and walls
  (:data:`mp_gym.strategies.loop.BOX_TOUCH`). The raster keeps the open fingers' outer faces
  inside the walls (:func:`~mp_gym.strategies.footprint.open_hand_bounds`).
"""

from __future__ import annotations

import numpy as np

from mp_gym.geometry import wrap_roll_deg
from mp_gym.strategies.actions import GUARDED, TRANSIT_Z, Approach, Arm, Outcome
from mp_gym.strategies.base import Strategy
from mp_gym.strategies.footprint import (
    FINGER_REACH,
    SLIDE_MARGIN,
    SLIDE_MAX_HEIGHT,
    SLIDE_STOP,
    WALL_DRAG_TOP,
    hook_press,
    open_hand_bounds,
    wall_drag,
)


class RandomBlind(Strategy):
    """Uniform top grasps inside the known box (roll, then position); a person ends the run.

    The position is drawn where the open hand, at the drawn roll, fits inside the walls
    (:func:`~mp_gym.strategies.footprint.open_hand_bounds`): a top grasp whose fingers land on
    a rim closes on nothing (about half of the draws over the whole box did).

    No top grasp reaches a low object lying against a wall (the pads cannot get between it and
    the wall). So each time ``stir_after`` more grasps in a row have lifted nothing, ``drags``
    drags at one random point of a random wall follow (:func:`~mp_gym.strategies.footprint.
    wall_drag`; one drag moves a marker 0.5 to 2.5 cm): the blind robot stirs the box's edges
    now and then, and keeps grasping in between, as the object left may lie anywhere (a drag
    before every grasp spent 76 of 102 attempts on drags with a speaker in the middle)."""

    name = "random_blind"
    # The grasp's search around a random point is what finds an object there, but its last two
    # retries rarely do: over seeds 0-3 of the Sec. 5 protocol 2 retries instead of 4 emptied
    # every box in 29 % less simulated time (less on every seed), 182 of 200 delivered against
    # 185; 1 retry left a box unemptied on seed 1. On seed 4 it leaves 2 of 10 boxes, 4 retries
    # 1 (a marker along a wall its draws never reach: docs/box_emptying.md).
    grasp_retries = 2

    def __init__(self, rng, *, stir_after: int = 8, drags: int = 3) -> None:
        super().__init__(rng)
        self.stir_after = stir_after
        self.drags = drags
        self._fruitless = 0  # grasps in a row that lifted nothing
        self._stir_due = False
        self._stir: list[Approach] = []  # the drags still to come before the next grasp

    def next_approach(self, arm: Arm) -> Approach | None:
        if not arm.u.in_box():  # "the person": the only ground truth a strategy reads
            return None
        box = arm.u.world.box
        if self._stir_due:
            self._stir_due = False
            lower, upper = np.asarray(box.lower[:2]), np.asarray(box.upper[:2])
            point = self.rng.uniform(lower, upper)
            wall = int(self.rng.integers(4))  # onto a random wall: x low, x high, y low, y high
            point[wall // 2] = (lower, upper)[wall % 2][wall // 2]
            press, target, roll = wall_drag(point, box)
            top = box.lower[2] + WALL_DRAG_TOP
            drag = Approach((*press, top), roll, mode="slide", source="wall_drag", slide_to=target)
            self._stir = [drag] * self.drags
        if self._stir:
            return self._stir.pop()
        yaw = float(self.rng.uniform(-90.0, 90.0))
        lo, hi = open_hand_bounds(box, yaw)
        x, y = self.rng.uniform(lo, np.maximum(lo, hi))
        return Approach((float(x), float(y), TRANSIT_Z), yaw, mode="descend", source="random")

    def feedback(self, approach: Approach, outcome: Outcome) -> None:
        if approach.mode == "slide":
            return
        self._fruitless = 0 if outcome.lifted else self._fruitless + 1
        if self.stir_after > 0 and self._fruitless and self._fruitless % self.stir_after == 0:
            self._stir_due = True


class BlindExploration(Strategy):
    """A raster of moves down to contact over the known box (Fig. 16(a)); an object contact gives
    the approach, a bottom contact starts a move along the bottom (the fingers' sliding close)
    until a tactile contact. Ends after a whole pass finds nothing: no probe lands on an object
    and no sweep's grasping pads meet one.

    Retries over one contact turn the hand's roll by 90 degrees each time (an object too wide
    between the pads one way is grasped across the other). Touches that never lead to a lift
    stop counting as findings after ``give_up`` in a row: the strategy then takes what it keeps
    touching for the box, so a run ends rather than grasping at the same spot for ever.

    Args:
        spacing: metres between the raster's probes.
        retries: approaches over one contact location before the raster moves on.
        bottom_tolerance: a contact this far (m) above the known bottom is an object (bottom
            contacts read within 1 mm; an 18 mm marker rolling under the probe 6-12 mm).
        sweep_bottom: on a bottom contact, sweep the fingers along the bottom (False: probe
            only, the next probe follows).
        give_up: fruitless touches in a row (touched, not lifted) after which touches no longer
            keep the exploration going.
        slide_walls: slide (or drag) an object touched against a wall off it before grasping.
        wall_rows: probe along the walls the raster's open hand does not reach (see
            :meth:`_raster`).
    """

    name = "blind_exploration"
    # Its approaches lie over a contact and its own retries there turn the roll, so the grasp's
    # search after a miss (the next 4 cm offset) only meets neighbours and walls: with the
    # grasp's 4 retries 567 of its 675 grasps in the Sec. 5 protocol ran to the 24 s budget, with
    # one its boxes emptied in less simulated time on each of seeds 0-2; on seed 4 one retry left
    # 1 box of 10 that 4 emptied, too few to choose by (docs/box_emptying.md).
    grasp_retries = 1

    def __init__(
        self,
        rng,
        *,
        spacing: float = 0.04,
        retries: int = 3,
        bottom_tolerance: float = 0.005,
        yaw: float = 0.0,
        sweep_bottom: bool = True,
        give_up: int = 40,
        slide_walls: bool = True,
        wall_rows: bool = True,
    ) -> None:
        super().__init__(rng)
        self.spacing = spacing
        self.retries = retries
        self.bottom_tolerance = bottom_tolerance
        self.yaw = yaw
        self.sweep_bottom = sweep_bottom
        self.give_up = give_up
        self.slide_walls = slide_walls
        self.wall_rows = wall_rows
        self._slides: dict[int, int] = {}  # raster spot -> objects slid off the walls there
        self._grid: list[tuple[float, float]] = []
        self._index = 0
        self._empty_probes = 0
        self._fruitless = 0
        self._here = 0
        self._tries: dict[int, int] = {}

    def _raster(self, box) -> list[tuple[float, float, float, bool]]:
        """The probes of one pass: (x, y, roll, whether to sweep the bottom there). A
        boustrophedon at the strategy's roll (Fig. 16(a)), and with ``wall_rows`` a probe-only
        row along each of the two walls the open hand's narrow side faces: there the fingers'
        lowest links stay 2.3 cm off the wall, so an 18 mm marker lying along it is never
        touched (blind exploration called such boxes empty); the hand turned 90 degrees brings
        a finger's outer face within WALL_CLEARANCE of that wall, onto the marker's top."""
        grid = []
        lo, hi = open_hand_bounds(box, self.yaw)
        xs, ys = self._line(lo[0], hi[0]), self._line(lo[1], hi[1])
        for i, y in enumerate(ys):  # boustrophedon, as Fig. 16(a)
            for x in xs if i % 2 == 0 else xs[::-1]:
                grid.append((float(x), float(y), self.yaw, True))
        along_x = abs(np.sin(np.radians(self.yaw))) < 1e-6  # the narrow side faces the y walls
        if self.wall_rows and (along_x or abs(np.cos(np.radians(self.yaw))) < 1e-6):
            roll = wrap_roll_deg(self.yaw + 90.0)
            lo, hi = open_hand_bounds(box, roll)
            k = 1 if along_x else 0  # the axis across those walls
            first, last = [], []
            for v in self._line(lo[1 - k], hi[1 - k]):
                for row, edge in ((first, lo[k]), (last, hi[k])):
                    p = [0.0, 0.0]
                    p[k], p[1 - k] = float(edge), float(v)
                    row.append((*p, roll, False))
            # the first row before the raster starts, the last one after it ends
            grid = first[::-1] + grid + (last[::-1] if len(ys) % 2 else last)
        return grid

    def _line(self, lo: float, hi: float) -> np.ndarray:
        return np.linspace(lo, hi, max(2, int(np.ceil((hi - lo) / self.spacing)) + 1))

    def restart(self) -> None:
        """Begin a new whole pass (a caller found an object by other means)."""
        self._empty_probes = 0
        self._fruitless = 0

    def next_approach(self, arm: Arm) -> Approach | None:
        box = arm.u.world.box
        if not self._grid:
            self._grid = self._raster(box)
        floor = box.lower[2]
        bottom_tcp = floor + FINGER_REACH
        while self._empty_probes < len(self._grid):
            self._here = self._index % len(self._grid)
            x, y, roll, sweep = self._grid[self._here]
            self._index += 1
            arm.move((x, y, TRANSIT_Z), roll)
            z = arm.descend_until_contact((x, y), floor, roll)
            if z is None:  # no contact in reach (cannot happen over a bottom): next probe
                arm.move((x, y, TRANSIT_Z), roll)
                self._empty_probes += 1
                continue
            cx, cy = self._contact_xy(arm)
            on_wall = not box.contains((cx, cy, 0.0), margin=-0.002, xy_only=True)
            if z > bottom_tcp + self.bottom_tolerance and not on_wall:
                # proprioception: above the known bottom and inside the known walls, an
                # object: approach over the contact, as far as the open fingers stay off the
                # walls, the roll turned on each retry here
                if self._fruitless < self.give_up:
                    self._empty_probes = 0
                else:
                    self._empty_probes += 1
                yaw = wrap_roll_deg(roll + 90.0 * (self._tries.get(self._here, 0) % 2))
                lo, hi = open_hand_bounds(box, yaw)
                gx = float(np.clip(cx, lo[0], hi[0]))
                gy = float(np.clip(cy, lo[1], hi[1]))
                arm.move((x, y, z + 0.03), roll, movement=GUARDED)
                top = z - FINGER_REACH  # the open fingertips touched its top
                plan = self._slide_plan(box, (cx, cy), (gx, gy), top)
                if plan is not None:
                    self._slides[self._here] = self._slides.get(self._here, 0) + 1
                    press, target, hook_roll = plan
                    return Approach(
                        (*press, top), hook_roll, mode="slide", source="slide", slide_to=target
                    )
                return Approach((gx, gy, z + 0.03), yaw, source="object_contact")
            if on_wall or not (sweep and self.sweep_bottom):  # the box, or probe only here
                arm.move((x, y, TRANSIT_Z), roll)
                self._empty_probes += 1
                continue
            # the bottom: move along it with the fingers until a tactile contact (the grasp)
            self._empty_probes += 1
            return Approach(
                (x, y, z), roll, mode="here", always_counts=False, source="bottom_sweep"
            )
        self.gave_up = self._fruitless >= self.give_up
        return None

    def _slide_plan(self, box, contact, grasp, top: float):
        """An object touched so near a wall that the grasp, kept inside the walls, lands 2 cm
        or more off the contact: slide it off the wall by as much (the hook pressing it at the
        contact, as near as the hand's footprint keeps off the rims), twice at most per raster
        spot (since an object was last lifted), if it is low; dragged off the wall
        (:func:`~mp_gym.strategies.footprint.wall_drag`) where the hook cannot press it there.
        None: grasp it where it is."""
        move = np.subtract(grasp, contact)
        distance = float(np.hypot(*move))
        low = top - box.lower[2] <= SLIDE_MAX_HEIGHT
        if not self.slide_walls or distance < 0.02 or not low:
            return None
        slides = self._slides.get(self._here, 0)
        roll, press = hook_press(contact, move, box)
        if float(np.hypot(*(press - contact))) > 0.015:
            # the palm cannot reach its top: drag it off the wall with the folded fingers, a
            # few cm a drag, four times at most per raster spot
            return wall_drag(contact, box) if slides < 4 else None
        if slides >= 2:
            return None
        target = press + move * (1.0 + (SLIDE_MARGIN + SLIDE_STOP) / distance)
        return (float(press[0]), float(press[1])), (float(target[0]), float(target[1])), roll

    def _contact_xy(self, arm: Arm) -> tuple[float, float]:
        """Where the hand touched: the force-weighted tactile centroid of the touching fingers,
        or the palm's position when only the wrist F/T felt it."""
        tactile = arm.u.robot.sensors.tactile()
        points = [c for force, c in tactile.values() if force >= 0.3 and np.all(np.isfinite(c))]
        pos = arm.tcp()
        if points:
            c = np.mean(points, axis=0)
            return float(c[0]), float(c[1])
        return float(pos[0]), float(pos[1])

    def feedback(self, approach: Approach, outcome: Outcome) -> None:
        if approach.mode == "slide":  # the object moved: look for it here again, a new pass
            self._empty_probes = 0
            self._index = max(self._index - 1, 0)
            return
        if outcome.lifted:
            self._fruitless = 0
            self._empty_probes = 0
            self._tries[self._here] = 0
            # what blocked a slide may have been this object: the slides may try again
            self._slides.clear()
            return
        if not (outcome.touched or approach.source == "object_contact"):
            return  # a sweep that met nothing
        self._fruitless += 1
        if outcome.touched and self._fruitless < self.give_up:
            self._empty_probes = 0  # the fingers met an object
        tries = self._tries.get(self._here, 0)
        if tries < self.retries:
            # the object is still about here: probe this spot again before moving on
            self._tries[self._here] = tries + 1
            self._index = max(self._index - 1, 0)
        else:
            self._tries[self._here] = 0
