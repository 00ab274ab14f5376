"""Registered task scenes for ``mp-gym run --scene NAME``: run a whole ASM in a task's world
(sampled as the task's reset samples it) instead of the world of the ASM's ``<environment>``.
The ASM's environment stays what the plan believes; the scene is what is there."""

from __future__ import annotations

from mp_gym.envs.registration import TASKS
from mp_gym.errors import UnknownNameError, choices

#: scene name -> the task env's entry point (``module:Class``)
SCENES = {task.scene: task.entry_point for task in TASKS.values()}


def scene_session(scene: str, embodiment: str, *, seed: int | None = 0, factory_options=None):
    """The session (robot, world, plant) of task ``scene`` after a reset with ``seed``."""
    import importlib

    if scene not in SCENES:
        raise UnknownNameError(choices(scene, list(SCENES), "scene"))
    module, cls = SCENES[scene].split(":")
    kwargs = dict(factory_options or {})
    env = getattr(importlib.import_module(module), cls)(embodiment, **kwargs)
    env.reset(seed=seed)
    return env.session
