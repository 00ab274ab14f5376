"""Task reset sampling: objects put upright at random, non-overlapping poses inside the box."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from mp_gym.errors import ParameterError
from mp_gym.world.info import ObjectInfo, Region, WorldInfo


def place_objects_in_box(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    info: WorldInfo,
    names: Sequence[str],
    rng: np.random.Generator,
    clearance: float = 0.01,
    *,
    gap: float = 0.005,
    settle_steps: int = 300,
    attempts: int = 10,
) -> None:
    """Put objects upright at random non-overlapping poses inside the box and let them settle.

    Each object gets a yaw (half of the draws squared up with the walls, the others uniform) and
    a position whose turned footprint keeps ``clearance`` from the walls and ``gap`` from the
    other objects' footprints; it is dropped from 2 mm above the box floor. When the floor is
    too full, an object starts clear above the ones under it and falls onto them (a cluttered
    box, as in the paper's box emptying). Then the world runs ``settle_steps`` physics steps
    (the robot holds its controls); objects still moving then (a ball slowed only by its
    rolling friction) are stopped, by zeroing their velocities as part of the reset, and settle
    again, up to 3 times. A sample whose objects do not end inside the box and at rest is drawn
    again. Objects not named stay put.

    Raises:
        ParameterError: the world has no box, or the objects do not fit after ``attempts`` tries.
    """
    if info.box is None:
        raise ParameterError("place_objects_in_box: this world has no box (build_world(box=True))")
    objs = [info.object(n) for n in names]
    region = info.box
    for _ in range(attempts):
        poses = _sample_footprints(objs, region, rng, clearance, gap)
        for obj, (pos, quat) in zip(objs, poses, strict=True):
            info.set_object_pose(data, obj.name, pos, quat)
        mujoco.mj_forward(model, data)
        for _ in range(settle_steps):
            mujoco.mj_step(model, data)
        for _ in range(3):
            if all(info.at_rest(data, o.name) for o in objs):
                break
            # rolling friction stops a ball only slowly: stop what still moves
            for obj in objs:
                data.qvel[obj.qvel_adr : obj.qvel_adr + 6] = 0.0
            for _ in range(settle_steps // 3):
                mujoco.mj_step(model, data)
        if all(info.at_rest(data, o.name) and _inside(data, o, region) for o in objs):
            return
    raise ParameterError(
        f"place_objects_in_box: could not place {list(names)} inside the box "
        f"(inner {2 * region.half_size[0]:.3f} x {2 * region.half_size[1]:.3f} m) with clearance "
        f"{clearance} m and gap {gap} m in {attempts} attempts"
    )


def _sample_footprints(
    objs: Sequence[ObjectInfo],
    region: Region,
    rng: np.random.Generator,
    clearance: float,
    gap: float,
    tries: int = 100,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Non-overlapping upright poses inside ``region``.

    Footprints are the objects' xy bounding rectangles turned by their yaw; they keep
    ``clearance`` from the walls and ``gap`` from each other (a separating axis test). An object
    that finds no free spot on the floor in ``tries`` draws is put above the objects under it
    (its bounding box clear of theirs by ``gap``) and falls onto them.
    """
    lo = np.asarray(region.lower[:2]) + clearance
    hi = np.asarray(region.upper[:2]) - clearance
    floor_z = region.lower[2]
    placed: list[tuple[np.ndarray, float]] = []  # world xy corners and top z of placed objects
    poses: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    # biggest first, so the small ones fill the gaps
    for i in sorted(range(len(objs)), key=lambda i: -_footprint_area(objs[i])):
        obj = objs[i]
        height = obj.extent_upper[2] - obj.extent_lower[2]
        for k in range(tries + 1):
            yaw, corners = _draw_footprint(obj, lo, hi, rng)
            under = [top for other, top in placed if not _apart(corners, other, gap)]
            if k == tries or not under:
                break
        bottom = max(under, default=floor_z) + (gap if under else 0.002)
        placed.append((corners, bottom + height))
        xy = -_footprint_offset(obj, yaw) + corners.mean(axis=0)
        z = bottom - obj.extent_lower[2]
        poses[i] = (np.array([xy[0], xy[1], z]), np.array([np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]))
    return [poses[i] for i in range(len(objs))]


def _draw_footprint(
    obj: ObjectInfo, lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator
) -> tuple[float, np.ndarray]:
    """A yaw and the world xy corners of a footprint that lies inside ``[lo, hi]``."""
    for _ in range(1000):
        if rng.random() < 0.5:  # squared up with the walls, as people pack a box
            yaw = float(rng.integers(4) * np.pi / 2 + rng.uniform(-0.2, 0.2))
        else:
            yaw = float(rng.uniform(-np.pi, np.pi))
        corners = _footprint_corners(obj, yaw)  # relative to the body origin
        x_lo, x_hi = lo - corners.min(axis=0), hi - corners.max(axis=0)
        if np.all(x_lo <= x_hi):
            return yaw, corners + rng.uniform(x_lo, x_hi)
    raise ParameterError(f"place_objects_in_box: object {obj.name!r} does not fit into the box")


def _footprint_offset(obj: ObjectInfo, yaw: float) -> np.ndarray:
    """Centre of the turned footprint relative to the body origin."""
    return _footprint_corners(obj, yaw).mean(axis=0)


def _footprint_area(obj: ObjectInfo) -> float:
    ext = np.asarray(obj.extent_upper) - np.asarray(obj.extent_lower)
    return float(ext[0] * ext[1])


def _footprint_corners(obj: ObjectInfo, yaw: float) -> np.ndarray:
    """The 4 xy corners, relative to the body origin, of the footprint turned by ``yaw``."""
    (x0, y0, _), (x1, y1, _) = obj.extent_lower, obj.extent_upper
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    c, s = np.cos(yaw), np.sin(yaw)
    return corners @ np.array([[c, s], [-s, c]])


def _apart(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
    """Separating-axis test of two convex quadrilaterals (4 x 2 corners) with a gap."""
    for poly in (a, b):
        for k in range(4):
            edge = poly[(k + 1) % 4] - poly[k]
            axis = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)
            pa, pb = a @ axis, b @ axis
            if pa.min() >= pb.max() + gap or pb.min() >= pa.max() + gap:
                return True
    return False


def _inside(data: mujoco.MjData, obj: ObjectInfo, region: Region) -> bool:
    """Centre above the box's inner floor area and not higher than the walls plus its size."""
    centre = data.site_xpos[obj.site_id]
    reach = max(np.abs(obj.extent_lower).max(), np.abs(obj.extent_upper).max())
    return region.contains(centre, xy_only=True) and centre[2] < region.upper[2] + reach
