"""Registration of the environments: one flat list, string entry points, so that importing
mp_gym stays cheap (no MuJoCo until an env is made)."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium

_ROBOTS = {"Tombatossals": "tombatossals", "Melfa": "melfa"}


@dataclass(frozen=True)
class Task:
    """A registered task: its env class (``module:Class``), its episode limit and the scene name
    ``mp-gym run --scene`` knows it by."""

    entry_point: str
    max_episode_steps: int
    scene: str


TASKS = {
    # BoxEmpty: the experiments' vision strategy needs 2.56 attempts per object of about 9
    # primitives each (baselines/results/box_empty.md): ~115 for 5 objects, and 150 leaves room
    "BoxEmpty": Task("mp_gym.envs.tasks:BoxEmptyEnv", 150, "box_empty"),
    "GraspRobustness": Task("mp_gym.envs.tasks:GraspRobustnessEnv", 8, "grasp_robustness"),
    "PushPick": Task("mp_gym.envs.tasks:PushPickEnv", 20, "push_pick"),
}

ENV_IDS = tuple(f"{task}-{robot}-v0" for task in TASKS for robot in _ROBOTS)


def register_envs() -> None:
    for task_name, task in TASKS.items():
        for robot, embodiment in _ROBOTS.items():
            env_id = f"{task_name}-{robot}-v0"
            if env_id not in gymnasium.registry:
                gymnasium.register(
                    id=env_id,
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
