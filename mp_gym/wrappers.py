"""Wrappers for learners: the primitive action as one Box (RAPS-style), for Stable-Baselines3."""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mp_gym.envs.spaces import MOVEMENT_LIST, PRESHAPE_LIST, PRIMITIVE_LIST, real_array


class FlattenPrimitiveAction(gym.ActionWrapper):
    """The Dict primitive action as one ``Box(-1, 1, (21,), float32)``.

    Layout: 7 primitive logits | position (3) | yaw (1) | tilt (2) | 3 movement logits |
    5 preshape logits. Discrete parts are chosen by the argmax of their logits, as RAPS (Dalal et
    al. 2021) encodes its hybrid action; the continuous parts pass through.
    """

    SLICES: ClassVar[dict[str, slice]] = {
        "primitive": slice(0, 7),
        "position": slice(7, 10),
        "yaw": slice(10, 11),
        "tilt": slice(11, 13),
        "movement": slice(13, 16),
        "preshape": slice(16, 21),
    }

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        assert len(PRIMITIVE_LIST) == 7 and len(MOVEMENT_LIST) == 3 and len(PRESHAPE_LIST) == 5
        self.action_space = spaces.Box(-1.0, 1.0, (21,), np.float32)

    def action(self, action):
        # a ValueError naming the Box for a wrong shape, dtype (str, bool, complex) or NaN / inf
        array = real_array(action, (21,), "action", self.action_space)
        s = self.SLICES
        return {
            "primitive": int(np.argmax(array[s["primitive"]])),
            "position": array[s["position"]].astype(np.float32),
            "yaw": array[s["yaw"]].astype(np.float32),
            "tilt": array[s["tilt"]].astype(np.float32),
            "movement": int(np.argmax(array[s["movement"]])),
            "preshape": int(np.argmax(array[s["preshape"]])),
        }

    def action_masks(self) -> np.ndarray:
        return self.env.unwrapped.action_masks()
