"""Box emptying (Sec. 5.2): the vision strategy's segmentation finds the objects of a fresh box,
and a short run of the experiment returns its JSON schema."""

import gymnasium as gym
import numpy as np

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.strategies import Arm, box_segments


def test_vision_segments_find_the_five_objects():
    """What the vision strategy needs of its segments: nearly every object has one centred on
    it (within 3 cm), and nearly every segment lies on an object (an object split in two still
    gets grasped; a segment between two merged objects or on a wall wastes an attempt)."""
    from mp_gym.perception import point_cloud

    found = segments = on_object = 0
    seeds = (0, 1, 2, 3)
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
    # measured over 12 boxes and 3 depth-noise draws: 163 of 180 objects found (91 %)
    assert found >= 0.8 * 5 * len(seeds), f"{found} of {5 * len(seeds)} objects have a segment"
    assert on_object >= 0.9 * segments, f"{on_object} of {segments} segments on an object"


def test_short_run_returns_the_schema():
    from mp_gym.experiments import box_empty

    specs = box_empty.trial_specs(1, 0, objects=1, strategies=("vision",))
    results = [box_empty.run_trial(s) for s in specs]
    summary = box_empty.summarize(results, 0)
    assert set(summary) >= {"strategies", "seed", "paper", "headline"}
    vision = summary["strategies"]["vision"]
    assert set(vision) == {"runs", "emptied", "mean_attempts_per_object", "attempts_by_remaining"}
    assert vision["runs"] == 1 and vision["emptied"] in (0, 1)
    for mean_std in vision["attempts_by_remaining"].values():
        assert len(mean_std) == 2 and np.isfinite(mean_std).all()


def test_vision_does_not_repeat_a_failed_grasp():
    """After a grasp that did not lift, the same object is approached differently: turned 90
    degrees where its length fits between the pads, else moved along its length."""
    from mp_gym.strategies import Outcome, Vision

    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("juice_box",))
    env.reset(seed=0)
    arm = Arm(env)
    vision = Vision(np.random.default_rng(0))
    first = vision.next_approach(arm)
    (segment,) = vision.last_segments
    assert segment.length < 0.086  # 64 mm long (its sides seen too): it fits turned
    vision.feedback(first, Outcome(touched=True, lifted=False))
    turned = vision.next_approach(arm)
    assert abs(((turned.yaw - first.yaw) % 180.0) - 90.0) < 10.0  # each view's noise: a few deg
    vision.feedback(turned, Outcome(touched=True, lifted=False))
    moved = vision.next_approach(arm)
    assert min((moved.yaw - first.yaw) % 180.0, (first.yaw - moved.yaw) % 180.0) < 10.0
    shift = np.hypot(moved.position[0] - first.position[0], moved.position[1] - first.position[1])
    assert shift > 0.01
    env.close()
