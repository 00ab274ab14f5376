"""World-frame depth point clouds of a robot's view.

Tombatossals reads its head camera; an embodiment without a camera (Melfa) gets the same view from
a fixed Kinect-like cell camera beside the table (clear of both arms), cast with
``mujoco.mj_multiRay`` as well.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mp_gym.robot.sensors import DEPTH_GEOM_GROUPS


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
    mujoco.mj_multiRay(
        model, data, pos, dirs.ravel(), DEPTH_GEOM_GROUPS, True, -1, geom, dist, None, n, 5.0
    )
    hit = dist >= 0
    if rng is not None and depth_std > 0:
        dist = dist + rng.normal(0.0, depth_std, n)
    return pos + dirs[hit] * dist[hit, None]
