"""Object clusters of a depth cloud on the table plane (Sec. 5.1).

A pass-through filter (a region, e.g. the box bounds), the background removed (points at the
table or box-floor height, and optionally the box walls), then clusters: connected cells of a
1 cm grid on the table plane, each with its centroid, highest point and the principal axes of
its points on the table plane.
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
    #: (4,) x-y bounds of its points: min x, min y, max x, max y (metres, world).
    bounds: np.ndarray = field(default_factory=lambda: np.zeros(4))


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
                np.concatenate([group[:, :2].min(axis=0), group[:, :2].max(axis=0)]),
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
