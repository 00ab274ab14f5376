"""What a robot part carries from one control tick to the next (servo targets, the hand's
closing, the grasp detector's memory, the plant's clock), saved and restored by name so that a
pickled or deep-copied env continues bitwise like the original, mid-episode.

A part lists those attributes in ``EPISODE_STATE``; everything else it holds is either fixed at
construction or recomputed from the MuJoCo data each tick.
"""

from __future__ import annotations

import copy

import numpy as np


def episode_state(part) -> dict:
    """Copies of ``part``'s ``EPISODE_STATE`` attributes."""
    return {name: copy.deepcopy(getattr(part, name)) for name in part.EPISODE_STATE}


def restore_episode_state(part, saved: dict) -> None:
    """Set ``part``'s attributes from :func:`episode_state`; lists and arrays in place, so that
    views of them (a hand's control targets) stay live."""
    for name, value in saved.items():
        current = getattr(part, name)
        if isinstance(current, (list, np.ndarray)):
            current[:] = value
        else:
            setattr(part, name, value)
