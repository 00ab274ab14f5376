"""Run an experiment's trials in parallel worker processes (or on a Ray cluster) and write its
results: ``<out>/<name>.json``, ``<name>.md`` and the PNG plots."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from mp_gym.errors import MpGymError
from mp_gym.experiments import experiment


def _pool_map(
    function: Callable, specs: Sequence[dict], workers: int, progress: bool, label: str
) -> list[dict]:
    from tqdm import tqdm

    bar = tqdm(total=len(specs), desc=label, unit="trial", disable=not progress, leave=True)
    results: list[dict | None] = [None] * len(specs)
    try:
        if workers <= 1:
            for i, spec in enumerate(specs):
                results[i] = function(spec)
                bar.update()
        else:
            import multiprocessing as mp

            # fork: workers inherit the imported modules (MuJoCo is not threaded, nothing shared)
            with mp.get_context("fork").Pool(workers) as pool:
                for i, result in pool.imap_unordered(
                    _indexed, [(function, i, s) for i, s in enumerate(specs)]
                ):
                    results[i] = result
                    bar.update()
    finally:
        bar.close()
    return results  # type: ignore[return-value]


def _indexed(job):
    function, index, spec = job
    return index, function(spec)


def _ray_map(
    function: Callable, specs: Sequence[dict], address: str | None, progress: bool, label: str
) -> list[dict]:
    try:
        import ray
    except ImportError:
        raise MpGymError("--backend ray needs Ray: pip install 'mp-gym[ray]'") from None
    from tqdm import tqdm

    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(function)
        pending = {remote.remote(spec): i for i, spec in enumerate(specs)}
        results: list[dict | None] = [None] * len(specs)
        with tqdm(total=len(specs), desc=label, unit="trial", disable=not progress) as bar:
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    results[pending.pop(ref)] = ray.get(ref)
                    bar.update()
        return results  # type: ignore[return-value]
    finally:
        if started:
            ray.shutdown()


def run_experiment(
    name: str,
    *,
    trials: int | None = None,
    workers: int | None = None,
    seed: int = 0,
    out: str | os.PathLike | None = None,
    backend: str = "local",
    address: str | None = None,
    progress: bool = True,
) -> tuple[dict, list[Path]]:
    """Run experiment ``name``; returns its summary and the files written (none without ``out``).

    Args:
        trials: trials per condition as the experiment defines it (default: the paper's size).
        workers: worker processes (default: all cores); 1 runs in this process.
        backend: ``"local"`` (processes) or ``"ray"`` (``address`` of a cluster, or a local one).
    """
    module = experiment(name)
    n = module.DEFAULT_TRIALS if trials is None else int(trials)
    if n < 1:
        raise MpGymError(f"--trials must be at least 1, got {n}")
    specs = module.trial_specs(n, seed)
    workers = os.cpu_count() or 1 if workers is None else max(1, int(workers))
    start = time.perf_counter()
    if backend == "ray":
        results = _ray_map(module.run_trial, specs, address, progress, name)
    elif backend == "local":
        results = _pool_map(module.run_trial, specs, workers, progress, name)
    else:
        raise MpGymError(f"unknown backend '{backend}'; valid: local, ray")
    summary = module.summarize(results, seed)
    summary["wall_time_s"] = round(time.perf_counter() - start, 2)
    summary["workers"] = workers if backend == "local" else "ray"
    files: list[Path] = []
    if out is not None:
        out_dir = Path(out)
        out_dir.mkdir(parents=True, exist_ok=True)
        path = out_dir / f"{name.replace('-', '_')}.json"
        path.write_text(json.dumps(summary, indent=2) + "\n")
        files = [path, *module.write_report(summary, out_dir)]
    return summary, files
