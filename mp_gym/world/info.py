"""Where everything is in a compiled world: regions (the box's and the tray's inner space),
free objects' addresses, and their poses read and written for resets."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mp_gym.errors import UnknownNameError, choices

#: An object whose centre moves slower than this (m/s) stays where it is: it is at rest. Its
#: turning is not bounded: a marker spinning slowly in place or a ball rolling at a few mm/s in
#: the tray rests there (a bound on every velocity component counted them as moving).
REST_SPEED = 0.01


@dataclass(frozen=True)
class Region:
    """An axis-aligned box in the world frame, e.g. the inner space of the box or the tray."""

    name: str
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    @property
    def centre(self) -> np.ndarray:
        """Centre of the region, metres."""
        return (np.asarray(self.lower) + np.asarray(self.upper)) / 2

    @property
    def half_size(self) -> np.ndarray:
        """Half extents of the region, metres."""
        return (np.asarray(self.upper) - np.asarray(self.lower)) / 2

    def contains(
        self, point: Sequence[float], margin: float = 0.0, *, xy_only: bool = False
    ) -> bool:
        """Whether ``point`` lies inside the region shrunk by ``margin`` on every side."""
        # plain floats: the referee asks this of every object after every step, and two or three
        # comparisons cost less than building arrays for them (the same float sums and tests)
        lower, upper, m = self.lower, self.upper, float(margin)
        return all(
            lower[i] + m <= float(point[i]) <= upper[i] - m for i in range(2 if xy_only else 3)
        )


@dataclass(frozen=True)
class ObjectInfo:
    """Where a free object lives in the compiled model.

    Attributes:
        name: instance (body) name.
        kind: object kind (file stem) or ``"primitive:<shape>"``.
        body_id: body id.
        qpos_adr / qvel_adr: first address of its freejoint in ``qpos`` (7 values: position,
            quaternion) and ``qvel`` (6 values).
        site_id: id of its ``<name>_centre`` site.
        mass: kilograms.
        extent_lower / extent_upper: axis-aligned bounding box of its collision geoms in the
            body frame, metres.
    """

    name: str
    kind: str
    body_id: int
    qpos_adr: int
    qvel_adr: int
    site_id: int
    mass: float
    extent_lower: tuple[float, float, float]
    extent_upper: tuple[float, float, float]


@dataclass(frozen=True)
class WorldInfo:
    """What tasks need to know about a compiled world.

    Attributes:
        robot_scene: the robot scene the world was built from.
        objects: free objects by name (household objects and free primitives).
        obstacles: static primitive bodies, name -> body id.
        box / tray: inner space of the box and of the tray, ``None`` when absent.
    """

    robot_scene: Path
    objects: Mapping[str, ObjectInfo] = field(default_factory=dict)
    obstacles: Mapping[str, int] = field(default_factory=dict)
    box: Region | None = None
    tray: Region | None = None

    def object(self, name: str) -> ObjectInfo:
        """The object called ``name``; the error lists the objects there are."""
        try:
            return self.objects[name]
        except KeyError:
            raise UnknownNameError(choices(name, self.objects, "object of this world")) from None

    def object_pose(self, data: mujoco.MjData, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion ``(w, x, y, z)`` of an object's body (copies)."""
        adr = self.object(name).qpos_adr
        return data.qpos[adr : adr + 3].copy(), data.qpos[adr + 3 : adr + 7].copy()

    def at_rest(self, data: mujoco.MjData, name: str) -> bool:
        """Whether the object's centre moves slower than :data:`REST_SPEED`."""
        adr = self.object(name).qvel_adr
        v = data.qvel[adr : adr + 3]
        return float(v @ v) < REST_SPEED**2

    def set_object_pose(
        self,
        data: mujoco.MjData,
        name: str,
        pos: Sequence[float],
        quat: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
    ) -> None:
        """Write an object's pose into ``qpos`` and zero its velocity: for resets only."""
        info = self.object(name)
        q = np.asarray(quat, dtype=float)
        data.qpos[info.qpos_adr : info.qpos_adr + 3] = pos
        data.qpos[info.qpos_adr + 3 : info.qpos_adr + 7] = q / np.linalg.norm(q)
        data.qvel[info.qvel_adr : info.qvel_adr + 6] = 0.0
