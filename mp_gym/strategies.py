"""Approach-vector strategies of the box-emptying task (Sec. 5.2, Fig. 14-17) and the pick and place
loop that executes them with the env's primitives.

A strategy proposes the next :class:`Approach` (a top grasp: where the hand starts, its roll, and
whether it must first move down until contact) from what the robot senses, and says when it is
done. :func:`empty_box` runs the loop of Fig. 14 until the strategy is done or the attempt bound
is reached, and counts the attempts per object removed.

- :class:`RandomBlind`: top grasps uniformly at random inside the known box. It senses nothing,
  so it cannot tell when the box is empty: as in the paper, "a person" decides the end; here that
  person is the simulator's ground truth (no object in the box), the only ground truth any
  strategy reads.
- :class:`BlindExploration`: a raster over the known box of moves down until contact (the place
  primitive: F/T contact). Proprioception tells the box bottom from an object, since the box
  pose is known: a contact above the bottom is an object, and the approach is generated over the
  contact (the tactile centroid of the touching finger, or the palm). On the bottom, the hand
  moves along the bottom with its fingers (the robust grasp's sliding close) until the tactile
  sensors feel an object. The task ends after a whole pass over the box finds nothing: no grasp
  whose grasping pads met anything but the known bottom and walls (:data:`BOX_TOUCH`). The
  raster keeps the open fingers' outer faces inside the walls.
- :class:`Vision`: the head depth camera's cloud, a pass-through filter on the box bounds, the
  background (box floor and walls) removed, clusters; the centroid of a random cluster approached
  from the top, the hand's roll across the cluster's narrow axis. Ends when no cluster is left.
  Beyond the paper, the random cluster is drawn among those the open hand can grasp with its
  fingers inside the walls and landing beside it, not on a neighbour's top (the cloud's height
  map, :class:`HeightMap`), so an object lying against a wall or hemmed in waits until the
  others are out or it has moved; when none can be, a low one is slid off the wall with the
  slide primitive (the hook pressing its top, Eq. 6) and the box looked at again. Clusters are
  split where two objects' tops meet in a valley (a watershed on the height map), not only
  where heights step.

Ground truth in the loop (:func:`empty_box`) is read for the record only (objects remaining per
attempt, the box emptied), never to decide an approach.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from mp_gym.envs.spaces import MAX_YAW_DEG, to_normalised
from mp_gym.perception import wrap_roll_deg
from mp_gym.seeding import stream

#: Primitive indices of the env's action space (mp_gym.envs.spaces.PRIMITIVE_LIST).
MOVE, TRANSPORT, PLACE, SLIDE, GRASP, RELEASE = 0, 1, 2, 4, 5, 6
FREE, GUARDED = 0, 1
CYLINDRICAL, HOOK = 2, 4
#: Height (m) of the tool centre point when moving across the cell: clears the tallest object.
TRANSIT_Z = 0.30
#: Open fingertips reach this far (m) below the tool centre point (the Tombatossals README).
FINGER_REACH = 0.038
#: Where the depth camera's view of the box is clear of the arm (tool centre point, roll deg).
VIEW_POSE = ((-0.22, -0.18, TRANSIT_Z), 45.0)
#: Half-size (m) of the open hand's footprint along the opposition axis (outer faces of the
#: fingers' collision geoms) and the half opening between the pads, from the Tombatossals model
#: (tests/test_box_empty.py measures them on it).
HAND_HALF_SPAN = 0.072
PAD_HALF_OPENING = 0.048
#: Half-width (m) of the open hand's footprint across the opposition axis (the second finger's
#: knuckle and links; the first finger's reach 0.036).
HAND_HALF_WIDTH = 0.040
#: How far (m) inside the known walls the open fingers' outer faces are kept: 4 mm, plus the
#: arm's position error at a guarded contact (up to 3-4 mm), so that a probe at the raster's edge
#: lands on the bottom and not on the wall's rim with a finger's proximal link.
WALL_CLEARANCE = 0.008
#: A grasping-pad contact this far (m) from the known box bottom and walls is an object.
BOX_TOUCH = 0.012
#: How far (m) below a segment's top the open fingers must reach beside it for a grasp (the
#: pads close on its side, not on its neighbours).
FINGER_DEPTH = 0.02
#: How much farther (m) than its grasp needs a segment is slid off the walls.
SLIDE_MARGIN = 0.005
#: The slide primitive stops within 1 cm of its target (mp_gym.controllers.motion.Slide): its
#: target lies this much (m) beyond where the press point must get to.
SLIDE_STOP = 0.01
#: Segments whose top is at most this high (m) above the box floor are slid off a wall (the
#: hook presses their top); a taller one would tip over, and is grasped where it stands.
SLIDE_MAX_HEIGHT = 0.07
#: Above the tray's centre; placed until contact, then released.
TRAY_XY = (0.0, 0.14)


@dataclass(frozen=True)
class Approach:
    """A top-grasp approach vector: the tool centre point (world, m) where the grasp starts, the
    hand's roll (deg, hand x = the fingers' opposition axis, from world x) and how the hand gets
    there (``mode``)."""

    position: tuple[float, float, float]
    yaw: float = 0.0
    #: "above": move there, then grasp; "descend": from above, move down until contact, then
    #: grasp; "here": grasp from where the hand is (it is there already); "slide": no grasp,
    #: the hook presses the object's top at ``position`` and slides it to ``slide_to``.
    mode: str = "above"
    #: Whether this grasp counts as an attempt whatever it touches (False: only when the fingers
    #: close on something, i.e. the exploration found an object).
    always_counts: bool = True
    source: str = ""
    slide_to: tuple[float, float] | None = None


@dataclass
class Outcome:
    """What the robot senses of an attempt (no ground truth)."""

    touched: bool  # the fingers closed on something (tactile: a grasping pad's contact)
    lifted: bool  # held stable after the lift (tactile and finger joints)
    contact_z: float | None = None  # tool centre point height of the descent's contact
    events: list[str] = field(default_factory=list)


# -- the robot's moves with env primitives -----------------------------------------------------


def env_action(**action) -> dict:
    """The env's Dict action from one given in metres (``position``) and degrees (``yaw``).

    Here ``yaw`` is the top-down hand's roll as the strategies measure it, the opposition axis
    counter-clockwise from world x seen from above; the env's yaw turns the hand about its
    approach axis, which points down: the same angle with the opposite sign
    (:func:`mp_gym.perception.grasp_roll_deg`)."""
    if "position" in action:
        action["position"] = to_normalised(np.asarray(action["position"], dtype=float))
    if "yaw" in action:
        action["yaw"] = np.array([np.clip(-action["yaw"] / MAX_YAW_DEG, -1, 1)], np.float32)
    return action


def reach_and_grasp(approach: Approach) -> list[dict]:
    """An "above" approach's primitives (metres, degrees): over it at the transit height, down
    guarded, grasp."""
    x, y, z = approach.position
    over = {"primitive": MOVE, "movement": FREE, "preshape": CYLINDRICAL, "yaw": approach.yaw}
    return [
        {**over, "position": (x, y, max(z, TRANSIT_Z))},
        {**over, "position": (x, y, z), "movement": GUARDED},
        {"primitive": GRASP, "preshape": CYLINDRICAL},
    ]


def lift(x: float, y: float, yaw: float) -> dict:
    """Up to the transit height, guarded, the hand's roll kept (a motion primitive without a
    yaw turns the hand to roll 0, twisting the grasped object among the others): held after it
    means lifted."""
    return {"primitive": TRANSPORT, "position": (x, y, TRANSIT_Z), "movement": GUARDED, "yaw": yaw}


def deliver(yaw: float) -> tuple[dict, dict]:
    """Carry a held object over the tray and put it down until contact (then release), the
    roll of the grasp kept (turning the wrist in the carry swings the object in the hand)."""
    return (
        {"primitive": TRANSPORT, "position": (*TRAY_XY, TRANSIT_Z), "movement": FREE, "yaw": yaw},
        {"primitive": PLACE, "position": (*TRAY_XY, 0.12), "movement": GUARDED, "yaw": yaw},
    )


def lifted_by(info: dict) -> bool:
    """Whether the lift's step ended held: success with the grasp stable."""
    return info.get("event") == "success" and "grasp_stable" in info.get("events", ())


