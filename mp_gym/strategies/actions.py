"""The box-emptying robot's moves as env actions: what a strategy proposes (:class:`Approach`),
what an attempt senses (:class:`Outcome`), the primitive sequences of a grasp, a lift, a delivery
and a slide, and :class:`Arm`, which steps an env through them.

Here actions are given in metres (``position``) and as a roll (``yaw``: the opposition axis
counter-clockwise from world x seen from above); :func:`env_action` turns them into the env's
normalised Dict action (:mod:`mp_gym.envs.spaces`, the yaw converted by
:func:`mp_gym.geometry.env_yaw_deg`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mp_gym.envs.spaces import (
    MOVEMENT_LIST,
    PRESHAPE_LIST,
    PRIMITIVE_LIST,
    to_normalised,
    yaw_to_normalised,
)
from mp_gym.geometry import env_yaw_deg
from mp_gym.strategies.footprint import FINGER_REACH
from mp_gym.vocabulary import Movement, Preshape, Primitive

#: Indices of the env's discrete action entries (mp_gym.envs.spaces).
MOVE, TRANSPORT, PLACE, SLIDE, GRASP, RELEASE = (
    PRIMITIVE_LIST.index(p)
    for p in (
        Primitive.MOVE,
        Primitive.TRANSPORT,
        Primitive.PLACE,
        Primitive.SLIDE,
        Primitive.GRASP,
        Primitive.RELEASE,
    )
)
FREE, GUARDED = (MOVEMENT_LIST.index(m) for m in (Movement.FREE, Movement.GUARDED))
CYLINDRICAL, HOOK = (PRESHAPE_LIST.index(p) for p in (Preshape.CYLINDRICAL, Preshape.HOOK))
#: Height (m) of the tool centre point when moving across the cell: clears the tallest object.
TRANSIT_Z = 0.30
#: Where the depth camera's view of the box is clear of the arm (tool centre point, roll deg).
VIEW_POSE = ((-0.22, -0.18, TRANSIT_Z), 45.0)
#: The places in the tray, as a cell's pallet pattern: the centres of (columns along x, rows
#: along y) cells of its inner space. Set down side by side, an object is neither dropped onto
#: the last one nor knocked off by the next; the open hand (fingers 0.072 m either way of the
#: tool centre point along the opposition axis, world x at :data:`PLACE_ROLL`) clears a
#: neighbour 0.112 m away.
TRAY_GRID = (5, 1)
#: The hand's roll (deg) as it sets an object down: a top grasp closes across an object's narrow
#: side, so its long side lies along the hand's y axis, here the tray's depth (world y).
PLACE_ROLL = 0.0
#: Tool centre point height (m) at which a place's descent is expected to meet the support; it
#: goes on down to contact (Eq. 4), at most 0.10 m further (the place controller's bound).
PLACE_Z = 0.12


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


def env_action(**action) -> dict:
    """The env's Dict action from one given in metres (``position``) and degrees (``yaw``, the
    roll seen from above: :func:`mp_gym.geometry.env_yaw_deg` gives the env's yaw)."""
    if "position" in action:
        action["position"] = to_normalised(np.asarray(action["position"], dtype=float))
    if "yaw" in action:
        action["yaw"] = np.array([yaw_to_normalised(env_yaw_deg(action["yaw"]))], np.float32)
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


def lift(x: float, y: float, yaw: float) -> dict:
    """Up to the transit height, guarded, the hand's roll kept (a motion primitive without a
    yaw turns the hand to roll 0, twisting the grasped object among the others): held after it
    means lifted."""
    return {"primitive": TRANSPORT, "position": (x, y, TRANSIT_Z), "movement": GUARDED, "yaw": yaw}


def tray_places(tray) -> tuple[tuple[float, float], ...]:
    """The places (x, y) of :data:`TRAY_GRID` in the tray's inner space (a ``Region``, a
    fixture whose pose the cell knows, as it knows the box's), the far row first: the carry to
    a far place then passes over no placed object."""
    columns, rows = TRAY_GRID
    lower, upper = np.asarray(tray.lower[:2]), np.asarray(tray.upper[:2])
    cell = (upper - lower) / (columns, rows)
    return tuple(
        (float(lower[0] + (i + 0.5) * cell[0]), float(upper[1] - (j + 0.5) * cell[1]))
        for j in range(rows)
        for i in range(columns)
    )


def deliver(yaw: float, place: tuple[float, float]) -> tuple[dict, dict]:
    """Carry a held object over ``place`` in the tray, turning the hand from the grasp's roll
    ``yaw`` to :data:`PLACE_ROLL` on the way, and put it down until contact (then release)."""
    return (
        {
            "primitive": TRANSPORT,
            "position": (*place, TRANSIT_Z),
            "movement": FREE,
            "yaw": PLACE_ROLL,
        },
        {"primitive": PLACE, "position": (*place, PLACE_Z), "movement": GUARDED, "yaw": PLACE_ROLL},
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
        self.places = tray_places(self.u.world.tray)
        #: objects set down in the tray so far (a carry that lost its object sets none down):
        #: the next goes to the next place
        self.placed = 0
        #: called ``observer(action, info)`` after every step (a record keeper, not a strategy)
        self.observer = None

    def next_place(self) -> tuple[float, float]:
        """Where the next object is set down (the pattern starts again once it is full)."""
        return self.places[self.placed % len(self.places)]

    def step(self, **action) -> dict:
        self.steps += 1
        _, _, _, _, info = self.env.step(env_action(**action))
        if self.observer is not None:
            self.observer(action, info)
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
