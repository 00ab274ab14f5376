"""Objects in a box from a depth cloud: the box-emptying vision's segmentation (Sec. 5.2).

:func:`box_segments` splits the cloud inside the known box into objects (a watershed on a height
map, so two objects whose tops meet in a valley are two); :class:`HeightMap` keeps the cloud's
highest point per grid cell over the box's inside, its bottom included, for where open fingers
would land.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mp_gym.geometry import wrap_roll_deg


@dataclass(frozen=True)
class Segment:
    """An object's points in the box (:func:`box_segments`)."""

    centroid: np.ndarray  # (3,)
    top: float
    #: deg: the roll (counter-clockwise seen from above, :mod:`mp_gym.geometry`) that puts the
    #: opposition axis across the segment's narrow axis
    yaw: float
    width: float  # extent (m) of its points along that opposition axis
    count: int
    length: float = 0.0  # extent (m) across it, along the footprint's major axis


def box_segments(
    points: np.ndarray,
    box,
    *,
    wall_margin: float = 0.012,
    floor_margin: float = 0.006,
    height: float = 0.40,
    cell: float = 0.01,
    max_step: float = 0.006,
    saddle: float | None = 0.004,
    min_points: int = 12,
) -> list[Segment]:
    """Objects in the box from a world-frame depth cloud.

    Pass-through filter on the box's inner bounds (shrunk by ``wall_margin``: the walls' inner
    faces are background) from ``floor_margin`` above the box floor (the floor is background) up
    to ``height``; then a height map of ``cell`` grid cells (each cell's highest point), split
    into objects: neighbouring cells (8-connected) belong together when their heights differ by
    at most ``max_step``, and, unlike plain connected components
    (:func:`mp_gym.perception.clusters`), two hills joined by a valley are two objects. Cells are
    flooded from the highest down (a watershed); where two regions meet, they merge only when
    the lower one's peak rises less than ``saddle`` above the meeting cell (depth noise on one
    flat top), so a lying glass against a sponge, whose sides slope smoothly into each other, is
    two segments. ``saddle=None``: no valley splits (region growing on ``max_step`` only).
    Regions too small to keep (under ``min_points``) are joined 8-connected whatever their
    steps, and kept if large enough then: a surface steeper than ``max_step`` per cell (an
    object leaning on a wall) is one segment, not nothing.
    """
    lo = np.array(
        [box.lower[0] + wall_margin, box.lower[1] + wall_margin, box.lower[2] + floor_margin]
    )
    hi = np.array([box.upper[0] - wall_margin, box.upper[1] - wall_margin, height])
    pts = points[np.all((points >= lo) & (points <= hi), axis=1)]
    if len(pts) == 0:
        return []
    ij = np.floor((pts[:, :2] - lo[:2]) / cell).astype(int)
    cells: dict[tuple[int, int], list[int]] = {}
    for k, key in enumerate(map(tuple, ij)):
        cells.setdefault(key, []).append(k)
    top = {c: float(pts[v, 2].max()) for c, v in cells.items()}
    parent: dict[int, int] = {}
    peak: dict[int, float] = {}

    def find(r: int) -> int:
        while parent[r] != r:
            parent[r] = parent[parent[r]]
            r = parent[r]
        return r

    label: dict[tuple[int, int], int] = {}
    for c in sorted(cells, key=lambda c: -top[c]):  # flood from the highest cells down
        near = {
            find(label[n])
            for n in ((c[0] + dx, c[1] + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1))
            if n in label and abs(top[n] - top[c]) <= max_step
        }
        if not near:
            parent[len(parent)] = len(parent)
            label[c] = len(parent) - 1
            peak[label[c]] = top[c]
            continue
        best = max(near, key=lambda r: peak[r])
        for r in near - {best}:
            if saddle is None or peak[r] - top[c] < saddle:
                parent[r] = best  # a noise bump on the same surface, not another object
        label[c] = best
    regions: dict[int, list[tuple[int, int]]] = {}
    for c, r in label.items():
        regions.setdefault(find(r), []).append(c)
    found, left = [], []
    for members in sorted(regions.values(), key=lambda m: -max(top[c] for c in m)):
        index = [k for c in members for k in cells[c]]
        if len(index) < min_points:
            left += members
            continue
        found.append(_segment(pts[index], cell))
    # a steep surface (an object leaning on a wall) rises more than max_step from cell to cell
    # and falls apart into regions too small to keep: what is left, 8-connected whatever its
    # steps, is an object still
    for members in _components(left):
        index = [k for c in members for k in cells[c]]
        if len(index) >= min_points:
            found.append(_segment(pts[index], cell))
    return found


def _components(cells: list[tuple[int, int]]) -> list[list[tuple[int, int]]]:
    """The 8-connected groups of grid cells."""
    todo, groups = set(cells), []
    while todo:
        stack, group = [todo.pop()], []
        while stack:
            c = stack.pop()
            group.append(c)
            for n in ((c[0] + dx, c[1] + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)):
                if n in todo:
                    todo.remove(n)
                    stack.append(n)
        groups.append(group)
    return groups


def _segment(group: np.ndarray, cell: float) -> Segment:
    """A segment of the points ``group``: its footprint's principal axes (the fingers close
    across the narrow one)."""
    xy = group[:, :2] - group[:, :2].mean(axis=0)
    _, vecs = np.linalg.eigh(xy.T @ xy)
    minor = vecs[:, 0]
    yaw = wrap_roll_deg(np.degrees(np.arctan2(minor[1], minor[0])))
    along, across = xy @ minor, xy @ vecs[:, 1]
    width = float(along.max() - along.min()) + cell / 2
    length = float(across.max() - across.min()) + cell / 2
    return Segment(group.mean(axis=0), float(group[:, 2].max()), yaw, width, len(group), length)


class HeightMap:
    """The highest point (m) of a depth cloud per ``cell`` grid cell over the box's inside,
    its bottom included: where the open fingers would land."""

    def __init__(self, points: np.ndarray, box, cell: float = 0.01) -> None:
        self.lo = np.asarray(box.lower[:2], dtype=float)
        self.cell = cell
        hi = np.asarray(box.upper[:2])
        inside = points[np.all((points[:, :2] >= self.lo) & (points[:, :2] <= hi), axis=1)]
        self.top: dict[tuple[int, int], float] = {}
        for key, z in zip(
            map(tuple, np.floor((inside[:, :2] - self.lo) / cell).astype(int)),
            inside[:, 2].tolist(),
            strict=True,
        ):
            if z > self.top.get(key, -np.inf):
                self.top[key] = z

    def at(self, xy) -> float | None:
        """The cell's highest point, None where the camera saw nothing."""
        return self.top.get(tuple(np.floor((np.asarray(xy) - self.lo) / self.cell).astype(int)))
