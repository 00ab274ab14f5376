"""What a compiled robot layer could save at most: a tick's Python with the servo ticks replayed.

The robot layer's Python per control tick (``Robot.step``: the arm's resolved-rate servo, the
hand's ramps and contact freezes, the physics stepped with the sensors in the last step only)
is what a compiled robot layer would replace; the controllers, the conditions and the runtime
above it would stay Python. This bounds what that would save without writing it: each of the
bench's scripted episodes (:func:`mp_gym.bench.scripted_actions`) runs as is, then once more
recording, tick by tick, what the robot layer computed (the actuator controls and the arm's and
the hand's ``EPISODE_STATE``), then a third time with ``Robot.step`` replaced by a replay of
those records and one ``mj_step`` call::

    python baselines/robot_layer_bound.py GraspRobustness-Melfa-v0
    python baselines/robot_layer_bound.py PushPick-Melfa-v0 --episodes 20 --json bound.json

The replay runs the same trajectory (the same physics steps per step and the same final
``qpos``, bit for bit: checked, and printed), so its Python per tick (the step calls' wall time
less MuJoCo's step timer, as the bench computes it) is the episode's without the robot layer's,
plus the replay's own bookkeeping (a copy of the controls and the state restored by name:
``replay_us``, timed alone). A compiled layer keeps its state in C and would cost one call a
tick, about a microsecond; the bound leaves that out.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import sys
import timeit
from pathlib import Path

import mp_gym.numerics

import gymnasium as gym
import mujoco

import mp_gym  # noqa: F401 (registers the env IDs)
from mp_gym.bench import _episode
from mp_gym.envs.registration import env_id_argument
from mp_gym.provenance import provenance
from mp_gym.robot.robot import step_physics
from mp_gym.robot.state import episode_state, restore_episode_state


def _python_us_per_tick(records, nstep: int) -> float:
    steps = sum(r[1] for r in records)
    return 1e6 * sum(r[2] - r[3] for r in records) * nstep / steps


def _qpos_hash(data) -> str:
    return hashlib.sha256(data.qpos.tobytes()).hexdigest()


def bound(env_id: str, episodes: int) -> dict:
    """Python per tick as is and with the robot layer replayed, over ``episodes`` seeds."""
    env = gym.make(env_id)
    robot = env.unwrapped.robot
    arm, hand, model, data = robot.arm, robot.hand, robot.model, robot.data
    nstep = robot.physics_steps_per_tick
    dt = nstep * model.opt.timestep

    def recording(records: list):
        def step(n_physics_steps=None):  # Robot.step's own work, recorded after the servo ticks
            arm.tick(dt)
            hand.tick(dt)
            records.append((data.ctrl.copy(), episode_state(arm), episode_state(hand)))
            step_physics(model, data, nstep)

        return step

    def replaying(records: list):
        ticks, ctrl = iter(records), data.ctrl

        def step(n_physics_steps=None):
            controls, arm_state, hand_state = next(ticks)
            ctrl[:] = controls
            restore_episode_state(arm, arm_state)
            restore_episode_state(hand, hand_state)
            mujoco.mj_step(model, data, nstep)

        return step

    as_is, replayed, same = [], [], True
    try:
        _episode(env, 0)  # warm-up: the passive checker's first step, caches
        for seed in range(1, episodes + 1):
            first = _episode(env, seed)
            first_qpos = _qpos_hash(data)
            records: list = []
            robot.step = recording(records)
            _episode(env, seed)
            robot.step = replaying(records)
            again = _episode(env, seed)
            del robot.step  # the instance attribute gone: Robot.step again
            same = (
                same
                and _qpos_hash(data) == first_qpos
                and [r[1] for r in again] == [r[1] for r in first]
            )
            as_is.append(_python_us_per_tick(first, nstep))
            replayed.append(_python_us_per_tick(again, nstep))
        controls, arm_state, hand_state = records[len(records) // 2]

        def bookkeeping():
            data.ctrl[:] = controls
            restore_episode_state(arm, arm_state)
            restore_episode_state(hand, hand_state)

        replay_us = min(timeit.repeat(bookkeeping, number=2000, repeat=5)) / 2000 * 1e6
    finally:
        vars(robot).pop("step", None)
        env.close()
    python, without = statistics.fmean(as_is), statistics.fmean(replayed)
    layer = python - without + replay_us
    return {
        "python_us_per_tick": round(python, 2),
        "replayed_us_per_tick": round(without, 2),
        "replay_us": round(replay_us, 2),
        "robot_layer_us_per_tick": round(layer, 2),
        "robot_layer_share": round(layer / python, 3),
        "episodes": episodes,
        "same_trajectories": same,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("env_ids", nargs="+", type=env_id_argument, metavar="ENV_ID")
    parser.add_argument("--episodes", type=int, default=10, help="seeds per env (default 10)")
    parser.add_argument("--json", type=Path, help="write the figures and provenance here")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be at least 1, got {args.episodes}")
    results = {}
    for env_id in args.env_ids:
        r = results[env_id] = bound(env_id, args.episodes)
        print(
            f"{env_id}: Python {r['python_us_per_tick']:.1f} us a tick, "
            f"{r['replayed_us_per_tick']:.1f} with the robot layer replayed "
            f"(the replay's own {r['replay_us']:.1f}): the robot layer "
            f"{r['robot_layer_us_per_tick']:.1f} us, {r['robot_layer_share']:.0%}; "
            f"same trajectories: {'yes' if r['same_trajectories'] else 'NO'}"
        )
    if args.json:
        record = {"envs": results, "provenance": provenance(seeds=list(range(args.episodes + 1)))}
        args.json.write_text(json.dumps(record, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
