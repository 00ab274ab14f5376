"""VisionProposal: the vision strategy's grasp proposal in a BoxEmpty learner's observation."""

import gymnasium as gym
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the envs)
from mp_gym.envs.spaces import to_normalised
from mp_gym.strategies import VIEW_POSE, env_action
from mp_gym.wrappers import VisionProposal


@pytest.fixture
def can_env():
    env = VisionProposal(
        gym.make("BoxEmpty-Tombatossals-v0", objects=("can",), observation_mode="blind")
    )
    yield env
    env.close()


def _feature(env, obs, name):
    n = len(VisionProposal.FEATURES)
    return obs[-n:][VisionProposal.FEATURES.index(name)]


def test_no_proposal_before_the_first_look(can_env):
    obs, _ = can_env.reset(seed=0)
    assert can_env.observation_space.contains(obs)
    assert obs.shape == (can_env.env.observation_space.shape[0] + len(VisionProposal.FEATURES),)
    assert _feature(can_env, obs, "proposal") == 0 and _feature(can_env, obs, "last_none") == 1
    assert can_env.proposal is None and not can_env.looked


def test_a_move_to_the_view_pose_looks_and_proposes_a_grasp_over_the_can(can_env):
    can_env.reset(seed=0)
    view, roll = VIEW_POSE
    obs, *_ = can_env.step(env_action(primitive=0, position=view, preshape=2, yaw=roll))
    a = can_env.proposal
    assert can_env.looked and a is not None and a.mode == "above"
    can = can_env.unwrapped.world.object_pose(can_env.unwrapped.data, "can")[0]
    # above the can: within its top (radius 29 mm); the segment's grasp point lies 3-24 mm off
    # its axis (80 resets, seeds 0-29 unset and with MPGYM_PERTURB=1, 0-9 with 2 and 3)
    assert np.hypot(*(np.asarray(a.position[:2]) - can[:2])) < 0.029
    n = len(VisionProposal.FEATURES)
    np.testing.assert_allclose(obs[-n:][3:6], to_normalised(np.asarray(a.position)))
    assert _feature(can_env, obs, "last_move") == 1 and _feature(can_env, obs, "before_none") == 1
    # a step elsewhere keeps the proposal but is no look
    obs, *_ = can_env.step({"primitive": 6})  # release
    assert not can_env.looked and can_env.proposal is a
    assert _feature(can_env, obs, "last_release") == 1 and _feature(can_env, obs, "before_move")


def test_a_grasp_that_does_not_end_stable_is_remembered_as_a_miss_once(can_env):
    """The outcome rule on the steps' infos (the hand open, so the detector is not stable)."""
    can_env.reset(seed=0)
    view, roll = VIEW_POSE
    can_env.step(env_action(primitive=0, position=view, preshape=2, yaw=roll))
    assert can_env.vision._failed == []
    can_env._after({"primitive": "grasp", "event": "success", "events": ["success", "grasp_lost"]})
    assert len(can_env.vision._failed) == 1
    can_env._history = ("grasp", "move")
    # its lift: already fed back, not counted twice
    can_env._after({"primitive": "transport", "event": "success", "events": ["success"]})
    assert len(can_env.vision._failed) == 1


def test_a_lift_that_does_not_end_held_is_a_miss_and_one_that_does_is_not(can_env):
    can_env.reset(seed=0)
    view, roll = VIEW_POSE
    for held, misses in ((False, 1), (True, 0)):
        can_env.step(env_action(primitive=0, position=view, preshape=2, yaw=roll))
        can_env.vision._failed.clear()
        can_env._after({"primitive": "grasp", "event": "success", "events": ["grasp_stable"]})
        assert can_env.vision._failed == []  # stable: the lift decides
        can_env._history = ("grasp", "move")
        events = ["success", "grasp_stable"] if held else ["success", "grasp_lost"]
        can_env._after({"primitive": "transport", "event": "success", "events": events})
        assert len(can_env.vision._failed) == misses


def test_a_depth_observation_is_refused_with_the_modes_that_work():
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=("can",), observation_mode="depth")
    with pytest.raises(ValueError, match="observation_mode='blind' or 'state'"):
        VisionProposal(env)
    env.close()
