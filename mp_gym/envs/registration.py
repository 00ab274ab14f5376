"""Registration of the environments: one flat list, string entry points, so that importing
mp_gym stays cheap (no MuJoCo until an env is made)."""

from __future__ import annotations

import gymnasium

_ROBOTS = {"Tombatossals": "tombatossals", "Melfa": "melfa"}
_TASKS = {
    # task: (entry point, max_episode_steps)
    # BoxEmpty: the experiments' vision strategy needs 2.56 attempts per object of about 9
    # primitives each (baselines/results/box_empty.md): ~115 for 5 objects, and 150 leaves room
    "BoxEmpty": ("mp_gym.envs.tasks:BoxEmptyEnv", 150),
    "GraspRobustness": ("mp_gym.envs.tasks:GraspRobustnessEnv", 8),
    "PushPick": ("mp_gym.envs.tasks:PushPickEnv", 20),
}

ENV_IDS = tuple(f"{task}-{robot}-v0" for task in _TASKS for robot in _ROBOTS)


def register_envs() -> None:
    for task, (entry_point, max_steps) in _TASKS.items():
        for robot, embodiment in _ROBOTS.items():
            env_id = f"{task}-{robot}-v0"
            if env_id not in gymnasium.registry:
                gymnasium.register(
                    id=env_id,
                    entry_point=entry_point,
                    max_episode_steps=max_steps,
                    kwargs={"embodiment": embodiment},
                )
