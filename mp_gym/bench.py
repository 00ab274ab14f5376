"""Speed of the primitive rollouts against raw MuJoCo: ``mp-gym bench`` and ``baselines/bench.py``.

For every registered env, in its own process (so that its peak RSS is its own):

- a fixed scripted primitive sequence (approach, grasp, lift, carry, place, release, push,
  slide; what the embodiment cannot execute is left out) from seeded resets;
- ``env``: physics steps per second inside ``env.step`` (the sum of ``info["physics_steps"]``
  over the wall time of the step calls: translation, controller ticks, conditions, observations
  and physics together, less the time the raw side's recording below takes inside them);
- ``raw``: while the sequence runs, the plant records the whole physics data (``mj_copyData``)
  every few control ticks and the actuator controls of every tick; after each step, raw
  ``mj_step`` of the same model replays the same physics from each snapshot, the recorded
  controls set tick by tick, and only the ``mj_step`` calls are timed (``replay_exact``: the
  replay reproduced the env's states bitwise, so both sides did the same physics work);
- their ratio per repeat (env and raw measured back to back in one process), and its median;
- ``python_us_per_tick``: what is not physics in ``env.step``, per control tick: the step calls'
  wall time less the time MuJoCo's own step timer (``mjTIMER_STEP``) counted in them, over the
  ticks. ``python_us_per_tick_at_goal`` is what a ratio of :data:`~mp_gym.bench_report.GOAL`
  leaves for it: raw physics per tick times ``1 / GOAL - 1``.

Timings on a shared machine are noisy: the figures are medians over repeats.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import platform
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from mp_gym.bench_report import GOAL, to_markdown
from mp_gym.envs.registration import env_id_argument
from mp_gym.robot.robot import step_physics
from mp_gym.robot.spec import CONTROL_PERIOD

#: Control ticks between two state snapshots of the raw replay.
SNAPSHOT_EVERY = 20
#: The top-level keys of a benchmark's JSON document (the smoke test checks them).
JSON_KEYS = ("machine", "settings", "envs", "experiments")
ENV_KEYS = (
    "env_id",
    "ratio",
    "ratios",
    "env_steps_per_s",
    "raw_steps_per_s",
    "physics_steps",
    "primitives_per_s",
    "sim_s_per_wall_s",
    "python_us_per_tick",
    "python_us_per_tick_at_goal",
    "primitives",
    "make_s",
    "reset_s",
    "peak_rss_mb",
    "deterministic",
    "replay_exact",
)


# -- the scripted sequence -------------------------------------------------------------------------


def scripted_actions(env, info: dict) -> list[dict]:
    """A pick-and-place of the env's first object, then a push and a slide beside it.

    Positions follow the reset (GraspRobustness: its estimated approach), so every primitive
    does real work; primitives the embodiment lacks (``action_masks``) are left out.
    """
    from mp_gym.envs.spaces import to_normalised
    from mp_gym.envs.tasks import GraspRobustnessEnv

    u = env.unwrapped
    name = u._object_names()[0]
    pos, _ = u.world.object_pose(u.data, name)
    if isinstance(u, GraspRobustnessEnv):  # its estimate is of that object (PushPick's: of two)
        target = np.asarray(info["approach"]["position"], dtype=float)
    else:
        target = np.array([pos[0], pos[1], pos[2] + u.world.object(name).extent_upper[2] + 0.06])
    side = target + [0.0, 0.12, 0.15]

    def at(p):
        return to_normalised(np.asarray(p, dtype=float))

    sequence = [
        {"primitive": 0, "position": at(target + [0, 0, 0.10]), "movement": 0, "preshape": 2},
        {"primitive": 0, "position": at(target), "movement": 1, "preshape": 2},
        {"primitive": 5, "preshape": 2},
        {"primitive": 1, "position": at(target + [0, 0, 0.15]), "movement": 1},
        {"primitive": 1, "position": at(side), "movement": 0},
        {"primitive": 2, "position": at(side - [0, 0, 0.15]), "movement": 1},
        {"primitive": 6},
        {"primitive": 3, "position": at(side + [0.1, 0, -0.1]), "movement": 2},
        {"primitive": 4, "position": at(side + [0.0, -0.1, -0.1])},
    ]
    mask = u.action_masks()
    return [a for a in sequence if mask[a["primitive"]]]


# -- one env ---------------------------------------------------------------------------------------


class _RawReplay:
    """A plant step hook (``plant.step_hooks``) that records the physics the env ran, so that
    raw ``mj_step`` can run exactly the same physics: a copy of the whole ``MjData``
    (``mj_copyData``) every ``every`` control ticks and the actuator controls of every tick.
    :meth:`replay` then steps a data of its own from each copy through the recorded controls,
    one control period per tick as the robot steps it (:func:`~mp_gym.robot.robot.step_physics`),
    timing only those calls: the same states, contacts and solver work as inside ``env.step``,
    without the controllers. ``exact`` says whether each replay landed bitwise on the env's
    next copy (its ``mj_getState``; it does when nothing but ``ctrl`` drives the physics).

    The whole data, not only ``mj_getState``'s integration state: with sleeping enabled
    (:func:`mp_gym.world.build_world`) which trees sleep, and the kinematics they keep from when
    they fell asleep, are part of what the next step does, and no ``mjtState`` holds them.

    The hook costs one Python call and one copy of ``ctrl`` per tick and one ``mj_copyData``
    per ``every`` ticks: it times itself (``hook_wall``), and :func:`_episode` leaves that time
    out of the env side, which would otherwise pay for the benchmark's own recording; the copies
    are a pool reused step after step (1-14 MB more peak RSS than the state vectors they
    replaced, at 1991aa0).
    """

    def __init__(self, model, every: int, nstep: int) -> None:
        import mujoco

        self.model = model
        self.data = mujoco.MjData(model)
        self.spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self.size = mujoco.mj_stateSize(model, self.spec)
        self.every = every
        self.nstep = nstep
        self.ticks = 0
        self.segments: list[tuple[Any, list[np.ndarray]]] = []
        self._pool: list[Any] = []
        self.steps = 0
        self.wall = 0.0
        self.hook_wall = 0.0  # this recorder's own time inside env.step
        self.exact = True

    def _snapshot(self, plant):
        import mujoco

        k = len(self.segments)
        if k == len(self._pool):
            self._pool.append(mujoco.MjData(self.model))
        mujoco.mj_copyData(self._pool[k], self.model, plant.robot.data)
        return self._pool[k]

    def __call__(self, plant) -> None:
        t0 = time.perf_counter()
        if self.segments:
            self.segments[-1][1].append(plant.robot.data.ctrl.copy())
        if self.ticks % self.every == 0:
            self.segments.append((self._snapshot(plant), []))
        self.ticks += 1
        self.hook_wall += time.perf_counter() - t0

    def replay(self) -> None:
        """Time raw ``mj_step`` through the segments recorded so far, then forget them (the
        next tick starts a new snapshot)."""
        import mujoco

        model, data, n = self.model, self.data, self.nstep
        after, expected = np.empty(self.size), np.empty(self.size)
        for k, (snapshot, controls) in enumerate(self.segments):
            mujoco.mj_copyData(data, model, snapshot)
            for ctrl in controls:
                data.ctrl[:] = ctrl
                t0 = time.perf_counter()
                step_physics(model, data, n)
                self.wall += time.perf_counter() - t0
            self.steps += n * len(controls)
            if k + 1 < len(self.segments):
                mujoco.mj_getState(model, data, after, self.spec)
                mujoco.mj_getState(model, self.segments[k + 1][0], expected, self.spec)
                self.exact = self.exact and np.array_equal(after, expected)
        self.segments.clear()
        self.ticks = 0


def _episode(env, seed: int, raw: _RawReplay | None = None) -> list[tuple[str, int, float, float]]:
    """Reset with ``seed`` and run the scripted sequence: (primitive, steps, wall, physics wall)
    per step, the last as MuJoCo's step timer counted it.

    With ``raw``, its replay runs right after each step: env and raw timed back to back, so
    that a load change on a shared machine hits both alike; the step's wall time is without the
    recorder's own (``raw.hook_wall``)."""
    import mujoco

    _, info = env.reset(seed=seed)
    plant = env.unwrapped.plant
    step_timer = plant.robot.data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)]
    if raw is not None:
        plant.step_hooks.append(raw)
    records = []
    try:
        for action in scripted_actions(env, info):
            recording = raw.hook_wall if raw is not None else 0.0
            physics = step_timer.duration
            t0 = time.perf_counter()
            _, _, _, _, info = env.step(action)
            wall = time.perf_counter() - t0
            physics = step_timer.duration - physics
            if raw is not None:
                wall -= raw.hook_wall - recording
            records.append((info["primitive"], int(info["physics_steps"]), wall, physics))
            if raw is not None:
                raw.replay()
    finally:
        if raw is not None:
            plant.step_hooks.remove(raw)
    return records


