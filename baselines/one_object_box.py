"""One object alone in the box, emptied by one strategy over many env seeds: where it ends.

    python baselines/one_object_box.py --strategy random_blind --objects bottle --seeds 0:40
    python baselines/one_object_box.py --strategy vision --seeds 0:4      # each of the 10 objects

One JSON line per run (object, env seed, attempts, delivered, the loss record's losses, where
the object ended), then per object the runs that did not deliver and, for each, the primitive
of its last loss (``grasp``: knocked out of the box; ``release`` and ``move``: off the tray
after it was let go). A single object isolates a loss mode from the clutter of the 5-object
experiment in seconds per run: the figures of 4c95757 and 7b2ba63 (the release and the tray's
lips) came from it. The env is reset with the seed, the strategy's generator seeded 100 + seed.
"""

from __future__ import annotations

import argparse
import collections
import json
import time

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import numpy as np

from mp_gym.envs.tasks import HOUSEHOLD
from mp_gym.experiments import box_empty
from mp_gym.strategies import STRATEGIES, empty_box


def run(strategy: str, obj: str, seed: int, attempts: int) -> dict:
    env = box_empty.make_env(strategy, (obj,))
    env.reset(seed=seed)
    start = time.perf_counter()
    result = empty_box(
        env, STRATEGIES[strategy](np.random.default_rng(100 + seed)), max_attempts=attempts
    )
    env.close()
    return {
        "object": obj,
        "seed": seed,
        "attempts": result["attempts"],
        "delivered": result["delivered"],
        "lost": result["lost"],
        "ends": result["ends"],
        "wall_s": round(time.perf_counter() - start, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--strategy", choices=sorted(STRATEGIES), required=True)
    parser.add_argument("--objects", default=",".join(HOUSEHOLD), help="comma-separated")
    parser.add_argument("--seeds", default="0:10", metavar="A:B", help="env seeds A to B-1")
    parser.add_argument("--attempts", type=int, default=30, help="attempt bound per run")
    args = parser.parse_args()
    objects = [o.strip() for o in args.objects.split(",") if o.strip()]
    unknown = [o for o in objects if o not in HOUSEHOLD]
    if unknown:
        parser.error(f"unknown object(s) {unknown}; the household objects are {list(HOUSEHOLD)}")
    try:
        first, last = (int(v) for v in args.seeds.split(":"))
    except ValueError:
        parser.error(f"--seeds takes A:B (env seeds A to B-1), got {args.seeds!r}")
    failed: dict[str, list] = collections.defaultdict(list)
    for obj in objects:
        for seed in range(first, last):
            line = run(args.strategy, obj, seed, args.attempts)
            print(json.dumps(line), flush=True)
            if not line["delivered"]:
                failed[obj].append(line["lost"][-1]["during"] if line["lost"] else "in the box")
    runs = last - first
    for obj in objects:
        modes = dict(collections.Counter(failed[obj]))
        print(f"{obj}: delivered {runs - len(failed[obj])} of {runs}; not delivered: {modes}")


if __name__ == "__main__":
    main()
