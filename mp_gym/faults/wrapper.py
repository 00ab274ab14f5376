"""The Gymnasium wrapper that injects faults into an mp-gym environment, episode by episode."""

from __future__ import annotations

import gymnasium as gym

from mp_gym.faults.injector import FaultInjector


class FaultInjection(gym.Wrapper):
    """Injects faults into an mp-gym environment (see :mod:`mp_gym.faults`).

    Faults are drawn anew at every ``reset`` from the env's ``faults`` stream (so
    ``reset(seed=s)`` gives the same faults again) and are removed (the model
    restored) at the next ``reset`` and on ``close``. They surface as the abstract events of the
    step (``info["event"]``: ``hardware_failure``, ``grasp_lost``, ``timeout``) and in corrupted
    readings of the observation. ``info["faults"]`` lists the faults acting after the step
    (after a reset: every fault of the episode), ``info["fault_log"]`` when each started and
    ended.

    Args:
        env: an mp-gym environment (wrapped or not).
        faults: a level (``"none"``, ``"easy"``, ``"medium"``, ``"hard"``, ``"diverge"``), a
            :class:`Fault` or a sequence of faults.
    """

    def __init__(self, env: gym.Env, faults="medium") -> None:
        super().__init__(env)
        self.injector = FaultInjector(faults)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self.injector.uninstall()  # the model as compiled before the env resets
        obs, info = self.env.reset(seed=seed, options=options)
        base = self.env.unwrapped
        self.injector.install(base.robot, base.plant, base.stream("faults"))
        info = dict(info, faults=self.injector.describe(), fault_log=list(self.injector.log))
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info = dict(info, faults=self.injector.active(), fault_log=list(self.injector.log))
        return obs, reward, terminated, truncated, info

    def close(self):
        self.injector.uninstall()
        return super().close()
