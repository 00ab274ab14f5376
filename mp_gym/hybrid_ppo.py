"""A hybrid (parameterized) action policy for Stable-Baselines3's PPO on the Dict primitive action.

The recipe, on any registered env (``baselines/train.py`` adds VecNormalize, the hyperparameters
of its results and a warm start from the scripted planner)::

    import gymnasium as gym
    from stable_baselines3 import PPO

    import mp_gym  # registers the envs
    from mp_gym.hybrid_ppo import HybridPolicy, wrap_hybrid

    env = wrap_hybrid(gym.make("GraspRobustness-Tombatossals-v0", observation_mode="blind"))
    model = PPO(HybridPolicy, env, n_steps=256, batch_size=64)
    model.learn(10_000)
    model.save("hybrid.zip")  # PPO.load("hybrid.zip") once this module is imported

SB3 has no parameterized-action support (sb3-contrib issue 65): its rollout buffers store actions
as one float array (``get_action_dim`` refuses a Dict) and MaskablePPO masks only discrete spaces.
So the design keeps SB3's PPO (its buffer, GAE, clipped loss, callbacks, saving, VecNormalize) and
swaps two things:

1. **A lossless vector codec of the Dict action** (:class:`HybridActionVector`): the env sees the
   Dict action; SB3 sees ``Box((9,))`` laid out as ``[primitive index | position (3) | yaw (1) |
   tilt (2) | movement index | preshape index]``. The indices travel as floats in the buffer and
   are read back with ``round``; this is storage, not an encoding the policy has to learn
   (unlike the RAPS-style argmax over 21 Gaussian logits of
   :class:`mp_gym.wrappers.FlattenPrimitiveAction`).
2. **A hybrid distribution** (:class:`HybridDistribution`), as in H-PPO (Fan et al. 2019) and
   P-DQN's parameterized actions (Xiong et al. 2018): a categorical over the 7 primitives whose
   masked logits are -1e8 (``exp`` of it is exactly 0, and ``0 * -1e8`` keeps the entropy finite
   where -inf would give NaN), then, **per primitive**, a diagonal Gaussian over its continuous
   parameters (position, yaw, tilt; state-independent log std per primitive) and categoricals over
   its movement and preshape. ``log pi(a) = log pi(k) + sum_j rel[k, j] log pi(x_j | k)``: only the
   parameters primitive ``k`` reads (``rel``, derived from :data:`mp_gym.vocabulary.PRIMITIVES`
   exactly as :func:`mp_gym.envs.spaces.decode_action` reads them) enter its likelihood and its
   entropy, so ignored parameters add no noise to the policy gradient. The entropy is
   ``H(k) + sum_k pi(k) H(x | k)`` (exact, differentiable).

The action mask reaches the policy through the observation (:class:`ActionMaskObservation`:
``{"observation": obs, "action_mask": mask}``), so it is stored with each sample in SB3's
DictRolloutBuffer and applied identically when acting and when the PPO loss re-evaluates the
action, a mask that varies per state included (``sensed_preconditions``). The features extractor
reads only ``"observation"``; VecNormalize normalises only that key.
"""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from mp_gym.envs.spaces import MOVEMENT_LIST, PRESHAPE_LIST, PRIMITIVE_LIST
from mp_gym.errors import ParameterError
from mp_gym.vocabulary import PRIMITIVES, Kind

N_PRIM, N_MOV, N_PRE, N_CONT = len(PRIMITIVE_LIST), len(MOVEMENT_LIST), len(PRESHAPE_LIST), 6
MASKED_LOGIT = -1e8
#: Vector layout of the Dict action (SB3's storage of it).
LAYOUT: dict[str, slice] = {
    "primitive": slice(0, 1),
    "position": slice(1, 4),
    "yaw": slice(4, 5),
    "tilt": slice(5, 7),
    "movement": slice(7, 8),
    "preshape": slice(8, 9),
}


