"""Perception (mp_gym.perception): the box-emptying segmentation of a depth cloud and its height
map, on the simulated head camera's view of a fresh box and on synthetic clouds."""

import gymnasium as gym
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.perception import HeightMap, box_segments, point_cloud
from mp_gym.strategies import Arm
from mp_gym.world import Region

#: The BoxEmpty box's inner bounds (world, m), for synthetic clouds.
BOX = Region("box", (-0.13, -0.19, 0.01), (0.13, 0.01, 0.08))


def slab(centre, half, z, step=0.004):
    """Top-surface points (world) of an object: a flat rectangle at height ``z``."""
    xs = np.arange(centre[0] - half[0], centre[0] + half[0] + 1e-9, step)
    ys = np.arange(centre[1] - half[1], centre[1] + half[1] + 1e-9, step)
    return np.array([(x, y, z) for x in xs for y in ys])


def _ridge(peak_y, peak_z, slope, ys, half_x=0.05, step=0.004):
    """Top-surface points (world) of a rounded object lying along world x: its height falls
    ``slope`` m per m on either side of its ridge at ``peak_y``."""
    xs = np.arange(-half_x, half_x + 1e-9, step)
    return np.array([(x, y, peak_z - slope * abs(y - peak_y)) for x in xs for y in ys])


def test_vision_segments_find_the_five_objects():
    """What the vision strategy needs of its segments: nearly every object has one centred on
    it (within 3 cm), and nearly every segment lies on an object (an object split in two still
    gets grasped; a segment between two merged objects or on a wall wastes an attempt)."""
    found = segments = on_object = 0
    seeds = tuple(range(8))
    for seed in seeds:
        env = gym.make("BoxEmpty-Tombatossals-v0", object_seed=seed)
        env.reset(seed=seed)
        arm = Arm(env)
        arm.view()
        u = env.unwrapped
        truth = [u.world.object_pose(u.data, n)[0][:2] for n in u._object_names()]
        centres = [s.centroid[:2] for s in box_segments(point_cloud(u.robot), u.world.box)]
        env.close()
        found += sum(any(np.linalg.norm(c - p) < 0.03 for c in centres) for p in truth)
        on_object += sum(any(np.linalg.norm(c - p) < 0.05 for p in truth) for c in centres)
        segments += len(centres)
    # measured on these 8 boxes (the objects' settled poses since rolling friction, 20fe145),
    # plain and with MPGYM_PERTURB=7: 34 of 40 objects found both times (85 %), 44 of 47 and 42
    # of 45 segments on an object (93 %); 4 boxes alone ranged 80-89 % on objects
    assert found >= 0.75 * 5 * len(seeds), f"{found} of {5 * len(seeds)} objects have a segment"
    assert on_object >= 0.85 * segments, f"{on_object} of {segments} segments on an object"


def test_the_box_floor_and_walls_are_background():
    """Points on the box floor and on the walls' inner faces are no object; an object on the
    floor is one segment, its top the highest point, its roll across its narrow side."""
    floor = slab((0.0, -0.09), (0.13, 0.10), 0.01)
    ys, zs = np.arange(-0.18, 0.0, 0.004), np.arange(0.01, 0.08, 0.004)
    wall = np.array([(BOX.lower[0] + 0.005, y, z) for y in ys for z in zs])
    assert box_segments(np.vstack([floor, wall]), BOX) == []
    lying = slab((0.0, -0.09), (0.03, 0.01), 0.05)  # 6 cm along x, 2 cm along y
    (segment,) = box_segments(np.vstack([floor, wall, lying]), BOX)
    assert segment.top == 0.05 and segment.count == len(lying)
    assert abs(segment.yaw) == pytest.approx(90.0)  # the fingers close along y
    assert segment.width < 0.03 and segment.length > 0.06


