"""The vision estimate of a top grasp (Sec. 5.1): the chosen cluster's centroid approached from
above, the hand's opposition axis across the cluster's narrow side."""

from __future__ import annotations

import numpy as np

from mp_gym.geometry import env_yaw_deg, tilted_approach, wrap_roll_deg
from mp_gym.perception.cloud import point_cloud
from mp_gym.perception.clusters import Cluster, clusters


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
    :func:`top_grasp` of the leftmost cluster (``pick="first"``: the first found).

    ``roll``: ``"pca"`` (default) turns the hand's opposition axis along the cluster's narrow
    side (:func:`grasp_roll_deg`), a documented departure from the paper's fixed roll, needed
    because objects stand at any yaw here while the paper's were placed graspably for its fixed
    roll; ``"fixed"`` keeps the paper's yaw 0. The roll error adds on top, wrapped modulo 180.
    """
    found = clusters(point_cloud(robot))
    if not found:
        return top_grasp(None, height, error, rng, roll=roll)
    # "leftmost" as seen from the robot standing at -x looking along +x: largest y
    chosen = max(found, key=lambda c: c.centroid[1]) if pick == "leftmost" else found[0]
    return {**top_grasp(chosen, height, error, rng, roll=roll), "found": len(found)}


def top_grasp(cluster: Cluster | None, height: float, error, rng, *, roll: str = "pca") -> dict:
    """A top grasp of ``cluster``: above its centroid, ``height`` above its highest point, the
    hand's opposition axis across its narrow side (``roll``: as in :func:`estimate_top_grasp`);
    ``error=(metres, degrees)`` adds uniform noise per axis (position, the two tilts and the
    roll). The ``yaw`` is the env's (:func:`grasp_roll_deg`); ``bounds`` the cluster's x-y
    bounds (:attr:`Cluster.bounds`, without the error). Without a cluster (nothing seen): a
    top-down approach 0.2 m above the table's centre, zero bounds, ``found`` 0."""
    if cluster is None:
        return {
            "position": np.array([0.0, 0.0, 0.2]),
            "direction": np.array([0.0, 0.0, -1.0]),
            "yaw": 0.0,
            "bounds": np.zeros(4),
            "found": 0,
        }
    position = np.array([cluster.centroid[0], cluster.centroid[1], cluster.top + height])
    tilt = np.zeros(2)
    yaw = grasp_roll_deg(cluster.minor_axis) if roll == "pca" else 0.0
    if error is not None:
        metres, degrees = error
        position = position + rng.uniform(-metres, metres, 3)
        tilt = rng.uniform(-degrees, degrees, 2)
        yaw = wrap_roll_deg(yaw + float(rng.uniform(-degrees, degrees)))
    return {
        "position": position,
        "direction": np.array(tilted_approach(*tilt)),
        "yaw": yaw,
        "bounds": np.array(cluster.bounds, dtype=float),
        "found": 1,
    }
