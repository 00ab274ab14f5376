"""Box emptying (Sec. 5.2) in the BoxEmpty env: a short run of the experiment returns its JSON
schema, and the objects' contacts hold up to the hand's presses. The strategies' tests are in
tests/test_strategies.py, the segmentation's in tests/test_perception.py."""

import gymnasium as gym
import mujoco
import numpy as np

import mp_gym  # noqa: F401  (registers the environments)
from mp_gym.experiments import box_empty


def test_short_run_returns_the_schema():
    specs = box_empty.trial_specs(1, 0, objects=1, strategies=("vision",))
    results = [box_empty.run_trial(s) for s in specs]
    summary = box_empty.summarize(results, 0)
    assert set(summary) >= {"strategies", "seed", "paper", "headline"}
    vision = summary["strategies"]["vision"]
    assert set(vision) == {
        "runs",
        "emptied",
        "removed",
        "delivered",
        "delivered_fraction",
        "delivered_fraction_ci95",
        "mean_attempts_per_object",
        "mean_attempts_per_object_ci95",
        "attempts_by_remaining",
        "attempts_by_remaining_ci95",
        "per_seed",
    }
    assert vision["runs"] == 1 and vision["emptied"] in (0, 1)
    assert 0 <= vision["delivered"] <= vision["removed"] <= 1
    for mean_std in vision["attempts_by_remaining"].values():
        assert len(mean_std) == 2 and np.isfinite(mean_std).all()


def test_a_pressed_marker_does_not_sink_through_the_box_bottom():
    """The 15 g marker's contacts are as stiff as the fingers': pressed onto the box bottom at
    40 N (a fingertip's landing press), it sinks less than 2 mm into it. With MuJoCo's default
    contact softness, the light thin cylinder went through the 10 mm bottom and stayed under
    it, in the box for ever (a blind-exploration run ended so)."""
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("marker",))
    env.reset(seed=0)
    u = env.unwrapped
    name = u._object_names()[0]
    info = u.world.object(name)
    floor = u.world.box.lower[2]
    u.world.set_object_pose(u.data, name, (0.0, -0.09, floor + 0.009))
    mujoco.mj_forward(u.model, u.data)
    u.data.xfrc_applied[info.body_id, 2] = -40.0
    for _ in range(500):
        mujoco.mj_step(u.model, u.data)
    centre = u.world.object_pose(u.data, name)[0][2]
    assert floor + 0.009 - centre < 0.002, centre
    env.close()
