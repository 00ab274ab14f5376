"""Trace one box-emptying run attempt by attempt: where each approach went, what it sensed, and
where every object in the box was before and after (the simulator's ground truth, read for the
trace only; the strategy reads none).

    python baselines/trace_box_trial.py --strategy random_blind --seed 0 --run 5 --out run5.jsonl
    python baselines/trace_box_trial.py --strategy vision --at-wall --strategy-seed 77 --out w.jsonl

The first replays a trial of ``mp-gym experiment box-empty --seeds SEED`` (the same spec, so on
the same CPU and commit the same run, bitwise); ``--at-wall`` instead puts the 18 mm marker alone
along the box's +x wall, where random blind's seed 0 run 3 left it (README, box emptying), and
runs the strategy (the env reset with ``--env-seed``, its generator seeded ``--strategy-seed``)
for at most ``--attempts`` attempts.
"""

from __future__ import annotations

import argparse
import json
import time

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import mujoco
import numpy as np

from mp_gym.experiments import box_empty
from mp_gym.strategies import STRATEGIES, empty_box
from mp_gym.strategies.base import Strategy

#: The marker along the +x wall (world position m, quaternion): its pose at random blind's
#: seed 0 run 3 (2f99a56) once the other four objects had left.
MARKER_AT_WALL = ((0.1184, -0.1047, 0.019), (0.7017, -0.0865, 0.0865, -0.7019))


class Traced(Strategy):
    """A strategy whose approaches and outcomes are written, one JSON line per attempt."""

    def __init__(self, inner: Strategy, env, out) -> None:
        self.inner, self.u, self.out = inner, env.unwrapped, out
        self.name = inner.name
        self._before: dict = {}
        self._count = 0
        self._t0 = time.perf_counter()

    @property
    def gave_up(self) -> bool:
        return self.inner.gave_up

    def _poses(self) -> dict:
        world, data = self.u.world, self.u.data
        return {n: np.round(world.object_pose(data, n)[0], 4).tolist() for n in self.u.in_box()}

    def next_approach(self, arm):
        self._before = self._poses()
        return self.inner.next_approach(arm)

    def feedback(self, approach, outcome) -> None:
        self.inner.feedback(approach, outcome)
        self._count += 1
        record = {
            "attempt": self._count,
            "wall_s": round(time.perf_counter() - self._t0, 1),
            "mode": approach.mode,
            "source": approach.source,
            "position": [round(float(v), 4) for v in approach.position],
            "yaw": round(float(approach.yaw), 1),
            "slide_to": approach.slide_to,
            "touched": outcome.touched,
            "lifted": outcome.lifted,
            "contact_z": outcome.contact_z,
            "in_box_before": self._before,
            "in_box_after": self._poses(),
        }
        self.out.write(json.dumps(record) + "\n")
        self.out.flush()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strategy", choices=sorted(STRATEGIES), default="random_blind")
    parser.add_argument("--seed", type=int, default=0, help="the experiment seed")
    parser.add_argument("--run", type=int, default=0)
    parser.add_argument("--at-wall", action="store_true")
    parser.add_argument("--env-seed", type=int, default=0, help="with --at-wall")
    parser.add_argument("--strategy-seed", type=int, default=0, help="with --at-wall")
    parser.add_argument("--attempts", type=int, default=box_empty.MAX_ATTEMPTS)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)

    if args.at_wall:
        env = box_empty.make_env(args.strategy, ("marker",))
        env.reset(seed=args.env_seed)
        u = env.unwrapped
        u.world.set_object_pose(u.data, "marker", *MARKER_AT_WALL)
        mujoco.mj_forward(u.model, u.data)
        u.settle()
        strategy = STRATEGIES[args.strategy](np.random.default_rng(args.strategy_seed))
    else:
        spec = next(
            s
            for s in box_empty.trial_specs(args.run + 1, args.seed)
            if s["strategy"] == args.strategy and s["run"] == args.run
        )
        env, strategy, _ = box_empty.trial_setup(spec)
    with open(args.out, "w") as out:
        result = empty_box(
            env,
            Traced(strategy, env, out),
            max_attempts=args.attempts,
            max_primitives=box_empty.MAX_PRIMITIVES,  # the experiment's bounds: the same run
        )
    env.close()
    keys = ("attempts", "emptied", "delivered", "stopped", "slides", "lost", "ends")
    print(json.dumps({k: result[k] for k in keys}))


if __name__ == "__main__":
    main()
