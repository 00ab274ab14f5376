"""Box emptying (Sec. 5.2): the vision strategy's segmentation finds the objects of a fresh box,
and a short run of the experiment returns its JSON schema."""

import gymnasium as gym
import numpy as np

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.strategies import Arm, box_segments


def test_vision_segments_find_the_five_objects():
    from mp_gym.perception import point_cloud

    counts = []
    for seed in (0, 1):
        env = gym.make("BoxEmpty-Tombatossals-v0", object_seed=seed)
        env.reset(seed=seed)
        arm = Arm(env)
        arm.view()
        u = env.unwrapped
        counts.append(len(box_segments(point_cloud(u.robot), u.world.box)))
        env.close()
    assert all(abs(c - 5) <= 1 for c in counts), counts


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
