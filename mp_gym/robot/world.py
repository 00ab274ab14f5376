"""The world builder: one robot scene, household objects, the box, the tray and primitive shapes.

The world is composed with :class:`mujoco.MjSpec` (the robot's ``scene.xml``, then one attached
copy of ``envs/assets/objects/<kind>.xml`` per object, the box and the tray, and bodies built from
:class:`PrimitiveObject` descriptions such as an ASM's ``<environment>``) and compiled once.
:class:`WorldInfo` tells tasks where everything is in the compiled model, so that they can sample
object poses at reset by writing ``qpos``. That is reset, not teleporting: during an episode only
physics moves objects.

Frames and units: world frame at the centre of the table top, z up, metres, kilograms,
quaternions ``(w, x, y, z)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mp_gym.errors import ParameterError, UnknownNameError, choices
from mp_gym.paths import asset_path

SHAPES = ("box", "cylinder", "sphere")
"""Shapes a :class:`PrimitiveObject` may have."""

_SIZE_LENGTHS = {"box": 3, "cylinder": 2, "sphere": 1}
_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}
_OBJECT_FRICTION = (0.5, 0.005, 0.0001)
_FIXTURES = ("box", "tray")


def objects_dir() -> Path:
    """Directory holding the object MJCF files."""
    return asset_path("objects")


def available_objects() -> list[str]:
    """Kinds of household objects that :class:`ObjectPlacement` may name, sorted."""
    return sorted(p.stem for p in objects_dir().glob("*.xml") if p.stem not in _FIXTURES)


@dataclass(frozen=True)
class ObjectPlacement:
    """One household object to put into the world.

    Attributes:
        kind: file stem in ``envs/assets/objects`` (see :func:`available_objects`).
        pos: world position of the object's body, ``(x, y, z)``; with only ``(x, y)`` the
            object rests on the table top in its file's orientation (its body z from the file).
        quat: world orientation ``(w, x, y, z)``; identity is the object's resting orientation.
        name: instance name; defaults to ``kind``, then ``kind_1``, ``kind_2``, ... for repeats.
            The body, its freejoint (``<name>_free``), its geoms (``<name>_...``) and its site
            ``<name>_centre`` carry it.
    """

    kind: str
    pos: tuple[float, ...] = (0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    name: str | None = None

    def __post_init__(self) -> None:
        if len(self.pos) not in (2, 3):
            raise ParameterError(
                f"ObjectPlacement {self.kind!r}: pos needs 2 or 3 values, got {self.pos}"
            )
        if len(self.quat) != 4:
            raise ParameterError(
                f"ObjectPlacement {self.kind!r}: quat needs 4 values, got {self.quat}"
            )


@dataclass(frozen=True)
class PrimitiveObject:
    """A box, cylinder or sphere, e.g. an object or obstacle of an ASM's ``<environment>``.

    Attributes:
        name: body name (an object also gets ``<name>_free``, ``<name>_geom``, ``<name>_centre``).
        shape: one of :data:`SHAPES`.
        size: MuJoCo geom size (half sizes): box ``(hx, hy, hz)``, cylinder ``(radius,
            half_height)`` along its z axis, sphere ``(radius,)``; metres.
        mass: kilograms (ignored for a static body).
        pos: world position of the body (the shape's centre).
        quat: world orientation ``(w, x, y, z)``.
        static: ``True`` for an obstacle welded to the world, ``False`` for a free object.
        rgba: colour.
    """

    name: str
    shape: str
    size: tuple[float, ...]
    mass: float = 0.1
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    static: bool = False
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.7, 1.0)

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ParameterError(
                f"PrimitiveObject {self.name!r}: " + choices(self.shape, SHAPES, "shape")
            )
        n = _SIZE_LENGTHS[self.shape]
        if len(self.size) != n or any(s <= 0 for s in self.size):
            raise ParameterError(
                f"PrimitiveObject {self.name!r}: a {self.shape} needs {n} positive size "
                f"value(s), got {self.size}"
            )
        if not self.static and self.mass <= 0:
            raise ParameterError(
                f"PrimitiveObject {self.name!r}: mass must be > 0, got {self.mass}"
            )
        if len(self.pos) != 3 or len(self.quat) != 4:
            raise ParameterError(f"PrimitiveObject {self.name!r}: pos needs 3 and quat 4 values")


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
        p = np.asarray(point, dtype=float)
        lo = np.asarray(self.lower) + margin
        hi = np.asarray(self.upper) - margin
        k = 2 if xy_only else 3
        return bool(np.all(p[:k] >= lo[:k]) and np.all(p[:k] <= hi[:k]))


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


def build_world(
    robot_scene: Path | str,
    objects: Sequence[ObjectPlacement] = (),
    *,
    box: bool = False,
    tray: bool = False,
    primitives: Sequence[PrimitiveObject] = (),
) -> tuple[mujoco.MjModel, WorldInfo]:
    """Compose a robot scene with objects and fixtures and compile it once.

    Args:
        robot_scene: the robot's ``scene.xml`` (robot, table ``table``, floor, lights).
        objects: household objects to add, each a free body.
        box: add the open box of the box-emptying task (``objects/box.xml``).
        tray: add the destination tray (``objects/tray.xml``).
        primitives: boxes, cylinders and spheres to add, free (objects) or static (obstacles).

    Returns:
        The compiled model (its keyframes keep the robot's values; the new free joints take
        their initial placement) and the :class:`WorldInfo` that locates everything in it.
    """
    robot_scene = Path(robot_scene)
    spec = mujoco.MjSpec.from_file(str(robot_scene))
    kinds: dict[str, str] = {}

    for name, placement in zip(_instance_names(objects), objects, strict=True):
        _attach_object(spec, placement, name)
        kinds[name] = placement.kind
    for fixture, wanted in (("box", box), ("tray", tray)):
        if wanted:
            _attach_fixture(spec, fixture)
    for prim in primitives:
        _add_primitive(spec, prim)
        if not prim.static:
            kinds[prim.name] = f"primitive:{prim.shape}"

    model = spec.compile()
    return model, _world_info(model, robot_scene, kinds, primitives, box=box, tray=tray)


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
    (the robot holds its controls); objects still moving then (a ball rolls for ever on
    condim-3 contacts) are stopped, by zeroing their velocities as part of the reset, and settle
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
            if all(_at_rest(data, o) for o in objs):
                break
            # condim-3 contacts have no rolling resistance: a ball would roll for ever
            for obj in objs:
                data.qvel[obj.qvel_adr : obj.qvel_adr + 6] = 0.0
            for _ in range(settle_steps // 3):
                mujoco.mj_step(model, data)
        if all(_at_rest(data, o) and _inside(data, o, region) for o in objs):
            return
    raise ParameterError(
        f"place_objects_in_box: could not place {list(names)} inside the box "
        f"(inner {2 * region.half_size[0]:.3f} x {2 * region.half_size[1]:.3f} m) with clearance "
        f"{clearance} m and gap {gap} m in {attempts} attempts"
    )


# --- composition -------------------------------------------------------------------------------


def _instance_names(objects: Sequence[ObjectPlacement]) -> list[str]:
    used: set[str] = set()
    names = []
    for p in objects:
        name = p.name
        if name is None:
            name, k = p.kind, 1
            while name in used:
                name, k = f"{p.kind}_{k}", k + 1
        if name in used:
            raise ParameterError(f"build_world: two objects are called {name!r}")
        used.add(name)
        names.append(name)
    return names


def _load_child(kind: str) -> mujoco.MjSpec:
    path = objects_dir() / f"{kind}.xml"
    if not path.is_file():
        raise UnknownNameError(choices(kind, available_objects(), "object kind"))
    return mujoco.MjSpec.from_file(str(path))


def _attach_object(spec: mujoco.MjSpec, placement: ObjectPlacement, name: str) -> None:
    child = _load_child(placement.kind)
    body = child.body(placement.kind)
    if body is None:
        raise ParameterError(f"objects/{placement.kind}.xml: no body named {placement.kind!r}")
    z = placement.pos[2] if len(placement.pos) == 3 else float(body.pos[2])
    body.pos = [placement.pos[0], placement.pos[1], z]
    body.quat = list(placement.quat)
    prefix = f"{name}:"
    spec.worldbody.add_frame().attach_body(body, prefix, "")
    _rename_subtree(spec.body(prefix + placement.kind), prefix, placement.kind, name)


def _attach_fixture(spec: mujoco.MjSpec, fixture: str) -> None:
    child = mujoco.MjSpec.from_file(str(objects_dir() / f"{fixture}.xml"))
    prefix = f"{fixture}:"
    spec.worldbody.add_frame().attach_body(child.body(fixture), prefix, "")
    _rename_subtree(spec.body(prefix + fixture), prefix, fixture, fixture)


def _rename_subtree(body: mujoco.MjsBody, prefix: str, kind: str, name: str) -> None:
    """Strip the attach prefix and replace the leading ``kind`` by the instance ``name``."""
    elements = [body]
    for obj_type in (mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_SITE):
        elements += body.find_all(obj_type)
    elements += list(body.joints)
    for el in elements:
        base = el.name[len(prefix) :] if el.name.startswith(prefix) else el.name
        if not base:
            continue
        el.name = name + base[len(kind) :] if base.startswith(kind) else f"{name}_{base}"


def _add_primitive(spec: mujoco.MjSpec, prim: PrimitiveObject) -> None:
    body = spec.worldbody.add_body(name=prim.name, pos=list(prim.pos), quat=list(prim.quat))
    size = [*prim.size, 0.0, 0.0][:3]
    geom_kwargs = {
        "name": f"{prim.name}_geom",
        "type": _GEOM_TYPES[prim.shape],
        "size": size,
        "condim": 3,
        "friction": list(_OBJECT_FRICTION),
        "rgba": list(prim.rgba),
    }
    if prim.static:
        body.add_geom(**geom_kwargs)
        return
    body.add_freejoint(name=f"{prim.name}_free")
    body.add_geom(mass=prim.mass, **geom_kwargs)
    body.add_site(name=f"{prim.name}_centre", size=[0.005, 0.005, 0.005], group=4)


# --- the compiled world ------------------------------------------------------------------------


def _world_info(
    model: mujoco.MjModel,
    robot_scene: Path,
    kinds: Mapping[str, str],
    primitives: Sequence[PrimitiveObject],
    *,
    box: bool,
    tray: bool,
) -> WorldInfo:
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    objects = {name: _object_info(model, name, kind) for name, kind in kinds.items()}
    obstacles = {
        p.name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, p.name)
        for p in primitives
        if p.static
    }
    return WorldInfo(
        robot_scene=robot_scene,
        objects=objects,
        obstacles=obstacles,
        box=_region(model, data, "box") if box else None,
        tray=_region(model, data, "tray") if tray else None,
    )


def _object_info(model: mujoco.MjModel, name: str, kind: str) -> ObjectInfo:
    body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    joint_id = model.body_jntadr[body_id]
    if joint_id < 0 or model.jnt_type[joint_id] != mujoco.mjtJoint.mjJNT_FREE:
        raise ParameterError(f"object {name!r} ({kind}) has no freejoint")
    lower, upper = _body_extent(model, body_id)
    return ObjectInfo(
        name=name,
        kind=kind,
        body_id=int(body_id),
        qpos_adr=int(model.jnt_qposadr[joint_id]),
        qvel_adr=int(model.jnt_dofadr[joint_id]),
        site_id=int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{name}_centre")),
        mass=float(model.body_subtreemass[body_id]),
        extent_lower=lower,
        extent_upper=upper,
    )


def _body_extent(
    model: mujoco.MjModel, body_id: int
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Axis-aligned bounding box, in the body frame, of the body's colliding geoms."""
    corners = []
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    for g in range(model.ngeom):
        if (
            model.geom_bodyid[g] != body_id
            or (model.geom_contype[g] | model.geom_conaffinity[g]) == 0
        ):
            continue
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        local = centre + signs * half
        corners.append(model.geom_pos[g] + local @ rot.reshape(3, 3).T)
    pts = np.vstack(corners)
    return tuple(pts.min(axis=0).tolist()), tuple(pts.max(axis=0).tolist())


def _region(model: mujoco.MjModel, data: mujoco.MjData, fixture: str) -> Region:
    """The fixture's inner space, read from its ``<fixture>_inner`` box site."""
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{fixture}_inner")
    rot = data.site_xmat[site].reshape(3, 3)
    half = np.abs(rot) @ model.site_size[site]
    centre = data.site_xpos[site]
    return Region(fixture, tuple((centre - half).tolist()), tuple((centre + half).tolist()))


# --- sampling ----------------------------------------------------------------------------------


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


def _at_rest(data: mujoco.MjData, obj: ObjectInfo) -> bool:
    return bool(np.linalg.norm(data.qvel[obj.qvel_adr : obj.qvel_adr + 6]) < 0.05)


def _inside(data: mujoco.MjData, obj: ObjectInfo, region: Region) -> bool:
    """Centre above the box's inner floor area and not higher than the walls plus its size."""
    centre = data.site_xpos[obj.site_id]
    reach = max(np.abs(obj.extent_lower).max(), np.abs(obj.extent_upper).max())
    return region.contains(centre, xy_only=True) and centre[2] < region.upper[2] + reach
