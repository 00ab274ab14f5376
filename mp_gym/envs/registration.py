"""Registration of the environments: every task on every declared embodiment (the plugins of
:mod:`mp_gym.embodiments`), string entry points, so that importing mp_gym stays cheap (no MuJoCo
until an env is made; a broken plugin's IDs are refused then, with the plugin's problem)."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium

from mp_gym import embodiments


@dataclass(frozen=True)
class Task:
    """A registered task: its env class (``module:Class``), its episode limit and the scene name
    ``mp-gym run --scene`` knows it by."""

    entry_point: str
    max_episode_steps: int
    scene: str


TASKS = {
    # BoxEmpty: 150 primitives, the bound the learning results stand on. The experiments set
    # their own (box_empty.MAX_PRIMITIVES): their vision runs took a median of 186 primitives,
    # looks, slides and drags included (baselines/results/box_empty.trials.jsonl, d78414f)
    "BoxEmpty": Task("mp_gym.envs.tasks:BoxEmptyEnv", 150, "box_empty"),
    "GraspRobustness": Task("mp_gym.envs.tasks:GraspRobustnessEnv", 8, "grasp_robustness"),
    "PushPick": Task("mp_gym.envs.tasks:PushPickEnv", 20, "push_pick"),
}


def env_id(task: str, embodiment: str) -> str:
    """``BoxEmpty`` on ``tombatossals``: ``BoxEmpty-Tombatossals-v0``."""
    return f"{task}-{embodiments.env_name(embodiment)}-v0"


#: Every registered env ID: the tasks on each embodiment declared when mp_gym was imported.
ENV_IDS = tuple(env_id(task, e) for task in TASKS for e in embodiments.names())


def register_envs() -> None:
    for task_name, task in TASKS.items():
        for embodiment in embodiments.names():
            name = env_id(task_name, embodiment)
            if name not in gymnasium.registry:
                gymnasium.register(
                    id=name,
                    entry_point=task.entry_point,
                    max_episode_steps=task.max_episode_steps,
                    kwargs={"embodiment": embodiment},
                )


def env_id_argument(text: str) -> str:
    """An argparse ``type`` for an env ID: a usage error naming the close match and every ID,
    where ``gymnasium.make`` would end in a traceback suggesting a Gymnasium env."""
    import argparse

    from mp_gym.errors import choices

    if text not in ENV_IDS:
        raise argparse.ArgumentTypeError(choices(text, ENV_IDS, "env ID"))
    return text
