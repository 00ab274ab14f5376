"""Gymnasium environments whose action is one abstract primitive with its parameters."""

from mp_gym.envs.registration import ENV_IDS, register_envs

__all__ = ["ENV_IDS", "register_envs"]
