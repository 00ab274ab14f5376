"""A robot in a compiled world, ready to run FSMs: what ``run_asm`` (``mp-gym run``) and the
Gymnasium envs share, and the one way back to the robot's home keyframe.

The world is composed by :mod:`mp_gym.world`, the robot wrapped by :mod:`mp_gym.robot`, the
factory named by :mod:`mp_gym.embodiments`. With ``MPGYM_PERTURB=N`` (:mod:`mp_gym.seeding`)
every reset moves the free objects by a further ~0.1 mm: a nearby trajectory of the same trial.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from mp_gym import embodiments
from mp_gym.robot.plant import RobotPlant
from mp_gym.robot.robot import Robot, SensorNoise
from mp_gym.robot.spec import CONTROL_PERIOD
from mp_gym.seeding import jitter_pose, perturbation, seed_sequence, stream
from mp_gym.world import WorldInfo, build_world


@dataclass
class Session:
    """A robot in a compiled world: model and data, the world's :class:`WorldInfo`, the
    :class:`~mp_gym.robot.robot.Robot`, the plant the FSMs run on, the factory's options."""

    embodiment: str
    model: mujoco.MjModel
    data: mujoco.MjData
    info: WorldInfo
    robot: Robot
    plant: RobotPlant
    factory_options: dict

    def factory(self):
        """A new factory of this embodiment for this robot."""
        return embodiments.module(self.embodiment).Factory(self.robot, **self.factory_options)

    def go_home(self) -> None:
        """Back to the home keyframe: the robot home, the objects as compiled, the clock at 0.
        A reset then writes the task's poses and ends with :meth:`finish_reset`."""
        go_home(self.model, self.data, self.robot.spec.home_key)

    def finish_reset(self, perturb_rng: np.random.Generator | None = None) -> None:
        """End a reset: the ``MPGYM_PERTURB`` jitter drawn from ``perturb_rng`` (None: none),
        then the derived quantities (``mj_forward``)."""
        finish_reset(self.model, self.data, self.info, perturb_rng)


def go_home(model: mujoco.MjModel, data: mujoco.MjData, home_key: str) -> None:
    """Reset ``data`` to keyframe ``home_key`` (the robot home, the objects as compiled)."""
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, home_key)
    mujoco.mj_resetDataKeyframe(model, data, key)


def finish_reset(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    info: WorldInfo,
    perturb_rng: np.random.Generator | None,
) -> None:
    """The end of every reset: the ``MPGYM_PERTURB`` jitter of the free objects (when
    ``perturb_rng`` is given), then ``mj_forward``."""
    if perturb_rng is not None:
        perturb_objects(data, info, perturb_rng)
    mujoco.mj_forward(model, data)


def make_session(
    embodiment: str,
    *,
    objects=(),
    primitives=(),
    box: bool = False,
    tray: bool = False,
    seed: int | None = 0,
    control_period: float = CONTROL_PERIOD,
    noise: SensorNoise | None = None,
    factory_options: Mapping | None = None,
    sleep: bool = False,
) -> Session:
    """Compile a world with the robot at its home keyframe and wrap it for execution.

    ``seed`` seeds the robot's streams (sensor noise: :mod:`mp_gym.seeding`); with
    ``MPGYM_PERTURB=N`` set, the free objects are jittered (:func:`perturb_objects`) and the
    noise streams are those of the seed mixed with N. ``sleep``: let objects at rest sleep
    (:func:`mp_gym.world.build_world`).
    """
    spec = embodiments.module(embodiment).SPEC
    model, info = build_world(
        spec.scene_path(), objects, box=box, tray=tray, primitives=primitives, sleep=sleep
    )
    data = mujoco.MjData(model)
    go_home(model, data, spec.home_key)
    seq = seed_sequence(seed)
    n = perturbation()
    finish_reset(
        model, data, info, stream(seq, "perturb.pose", perturb=n) if n is not None else None
    )
    robot = Robot(
        model,
        data,
        spec,
        control_period=control_period,
        noise=noise if noise is not None else SensorNoise(),
        rng=seq,
    )
    plant = RobotPlant(robot)
    return Session(embodiment, model, data, info, robot, plant, dict(factory_options or {}))


def perturb_objects(data: mujoco.MjData, info: WorldInfo, rng: np.random.Generator) -> None:
    """The ``MPGYM_PERTURB`` jitter (:func:`mp_gym.seeding.jitter_pose`) of every free object of
    world ``info`` in ``data``, drawn from ``rng`` (a run's ``perturb.pose`` stream). Call it
    after the reset pose is written and before ``mj_forward``."""
    for name in info.objects:
        pos, quat = info.object_pose(data, name)
        info.set_object_pose(data, name, *jitter_pose(pos, quat, rng))


__all__ = ["Session", "finish_reset", "go_home", "make_session", "perturb_objects"]