def bench_env(
    env_id: str, *, repeats: int = 3, seed: int = 0, control_period: float | None = None
) -> dict[str, Any]:
    """Benchmark one env in this process (see the module docstring); ``control_period``: the
    env's (default: its own, :data:`mp_gym.robot.spec.CONTROL_PERIOD`)."""
    import gymnasium as gym

    import mp_gym  # noqa: F401  (registers the envs)

    kwargs = {} if control_period is None else {"control_period": float(control_period)}

    make_s, reset_s = [], []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        env = gym.make(env_id, **kwargs)
        make_s.append(time.perf_counter() - t0)
        env.close()
    env = gym.make(env_id, **kwargs)
    for r in range(max(1, repeats)):
        t0 = time.perf_counter()
        env.reset(seed=seed + r)
        reset_s.append(time.perf_counter() - t0)
    u = env.unwrapped
    model = u.model
    nstep = u.robot.physics_steps_per_tick
    # warm-up (gymnasium's passive checker runs on the first step), and the determinism check
    warm = _episode(env, seed)

    ratios, env_rates, raw_rates = [], [], []
    per_type: dict[str, list[float]] = defaultdict(list)
    per_type_steps: dict[str, list[int]] = defaultdict(list)
    total_steps, total_wall, total_physics, total_primitives = 0, 0.0, 0.0, 0
    raw_steps, raw_wall = 0, 0.0
    deterministic = True
    exact = True
    for r in range(repeats):
        raw = _RawReplay(model, SNAPSHOT_EVERY, nstep)
        records = _episode(env, seed + r, raw)
        if r == 0:
            deterministic = [r[1] for r in records] == [r[1] for r in warm]
        steps = sum(r[1] for r in records)
        wall = sum(r[2] for r in records)
        for primitive, s, w, _ in records:
            per_type[primitive].append(w)
            per_type_steps[primitive].append(s)
        exact = exact and raw.exact
        env_rate = steps / wall if wall > 0 else 0.0
        raw_rate = raw.steps / raw.wall if raw.wall > 0 else 0.0
        env_rates.append(env_rate)
        raw_rates.append(raw_rate)
        ratios.append(env_rate / raw_rate if raw_rate > 0 else 0.0)
        total_steps += steps
        total_wall += wall
        total_physics += sum(r[3] for r in records)
        total_primitives += len(records)
        raw_steps += raw.steps
        raw_wall += raw.wall
    env.close()
    ticks = total_steps / nstep
    raw_tick = raw_wall / raw_steps * nstep if raw_steps else 0.0
    return {
        "env_id": env_id,
        "ratio": round(statistics.median(ratios), 3),
        "ratios": [round(x, 3) for x in ratios],
        "env_steps_per_s": round(statistics.median(env_rates)),
        "raw_steps_per_s": round(statistics.median(raw_rates)),
        "physics_steps": total_steps,
        "primitives_per_s": round(total_primitives / total_wall, 2) if total_wall else 0.0,
        # simulated seconds per wall second inside env.step (the real-time factor)
        "sim_s_per_wall_s": round(total_steps * model.opt.timestep / total_wall, 1)
        if total_wall
        else 0.0,
        "python_us_per_tick": round(1e6 * (total_wall - total_physics) / ticks, 1)
        if ticks
        else 0.0,
        "python_us_per_tick_at_goal": round(1e6 * raw_tick * (1.0 / GOAL - 1.0), 1),
        "primitives": {
            p: {
                "count": len(w),
                "mean_wall_ms": round(1e3 * statistics.fmean(w), 2),
                "mean_physics_steps": round(statistics.fmean(per_type_steps[p]), 1),
            }
            for p, w in sorted(per_type.items())
        },
        "make_s": round(statistics.median(make_s), 4),
        "reset_s": round(statistics.median(reset_s), 4),
        "peak_rss_mb": round(_peak_rss_mb(), 1),
        "deterministic": deterministic,
        "replay_exact": exact,
    }


