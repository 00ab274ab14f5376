"""FlattenPrimitiveAction (mp_gym.wrappers): the Dict primitive action as one Box, on a stand-in
env with the primitive action space (no physics)."""

import gymnasium as gym
import numpy as np
import pytest

from mp_gym.envs.spaces import (
    MOVEMENT_LIST,
    PRESHAPE_LIST,
    PRIMITIVE_LIST,
    decode_action,
    primitive_action_space,
)
from mp_gym.wrappers import FlattenPrimitiveAction


class _PrimitiveSpaceEnv(gym.Env):
    """Only the action space and the action mask of a primitive env."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = primitive_action_space()

    def action_masks(self) -> np.ndarray:
        return np.array([True, True, True, True, False, True, True])


@pytest.fixture
def flat():
    return FlattenPrimitiveAction(_PrimitiveSpaceEnv())


def _flatten(flat, action: dict) -> np.ndarray:
    """The Box action whose logits pick ``action``'s discrete entries."""
    vector = np.full(flat.action_space.shape, -0.5, np.float32)
    s = flat.SLICES
    for key in ("primitive", "movement", "preshape"):
        vector[s[key].start + action[key]] = 0.9
    for key in ("position", "yaw", "tilt"):
        vector[s[key]] = action[key]
    return vector


def test_the_box_covers_the_dict_action_and_its_slices_tile_it(flat):
    assert flat.action_space == gym.spaces.Box(-1.0, 1.0, (21,), np.float32)
    sizes = {"primitive": len(PRIMITIVE_LIST), "movement": len(MOVEMENT_LIST)}
    sizes |= {"preshape": len(PRESHAPE_LIST), "position": 3, "yaw": 1, "tilt": 2}
    covered = sorted(i for s in flat.SLICES.values() for i in range(s.start, s.stop))
    assert covered == list(range(21))
    assert {key: s.stop - s.start for key, s in flat.SLICES.items()} == sizes


def test_a_dict_action_survives_the_round_trip_through_the_box(flat):
    rng = np.random.default_rng(0)
    for _ in range(20):
        action = {
            "primitive": int(rng.integers(len(PRIMITIVE_LIST))),
            "position": rng.uniform(-1, 1, 3).astype(np.float32),
            "yaw": rng.uniform(-1, 1, 1).astype(np.float32),
            "tilt": rng.uniform(-1, 1, 2).astype(np.float32),
            "movement": int(rng.integers(len(MOVEMENT_LIST))),
            "preshape": int(rng.integers(len(PRESHAPE_LIST))),
        }
        back = flat.action(_flatten(flat, action))
        assert back.keys() == action.keys()
        for key, value in action.items():
            np.testing.assert_array_equal(back[key], value)
        assert flat.env.action_space.contains(back)
        decode_action(back, flat.env.action_space)  # the env accepts it


def test_bad_box_actions_are_refused_naming_the_box(flat):
    for bad, why in (
        (np.zeros(20, np.float32), "shape"),
        (np.zeros((1, 21), np.float32), "shape"),
        (np.full(21, np.nan, np.float32), "finite"),
        (np.array(["0"] * 21), "real numbers"),
        (np.zeros(21, bool), "real numbers"),
    ):
        with pytest.raises(ValueError, match=why) as error:
            flat.action(bad)
        assert "Box" in str(error.value)


def test_the_action_mask_is_the_envs(flat):
    assert flat.action_masks().tolist() == flat.env.action_masks().tolist()


def test_the_discrete_action_picks_bins_that_the_env_action_space_holds():
    from mp_gym.wrappers import DiscretePrimitiveAction

    env = DiscretePrimitiveAction(_PrimitiveSpaceEnv(), position_bins=5, angle_bins=3)
    assert env.action_space.nvec.tolist() == [7, 5, 5, 5, 3, 3, 3, 3, 5]
    space = primitive_action_space()
    env.action_space.seed(0)
    for _ in range(20):
        action = env.action(env.action_space.sample())
        assert space.contains({k: action[k] for k in space.spaces})
    first = env.action(np.array([2, 0, 2, 4, 1, 0, 2, 1, 3]))
    assert first["primitive"] == 2 and first["movement"] == 1 and first["preshape"] == 3
    np.testing.assert_array_equal(first["position"], [-1.0, 0.0, 1.0])
    np.testing.assert_array_equal(first["tilt"], [-1.0, 1.0])
    mask = env.action_masks()
    assert mask.shape == (int(env.action_space.nvec.sum()),) and mask[:7].tolist() == (
        _PrimitiveSpaceEnv().action_masks().tolist()
    )