def grasped_by(env, info: dict) -> bool:
    """Whether a grasp's step closed stable (the detector, or a ``grasp_stable`` on the way); a
    lift after one that did not never held in the BoxEmpty planner's runs."""
    stable = env.unwrapped.factory.detector.stable()
    return bool(stable or "grasp_stable" in info.get("events", ()))


class Arm:
    """The env primitives of Fig. 14 for one env (``env.unwrapped`` of BoxEmpty)."""

    def __init__(self, env) -> None:
        self.env = env
        self.u = env.unwrapped
        self.steps = 0

    def step(self, **action) -> dict:
        self.steps += 1
        _, _, _, _, info = self.env.step(env_action(**action))
        return info

    def tcp(self) -> np.ndarray:
        return self.u.robot.arm.tcp_pose()[0].copy()

    def move(self, xyz, yaw=None, movement=FREE, preshape=CYLINDRICAL) -> dict:
        action = {"primitive": MOVE, "position": xyz, "movement": movement, "preshape": preshape}
        if yaw is not None:
            action["yaw"] = yaw
        return self.step(**action)

    def descend_until_contact(self, xy, floor_z: float, yaw: float) -> float | None:
        """Move down from the present height, the hand at roll ``yaw``, until the wrist F/T
        feels a contact (the place primitive, Eq. 4); the tool centre point height at the
        contact, None without one."""
        target = (xy[0], xy[1], floor_z + FINGER_REACH + 0.09)
        info = self.step(primitive=PLACE, position=target, movement=GUARDED, yaw=yaw)
        return float(self.tcp()[2]) if info["event"] == "success" else None

    def open_and_retreat(self) -> None:
        self.step(primitive=RELEASE)

    def view(self) -> None:
        xyz, yaw = VIEW_POSE
        self.move(xyz, yaw)


