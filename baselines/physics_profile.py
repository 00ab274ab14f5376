"""Where a contact-rich step's physics time goes, and what a physics option would change.

Runs the first attempts of one box-emptying run (``mp-gym experiment box-empty``'s run 0 of
seed 0), keeps a snapshot of the physics state every 50 control ticks, then steps the same
snapshots (20 physics steps each, one control tick as the robot steps it: the sensors computed
in the last step only) under each variant of ``--variants``, interleaved over ``--repeats``
rounds so that a load change on a shared machine hits them alike, and prints the median
microseconds per ``mj_step``, MuJoCo's own timers (collision, constraint solver, noslip's
projection) and the mean number of contacts::

    python baselines/physics_profile.py
    python baselines/physics_profile.py --variants "impratio=10,noslip_iterations=4" "impratio=50"
    python baselines/physics_profile.py --variants "" --sensors-every-step

Sleeping islands cannot be judged on snapshots (no ``mjtState`` holds which trees sleep, so a
state restored into another data does not sleep as it did): ``--sleep`` runs the trial's first
``--attempts`` attempts live, once with the objects allowed to sleep (the BoxEmpty default) and
once without, and prints MuJoCo's step timer per ``mj_step`` with the same stages. The two runs
take other trajectories from the first sleep on: compare their cost per step, not their steps::

    python baselines/physics_profile.py --sleep --attempts 30
"""

from __future__ import annotations

import argparse
import statistics
import time

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import mujoco
import numpy as np

from mp_gym.experiments import box_empty
from mp_gym.robot.robot import step_physics
from mp_gym.strategies import empty_box

SNAPSHOT_EVERY = 50  # control ticks
#: The row of ``--sensors-every-step``: the model as committed, stepped by plain ``mj_step``.
EVERY_STEP = "as committed, sensors in every step"
STATE = mujoco.mjtState.mjSTATE_INTEGRATION
TIMERS = ("POS_COLLISION", "POS_MAKE", "POS_PROJECT", "CONSTRAINT")


def _run0(strategy: str) -> dict:
    """The spec of ``mp-gym experiment box-empty``'s run 0 of ``strategy``, seed 0."""
    return next(
        s for s in box_empty.trial_specs(1, 0) if s["strategy"] == strategy and s["run"] == 0
    )


def snapshots(strategy: str, attempts: int, limit: int = 300) -> tuple[mujoco.MjModel, list]:
    """The model and up to ``limit`` physics states of a box-emptying run's first attempts."""
    spec = _run0(strategy)
    env, chosen, _ = box_empty.trial_setup(spec, sleep=False)  # snapshots hold no sleep state
    model, data = env.unwrapped.model, env.unwrapped.robot.data
    states: list[np.ndarray] = []
    ticks = 0

    def keep(_plant) -> None:  # after every control tick
        nonlocal ticks
        ticks += 1
        if ticks % SNAPSHOT_EVERY == 0 and len(states) < limit:
            state = np.empty(mujoco.mj_stateSize(model, STATE))
            mujoco.mj_getState(model, data, state, STATE)
            states.append(state)

    env.unwrapped.plant.step_hooks.append(keep)
    empty_box(env, chosen, max_attempts=attempts, max_primitives=2000)
    return model, states


def parse_variant(text: str) -> dict[str, float]:
    """``"impratio=50,noslip_iterations=0"`` as ``{"impratio": 50.0, ...}`` (``model.opt``
    fields); ``""`` is the model as it is."""
    out = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, _, value = (x.strip() for x in part.partition("="))
        if not hasattr(mujoco.MjOption(), name):
            raise argparse.ArgumentTypeError(f"{name!r} is not a field of model.opt (MjOption)")
        try:
            out[name] = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{part!r}: expected NAME=NUMBER") from None
    return out


def step_all(
    model: mujoco.MjModel, states: list, steps: int = 20, sensors_every_step: bool = False
) -> tuple[float, dict, float]:
    """Microseconds per ``mj_step`` over ``states``, the timers (us per step), mean contacts;
    ``sensors_every_step``: plain ``mj_step``, the sensors computed in each of the steps."""
    data = mujoco.MjData(model)
    wall, contacts = 0.0, 0
    timers = dict.fromkeys(TIMERS, 0.0)
    for state in states:
        mujoco.mj_setState(model, data, state, STATE)
        mujoco.mj_forward(model, data)
        for timer in data.timer:
            timer.duration, timer.number = 0.0, 0
        t0 = time.perf_counter()
        if sensors_every_step:
            mujoco.mj_step(model, data, steps)
        else:
            step_physics(model, data, steps)  # one control tick, as the robot steps it
        wall += time.perf_counter() - t0
        contacts += data.ncon
        for name in TIMERS:
            timers[name] += data.timer[int(getattr(mujoco.mjtTimer, f"mjTIMER_{name}"))].duration
    n = steps * len(states)
    return 1e6 * wall / n, {k: 1e6 * v / n for k, v in timers.items()}, contacts / len(states)