@pytest.mark.parametrize("bad", [[0] * 8, [7, 0, 0, 0, 0, 0, 0, 0, 0], [0.5] * 9, "x"])
def test_a_bad_discrete_action_is_a_value_error_naming_the_space(bad):
    from mp_gym.wrappers import DiscretePrimitiveAction

    with pytest.raises(ValueError, match="MultiDiscrete"):
        DiscretePrimitiveAction(_PrimitiveSpaceEnv()).action(bad)
    with pytest.raises(ValueError, match="position_bins"):
        DiscretePrimitiveAction(_PrimitiveSpaceEnv(), position_bins=1)


_APPROACH = {"position": [0.05, -0.02, 0.2], "direction": [0.0, 0.0, -1.0], "yaw": 30.0}


class _ApproachEnv(_PrimitiveSpaceEnv):
    """A stand-in whose reset reports an approach estimate, and which records its actions."""

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.actions = []
        return np.zeros(1, np.float32), {"approach": _APPROACH}

    def step(self, action):
        self.actions.append(action)
        return np.zeros(1, np.float32), 0.0, False, False, {}


def test_the_estimate_relative_action_is_zero_at_the_estimate():
    from mp_gym.envs.spaces import MAX_YAW_DEG, to_normalised, to_world
    from mp_gym.wrappers import EstimateRelativeAction

    env = EstimateRelativeAction(_ApproachEnv(), reach=0.2)
    env.reset(seed=0)
    env.step({"primitive": 0})  # every pose key omitted: 0, the estimate
    sent = env.unwrapped.actions[-1]
    np.testing.assert_allclose(sent["position"], to_normalised([0.05, -0.02, 0.2]), atol=1e-6)
    np.testing.assert_allclose(sent["yaw"], [30.0 / MAX_YAW_DEG])
    np.testing.assert_allclose(sent["tilt"], [0.0, 0.0], atol=1e-12)
    env.step({"primitive": 1, "position": [0.0, 0.0, 0.75], "yaw": [1.0], "tilt": [0.5, 0.0]})
    sent = env.unwrapped.actions[-1]
    np.testing.assert_allclose(to_world(sent["position"]), [0.05, -0.02, 0.35], atol=1e-6)
    assert sent["yaw"][0] == 1.0 and sent["tilt"][0] == 0.5  # added, clipped to the range
    _, _, _, _, _ = env.step({"primitive": 1, "position": [0.0, 0.0, 0.75]})
    assert env.unwrapped.actions[-1]["primitive"] == 1


def test_the_tray_carry_origin_moves_transport_and_place_only():
    from mp_gym.envs.spaces import PRIMITIVE_LIST, to_world
    from mp_gym.vocabulary import Primitive
    from mp_gym.wrappers import EstimateRelativeAction

    class TrayEnv(_ApproachEnv):
        def reset(self, *, seed=None, options=None):
            obs, info = super().reset(seed=seed)
            return obs, {**info, "tray": {"position": [0.0, 0.16, 0.004]}}

    env = EstimateRelativeAction(TrayEnv(), reach=0.2, carry_origin="tray")
    env.reset(seed=0)
    sent = {}
    for p in Primitive:
        env.step({"primitive": PRIMITIVE_LIST.index(p), "position": [0.5, 0.0, 0.0]})
        sent[p] = to_world(env.unwrapped.actions[-1]["position"])
    for p in (Primitive.TRANSPORT, Primitive.PLACE):  # x-y about the tray, z the estimate's
        np.testing.assert_allclose(sent[p], [0.1, 0.16, 0.2], atol=1e-6)
    for p in (Primitive.MOVE, Primitive.GRASP, Primitive.PUSH, Primitive.SLIDE):
        np.testing.assert_allclose(sent[p], [0.15, -0.02, 0.2], atol=1e-6)


def test_the_estimate_relative_action_refuses_what_it_cannot_place():
    from mp_gym.errors import ParameterError
    from mp_gym.wrappers import EstimateRelativeAction

    with pytest.raises(ParameterError, match="reach"):
        EstimateRelativeAction(_ApproachEnv(), reach=0.0)
    env = EstimateRelativeAction(_ApproachEnv())
    with pytest.raises(gym.error.ResetNeeded):
        env.step({"primitive": 0})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="position"):
        env.step({"primitive": 0, "position": [np.nan, 0.0, 0.0]})

    class NoEstimate(_ApproachEnv):
        def reset(self, *, seed=None, options=None):
            return super().reset(seed=seed)[0], {}

    with pytest.raises(ParameterError, match="GraspRobustness"):
        EstimateRelativeAction(NoEstimate()).reset(seed=0)
    with pytest.raises(ParameterError, match="carry origin"):
        EstimateRelativeAction(_ApproachEnv(), carry_origin="box")
    with pytest.raises(ParameterError, match="PushPick"):
        EstimateRelativeAction(_ApproachEnv(), carry_origin="tray").reset(seed=0)
