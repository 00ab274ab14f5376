"""Measure what spreading the work costs on this machine (docs/scaling.md): Ray's per-task
overhead, and one experiment through Ray against the local process pool.

    python baselines/scaling.py [--tasks 2000] [--trials 2] [--out baselines/results/scaling.json]

Ray runs a local cluster of this machine's cores (``ray.init(num_cpus=...)``); on a real cluster
the same experiment runs with ``mp-gym experiment NAME --backend ray --address HOST:PORT``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from mp_gym.provenance import provenance


def _noop(i: int) -> int:
    return i


def ray_overhead(tasks: int) -> dict:
    """Start-up time, and tasks per second for ``tasks`` no-op tasks (the per-task cost Ray adds
    to every trial)."""
    import ray

    t0 = time.perf_counter()
    ray.init(num_cpus=os.cpu_count(), include_dashboard=False, log_to_driver=False)
    started = time.perf_counter() - t0
    try:
        remote = ray.remote(_noop)
        ray.get([remote.remote(i) for i in range(50)])  # workers up
        rates = []
        for _ in range(3):
            t0 = time.perf_counter()
            ray.get([remote.remote(i) for i in range(tasks)])
            rates.append(tasks / (time.perf_counter() - t0))
    finally:
        ray.shutdown()
    rate = statistics.median(rates)
    return {
        "init_s": round(started, 2),
        "noop_tasks": tasks,
        "noop_tasks_per_s": round(rate, 1),
        "overhead_ms_per_task_per_core": round(1000 * (os.cpu_count() or 1) / rate, 3),
    }


def experiment_backends(trials: int) -> dict:
    """Wall seconds of grasp robustness (``trials`` per object and condition) with the local
    pool and with Ray on the same cores; the results must be the same."""
    from mp_gym.experiments.runner import run_experiment

    out = {}
    summaries = {}
    for backend in ("local", "ray"):
        t0 = time.perf_counter()
        summary, _ = run_experiment(
            "grasp-robustness", trials=trials, backend=backend, progress=False
        )
        out[f"{backend}_wall_s"] = round(time.perf_counter() - t0, 2)
        summaries[backend] = summary
    local, ray_ = (
        {k: v for k, v in s.items() if k not in ("provenance", "timing")}
        for s in summaries.values()
    )
    out["trials"] = len(summaries["local"]["timing"]["trial_wall_s"])
    out["same_results"] = local == ray_  # only provenance and timing may differ
    return out


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tasks", type=int, default=2000)
    p.add_argument("--trials", type=int, default=2)
    p.add_argument("--out", default=str(Path(__file__).parent / "results" / "scaling.json"))
    args = p.parse_args(argv)
    result = {
        "ray": ray_overhead(args.tasks),
        "grasp_robustness": experiment_backends(args.trials),
        "provenance": provenance(command="python baselines/scaling.py"),
    }
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps({k: v for k, v in result.items() if k != "provenance"}, indent=2))
    return result


if __name__ == "__main__":
    main()
