"""Compose a robot scene with objects, fixtures and primitive shapes and compile it once."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import mujoco
import numpy as np

from mp_gym.errors import ParameterError, UnknownNameError, choices
from mp_gym.world.info import ObjectInfo, Region, WorldInfo
from mp_gym.world.objects import ObjectPlacement, PrimitiveObject, available_objects, objects_dir

_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}
_OBJECT_FRICTION = (0.5, 0.005, 0.0001)


def build_world(
    robot_scene: Path | str,
    objects: Sequence[ObjectPlacement] = (),
    *,
    box: bool = False,
    tray: bool = False,
    primitives: Sequence[PrimitiveObject] = (),
    sleep: bool = False,
) -> tuple[mujoco.MjModel, WorldInfo]:
    """Compose a robot scene with objects and fixtures and compile it once.

    Args:
        robot_scene: the robot's ``scene.xml`` (robot, table ``table``, floor, lights).
        objects: household objects to add, each a free body.
        box: add the open box of the box-emptying task (``objects/box.xml``).
        tray: add the destination tray (``objects/tray.xml``).
        primitives: boxes, cylinders and spheres to add, free (objects) or static (obstacles).
        sleep: enable MuJoCo's sleeping islands: objects that have come to rest leave the
            pipeline (their contacts with each other and the static world are skipped) until an
            awake body touches them. The robot, being actuated, never sleeps. It pays in clutter
            (a box of objects at rest); elsewhere it changes trajectories for little gain.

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

    if sleep:
        spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    model = spec.compile()
    return model, _world_info(model, robot_scene, kinds, primitives, box=box, tray=tray)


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