# -- perception for the vision strategy ----------------------------------------------------------


@dataclass(frozen=True)
class Segment:
    centroid: np.ndarray  # (3,)
    top: float
    yaw: float  # deg: roll that puts the opposition axis across the segment's narrow axis
    width: float  # extent (m) of its points along that opposition axis
    count: int
    length: float = 0.0  # extent (m) across it, along the footprint's major axis


def box_segments(
    points: np.ndarray,
    box,
    *,
    wall_margin: float = 0.012,
    floor_margin: float = 0.006,
    height: float = 0.40,
    cell: float = 0.01,
    max_step: float = 0.006,
    saddle: float | None = 0.004,
    min_points: int = 12,
) -> list[Segment]:
    """Objects in the box from a world-frame depth cloud.

    Pass-through filter on the box's inner bounds (shrunk by ``wall_margin``: the walls' inner
    faces are background) from ``floor_margin`` above the box floor (the floor is background) up
    to ``height``; then a height map of ``cell`` grid cells (each cell's highest point), split
    into objects: neighbouring cells (8-connected) belong together when their heights differ by
    at most ``max_step``, and, unlike plain connected components
    (:func:`mp_gym.perception.clusters`), two hills joined by a valley are two objects. Cells are
    flooded from the highest down (a watershed); where two regions meet, they merge only when
    the lower one's peak rises less than ``saddle`` above the meeting cell (depth noise on one
    flat top), so a lying glass against a sponge, whose sides slope smoothly into each other, is
    two segments. ``saddle=None``: no valley splits (region growing on ``max_step`` only).
    """
    lo = np.array(
        [box.lower[0] + wall_margin, box.lower[1] + wall_margin, box.lower[2] + floor_margin]
    )
    hi = np.array([box.upper[0] - wall_margin, box.upper[1] - wall_margin, height])
    pts = points[np.all((points >= lo) & (points <= hi), axis=1)]
    if len(pts) == 0:
        return []
    ij = np.floor((pts[:, :2] - lo[:2]) / cell).astype(int)
    cells: dict[tuple[int, int], list[int]] = {}
    for k, key in enumerate(map(tuple, ij)):
        cells.setdefault(key, []).append(k)
    top = {c: float(pts[v, 2].max()) for c, v in cells.items()}
    parent: dict[int, int] = {}
    peak: dict[int, float] = {}

    def find(r: int) -> int:
        while parent[r] != r:
            parent[r] = parent[parent[r]]
            r = parent[r]
        return r

    label: dict[tuple[int, int], int] = {}
    for c in sorted(cells, key=lambda c: -top[c]):  # flood from the highest cells down
        near = {
            find(label[n])
            for n in ((c[0] + dx, c[1] + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1))
            if n in label and abs(top[n] - top[c]) <= max_step
        }
        if not near:
            parent[len(parent)] = len(parent)
            label[c] = len(parent) - 1
            peak[label[c]] = top[c]
            continue
        best = max(near, key=lambda r: peak[r])
        for r in near - {best}:
            if saddle is None or peak[r] - top[c] < saddle:
                parent[r] = best  # a noise bump on the same surface, not another object
        label[c] = best
    regions: dict[int, list[tuple[int, int]]] = {}
    for c, r in label.items():
        regions.setdefault(find(r), []).append(c)
    found = []
    for members in sorted(regions.values(), key=lambda m: -max(top[c] for c in m)):
        index = [k for c in members for k in cells[c]]
        if len(index) < min_points:
            continue
        group = pts[index]
        xy = group[:, :2] - group[:, :2].mean(axis=0)
        # principal axes of the footprint: the fingers close across the narrow one
        _, vecs = np.linalg.eigh(xy.T @ xy)
        minor = vecs[:, 0]
        yaw = wrap_roll_deg(np.degrees(np.arctan2(minor[1], minor[0])))
        along, across = xy @ minor, xy @ vecs[:, 1]
        width = float(along.max() - along.min()) + cell / 2
        length = float(across.max() - across.min()) + cell / 2
        found.append(
            Segment(group.mean(axis=0), float(group[:, 2].max()), yaw, width, len(index), length)
        )
    return found


