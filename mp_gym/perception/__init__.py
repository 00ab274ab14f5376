"""The paper's vision pipeline on the simulated depth camera (Sec. 5.1 and 5.2).

- :mod:`~mp_gym.perception.cloud`: a robot's world-frame depth cloud (its head camera, or a cell
  camera for a robot without one).
- :mod:`~mp_gym.perception.clusters`: pass-through filter, background removed, connected
  clusters on the table plane with their principal axes.
- :mod:`~mp_gym.perception.top_grasp`: Sec. 5.1's top-grasp estimate over a cluster.
- :mod:`~mp_gym.perception.segmentation`: Sec. 5.2's objects in the box (a watershed on the
  cloud's height map) and the height map itself.

Perception reads a robot or arrays, never an env; angles follow :mod:`mp_gym.geometry`.
"""

from mp_gym.perception.cloud import cell_camera_cloud, point_cloud
from mp_gym.perception.clusters import Cluster, clusters, principal_axes
from mp_gym.perception.segmentation import HeightMap, Segment, box_segments
from mp_gym.perception.top_grasp import estimate_top_grasp, grasp_roll_deg, top_grasp

__all__ = [
    "Cluster",
    "HeightMap",
    "Segment",
    "box_segments",
    "cell_camera_cloud",
    "clusters",
    "estimate_top_grasp",
    "grasp_roll_deg",
    "point_cloud",
    "principal_axes",
    "top_grasp",
]