def live(strategy: str, attempts: int, sleep: bool) -> tuple[float, dict, float, int]:
    """Run 0 of ``strategy`` (seed 0) for ``attempts`` attempts: microseconds per ``mj_step``
    (MuJoCo's step timer), the stages' timers (us per step), mean contacts at the end of a
    control tick, and the physics steps run."""
    spec = _run0(strategy)
    env, chosen, _ = box_empty.trial_setup(spec, sleep=sleep)
    data = env.unwrapped.robot.data
    contacts = [0, 0]

    def count(_plant) -> None:
        contacts[0] += data.ncon
        contacts[1] += 1

    env.unwrapped.plant.step_hooks.append(count)
    for timer in data.timer:
        timer.duration, timer.number = 0.0, 0
    empty_box(env, chosen, max_attempts=attempts, max_primitives=2000)
    step = data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)]
    n = step.number
    timers = {
        k: 1e6 * data.timer[int(getattr(mujoco.mjtTimer, f"mjTIMER_{k}"))].duration / n
        for k in TIMERS
    }
    us = 1e6 * step.duration / n
    env.close()
    return us, timers, contacts[0] / max(1, contacts[1]), n


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strategy", default="random_blind", choices=box_empty.STRATEGIES)
    parser.add_argument("--attempts", type=int, default=6, help="attempts run for the snapshots")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--sleep",
        action="store_true",
        help="run the attempts live with the objects allowed to sleep and without (see above)",
    )
    parser.add_argument(
        "--sensors-every-step",
        action="store_true",
        help="also step the snapshots with plain mj_step, the sensors computed in every step",
    )
    parser.add_argument(
        "--variants",
        nargs="+",
        default=["", "impratio=10,noslip_iterations=4", "impratio=10"],
        help='model.opt overrides per variant, e.g. "impratio=10,noslip_iterations=4"; "" is '
        "the model as committed",
    )
    args = parser.parse_args(argv)
    if args.attempts < 1:
        parser.error(f"--attempts: at least 1, got {args.attempts}")
    try:
        variants = {v: parse_variant(v) for v in args.variants}
    except argparse.ArgumentTypeError as exc:
        parser.error(f"--variants: {exc}")
    if args.sleep:
        print(f"{args.strategy} run 0, seed 0, its first {args.attempts} attempts, live")
        for sleep in (True, False):
            us, timers, contacts, n = live(args.strategy, args.attempts, sleep)
            detail = ", ".join(f"{k.lower()} {v:.1f}" for k, v in timers.items())
            print(
                f"{'sleep' if sleep else 'no sleep':10s} {us:6.1f} us/step ({detail}; "
                f"{contacts:.1f} contacts; {n} steps)"
            )
        return 0
    model, states = snapshots(args.strategy, args.attempts)
    base = {name: getattr(model.opt, name) for v in variants.values() for name in v}
    rows = list(args.variants) + ([EVERY_STEP] if args.sensors_every_step else [])
    walls: dict[str, list[float]] = {v: [] for v in rows}
    last: dict[str, tuple] = {}
    for _ in range(args.repeats):
        for variant in rows:
            for name, value in base.items():
                setattr(model.opt, name, value)
            for name, value in variants.get(variant, {}).items():
                setattr(model.opt, name, type(getattr(model.opt, name))(value))
            us, timers, contacts = step_all(model, states, sensors_every_step=variant == EVERY_STEP)
            walls[variant].append(us)
            last[variant] = (timers, contacts)
    print(f"{len(states)} snapshots of {args.strategy} run 0, seed 0; {args.repeats} rounds")
    for variant in rows:
        timers, contacts = last[variant]
        detail = ", ".join(f"{k.lower()} {v:.1f}" for k, v in timers.items())
        print(
            f"{variant or 'as committed':34s} {statistics.median(walls[variant]):6.1f} us/step "
            f"({detail}; {contacts:.1f} contacts)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