# -- strategies ----------------------------------------------------------------------------------


class Strategy:
    name = ""

    def __init__(self, rng: np.random.Generator | int | np.random.SeedSequence) -> None:
        #: the strategy's own generator: the one given, or the ``strategy.<name>`` stream of a
        #: seed (:mod:`mp_gym.seeding`), never shared with the env's streams
        self.rng = (
            rng if isinstance(rng, np.random.Generator) else stream(rng, f"strategy.{self.name}")
        )
        #: Set when the strategy ends while it still senses something it could not lift (the
        #: blind exploration's ``give_up``): the run ended, the box need not be empty.
        self.gave_up = False

    def next_approach(self, arm: Arm) -> Approach | None:
        """The next approach, or None when the strategy decides the box is empty."""
        raise NotImplementedError

    def feedback(self, approach: Approach, outcome: Outcome) -> None:
        """What the attempt sensed."""


class RandomBlind(Strategy):
    """Uniform top grasps inside the known box (position and roll); a person ends the run."""

    name = "random_blind"

    def __init__(self, rng, *, margin: float = 0.02) -> None:
        super().__init__(rng)
        self.margin = margin

    def next_approach(self, arm: Arm) -> Approach | None:
        if not arm.u.in_box():  # "the person": the only ground truth a strategy reads
            return None
        box = arm.u.world.box
        lo = np.asarray(box.lower[:2]) + self.margin
        hi = np.asarray(box.upper[:2]) - self.margin
        x, y = self.rng.uniform(lo, hi)
        yaw = float(self.rng.uniform(-90.0, 90.0))
        return Approach((float(x), float(y), TRANSIT_Z), yaw, mode="descend", source="random")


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
    """

    name = "blind_exploration"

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
    ) -> None:
        super().__init__(rng)
        self.spacing = spacing
        self.retries = retries
        self.bottom_tolerance = bottom_tolerance
        self.yaw = yaw
        self.sweep_bottom = sweep_bottom
        self.give_up = give_up
        self.slide_walls = slide_walls
        self._slides: dict[int, int] = {}  # raster spot -> objects slid off the walls there
        self._grid: list[tuple[float, float]] = []
        self._index = 0
        self._empty_probes = 0
        self._fruitless = 0
        self._here = 0
        self._tries: dict[int, int] = {}

    def _bounds(self, box, yaw: float) -> tuple[np.ndarray, np.ndarray]:
        """Where the tool centre point may be with roll ``yaw`` so that the open hand's
        footprint (HAND_HALF_SPAN along its x, HAND_HALF_WIDTH across) stays WALL_CLEARANCE
        inside the known walls and the fingertips land on the bottom, not on a wall."""
        along_x = abs(wrap_roll_deg(yaw)) < 45
        half = np.array(
            [HAND_HALF_SPAN, HAND_HALF_WIDTH] if along_x else [HAND_HALF_WIDTH, HAND_HALF_SPAN]
        )
        return (
            np.asarray(box.lower[:2]) + half + WALL_CLEARANCE,
            np.asarray(box.upper[:2]) - half - WALL_CLEARANCE,
        )

    def _raster(self, box) -> list[tuple[float, float]]:
        lo, hi = self._bounds(box, self.yaw)
        xs = np.linspace(lo[0], hi[0], max(2, int(np.ceil((hi[0] - lo[0]) / self.spacing)) + 1))
        ys = np.linspace(lo[1], hi[1], max(2, int(np.ceil((hi[1] - lo[1]) / self.spacing)) + 1))
        grid = []
        for i, y in enumerate(ys):  # boustrophedon, as Fig. 16(a)
            for x in xs if i % 2 == 0 else xs[::-1]:
                grid.append((float(x), float(y)))
        return grid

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
            x, y = self._grid[self._here]
            self._index += 1
            arm.move((x, y, TRANSIT_Z), self.yaw)
            z = arm.descend_until_contact((x, y), floor, self.yaw)
            if z is None:  # no contact in reach (cannot happen over a bottom): next probe
                arm.move((x, y, TRANSIT_Z), self.yaw)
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
                yaw = wrap_roll_deg(self.yaw + 90.0 * (self._tries.get(self._here, 0) % 2))
                lo, hi = self._bounds(box, yaw)
                gx = float(np.clip(cx, lo[0], hi[0]))
                gy = float(np.clip(cy, lo[1], hi[1]))
                arm.move((x, y, z + 0.03), self.yaw, movement=GUARDED)
                top = z - FINGER_REACH  # the open fingertips touched its top
                plan = self._slide_plan(box, (cx, cy), (gx, gy), top)
                if plan is not None:
                    self._slides[self._here] = self._slides.get(self._here, 0) + 1
                    press, target, roll = plan
                    return Approach(
                        (*press, top), roll, mode="slide", source="slide", slide_to=target
                    )
                return Approach((gx, gy, z + 0.03), yaw, source="object_contact")
            if on_wall or not self.sweep_bottom:  # the box itself: next probe
                arm.move((x, y, TRANSIT_Z), self.yaw)
                self._empty_probes += 1
                continue
            # the bottom: move along it with the fingers until a tactile contact (the grasp)
            self._empty_probes += 1
            return Approach(
                (x, y, z), self.yaw, mode="here", always_counts=False, source="bottom_sweep"
            )
        self.gave_up = self._fruitless >= self.give_up
        return None

    def _slide_plan(self, box, contact, grasp, top: float):
        """An object touched so near a wall that the grasp, kept inside the walls, lands 2 cm
        or more off the contact: slide it off the wall by as much (the hook pressing it at the
        contact, as near as the hand's footprint keeps off the rims), twice at most per raster
        spot, if it is low. None: grasp it where it is."""
        move = np.subtract(grasp, contact)
        distance = float(np.hypot(*move))
        low = top - box.lower[2] <= SLIDE_MAX_HEIGHT
        if not self.slide_walls or distance < 0.02 or not low:
            return None
        if self._slides.get(self._here, 0) >= 2:
            return None
        roll, press = hook_press(contact, move, box)
        if float(np.hypot(*(press - contact))) > 0.015:  # the press would miss the object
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
    (:func:`slide_off_walls`, twice at most at one place; the slide counts as an attempt):
    a speaker lying flat 1 cm from a wall has no grasp a finger fits beside.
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
        from mp_gym.perception import point_cloud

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
        clear = [g for g in grasps if g[3] and heights.fingers_clear(g[1], g[2], box)]
        pool = clear or [g for g in grasps if g[3]] or grasps
        centre, chosen, (x, y), fits = pool[int(self.rng.integers(len(pool)))]
        self._centre = centre
        if not fits and self.slide_walls:
            # no segment the open hand fits beside: slide a low one off the walls it lies
            # against (the hook on its top), then look again; twice at most at one place
            move = slide_off_walls(chosen, box)
            low = chosen.top - box.lower[2] <= SLIDE_MAX_HEIGHT
            if move is not None and low and self._near(self._slid, centre) < 2:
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
        elif approach.mode != "slide" and not outcome.lifted:
            self._failed.append(self._centre)


class HeightMap:
    """The highest point (m) of a depth cloud per ``cell`` grid cell over the box's inside,
    its bottom included: where the open fingers would land."""

    def __init__(self, points: np.ndarray, box, cell: float = 0.01) -> None:
        self.lo = np.asarray(box.lower[:2], dtype=float)
        self.cell = cell
        hi = np.asarray(box.upper[:2])
        inside = points[np.all((points[:, :2] >= self.lo) & (points[:, :2] <= hi), axis=1)]
        self.top: dict[tuple[int, int], float] = {}
        for key, z in zip(
            map(tuple, np.floor((inside[:, :2] - self.lo) / cell).astype(int)),
            inside[:, 2].tolist(),
            strict=True,
        ):
            if z > self.top.get(key, -np.inf):
                self.top[key] = z

    def at(self, xy) -> float | None:
        """The cell's highest point, None where the camera saw nothing."""
        return self.top.get(tuple(np.floor((np.asarray(xy) - self.lo) / self.cell).astype(int)))

    def fingers_clear(self, segment: Segment, xy, box) -> bool:
        """Whether the open fingers' columns beside a grasp of ``segment`` centred at ``xy``
        (each side's fingers, PAD_HALF_OPENING to HAND_HALF_SPAN out along the opposition axis,
        3 cm to either side across it) are free down to FINGER_DEPTH below its top (or to the
        bottom, for a lower object): no neighbour's top the fingers would land on. Cells the
        camera did not see count as free."""
        a = np.radians(segment.yaw)
        axis = np.array([np.cos(a), np.sin(a)])
        cross = np.array([-axis[1], axis[0]])
        floor = box.lower[2]
        depth = max(floor + 0.005, segment.top - FINGER_DEPTH) + 0.005
        centre = np.asarray(xy, dtype=float)
        for side in (1.0, -1.0):
            for out in np.linspace(PAD_HALF_OPENING + 0.004, HAND_HALF_SPAN - 0.004, 3):
                for across in np.linspace(-0.03, 0.03, 7):
                    h = self.at(centre + side * out * axis + across * cross)
                    if h is not None and h > depth:
                        return False
        return True


def _turned(segment: Segment) -> Segment:
    """The segment grasped across its length (the hand turned 90 degrees)."""
    return replace(segment, yaw=wrap_roll_deg(segment.yaw + 90.0), width=segment.length)


def clear_of_walls(segment: Segment, box) -> tuple[tuple[float, float], bool]:
    """The grasp centre shifted along the opposition axis, away from a wall the open fingers
    would land on, as far as the object stays between the pads; and whether that is enough
    (both finger sides' outer faces inside the walls)."""
    c = np.asarray(segment.centroid[:2], dtype=float)
    a = np.radians(segment.yaw)
    axis = np.array([np.cos(a), np.sin(a)])
    room = max(0.0, PAD_HALF_OPENING - segment.width / 2 - 0.004)
    lo = np.asarray(box.lower[:2]) + WALL_CLEARANCE
    hi = np.asarray(box.upper[:2]) - WALL_CLEARANCE
    shift = 0.0
    for sign in (1.0, -1.0):  # each finger side's outer face must stay inside the walls
        tip = c + sign * HAND_HALF_SPAN * axis
        over = np.maximum(tip - hi, 0.0) + np.minimum(tip - lo, 0.0)
        for k in range(2):
            if abs(axis[k]) > 0.3 and over[k] != 0.0:
                need = -over[k] / axis[k]  # metres along the axis that bring that face inside
                shift = need if abs(need) > abs(shift) else shift
    c = c + float(np.clip(shift, -room, room)) * axis
    return (float(c[0]), float(c[1])), bool(abs(shift) <= room)


def hook_press(point, move, box) -> tuple[float, np.ndarray]:
    """The hand's roll for sliding an object by ``move`` (its long side along the wall the
    object moves off) and the press point nearest ``point`` where the hook's footprint (that
    of the open hand: the folded fingers' proximal links reach as far) stays WALL_CLEARANCE
    off the walls' rims."""
    roll = 0.0 if abs(move[1]) >= abs(move[0]) else 90.0
    half = [HAND_HALF_SPAN, HAND_HALF_WIDTH] if roll == 0.0 else [HAND_HALF_WIDTH, HAND_HALF_SPAN]
    margin = np.array(half) + WALL_CLEARANCE
    lower, upper = np.asarray(box.lower[:2]) + margin, np.asarray(box.upper[:2]) - margin
    return roll, np.clip(np.asarray(point, dtype=float), lower, upper)


def slide_off_walls(
    segment: Segment, box
) -> tuple[tuple[float, float], tuple[float, float], float] | None:
    """How to slide a segment the open hand does not fit beside off the walls: where the hook
    presses its top, where the press point goes (the object's centre moved so far that its
    grasp across its narrow axis fits) and the hand's roll (its long side along the wall the
    object moves off): :func:`hook_press`, and 5 mm inside the object's top as the camera sees
    it. None when the object is clear of the walls already, or too close to them to press its
    top."""
    c = np.asarray(segment.centroid[:2], dtype=float)
    a = np.radians(segment.yaw)
    axis = np.abs([np.cos(a), np.sin(a)])
    cross = axis[::-1]
    lower, upper = np.asarray(box.lower[:2]), np.asarray(box.upper[:2])
    extent = HAND_HALF_SPAN * axis + HAND_HALF_WIDTH * cross + WALL_CLEARANCE + SLIDE_MARGIN
    lo, hi = lower + extent, upper - extent
    target = np.where(lo <= hi, np.clip(c, lo, hi), (lower + upper) / 2)
    move = target - c
    if float(np.hypot(*move)) < 0.01:
        return None
    roll, press = hook_press(c, move, box)
    half = axis * segment.width / 2 + cross * segment.length / 2  # the object's half extent
    if np.any(np.abs(press - c) > half - 0.005):
        return None
    target = press + move * (1.0 + SLIDE_STOP / float(np.hypot(*move)))
    return (float(press[0]), float(press[1])), (float(target[0]), float(target[1])), roll


STRATEGIES = {cls.name: cls for cls in (RandomBlind, BlindExploration, Vision)}


# -- the pick and place loop (Fig. 14) ------------------------------------------------------------


def attempt(arm: Arm, approach: Approach) -> Outcome:
    """Approach, grasp, lift; if held, carry to the tray, place and release; else open."""
    x, y, _ = approach.position
    yaw = approach.yaw
    if approach.mode == "slide":
        return slide(arm, approach)
    box = arm.u.world.box
    floor = box.lower[2]
    contact = None
    if approach.mode == "descend":
        arm.move((x, y, TRANSIT_Z), yaw)
        contact = arm.descend_until_contact((x, y), floor, yaw)
    steps = reach_and_grasp(approach)
    if approach.mode == "above":
        for action in steps[:-1]:
            arm.step(**action)
    info = arm.step(**steps[-1])
    # tactile: held, or a grasping pad met something that is not the known box (the fingers'
    # stop alone does not tell an object from fingers curled onto the bottom or a wall)
    detector = arm.u.factory.detector
    touched = (
        detector.stable()
        or "grasp_stable" in info["events"]
        or any(
            c[2] > floor + BOX_TOUCH and box.contains(c, BOX_TOUCH, xy_only=True)
            for c in detector.grip_contacts()
        )
    )
    info = arm.step(**lift(x, y, yaw))
    lifted = lifted_by(info)
    events = list(info["events"])
    if lifted:
        for action in deliver(yaw):
            arm.step(**action)
    arm.open_and_retreat()
    arm.move((*arm.tcp()[:2], TRANSIT_Z), yaw)
    return Outcome(touched=bool(touched), lifted=bool(lifted), contact_z=contact, events=events)


def slide_steps(approach: Approach) -> list[dict]:
    """A "slide" approach's primitives (metres, degrees) up to the slide itself: over the
    object with the hook preshaped, down guarded, then the slide primitive (Eq. 6): the palm
    pressed on the object's top and moved to ``slide_to`` within the force band."""
    x, y, top = approach.position
    hook = {"primitive": MOVE, "preshape": HOOK, "yaw": approach.yaw}
    return [
        {**hook, "position": (x, y, TRANSIT_Z), "movement": FREE},
        # the folded fingers end about at the palm, 6 cm above the tool centre point
        {**hook, "position": (x, y, top + 0.06), "movement": GUARDED},
        {"primitive": SLIDE, "position": (*approach.slide_to, top), "yaw": approach.yaw},
    ]


def slide(arm: Arm, approach: Approach) -> Outcome:
    """Slide an object (:func:`slide_steps`), then straight up with the hook kept."""
    *reach, push = slide_steps(approach)
    for action in reach:
        arm.step(**action)
    info = arm.step(**push)
    arm.move((*arm.tcp()[:2], TRANSIT_Z), approach.yaw, preshape=HOOK)  # opening would kick it
    return Outcome(touched=info["event"] == "success", lifted=False, events=list(info["events"]))


def empty_box(
    env, strategy: Strategy, *, max_attempts: int = 150, max_primitives: int = 6000
) -> dict:
    """Run the pick and place loop until the strategy is done or a bound is reached.

    Returns per run: ``attempts_by_remaining`` (objects in the box when the attempts were made ->
    attempts until that number dropped), ``attempts``, ``emptied``, ``stopped`` (why it ended:
    ``strategy_done``, ``strategy_gave_up`` (:attr:`Strategy.gave_up`), ``attempt_bound`` or
    ``primitive_bound``),
    ``delivered`` and ``primitives``. The record reads the ground truth (``in_box``); the
    strategy does not (but for the random-blind "person").
    """
    u = env.unwrapped
    arm = Arm(env)
    counts: dict[int, int] = {}
    remaining = len(u.in_box())
    current = 0
    attempts = 0
    slides = 0
    stopped = "strategy_done"
    while True:
        if attempts >= max_attempts:
            stopped = "attempt_bound"
            break
        if arm.steps >= max_primitives:
            stopped = "primitive_bound"
            break
        approach = strategy.next_approach(arm)
        if approach is None:
            stopped = "strategy_gave_up" if strategy.gave_up else "strategy_done"
            break
        outcome = attempt(arm, approach)
        strategy.feedback(approach, outcome)
        slides += approach.mode == "slide"
        if approach.always_counts or outcome.touched or outcome.lifted:
            attempts += 1
            current += 1
        now = len(u.in_box())
        if now < remaining:
            counts[remaining] = current  # levels skipped at once (two objects out) get none
            remaining, current = now, 0
    return {
        "attempts_by_remaining": {str(k): v for k, v in sorted(counts.items(), reverse=True)},
        "attempts": attempts,
        "emptied": not u.in_box(),
        "left_in_box": len(u.in_box()),
        "delivered": len(u.in_tray()),
        "stopped": stopped,
        "primitives": arm.steps,
        "slides": slides,
    }
