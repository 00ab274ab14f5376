"""The open hand's footprint over the known box: where the strategies' grasps and slides fit.

The Tombatossals hand, open, seen from above: fingers whose outer faces reach
:data:`HAND_HALF_SPAN` either way along the opposition axis and :data:`HAND_HALF_WIDTH` across
it, pads :data:`PAD_HALF_OPENING` apart from the centre, fingertips :data:`FINGER_REACH` below
the tool centre point (tests/test_strategies.py measures them on the model). From these and the
box's known walls: where the tool centre point may go (:func:`open_hand_bounds`), a grasp moved
off a wall (:func:`clear_of_walls`), whether the fingers land beside a segment rather than on a
neighbour (:func:`fingers_clear`), and how the hook slides an object off a wall
(:func:`hook_press`, :func:`slide_off_walls`). Rolls are counter-clockwise seen from above
(:mod:`mp_gym.geometry`).
"""

from __future__ import annotations

import numpy as np

from mp_gym.geometry import wrap_roll_deg
from mp_gym.perception import HeightMap, Segment

#: Open fingertips reach this far (m) below the tool centre point (the Tombatossals README).
FINGER_REACH = 0.038
#: Half-size (m) of the open hand's footprint along the opposition axis (outer faces of the
#: fingers' collision geoms) and the half opening between the pads, from the Tombatossals model
#: (tests/test_strategies.py measures them on it).
HAND_HALF_SPAN = 0.072
PAD_HALF_OPENING = 0.048
#: Half-width (m) of the open hand's footprint across the opposition axis (the second finger's
#: knuckle and links; the first finger's reach 0.036).
HAND_HALF_WIDTH = 0.040
#: How far (m) inside the known walls the open fingers' outer faces are kept: 4 mm, plus the
#: arm's position error at a guarded contact (up to 3-4 mm), so that a probe at the raster's edge
#: lands on the bottom and not on the wall's rim with a finger's proximal link.
WALL_CLEARANCE = 0.008
#: How far (m) below a segment's top the open fingers must reach beside it for a grasp (the
#: pads close on its side, not on its neighbours).
FINGER_DEPTH = 0.02
#: How much farther (m) than its grasp needs a segment is slid off the walls.
SLIDE_MARGIN = 0.005
#: The slide primitive stops within 1 cm of its target (mp_gym.controllers.motion.Slide): its
#: target lies this much (m) beyond where the press point must get to.
SLIDE_STOP = 0.01
#: How far (m) a drag off a wall moves the hook (:func:`wall_drag`): a marker lying against a
#: wall follows by 0.5 to 2.5 cm a drag (measured on the model), so it takes a few.
WALL_DRAG = 0.06
#: The height (m) above the box floor from which a drag's hook goes down to contact (the slide
#: primitive's descent): below the rims, above a low object's top.
WALL_DRAG_TOP = 0.02
#: Segments whose top is at most this high (m) above the box floor are slid off a wall (the
#: hook presses their top); a taller one would tip over, and is grasped where it stands.
SLIDE_MAX_HEIGHT = 0.07


def open_hand_bounds(box, roll: float) -> tuple[np.ndarray, np.ndarray]:
    """Where the tool centre point may be with roll ``roll`` so that the open hand's footprint
    (HAND_HALF_SPAN along its x, HAND_HALF_WIDTH across) stays WALL_CLEARANCE inside the known
    walls and the fingertips land on the bottom, not on a wall (the footprint turned by the
    roll: its axis-aligned half extents)."""
    a = np.radians(wrap_roll_deg(roll))
    c, s = abs(np.cos(a)), abs(np.sin(a))
    half = np.array(
        [c * HAND_HALF_SPAN + s * HAND_HALF_WIDTH, s * HAND_HALF_SPAN + c * HAND_HALF_WIDTH]
    )
    return (
        np.asarray(box.lower[:2]) + half + WALL_CLEARANCE,
        np.asarray(box.upper[:2]) - half - WALL_CLEARANCE,
    )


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


def fingers_clear(heights: HeightMap, segment: Segment, xy, box) -> bool:
    """Whether the open fingers' columns beside a grasp of ``segment`` centred at ``xy`` (each
    side's fingers, PAD_HALF_OPENING to HAND_HALF_SPAN out along the opposition axis, 3 cm to
    either side across it) are free in the cloud's ``heights`` down to FINGER_DEPTH below its
    top (or to the bottom, for a lower object): no neighbour's top the fingers would land on.
    Cells the camera did not see count as free."""
    a = np.radians(segment.yaw)
    axis = np.array([np.cos(a), np.sin(a)])
    cross = np.array([-axis[1], axis[0]])
    floor = box.lower[2]
    depth = max(floor + 0.005, segment.top - FINGER_DEPTH) + 0.005
    centre = np.asarray(xy, dtype=float)
    for side in (1.0, -1.0):
        for out in np.linspace(PAD_HALF_OPENING + 0.004, HAND_HALF_SPAN - 0.004, 3):
            for across in np.linspace(-0.03, 0.03, 7):
                h = heights.at(centre + side * out * axis + across * cross)
                if h is not None and h > depth:
                    return False
    return True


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


def wall_drag(point, box) -> tuple[tuple[float, float], tuple[float, float], float]:
    """How to drag a low object lying against a wall (one no top grasp fits beside, and whose
    top the palm cannot reach: an 18 mm marker) away from it: the hook, its opposition axis
    across the wall nearest ``point``, pressed down as near that wall as the open hand's
    footprint keeps off the rim, then moved :data:`WALL_DRAG` away from the wall: the folded
    fingers on the wall's side press the object's top and drag it along. Returns the press
    point, where it goes and the roll, as :func:`slide_off_walls` does."""
    p = np.asarray(point, dtype=float)[:2]
    lower, upper = np.asarray(box.lower[:2]), np.asarray(box.upper[:2])
    gaps = (p[0] - lower[0], upper[0] - p[0], p[1] - lower[1], upper[1] - p[1])
    wall = int(np.argmin(gaps))
    axis, inward = wall // 2, (1.0 if wall % 2 == 0 else -1.0)
    roll = 0.0 if axis == 0 else 90.0
    lo, hi = open_hand_bounds(box, roll)
    press = np.clip(p, lo, np.maximum(lo, hi))
    target = press.copy()
    target[axis] += inward * WALL_DRAG
    return (float(press[0]), float(press[1])), (float(target[0]), float(target[1])), roll
