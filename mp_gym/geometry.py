"""The hand's angles in one place: the roll convention and the approach directions.

Two conventions meet in a top grasp. The planners (the box-emptying strategies, the depth
segments) measure the hand's **roll** as a map does: the opposition axis's angle from world x,
counter-clockwise seen from above. The env's **yaw** (:mod:`mp_gym.envs.spaces`) turns the hand
about its approach axis, which points down: seen from above, the same angle clockwise
(:func:`mp_gym.controllers.base.hand_rotation` puts the hand's x at (cos a, -sin a, 0) for yaw
a). :func:`env_yaw_deg` and :func:`roll_ccw_deg` are the one conversion between them. The
opposition axis is symmetric, so a roll is only defined modulo 180 degrees
(:func:`wrap_roll_deg`).

Plain numpy: no MuJoCo, no Gymnasium.
"""

from __future__ import annotations

import numpy as np


def env_yaw_deg(roll: float) -> float:
    """The env's yaw (deg, about the downward approach axis) of a top-down hand whose roll is
    ``roll`` (deg, counter-clockwise from world x seen from above)."""
    return -roll


def roll_ccw_deg(yaw: float) -> float:
    """The roll (deg, counter-clockwise from world x seen from above) of a top-down hand at the
    env's yaw ``yaw`` (the inverse of :func:`env_yaw_deg`)."""
    return -yaw


def wrap_roll_deg(angle: float) -> float:
    """An opposition-axis angle (deg) modulo 180, in [-90, 90)."""
    return float((angle + 90.0) % 180.0 - 90.0)


def tilted_approach(tilt_x_deg: float, tilt_y_deg: float) -> tuple[float, float, float]:
    """The top-down direction (0, 0, -1) turned about world x, then about world y."""
    ax, ay = np.radians(tilt_x_deg), np.radians(tilt_y_deg)
    v = np.array([0.0, np.sin(ax), -np.cos(ax)])  # about x
    c, s = np.cos(ay), np.sin(ay)
    v = np.array([v[0] * c + v[2] * s, v[1], -v[0] * s + v[2] * c])  # about y
    return tuple(float(c) for c in v / np.linalg.norm(v))