def _peak_rss_mb() -> float:
    import resource  # POSIX only

    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / 2**20 if sys.platform == "darwin" else rss / 1024  # bytes on macOS, else KiB


def _bench_env_job(job: tuple) -> dict[str, Any]:
    env_id, repeats, seed, control_period = job
    return bench_env(env_id, repeats=repeats, seed=seed, control_period=control_period)


def bench_env_isolated(
    env_id: str, *, repeats: int = 3, seed: int = 0, control_period: float | None = None
) -> dict[str, Any]:
    """:func:`bench_env` in a fresh (spawned) process, so that its peak RSS is the env's own."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    job = (env_id, repeats, seed, control_period)
    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as pool:
        return pool.submit(_bench_env_job, job).result()


# -- experiments -----------------------------------------------------------------------------------


def bench_experiment(name: str, *, trials: int = 1, workers=(1, 2)) -> dict[str, Any]:
    """Wall time of ``run_experiment(name, trials=trials)`` per worker count; skipped (with the
    reason) when the experiment's module is not there."""
    from mp_gym.experiments import experiment
    from mp_gym.experiments.runner import run_experiment

    try:
        experiment(name)
    except ImportError as exc:
        return {"name": name, "skipped": f"{type(exc).__name__}: {exc}"}
    out: dict[str, Any] = {"name": name, "trials": trials, "wall_s": {}}
    for n in workers:
        t0 = time.perf_counter()
        try:
            run_experiment(name, trials=trials, workers=n, progress=False)
        except Exception as exc:  # an experiment under construction must not sink the benchmark
            return {"name": name, "skipped": f"{type(exc).__name__}: {exc}"}
        out["wall_s"][str(n)] = round(time.perf_counter() - t0, 2)
    return out


