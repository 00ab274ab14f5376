"""Approach-vector strategies of the box-emptying task (Sec. 5.2, Fig. 14-17) and the pick and place
loop that executes them with the env's primitives.

A strategy proposes the next approach (a top grasp: where the hand starts, its roll, and whether
it must first move down until contact) from what the robot senses, and says when it is done.

- :mod:`~mp_gym.strategies.actions`: :class:`Approach`, :class:`Outcome`, the env actions of a
  grasp, lift, delivery and slide, and :class:`Arm`, which steps an env through them.
- :mod:`~mp_gym.strategies.footprint`: the open hand's footprint over the known box (wall
  clearance, where the fingers land, slides off a wall).
- :mod:`~mp_gym.strategies.base`: the :class:`Strategy` interface.
- :mod:`~mp_gym.strategies.blind`: :class:`RandomBlind` and :class:`BlindExploration`.
- :mod:`~mp_gym.strategies.vision`: :class:`Vision`, on the depth cloud's segments
  (:mod:`mp_gym.perception`).
- :mod:`~mp_gym.strategies.loop`: the loop of Fig. 14 (:func:`empty_box`, :func:`attempt`).

:data:`STRATEGIES` names the three strategies as the experiments do.
"""

from mp_gym.strategies.actions import (
    TRANSIT_Z,
    VIEW_POSE,
    Approach,
    Arm,
    Outcome,
    deliver,
    env_action,
    grasped_by,
    lift,
    lifted_by,
    reach_and_grasp,
    slide_steps,
    tray_places,
)
from mp_gym.strategies.base import Strategy
from mp_gym.strategies.blind import BlindExploration, RandomBlind
from mp_gym.strategies.footprint import (
    FINGER_REACH,
    HAND_HALF_SPAN,
    HAND_HALF_WIDTH,
    SLIDE_STOP,
    WALL_CLEARANCE,
    clear_of_walls,
    slide_off_walls,
)
from mp_gym.strategies.loop import attempt, empty_box, slide
from mp_gym.strategies.vision import Vision

STRATEGIES = {cls.name: cls for cls in (RandomBlind, BlindExploration, Vision)}

__all__ = [
    "FINGER_REACH",
    "HAND_HALF_SPAN",
    "HAND_HALF_WIDTH",
    "SLIDE_STOP",
    "STRATEGIES",
    "TRANSIT_Z",
    "VIEW_POSE",
    "WALL_CLEARANCE",
    "Approach",
    "Arm",
    "BlindExploration",
    "Outcome",
    "RandomBlind",
    "Strategy",
    "Vision",
    "attempt",
    "clear_of_walls",
    "deliver",
    "empty_box",
    "env_action",
    "grasped_by",
    "lift",
    "lifted_by",
    "reach_and_grasp",
    "slide",
    "slide_off_walls",
    "slide_steps",
    "tray_places",
]