def relevance() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which parameters each primitive reads: (7, 6) continuous, (7,) movement, (7,) preshape."""
    cont = np.zeros((N_PRIM, N_CONT), np.float32)
    mov = np.zeros(N_PRIM, np.float32)
    pre = np.zeros(N_PRIM, np.float32)
    for k, primitive in enumerate(PRIMITIVE_LIST):
        for spec in PRIMITIVES[primitive].params:
            if spec.kind is Kind.PATH:
                cont[k, 0:3] = 1.0
            elif spec.kind is Kind.MOVEMENT:
                mov[k] = 1.0
            elif spec.kind is Kind.PRESHAPE:
                pre[k] = 1.0
            elif spec.name == "yaw":
                cont[k, 3] = 1.0
            elif spec.name == "approach":
                cont[k, 4:6] = 1.0
    return cont, mov, pre


# -- wrappers --------------------------------------------------------------------------------------


class HybridActionVector(gym.ActionWrapper):
    """The Dict primitive action stored as ``Box((9,))``: indices as floats, parameters as is."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        low = np.array([0, -1, -1, -1, -1, -1, -1, 0, 0], np.float32)
        high = np.array([N_PRIM - 1, 1, 1, 1, 1, 1, 1, N_MOV - 1, N_PRE - 1], np.float32)
        self.action_space = spaces.Box(low, high, dtype=np.float32)

    def action(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (9,) or not np.isfinite(a).all():
            raise ParameterError(
                f"hybrid action of shape {a.shape}: expected {self.action_space}, every entry "
                f"finite ([primitive | position (3) | yaw | tilt (2) | movement | preshape])"
            )
        return {
            "primitive": int(np.clip(round(a[0]), 0, N_PRIM - 1)),
            "position": a[LAYOUT["position"]].astype(np.float32),
            "yaw": a[LAYOUT["yaw"]].astype(np.float32),
            "tilt": a[LAYOUT["tilt"]].astype(np.float32),
            "movement": int(np.clip(round(a[7]), 0, N_MOV - 1)),
            "preshape": int(np.clip(round(a[8]), 0, N_PRE - 1)),
        }

    def action_masks(self) -> np.ndarray:
        return self.env.unwrapped.action_masks()

    @staticmethod
    def encode(action: dict) -> np.ndarray:
        """The vector of a Dict action (what :meth:`action` decodes back to it); parameters the
        action leaves out are 0 (the primitive does not read them)."""
        vec = np.zeros(9, np.float32)
        vec[0] = int(action["primitive"])
        for key in ("position", "yaw", "tilt"):
            if key in action:
                vec[LAYOUT[key]] = np.asarray(action[key], np.float32).reshape(-1)
        vec[7] = int(action.get("movement", 0))
        vec[8] = int(action.get("preshape", 0))
        return vec


class ActionMaskObservation(gym.ObservationWrapper):
    """``{"observation": obs, "action_mask": the primitive mask as 0/1 floats}``."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = spaces.Dict(
            {
                "observation": env.observation_space,
                "action_mask": spaces.Box(0.0, 1.0, (N_PRIM,), np.float32),
            }
        )

    def observation(self, observation):
        mask = np.asarray(self.env.unwrapped.action_masks(), dtype=np.float32)
        return {"observation": observation, "action_mask": mask}


def wrap_hybrid(env: gym.Env) -> gym.Env:
    """An env with the Dict action made ready for :class:`HybridPolicy`."""
    return ActionMaskObservation(HybridActionVector(env))


# -- the distribution ---------------------------------------------------------------------------


class HybridDistribution(Distribution):
    """Masked categorical over primitives, then per-primitive Gaussian + categorical parameters."""

    #: flat size of the parameters one state gives the distribution (without the log std)
    N_PARAMS: ClassVar[int] = N_PRIM + N_PRIM * (N_CONT + N_MOV + N_PRE)

    def __init__(self) -> None:
        super().__init__()
        cont, mov, pre = relevance()
        self.rel_cont, self.rel_mov, self.rel_pre = (th.as_tensor(x) for x in (cont, mov, pre))

    def proba_distribution_net(self, latent_dim: int, log_std_init: float = 0.0):
        net = nn.Linear(latent_dim, self.N_PARAMS)
        log_std = nn.Parameter(th.full((N_PRIM, N_CONT), float(log_std_init)))
        return net, log_std

    def proba_distribution(self, params: th.Tensor, log_std: th.Tensor, mask: th.Tensor | None):
        b = params.shape[0]
        i = 0
        logits = params[:, i : i + N_PRIM]
        i += N_PRIM
        self.mean = params[:, i : i + N_PRIM * N_CONT].reshape(b, N_PRIM, N_CONT)
        i += N_PRIM * N_CONT
        mov = params[:, i : i + N_PRIM * N_MOV].reshape(b, N_PRIM, N_MOV)
        i += N_PRIM * N_MOV
        pre = params[:, i : i + N_PRIM * N_PRE].reshape(b, N_PRIM, N_PRE)
        if mask is not None:
            logits = th.where(mask > 0.5, logits, th.full_like(logits, MASKED_LOGIT))
        self.std = log_std.exp().expand(b, N_PRIM, N_CONT)
        self.log_std = log_std.expand(b, N_PRIM, N_CONT)
        self.prim = th.distributions.Categorical(logits=logits)
        self.mov = th.distributions.Categorical(logits=mov)
        self.pre = th.distributions.Categorical(logits=pre)
        device = params.device
        self.rel_cont = self.rel_cont.to(device)
        self.rel_mov, self.rel_pre = self.rel_mov.to(device), self.rel_pre.to(device)
        return self

    @staticmethod
    def _pick(x: th.Tensor, k: th.Tensor) -> th.Tensor:
        """Row ``k[b]`` of ``x[b]`` for every b: (B, P, ...) -> (B, ...)."""
        index = k.view(-1, *([1] * (x.dim() - 1))).expand(-1, 1, *x.shape[2:])
        return x.gather(1, index).squeeze(1)

    def _compose(self, k, cont, m, p) -> th.Tensor:
        return th.cat([k[:, None].float(), cont, m[:, None].float(), p[:, None].float()], dim=1)

    def sample(self) -> th.Tensor:
        k = self.prim.sample()
        cont = self._pick(self.mean, k) + self._pick(self.std, k) * th.randn_like(self.mean[:, 0])
        m = self._pick(self.mov.sample(), k)
        p = self._pick(self.pre.sample(), k)
        return self._compose(k, cont, m, p)

    def mode(self) -> th.Tensor:
        k = self.prim.probs.argmax(dim=1)
        cont = self._pick(self.mean, k)
        m = self._pick(self.mov.probs.argmax(dim=2), k)
        p = self._pick(self.pre.probs.argmax(dim=2), k)
        return self._compose(k, cont, m, p)

    def log_prob(self, actions: th.Tensor) -> th.Tensor:
        k = actions[:, 0].round().long().clamp(0, N_PRIM - 1)
        cont = actions[:, 1:7]
        m = actions[:, 7].round().long().clamp(0, N_MOV - 1)
        p = actions[:, 8].round().long().clamp(0, N_PRE - 1)
        mean, std, log_std = self._pick(self.mean, k), self._pick(self.std, k), None
        log_std = self._pick(self.log_std, k)
        gauss = -0.5 * ((cont - mean) / std) ** 2 - log_std - 0.5 * np.log(2 * np.pi)
        logp = self.prim.log_prob(k) + (self.rel_cont[k] * gauss).sum(dim=1)
        mov_logp = self._pick(self.mov.logits, k).gather(1, m[:, None]).squeeze(1)
        pre_logp = self._pick(self.pre.logits, k).gather(1, p[:, None]).squeeze(1)
        return logp + self.rel_mov[k] * mov_logp + self.rel_pre[k] * pre_logp

    def entropy(self) -> th.Tensor:
        gauss = (self.log_std + 0.5 * (1.0 + np.log(2 * np.pi))) * self.rel_cont  # (B, P, 6)
        per_prim = gauss.sum(dim=2) + self.rel_mov * self.mov.entropy()
        per_prim = per_prim + self.rel_pre * self.pre.entropy()
        return self.prim.entropy() + (self.prim.probs * per_prim).sum(dim=1)

    def actions_from_params(self, params, log_std, mask=None, deterministic: bool = False):
        self.proba_distribution(params, log_std, mask)
        return self.get_actions(deterministic=deterministic)

    def log_prob_from_params(self, params, log_std, mask=None):
        actions = self.actions_from_params(params, log_std, mask)
        return actions, self.log_prob(actions)


# -- the policy -----------------------------------------------------------------------------------


class ObservationOnlyExtractor(BaseFeaturesExtractor):
    """Flattens ``obs["observation"]``; the mask goes to the distribution, not the network."""

    def __init__(self, observation_space: spaces.Dict) -> None:
        inner = observation_space["observation"]
        super().__init__(observation_space, int(np.prod(inner.shape)))

    def forward(self, observations: dict) -> th.Tensor:
        return th.flatten(observations["observation"], start_dim=1).float()


class HybridPolicy(ActorCriticPolicy):
    """Actor-critic MLP with a :class:`HybridDistribution` head (use with ``PPO``)."""

    def __init__(self, observation_space, action_space, lr_schedule, **kwargs) -> None:
        kwargs.setdefault("features_extractor_class", ObservationOnlyExtractor)
        kwargs.pop("use_sde", None)
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)

    def _build(self, lr_schedule) -> None:
        self._build_mlp_extractor()
        self.action_dist = HybridDistribution()
        self.action_net, self.log_std = self.action_dist.proba_distribution_net(
            self.mlp_extractor.latent_dim_pi, self.log_std_init
        )
        self.value_net = nn.Linear(self.mlp_extractor.latent_dim_vf, 1)
        if self.ortho_init:
            gains = {
                self.features_extractor: np.sqrt(2),
                self.mlp_extractor: np.sqrt(2),
                self.action_net: 0.01,
                self.value_net: 1.0,
            }
            for module, gain in gains.items():
                module.apply(lambda m, g=gain: self.init_weights(m, gain=g))
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def _dist(self, obs, latent_pi) -> HybridDistribution:
        mask = obs.get("action_mask") if isinstance(obs, dict) else None
        return self.action_dist.proba_distribution(self.action_net(latent_pi), self.log_std, mask)

    def _latents(self, obs):
        features = self.extract_features(obs)
        if self.share_features_extractor:
            return self.mlp_extractor(features)
        pi_features, vf_features = features
        return self.mlp_extractor.forward_actor(pi_features), self.mlp_extractor.forward_critic(
            vf_features
        )

    def forward(self, obs, deterministic: bool = False):
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._dist(obs, latent_pi)
        actions = distribution.get_actions(deterministic=deterministic)
        return actions, self.value_net(latent_vf), distribution.log_prob(actions)

    def evaluate_actions(self, obs, actions):
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._dist(obs, latent_pi)
        return self.value_net(latent_vf), distribution.log_prob(actions), distribution.entropy()

    def get_distribution(self, obs) -> HybridDistribution:
        features = super(ActorCriticPolicy, self).extract_features(obs, self.pi_features_extractor)
        return self._dist(obs, self.mlp_extractor.forward_actor(features))