# -- the machine and the whole run ---------------------------------------------------------------


def machine() -> dict[str, Any]:
    """Where the figures come from: the provenance (commit, command, CPU, versions) and the
    machine's cores, load, OS, interpreter and the date. The interpreter is named by its file
    and build: two builds of one Python version run a tick's Python 4-10 % apart
    (``docs/speed.md``), the physics not at all."""
    import gymnasium

    from mp_gym.provenance import provenance

    origin = provenance()
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return {
        "cpu": origin["cpu"],
        "cores": os.cpu_count(),
        "load_avg_1m": round(load[0], 2),
        "os": platform.platform(),
        "python": origin["python"],
        "interpreter": f"{os.path.realpath(sys.executable)}, built "
        f"{' '.join(platform.python_build())} with {platform.python_compiler()}",
        "mujoco": origin["mujoco"],
        "numpy": origin["numpy"],
        "gymnasium": gymnasium.__version__,
        "numerics": origin["numerics"],
        "commit": origin["commit"],
        "dirty": origin["dirty"],
        "command": origin["command"],
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
    }


def run_bench(
    env_ids=None,
    *,
    repeats: int = 3,
    seed: int = 0,
    experiment: str | None = "grasp-robustness",
    trials: int = 1,
    workers=(1, 2),
    isolate: bool = True,
    progress: bool = True,
    control_period: float | None = None,
) -> dict[str, Any]:
    """The whole benchmark as one JSON-able document."""
    from mp_gym.envs import ENV_IDS

    env_ids = tuple(env_ids or ENV_IDS)
    run = bench_env_isolated if isolate else bench_env
    envs = []
    for env_id in env_ids:
        result = run(env_id, repeats=repeats, seed=seed, control_period=control_period)
        envs.append(result)
        if progress:
            print(
                f"{env_id:<32} ratio {result['ratio']:.3f}  env {result['env_steps_per_s']:>7} "
                f"raw {result['raw_steps_per_s']:>7} steps/s",
                file=sys.stderr,
            )
    experiments = []
    if experiment:
        experiments.append(bench_experiment(experiment, trials=trials, workers=workers))
    return {
        "machine": machine(),
        "settings": {
            "repeats": repeats,
            "seed": seed,
            "snapshot_every_ticks": SNAPSHOT_EVERY,
            "control_period_s": control_period or CONTROL_PERIOD,
            "experiment_trials": trials,
        },
        "envs": envs,
        "experiments": experiments,
    }