def test_segments_split_objects_whose_sides_slope_into_each_other():
    """Two rounded objects side by side whose sides slope into each other in steps the region
    growing accepts (3 mm per 1 cm cell), which merged them into one segment: the watershed
    floods from the top and keeps the two hills apart at their valley (6.5 mm below the lower
    top); a flat top with depth noise stays one segment."""
    box = BOX
    valley = -0.0617  # where the two slopes meet
    left = _ridge(-0.12, 0.066, 0.3, np.arange(-0.16, valley, 0.004))
    right = _ridge(-0.04, 0.055, 0.3, np.arange(valley, -0.01, 0.004))
    cloud = np.vstack([left, right])
    assert len(box_segments(cloud, box, saddle=None)) == 1
    split = box_segments(cloud, box)
    assert len(split) == 2
    assert np.allclose(sorted(s.top for s in split), [0.055, 0.066], atol=0.0015)
    assert all(abs(s.centroid[1] - y) < 0.015 for s, y in zip(split, (-0.12, -0.04), strict=True))
    noisy = slab((0.0, -0.09), (0.05, 0.04), 0.05)
    noisy[:, 2] += np.random.default_rng(0).normal(0.0, 0.001, len(noisy))
    assert len(box_segments(noisy, box)) == 1


def test_the_height_map_keeps_each_cells_highest_point_inside_the_box():
    cloud = np.array(
        [
            [0.0, -0.1, 0.02],
            [0.004, -0.096, 0.05],  # the same 1 cm cell, higher
            [0.0, -0.1, 0.03],
            [0.5, 0.5, 0.9],  # outside the box
        ]
    )
    heights = HeightMap(cloud, BOX)
    assert heights.at((0.002, -0.098)) == 0.05
    assert heights.at((0.05, -0.05)) is None  # the camera saw nothing there
    assert len(heights.top) == 1


def test_an_object_leaning_on_a_wall_is_a_segment_though_it_rises_steeply():
    """A marker leaning on a wall rises 15 mm per 1 cm cell, more than the step that joins
    cells of one surface: it still comes out as one segment, along its length (a flat slab's
    segment is unchanged beside it)."""
    ys = np.arange(-0.07, -0.005, 0.004)
    xs = np.arange(-0.095, -0.085 + 1e-9, 0.004)
    leaning = np.array([(x, y, 0.02 + 1.5 * (y + 0.07)) for x in xs for y in ys])
    flat = slab((0.05, -0.12), (0.03, 0.02), 0.05)
    segments = box_segments(np.vstack([leaning, flat]), BOX)
    assert len(segments) == 2, segments
    lean = min(segments, key=lambda s: s.centroid[0])
    assert abs(lean.centroid[0] + 0.09) < 0.01 and lean.length > 0.05 and lean.width < 0.03
    assert abs(abs(lean.yaw) - 0.0) < 15.0  # the fingers close across it, along world x
    (alone,) = box_segments(flat, BOX)
    beside = max(segments, key=lambda s: s.centroid[0])
    assert np.allclose(alone.centroid, beside.centroid) and alone.count == beside.count


@pytest.mark.parametrize("robot", ["Tombatossals", "Melfa"])
def test_push_pick_sees_target_and_blocker_as_one_cluster_and_observes_its_bounds(robot):
    """The objects' x-y bounds from the depth cloud (tray left out) cover the two objects' true
    footprint (the referee's poses and models) within 1 cm, and are what the observation ends
    with; the blind observation holds no object pose."""
    env = gym.make(f"PushPick-{robot}-v0", observation_mode="blind")
    u = env.unwrapped
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
        for name in ("target", "blocker"):
            pos = u.world.object_pose(u.data, name)[0][:2]
            model = u.world.object(name)
            lo = np.minimum(lo, pos + model.extent_lower[:2])
            hi = np.maximum(hi, pos + model.extent_upper[:2])
        bounds = np.asarray(info["approach"]["bounds"])
        np.testing.assert_allclose(bounds, [*lo, *hi], atol=0.01, err_msg=f"seed {seed}")
        np.testing.assert_allclose(obs[-4:], bounds, atol=1e-6)
        np.testing.assert_allclose(obs[-11:-8], info["approach"]["position"], atol=1e-6)
        assert len(obs) == u.observation_space.shape[0]
        tray = info["tray"]["position"]  # the fixture's centre, the carry origin of a learner
        assert u.world.tray.contains((tray[0], tray[1], 0.0), xy_only=True)
        assert all(isinstance(v, float) for v in tray)
    names = [e.name for e in u.observation_entries()]
    assert not any(n.startswith("object.") for n in names), names
    env.close()
