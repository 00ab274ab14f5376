"""The world builder: composition, names, fixtures, primitives and the box-filling reset."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mp_gym.errors import MpGymError, ParameterError, UnknownNameError
from mp_gym.paths import asset_path
from mp_gym.world import (
    ObjectPlacement,
    PrimitiveObject,
    build_world,
    place_objects_in_box,
)

MELFA = asset_path("melfa/scene.xml")
TOMBATOSSALS = asset_path("tombatossals/scene.xml")
FIVE = ["can", "ball", "juice_box", "weight", "marker"]
SCENES = [MELFA] + ([TOMBATOSSALS] if TOMBATOSSALS.is_file() else [])


def _warnings(data: mujoco.MjData) -> int:
    return sum(w.number for w in data.warning)


def _home(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return data


@pytest.fixture(scope="module")
def world() -> tuple[mujoco.MjModel, object]:
    table_spots = [(0.2 - 0.1 * i, 0.1 if i % 2 else 0.0) for i in range(5)]
    objects = [ObjectPlacement(k, xy) for k, xy in zip(FIVE, table_spots, strict=True)]
    return build_world(MELFA, objects, box=True, tray=True)


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.parent.name)
def test_robot_box_tray_and_five_objects_step_2s_without_warnings(scene) -> None:
    model, info = build_world(scene, [ObjectPlacement(k) for k in FIVE], box=True, tray=True)
    data = _home(model)
    place_objects_in_box(model, data, info, FIVE, np.random.default_rng(3))
    mujoco.mj_step(model, data, 1000)
    assert _warnings(data) == 0
    assert all(info.box.contains(info.object_pose(data, n)[0], xy_only=True) for n in FIVE)


def test_world_info_locates_objects_box_and_tray(world) -> None:
    model, info = world
    assert sorted(info.objects) == sorted(FIVE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for name, obj in info.objects.items():
        assert model.body(obj.body_id).name == name
        assert model.joint(f"{name}_free").qposadr[0] == obj.qpos_adr
        assert model.site(obj.site_id).name == f"{name}_centre"
        assert obj.mass == pytest.approx(model.body_subtreemass[obj.body_id])
        # a 2-value placement rests on the table
        assert info.object_pose(data, name)[0][2] + obj.extent_lower[2] == pytest.approx(0.0)
    assert info.box.lower == pytest.approx((-0.13, -0.19, 0.01))
    assert info.box.upper == pytest.approx((0.13, 0.01, 0.08))
    assert info.tray.lower[:2] == pytest.approx((-0.28, 0.04))
    assert info.tray.upper[:2] == pytest.approx((0.28, 0.28))
    assert model.body("box").weldid[0] == 0 and model.body("tray").weldid[0] == 0  # static
    assert model.geom("table").id >= 0


def test_home_keyframe_survives_composition(world) -> None:
    model, _ = world
    plain = mujoco.MjModel.from_xml_path(str(MELFA))
    data = _home(model)
    robot_nq = plain.nq
    assert data.qpos[:robot_nq] == pytest.approx(plain.key("home").qpos)
    assert data.site("tcp").xpos == pytest.approx([0.0, 0.0, 0.30], abs=0.005)


def test_repeated_kinds_get_unique_names() -> None:
    model, info = build_world(
        MELFA, [ObjectPlacement("can", (0.1, 0)), ObjectPlacement("can", (-0.1, 0))]
    )
    assert sorted(info.objects) == ["can", "can_1"]
    assert model.site("can_1_centre").id >= 0 and model.geom("can_1_body").id >= 0
    with pytest.raises(ParameterError, match="two objects"):
        build_world(MELFA, [ObjectPlacement("can", name="x"), ObjectPlacement("ball", name="x")])


def test_bad_names_and_shapes_are_reported_with_the_choices() -> None:
    with pytest.raises(UnknownNameError, match="did you mean 'can'"):
        build_world(MELFA, [ObjectPlacement("cann")])
    with pytest.raises(ParameterError, match="valid: box, cylinder, sphere"):
        PrimitiveObject("p", "cube", (0.1, 0.1, 0.1))
    with pytest.raises(ParameterError, match="needs 2 positive"):
        PrimitiveObject("p", "cylinder", (0.1,))
    _, info = build_world(MELFA, [ObjectPlacement("ball")])
    with pytest.raises(UnknownNameError, match="ball"):
        info.object("bal")
    with pytest.raises(MpGymError, match="no box"):
        place_objects_in_box(*_model_data(MELFA), info, ["ball"], np.random.default_rng(0))


def _model_data(scene) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model, _ = build_world(scene, [ObjectPlacement("ball")])
    return model, mujoco.MjData(model)


def test_primitive_objects_and_obstacles() -> None:
    prims = [
        PrimitiveObject("can", "cylinder", (0.03, 0.06), mass=0.2, pos=(0.1, 0.1, 0.06)),
        PrimitiveObject("pebble", "sphere", (0.02,), mass=0.05, pos=(0.1, -0.1, 0.02)),
        PrimitiveObject("wall", "box", (0.02, 0.2, 0.1), pos=(0.2, 0.0, 0.1), static=True),
    ]
    model, info = build_world(MELFA, primitives=prims)
    assert sorted(info.objects) == ["can", "pebble"]
    assert info.objects["can"].kind == "primitive:cylinder"
    assert info.objects["can"].mass == pytest.approx(0.2)
    assert list(info.obstacles) == ["wall"]
    assert model.body("wall").weldid[0] == 0 and model.body("wall").jntnum[0] == 0
    data = _home(model)
    mujoco.mj_step(model, data, 500)
    assert _warnings(data) == 0
    pos, _ = info.object_pose(data, "can")
    assert pos == pytest.approx([0.1, 0.1, 0.06], abs=0.002)  # rests on the table


@pytest.mark.parametrize("seed", range(4))
def test_place_objects_in_box_ends_inside_and_at_rest(world, seed: int) -> None:
    model, info = world
    data = _home(model)
    place_objects_in_box(model, data, info, FIVE, np.random.default_rng(seed))
    for name in FIVE:
        obj = info.object(name)
        centre = data.site_xpos[obj.site_id]
        assert info.box.contains(centre, xy_only=True)
        assert centre[2] < info.box.upper[2] + 0.1
        assert np.linalg.norm(data.qvel[obj.qvel_adr : obj.qvel_adr + 6]) < 0.05
    # and they stay there
    before = {n: info.object_pose(data, n)[0] for n in FIVE}
    mujoco.mj_step(model, data, 250)
    for name in FIVE:
        assert np.linalg.norm(info.object_pose(data, name)[0] - before[name]) < 0.005
    assert _warnings(data) == 0


def test_place_objects_in_box_is_deterministic_per_seed(world) -> None:
    model, info = world
    poses = []
    for _ in range(2):
        data = _home(model)
        place_objects_in_box(model, data, info, FIVE, np.random.default_rng(7))
        poses.append(data.qpos.copy())
    assert np.array_equal(poses[0], poses[1])


def test_set_object_pose_writes_qpos_and_stops_the_object(world) -> None:
    model, info = world
    data = _home(model)
    data.qvel[info.object("ball").qvel_adr] = 1.0
    info.set_object_pose(data, "ball", (0.1, 0.1, 0.03), (2.0, 0.0, 0.0, 0.0))
    pos, quat = info.object_pose(data, "ball")
    assert pos == pytest.approx([0.1, 0.1, 0.03]) and quat == pytest.approx([1, 0, 0, 0])
    assert not data.qvel[info.object("ball").qvel_adr : info.object("ball").qvel_adr + 6].any()


def test_world_info_pickles(world) -> None:
    import pickle

    _, info = world
    clone = pickle.loads(pickle.dumps(info))
    assert clone == info and clone.box == info.box
