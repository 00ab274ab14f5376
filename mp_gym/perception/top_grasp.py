"""The vision estimate of a top grasp (Sec. 5.1): the chosen cluster's centroid approached from
above, the hand's opposition axis across the cluster's narrow side."""

from __future__ import annotations

import numpy as np

from mp_gym.geometry import env_yaw_deg, tilted_approach, wrap_roll_deg
from mp_gym.perception.cloud import point_cloud
from mp_gym.perception.clusters import clusters


def grasp_roll_deg(minor_axis) -> float:
    """The env's hand yaw (deg, in [-90, 90)) that puts the hand's opposition axis (its x) along
    the table direction ``minor_axis``: the grasp across the object's narrow side. The direction's
    counter-clockwise angle is the roll, turned into the env's yaw by
    :func:`mp_gym.geometry.env_yaw_deg`; the opposition axis is symmetric, so the yaw is taken
    modulo 180."""
    roll = float(np.degrees(np.arctan2(minor_axis[1], minor_axis[0])))
    return wrap_roll_deg(env_yaw_deg(roll))


def estimate_top_grasp(
    robot, height: float, error, rng, *, pick: str = "leftmost", roll: str = "pca"
) -> dict:
    """Sec. 5.1's estimate from ``robot``'s view (:func:`~mp_gym.perception.cloud.point_cloud`):
    the leftmost cluster's centroid, a top grasp ``height`` above its highest point;
    ``error=(metres, degrees)`` adds uniform noise per axis (position, the two tilts and the
    roll). The ``yaw`` returned is the env's (:func:`grasp_roll_deg`).

    ``roll``: ``"pca"`` (default) turns the hand's opposition axis along the cluster's narrow
    side (:func:`grasp_roll_deg`), a documented departure from the paper's fixed roll, needed
    because objects stand at any yaw here while the paper's were placed graspably for its fixed
    roll; ``"fixed"`` keeps the paper's yaw 0. The roll error adds on top, wrapped modulo 180.
    """
    found = clusters(point_cloud(robot))
    if not found:
        return {
            "position": np.array([0.0, 0.0, 0.2]),
            "direction": np.array([0.0, 0.0, -1.0]),
            "yaw": 0.0,
            "found": 0,
        }
    # "leftmost" as seen from the robot standing at -x looking along +x: largest y
    chosen = max(found, key=lambda c: c.centroid[1]) if pick == "leftmost" else found[0]
    position = np.array([chosen.centroid[0], chosen.centroid[1], chosen.top + height])
    tilt = np.zeros(2)
    yaw = grasp_roll_deg(chosen.minor_axis) if roll == "pca" else 0.0
    if error is not None:
        metres, degrees = error
        position = position + rng.uniform(-metres, metres, 3)
        tilt = rng.uniform(-degrees, degrees, 2)
        yaw = wrap_roll_deg(yaw + float(rng.uniform(-degrees, degrees)))
    return {
        "position": position,
        "direction": np.array(tilted_approach(*tilt)),
        "yaw": yaw,
        "found": len(found),
    }
