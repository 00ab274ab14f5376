"""The paper's vision pipeline on the simulated depth camera (Sec. 5.1 and 5.2).

Point cloud -> pass-through filter (a region, e.g. the box bounds) -> background removed (points at
the table or box-floor height, and the box walls) -> clusters (connected cells of a 1 cm grid on
the table plane) -> per cluster its centroid, highest point and the principal axes of its points
on the table plane. A top grasp approaches a cluster from ``height`` above its highest point.

Tombatossals reads its head camera; an embodiment without a camera (Melfa) gets the same view from
a fixed Kinect-like cell camera beside the table (clear of both arms), cast with
``mujoco.mj_multiRay`` as well.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Cluster:
    centroid: np.ndarray  # (3,) metres, world
    top: float  # highest z of its points
    extent: np.ndarray  # (2,) xy size of its cells' bounding box
    count: int
    #: (2,) unit xy direction of the points' smallest spread on the table plane (principal
    #: component analysis of their xy): the object's narrow side; x where undefined.
    minor_axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0]))
    #: sqrt of the ratio of the xy covariance's eigenvalues, small over large (1: round).
    roundness: float = 1.0


def clusters(
    points: np.ndarray,
    *,
    lower=(-0.28, -0.3, 0.004),
    upper=(0.35, 0.3, 0.25),
    cell: float = 0.01,
    min_points: int = 8,
    exclude=None,
) -> list[Cluster]:
    """Segment a world-frame point cloud into object clusters.

    Args:
        points: (N, 3) world points.
        lower, upper: pass-through filter; points at or below ``lower[2]`` are the support.
        cell: grid size (m) on the table plane for the connected components.
        min_points: smaller clusters are noise.
        exclude: optional callable (N, 3) -> bool mask of background points (e.g. box walls).
    """
    lo, hi = np.asarray(lower), np.asarray(upper)
    keep = np.all((points >= lo) & (points <= hi), axis=1)
    pts = points[keep]
    if exclude is not None and len(pts):
        pts = pts[~exclude(pts)]
    if len(pts) == 0:
        return []
    ij = np.floor((pts[:, :2] - lo[:2]) / cell).astype(int)
    shape = tuple(np.ceil((hi[:2] - lo[:2]) / cell).astype(int) + 1)
    occupied: dict[tuple[int, int], list[int]] = {}
    for index, key in enumerate(map(tuple, ij)):
        occupied.setdefault(key, []).append(index)
    seen: set[tuple[int, int]] = set()
    found = []
    for start in occupied:
        if start in seen:
            continue
        seen.add(start)
        queue, members, cells = deque([start]), [], []
        while queue:
            c = queue.popleft()
            cells.append(c)
            members.extend(occupied[c])
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    n = (c[0] + dx, c[1] + dy)
                    if n in occupied and n not in seen and 0 <= n[0] < shape[0]:
                        seen.add(n)
                        queue.append(n)
        if len(members) < min_points:
            continue
        group = pts[members]
        cells_xy = np.array(cells) * cell + lo[:2]
        minor, roundness = principal_axes(group[:, :2])
        found.append(
            Cluster(
                group.mean(axis=0),
                float(group[:, 2].max()),
                cells_xy.max(axis=0) - cells_xy.min(axis=0) + cell,
                len(members),
                minor,
                roundness,
            )
        )
    return found


def principal_axes(xy: np.ndarray) -> tuple[np.ndarray, float]:
    """The direction (2,) of the smallest spread of 2-D points and the roundness (sqrt of the
    eigenvalue ratio, small over large; 1 for a round or degenerate cloud)."""
    if len(xy) < 3:
        return np.array([1.0, 0.0]), 1.0
    values, vectors = np.linalg.eigh(np.cov(xy, rowvar=False))
    if values[1] <= 1e-12:
        return np.array([1.0, 0.0]), 1.0
    minor = vectors[:, 0]
    return minor / np.linalg.norm(minor), float(np.sqrt(max(values[0], 0.0) / values[1]))


def grasp_roll_deg(minor_axis) -> float:
    """The hand yaw (deg, in [-90, 90)) that puts the hand's opposition axis (its x) along the
    table direction ``minor_axis``: the grasp across the object's narrow side. The yaw follows
    :func:`mp_gym.controllers.base.hand_rotation` for a top-down hand, whose x axis is
    (cos a, -sin a, 0) at yaw a; the opposition axis is symmetric, so a is taken modulo 180."""
    phi = float(np.degrees(np.arctan2(minor_axis[1], minor_axis[0])))
    return wrap_roll_deg(-phi)


def wrap_roll_deg(angle: float) -> float:
    """An opposition-axis angle (deg) modulo 180, in [-90, 90)."""
    return float((angle + 90.0) % 180.0 - 90.0)


def point_cloud(robot) -> np.ndarray:
    """The robot's depth point cloud (world frame), or a cell camera's for a robot without one."""
    if robot.sensors.has_depth:
        return robot.sensors.point_cloud()
    return cell_camera_cloud(robot.model, robot.data)


def cell_camera_cloud(
    model,
    data,
    *,
    pos=(0.15, -0.65, 0.85),
    look_at=(0.0, 0.0, 0.0),
    fovy_deg: float = 45.0,
    width: int = 160,
    height: int = 120,
    depth_std: float = 0.002,
    rng=None,
) -> np.ndarray:
    """A fixed Kinect-like camera beside the table, clear of the arm's home pose (for
    embodiments without a head camera)."""
    import mujoco

    pos = np.asarray(pos, dtype=float)
    forward = np.asarray(look_at, dtype=float) - pos
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    f = 0.5 * height / np.tan(0.5 * np.radians(fovy_deg))
    u = (np.arange(width) + 0.5 - 0.5 * width) / f
    v = -(np.arange(height) + 0.5 - 0.5 * height) / f
    uu, vv = np.meshgrid(u, v)
    dirs = forward[None, :] + uu.reshape(-1, 1) * right + vv.reshape(-1, 1) * up
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    n = len(dirs)
    geom = np.zeros(n, dtype=np.int32)
    dist = np.zeros(n)
    from mp_gym.robot.sensors import DEPTH_GEOM_GROUPS

    mujoco.mj_multiRay(
        model, data, pos, dirs.ravel(), DEPTH_GEOM_GROUPS, True, -1, geom, dist, None, n, 5.0
    )
    hit = dist >= 0
    if rng is not None and depth_std > 0:
        dist = dist + rng.normal(0.0, depth_std, n)
    return pos + dirs[hit] * dist[hit, None]


def estimate_top_grasp(
    env, height: float, error, rng, *, pick: str = "leftmost", roll: str = "pca"
) -> dict:
    """Sec. 5.1's estimate: the leftmost cluster's centroid, a top grasp ``height`` above its
    highest point; ``error=(metres, degrees)`` adds uniform noise per axis (position, the two
    tilts and the roll).

    ``roll``: ``"pca"`` (default) turns the hand's opposition axis along the cluster's narrow
    side (:func:`grasp_roll_deg`), a documented departure from the paper's fixed roll, needed
    because objects stand at any yaw here while the paper's were placed graspably for its fixed
    roll; ``"fixed"`` keeps the paper's yaw 0. The roll error adds on top, wrapped modulo 180.
    """
    from mp_gym.envs.spaces import tilted_approach

    found = clusters(point_cloud(env.robot))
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
