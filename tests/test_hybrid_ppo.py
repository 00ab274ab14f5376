"""The hybrid-action policy of mp_gym.hybrid_ppo: its distribution, its action codec and the
documented recipe (plain Stable-Baselines3 PPO on a registered env)."""

import gymnasium as gym
import numpy as np
import pytest

import mp_gym  # noqa: F401  (registers the envs)

ENV = "GraspRobustness-Tombatossals-v0"


def test_hybrid_distribution_respects_the_mask_and_the_relevance():
    import torch as th

    from mp_gym.hybrid_ppo import N_PRIM, HybridDistribution, relevance

    cont, mov, pre = relevance()
    assert cont[5].sum() == 0 and pre[5] == 1  # grasp reads only its preshape
    assert cont[6].sum() == 0 and mov[6] == 0 and pre[6] == 0  # release reads none of them
    assert cont[0].sum() == 6 and mov[0] == 1 and pre[0] == 1  # move reads everything
    th.manual_seed(0)
    d = HybridDistribution()
    params = th.randn(64, d.N_PARAMS, requires_grad=True)
    log_std = th.zeros(N_PRIM, 6, requires_grad=True)
    mask = th.ones(64, N_PRIM)
    mask[:, 4] = 0  # no slide
    d.proba_distribution(params, log_std, mask)
    actions = th.cat([d.sample() for _ in range(20)])
    assert not (actions[:, 0] == 4).any()
    d.proba_distribution(params.repeat(20, 1), log_std, mask.repeat(20, 1))
    logp, entropy = d.log_prob(actions), d.entropy()
    assert th.isfinite(logp).all() and th.isfinite(entropy).all()
    (logp.mean() + entropy.mean()).backward()
    assert th.isfinite(params.grad).all() and params.grad.abs().sum() > 0
    # parameters a primitive ignores do not change its likelihood (release reads none)
    one = HybridDistribution().proba_distribution(params[:1], log_std, mask[:1])
    release = th.tensor([[6, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 0, 0]])
    moved = th.tensor([[6, -0.9, 0.8, -0.7, 0.6, 0.5, -0.4, 2, 4]])
    assert th.allclose(one.log_prob(release), one.log_prob(moved))
    assert not th.allclose(one.log_prob(release), one.log_prob(release - th.eye(9)[0]))


def test_hybrid_action_vector_round_trip():
    import gymnasium as gym

    from mp_gym.hybrid_ppo import wrap_hybrid

    env = wrap_hybrid(gym.make(ENV))
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"observation", "action_mask"} and obs["action_mask"].shape == (7,)
    vector = np.array([5, 0.1, -0.2, 0.3, 0.5, 0.0, 0.0, 1, 2], np.float32)
    action = env.env.action(vector)  # HybridActionVector under the mask observation
    assert action["primitive"] == 5 and action["movement"] == 1 and action["preshape"] == 2
    np.testing.assert_allclose(action["position"], [0.1, -0.2, 0.3], atol=1e-6)
    env.close()


def test_the_recipe_trains_saves_and_loads_with_plain_sb3(tmp_path):
    """The module docstring's recipe: SB3's PPO with HybridPolicy on wrap_hybrid(env)."""
    from stable_baselines3 import PPO

    from mp_gym.hybrid_ppo import HybridPolicy, wrap_hybrid

    env = wrap_hybrid(gym.make(ENV, observation_mode="blind"))
    model = PPO(HybridPolicy, env, n_steps=32, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(32)
    model.save(tmp_path / "hybrid.zip")
    loaded = PPO.load(tmp_path / "hybrid.zip", device="cpu")
    obs, _ = env.reset(seed=1)
    action, _ = loaded.predict(obs, deterministic=True)
    assert action.shape == (9,)
    assert obs["action_mask"][round(float(action[0]))] == 1  # an allowed primitive
    env.close()


def test_a_malformed_action_vector_is_refused_with_the_expected_shape():
    from mp_gym.errors import ParameterError
    from mp_gym.hybrid_ppo import wrap_hybrid

    env = wrap_hybrid(gym.make(ENV))
    env.reset(seed=0)
    with pytest.raises(ParameterError, match="expected"):
        env.step(np.zeros(5, np.float32))
    with pytest.raises(ParameterError, match="finite"):
        env.step(np.full(9, np.nan, np.float32))
    env.close()