def main(argv=None) -> int:
    import argparse

    from mp_gym.errors import MpGymError

    parser = argparse.ArgumentParser(prog="mp-gym bench", description=__doc__.splitlines()[0])
    add_arguments(parser)
    try:
        return run_from_args(parser.parse_args(argv))
    except MpGymError as exc:
        parser.error(str(exc))


def add_arguments(parser) -> None:
    parser.add_argument(
        "--env",
        action="append",
        type=env_id_argument,
        metavar="ID",
        help="env ID (repeatable; default: every registered one)",
    )
    parser.add_argument("--repeats", type=int, default=3, metavar="N")
    parser.add_argument("--seed", type=int, default=0, metavar="S")
    parser.add_argument(
        "--experiment",
        default="grasp-robustness",
        metavar="NAME",
        help="experiment to time with 1 and 2 workers ('' for none)",
    )
    parser.add_argument("--trials", type=int, default=1, metavar="N")
    parser.add_argument(
        "--control-period",
        type=float,
        default=None,
        metavar="S",
        help=f"the envs' control period in seconds (default: {CONTROL_PERIOD})",
    )
    parser.add_argument("--json", default="baselines/results/bench.json", metavar="FILE")
    parser.add_argument(
        "--md",
        default="BENCHMARKS.md",
        metavar="FILE",
        help="markdown report ('' for none)",
    )
    parser.add_argument("--before", metavar="FILE", help="an earlier bench.json to compare with")
    parser.add_argument(
        "--in-process",
        action="store_true",
        help="no process per env (peak RSS is then the whole run's)",
    )


def _checked(args) -> dict[str, Any] | None:
    """Every argument checked before the first env runs, so that a bad one costs nothing (not
    a benchmark's minutes, then its figures); returns ``--before``'s document."""
    from mp_gym.errors import MpGymError
    from mp_gym.experiments import experiment
    from mp_gym.outputs import check_output_file

    if args.repeats < 1:
        raise MpGymError(f"--repeats must be at least 1, got {args.repeats}")
    if args.experiment:
        # an unknown name is an error; a module that is not there skips (bench_experiment)
        with contextlib.suppress(ImportError):
            experiment(args.experiment)
        if args.trials < 1:
            raise MpGymError(f"--trials must be at least 1, got {args.trials}")
    check_output_file(args.json, "--json", (".json",))
    if args.md:
        check_output_file(args.md, "--md", (".md", ".markdown"))
    if not args.before:
        return None
    wanted = "give a bench.json that mp-gym bench wrote"
    try:
        before = json.loads(Path(args.before).read_text())
    except OSError as exc:
        raise MpGymError(
            f"--before {args.before}: cannot read it ({exc.strerror or exc}); {wanted}"
        ) from None
    except ValueError as exc:  # not UTF-8, or not JSON
        raise MpGymError(f"--before {args.before}: not JSON ({exc}); {wanted}") from None
    envs = before.get("envs") if isinstance(before, dict) else None
    if not (
        isinstance(envs, list)
        and all(
            isinstance(e, dict)
            and isinstance(e.get("env_id"), str)
            and isinstance(e.get("ratio"), (int, float))
            for e in envs
        )
        and all(isinstance(before.get(k, {}), dict) for k in ("machine", "settings"))
    ):
        raise MpGymError(
            f"--before {args.before}: not a bench result (a list of envs, each with its env_id "
            f"and ratio); {wanted}"
        )
    return before


def run_from_args(args) -> int:
    before = _checked(args)
    result = run_bench(
        args.env,
        repeats=args.repeats,
        seed=args.seed,
        experiment=args.experiment or None,
        trials=args.trials,
        isolate=not args.in_process,
        control_period=args.control_period,
    )
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {path}")
    if args.md:
        md = Path(args.md)
        md.parent.mkdir(parents=True, exist_ok=True)
        md.write_text(to_markdown(result, before))
        print(f"wrote {md}")
    return 0
