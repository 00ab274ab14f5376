"""Where an env's Python per control tick goes: the bench's scripted episodes, each part timed.

``mp-gym bench`` gives one figure per env, ``python_us_per_tick``: the step calls' wall time less
what MuJoCo's step timer counted in them. This splits that figure by part, in microseconds per
control tick over the same scripted sequence (:func:`mp_gym.bench.scripted_actions`)::

    python baselines/tick_profile.py GraspRobustness-Melfa-v0
    python baselines/tick_profile.py PushPick-Tombatossals-v0 --episodes 40

Parts, each the wall time of its calls (the nested ones' timers included in their parent):

- per tick: the arm's and the hand's servo ticks, the rest of ``Robot.step`` around the physics
  (MuJoCo's own ``mjTIMER_STEP``, not Python, is left out) and each controller class's ``tick``;
- each event's conditions: every tick, and once more at a step's end (``info["events"]``);
- per step (spread over the step's ticks): decoding the action, translating its one-state ASM,
  each controller's ``start`` and ``end``, and the observation;
- ``run loop and the rest``: the step calls' Python that no part above holds (the state loop,
  the plant's warning check, the trace, the Gymnasium wrappers).

The timers are wrappers on the env's own factory, robot and module functions; each costs about
0.2 us a call, which its parent's figure includes. Figures in a shared machine's hour move by a
third (``BENCHMARKS.md``): compare parts within one run.
"""

from __future__ import annotations

import argparse
import collections
import time

import mp_gym.numerics

import gymnasium as gym
import mujoco

import mp_gym  # noqa: F401 (registers the env IDs)
from mp_gym.bench import scripted_actions
from mp_gym.envs import primitive_env
from mp_gym.envs.registration import env_id_argument

_clock = time.perf_counter


class _Timers:
    """Wall time per label, counted only while ``active`` (the step calls: a reset's
    observation is not a step's)."""

    def __init__(self) -> None:
        self.wall: collections.Counter[str] = collections.Counter()
        self.active = False

    def wrap(self, fn, label: str):
        wall = self.wall

        def timed(*args, **kwargs):
            if not self.active:
                return fn(*args, **kwargs)
            t0 = _clock()
            try:
                return fn(*args, **kwargs)
            finally:
                wall[label] += _clock() - t0

        return timed


def _instrument(env, timers: _Timers) -> None:
    """Timers on the env's robot, factory (its controllers and conditions) and step parts."""
    u = env.unwrapped
    robot, factory = u.robot, u.factory
    robot.arm.tick = timers.wrap(robot.arm.tick, "tick: arm servo")
    robot.hand.tick = timers.wrap(robot.hand.tick, "tick: hand servo")
    robot.step = timers.wrap(robot.step, "robot.step")
    u._get_obs = timers.wrap(u._get_obs, "step: observation")

    controller = factory.controller
    conditions = factory.conditions

    def timed_controller(bound):
        name, build = controller(bound)

        def timed_build():
            c = build()
            kind = type(c).__name__
            c.tick = timers.wrap(c.tick, f"tick: {kind}.tick")
            c.start = timers.wrap(c.start, f"step: {kind}.start")
            c.end = timers.wrap(c.end, f"step: {kind}.end")
            return c

        return name, timers.wrap(timed_build, "step: controller built")

    def timed_conditions(event, bound):
        label = f"conditions: {event.value}"
        return tuple(timers.wrap(c, label) for c in conditions(event, bound))

    factory.controller = timed_controller
    factory.conditions = timed_conditions


def profile(env_id: str, episodes: int) -> tuple[dict[str, float], float, float, float]:
    """(part -> us per tick, Python us per tick, physics us per tick, ticks per step) over
    ``episodes`` seeds."""
    env = gym.make(env_id)
    timers = _Timers()
    _instrument(env, timers)
    module_parts = {"decode_action": "step: decode action", "translate": "step: translate ASM"}
    saved = {name: getattr(primitive_env, name) for name in module_parts}
    for name, label in module_parts.items():
        setattr(primitive_env, name, timers.wrap(saved[name], label))
    timer = env.unwrapped.plant.robot.data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)]
    steps = wall = physics = 0.0
    calls = 0
    try:
        for seed in range(-1, episodes):  # seed -1: a warm-up, not counted
            _, info = env.reset(seed=max(seed, 0))
            for action in scripted_actions(env, info):
                timers.active = seed >= 0
                p0, t0 = timer.duration, _clock()
                _, _, _, _, info = env.step(action)
                if timers.active:
                    wall += _clock() - t0
                    physics += timer.duration - p0
                    steps += info["physics_steps"]
                    calls += 1
                timers.active = False
    finally:
        for name, fn in saved.items():
            setattr(primitive_env, name, fn)
        env.close()
    ticks = steps / env.unwrapped.robot.physics_steps_per_tick
    parts = dict(timers.wall)
    robot_step = parts.pop("robot.step")
    parts["tick: Robot.step around the physics"] = (
        robot_step - parts["tick: arm servo"] - parts["tick: hand servo"] - physics
    )
    python = wall - physics
    parts["run loop and the rest"] = python - sum(parts.values())
    return (
        {k: v / ticks * 1e6 for k, v in parts.items()},
        python / ticks * 1e6,
        physics / ticks * 1e6,
        ticks / calls,
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "env_id", type=env_id_argument, help="a registered ID, e.g. GraspRobustness-Melfa-v0"
    )
    parser.add_argument("--episodes", type=int, default=20, help="seeds 0..N-1 (default 20)")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be at least 1, got {args.episodes}")
    parts, python, physics, ticks_per_step = profile(args.env_id, args.episodes)
    print(
        f"{args.env_id}, {args.episodes} episodes: Python {python:.1f} us a control tick, "
        f"{ticks_per_step:.1f} ticks a step"
    )
    print(
        f"(physics {physics:.1f} us a tick by MuJoCo's step timer; a ratio of 0.9 leaves "
        f"{physics / 9:.1f} us for the Python)"
    )
    for name, us in sorted(parts.items(), key=lambda kv: -kv[1]):
        print(f"  {us:6.2f}  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
