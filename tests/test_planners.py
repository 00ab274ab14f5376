"""The scripted planners of baselines/ (the learners' reference) do their tasks step by step."""

import sys
from pathlib import Path

import gymnasium as gym
import pytest

import mp_gym  # noqa: F401  (registers the envs)
from mp_gym.wrappers import VisionProposal

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))


def _run(env, planner, steps: int) -> dict:
    obs, info = env.reset(seed=0)
    planner.reset(env, info)
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(planner.act(env, obs, info))
        if terminated or truncated:
            break
    return info


def test_vision_box_planner_takes_a_can_out_of_the_box():
    from planners import VisionBoxPlanner

    env = VisionProposal(gym.make("BoxEmpty-Tombatossals-v0", objects=("can",)))
    info = _run(env, VisionBoxPlanner(), 30)
    # the episode ends once the can is out of the box and out of the hand: set down in the tray
    assert info["in_box"] == 0 and info["is_success"], info
    assert env.unwrapped.resting_in_tray() == ["can"]
    env.close()


def test_grasp_planner_lifts_the_can():
    from planners import GraspPlanner

    env = gym.make("GraspRobustness-Tombatossals-v0", object="can")
    info = _run(env, GraspPlanner(), 4)
    assert info["is_success"]
    env.close()


def test_sensed_preconditions_mask_follows_the_grasp_the_planner_makes():
    """With sensed_preconditions the mask is the empty hand's primitives until the grasp
    detector holds the can, then the holding hand's: transport, place, release."""
    from planners import GraspPlanner

    from mp_gym.vocabulary import Primitive

    empty = [p in ("move", "push", "slide", "grasp") for p in Primitive]
    holding = [p in ("transport", "place", "release") for p in Primitive]
    env = gym.make("GraspRobustness-Tombatossals-v0", object="can", sensed_preconditions=True)
    obs, info = env.reset(seed=0)
    planner = GraspPlanner()
    planner.reset(env, info)
    entries = env.unwrapped.observation_entries()
    names = [e.name for e in entries]
    at = sum(e.size for e in entries[: names.index("grasp_stable")])
    masks = [env.unwrapped.action_masks().tolist()]
    for _ in range(3):  # move, grasp, transport up
        obs, _, terminated, truncated, info = env.step(planner.act(env, obs, info))
        stable = bool(obs[at])
        masks.append(env.unwrapped.action_masks().tolist())
        assert masks[-1] == (holding if stable else empty), info
    assert masks[:2] == [empty, empty] and masks[2:] == [holding, holding], masks
    assert info["is_success"]
    # off by default; a non-bool is refused by name
    assert gym.make("GraspRobustness-Tombatossals-v0").unwrapped.action_masks().all()
    with pytest.raises(ValueError, match="sensed_preconditions"):
        gym.make("GraspRobustness-Tombatossals-v0", sensed_preconditions="yes")
    env.close()


def test_vision_box_planner_slides_a_slab_off_the_wall_then_grasps_it(speaker_at_wall):
    """A speaker lying flat against the -y wall, no grasp fits beside it: the planner slides it
    off the wall (hook, slide primitive), looks again, and takes it out."""
    from planners import VisionBoxPlanner

    env, obs, info = speaker_at_wall
    env = VisionProposal(env)  # the vision strategy, looking from the first view on
    planner = VisionBoxPlanner()
    planner.reset(env, info)
    primitives = []
    for _ in range(40):
        action = planner.act(env, obs, info)
        primitives.append(int(action["primitive"]))
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert 4 in primitives  # the slide
    assert primitives.index(4) < primitives.index(5)  # before the first grasp
    assert info["in_box"] == 0


@pytest.mark.parametrize("robot", ["Tombatossals", "Melfa"])
def test_push_pick_planner_pushes_the_blocker_away_then_delivers_the_target(robot):
    """From the perceived cluster only. 50 / 50 on each robot over seeds 10000-10049
    (``baselines/evaluate.py --env PushPick-<Robot>-v0 --policies scripted``)."""
    from planners import PushPickPlanner

    env = gym.make(f"PushPick-{robot}-v0")
    delivered = 0
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        planner = PushPickPlanner()
        planner.reset(env, info)
        pushed = False
        for _ in range(12):
            action = planner.act(env, obs, info)
            obs, _, terminated, truncated, info = env.step(action)
            pushed = pushed or (int(action["primitive"]) == 3 and info["cleared"])
            if terminated or truncated:
                break
        delivered += bool(info["is_success"] and pushed)
    assert delivered >= 3, f"{delivered} of 4 delivered after the push"
    env.close()


def test_push_pick_carry_progress_sums_to_the_distance_the_target_came_closer():
    """Potential-based: whatever the path, the terms sum to k times (start distance - end
    distance) to the tray; the target delivered into the tray ends at distance 0."""
    from planners import PushPickPlanner

    from mp_gym.errors import ParameterError

    for bad in (-1.0, float("nan"), "fast"):
        with pytest.raises(ParameterError, match="carry_progress"):
            gym.make("PushPick-Melfa-v0", carry_progress=bad)
    env = gym.make("PushPick-Melfa-v0", carry_progress=2.0)
    obs, info = env.reset(seed=0)
    start = env.unwrapped._target_to_tray()
    assert start > 0.05
    planner = PushPickPlanner()
    planner.reset(env, info)
    total = 0.0
    for _ in range(12):
        obs, _, terminated, truncated, info = env.step(planner.act(env, obs, info))
        total += info["reward_terms"]["carry_progress"]
        if terminated or truncated:
            break
    assert info["is_success"]
    assert abs(total - 2.0 * start) < 1e-9
    plain = gym.make("PushPick-Melfa-v0")
    plain.reset(seed=0)
    assert "carry_progress" not in plain.step({"primitive": 0})[4]["reward_terms"]
