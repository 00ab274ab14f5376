"""Run an experiment's trials in parallel worker processes (or on a Ray cluster) and write its
results: ``<out>/<name>.json``, ``<name>.md`` and the PNG plots.

The trials of every seed run as one list: the costliest first (where the experiment module says
which are, ``expected_cost(spec)``), their results gathered in spec order, so that the JSON is
the same for any number of workers. Only ``"provenance"`` and ``"timing"`` differ between two
runs of the same seeds.

With ``out``, every trial's result is appended to ``<out>/<name>.trials.jsonl`` as it finishes
(the journal): a run stopped part way (a machine lost, Ctrl-C, a session's end) keeps what it
did, and the same run with ``resume=True`` (``--resume``) runs only the trials the journal does
not hold, on the commit that wrote it, then writes the results of all of them.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType

from mp_gym import numerics
from mp_gym.errors import MpGymError
from mp_gym.experiments import experiment
from mp_gym.outputs import check_out_dir


def parse_seeds(text: str) -> list[int]:
    """``"0,1,2"`` as ``[0, 1, 2]``: distinct non-negative integers, at least one."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        seeds = [int(p) for p in parts]
    except ValueError:
        raise MpGymError(f"seeds {text!r}: expected comma-separated integers, e.g. 0,1,2") from None
    return _checked_seeds(seeds)


def _checked_seeds(seeds: Sequence[int]) -> list[int]:
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise MpGymError("seeds: give at least one")
    negative = [s for s in seeds if s < 0]
    if negative:
        raise MpGymError(f"seeds must be non-negative, got {negative[0]}")
    repeated = sorted({s for s in seeds if seeds.count(s) > 1})
    if repeated:
        raise MpGymError(f"seed {repeated[0]} is given twice: each seed runs its trials once")
    return seeds


def _resolve_seeds(seed: int | None, seeds: Sequence[int] | str | None) -> list[int]:
    if seed is not None and seeds is not None:
        raise MpGymError("give --seed or --seeds, not both")
    if seeds is None:
        return _checked_seeds([0 if seed is None else seed])
    if isinstance(seeds, str):
        return parse_seeds(seeds)
    return _checked_seeds(list(seeds))


def _check_distinct(specs: Sequence[dict]) -> None:
    """Two trials of different seeds must not draw the same randomness (same spec but for the
    run index): e.g. box emptying's seeds ``seed * 1000 + run`` meet with 1000 or more trials."""
    seen: dict[str, dict] = {}
    for spec in specs:
        key = json.dumps(
            {k: v for k, v in spec.items() if k not in ("run", "trial", "experiment_seed")},
            sort_keys=True,
            default=str,
        )
        if key in seen:
            raise MpGymError(
                f"seeds {seen[key].get('experiment_seed')} and {spec.get('experiment_seed')} give "
                "the same trial: use fewer trials or seeds further apart"
            )
        seen[key] = spec


def _schedule(module: ModuleType, specs: Sequence[dict]) -> list[int]:
    """The order to start the trials in: the costliest first, else spec order."""
    cost = getattr(module, "expected_cost", None)
    order = list(range(len(specs)))
    if cost is None:
        return order
    return sorted(order, key=lambda i: -float(cost(specs[i])))  # stable: ties in spec order


def journal_path(out: str | os.PathLike, name: str) -> Path:
    """Where a run with ``out`` records each trial as it finishes."""
    return Path(out) / f"{name.replace('-', '_')}.trials.jsonl"


def _spec_key(spec: dict) -> str:
    return json.dumps(spec, sort_keys=True, default=str)


def _plain(value):
    """JSON for NumPy scalars and arrays in a trial's result."""
    return value.tolist() if hasattr(value, "tolist") else str(value)


def _read_journal(path: Path, origin: dict) -> list[dict]:
    """The records of ``path`` (none if it does not exist), checked to come from the code that
    runs now: the same commit, with no uncommitted changes on either side. A last line cut
    short (the run stopped while writing it) is dropped."""
    if not path.exists():
        return []
    if origin["commit"] is None or origin["dirty"] is not False:
        why = "this is not a git checkout" if origin["commit"] is None else "uncommitted changes"
        raise MpGymError(
            f"--resume: {why}: a journal's trials are reused only on the commit that ran them, "
            "with a clean tree (commit the changes, or run without --resume to start over)"
        )
    lines = path.read_text().splitlines()
    records = []
    for number, line in enumerate(lines, 1):
        try:
            record = json.loads(line)
        except ValueError:
            record = None
        whole = (
            isinstance(record, dict)
            and isinstance(record.get("spec"), dict)
            and isinstance(record.get("result"), dict)
            and isinstance(record.get("wall_s"), (int, float))
            and "commit" in record
        )
        if not whole:
            if number == len(lines):
                break
            raise MpGymError(
                f"{path}:{number}: not a trial record; remove the journal to start over"
            )
        commit = record["commit"]
        if commit != origin["commit"] or record.get("dirty") is not False:
            raise MpGymError(
                f"{path}:{number}: recorded by commit {str(commit)[:10]}"
                f"{' with uncommitted changes' if record.get('dirty') is not False else ''}, "
                f"this is {origin['commit'][:10]}: check that commit out to resume it, or run "
                "without --resume to start over"
            )
        records.append(record)
    return records


def _timed(function: Callable, spec: dict) -> tuple[dict, float]:
    start = time.perf_counter()
    result = function(spec)
    return result, time.perf_counter() - start


def _pool_map(
    function: Callable,
    specs: Sequence[dict],
    order: Sequence[int],
    workers: int,
    progress: bool,
    label: str,
    finished: Callable[[int, dict, float], None] = lambda i, result, wall: None,
) -> tuple[list[dict], list[float]]:
    from tqdm import tqdm

    bar = tqdm(total=len(order), desc=label, unit="trial", disable=not progress, leave=True)
    results: list[dict | None] = [None] * len(specs)
    seconds = [0.0] * len(specs)
    try:
        if workers <= 1:
            for i in order:
                results[i], seconds[i] = _timed(function, specs[i])
                finished(i, results[i], seconds[i])
                bar.update()
        else:
            import multiprocessing as mp

            # fork: workers inherit the imported modules (MuJoCo is not threaded, nothing shared);
            # chunks of one trial, handed out in ``order``
            with mp.get_context("fork").Pool(workers) as pool:
                for i, result, wall in pool.imap_unordered(
                    _indexed, [(function, i, specs[i]) for i in order]
                ):
                    results[i], seconds[i] = result, wall
                    finished(i, result, wall)
                    bar.update()
    finally:
        bar.close()
    return results, seconds  # type: ignore[return-value]


def _indexed(job):
    function, index, spec = job
    return index, *_timed(function, spec)


def _ray_map(
    function: Callable,
    specs: Sequence[dict],
    order: Sequence[int],
    address: str | None,
    progress: bool,
    label: str,
    finished: Callable[[int, dict, float], None] = lambda i, result, wall: None,
) -> tuple[list[dict], list[float]]:
    try:
        import ray
    except ImportError:
        raise MpGymError("--backend ray needs Ray: pip install 'mp-gym[ray]'") from None
    from tqdm import tqdm

    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(_timed)
        pinned = numerics.worker_environment()
        if pinned:  # a cluster's workers do not inherit this process's environment
            remote = remote.options(runtime_env={"env_vars": pinned})
        pending = {remote.remote(function, specs[i]): i for i in order}
        results: list[dict | None] = [None] * len(specs)
        seconds = [0.0] * len(specs)
        with tqdm(total=len(order), desc=label, unit="trial", disable=not progress) as bar:
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    i = pending.pop(ref)
                    results[i], seconds[i] = ray.get(ref)
                    finished(i, results[i], seconds[i])
                    bar.update()
        return results, seconds  # type: ignore[return-value]
    finally:
        if started:
            ray.shutdown()


def run_experiment(
    name: str,
    *,
    trials: int | None = None,
    workers: int | None = None,
    seed: int | None = None,
    seeds: Sequence[int] | str | None = None,
    out: str | os.PathLike | None = None,
    backend: str = "local",
    address: str | None = None,
    progress: bool = True,
    command: str | None = None,
    embodiment: str | None = None,
    strategies: Sequence[str] | None = None,
    resume: bool = False,
) -> tuple[dict, list[Path]]:
    """Run experiment ``name``; returns its summary and the files written (none without ``out``).

    Args:
        trials: trials per condition and seed as the experiment defines it (default: the
            paper's size).
        seed, seeds: one experiment seed (default 0) or several (their trials pooled); not both.
        workers: worker processes (default: all cores, at most one per trial); 1 runs in this
            process.
        backend: ``"local"`` (processes) or ``"ray"`` (``address`` of a cluster, or a local one).
        command: what ran it, for the provenance (default: this Python call).
        embodiment: the robot, for an experiment that takes one (grasp-robustness: its
            ``trial_specs`` has an ``embodiment`` argument); None: the experiment's own.
        strategies: only these of an experiment that compares strategies (box-empty's
            ``STRATEGIES``); None: all of them.
        resume: reuse the trials recorded in ``out``'s journal (:func:`journal_path`) by this
            commit and run only the others; without it, a run starts its journal afresh.

    Everything is checked (name, trials, seeds, backend, ``out``) before the first trial runs.
    """
    module = experiment(name)
    n = module.DEFAULT_TRIALS if trials is None else int(trials)
    if n < 1:
        raise MpGymError(f"--trials must be at least 1, got {n}")
    if workers is not None and int(workers) < 1:
        raise MpGymError(f"--workers must be at least 1, got {workers}")
    seed_values = _resolve_seeds(seed, seeds)
    if backend not in ("local", "ray"):
        raise MpGymError(f"unknown backend '{backend}'; valid: local, ray")
    if out is not None:
        check_out_dir(out, name)
    elif resume:
        raise MpGymError("--resume reads the trials recorded under --out DIR: give --out")
    if command is None:
        command = (
            f"mp_gym.experiments.runner.run_experiment({name!r}, trials={n}, "
            f"seeds={seed_values}, workers={workers}, out={None if out is None else str(out)!r}, "
            f"backend={backend!r})"
        )
    options = {}
    if embodiment is not None:
        import inspect

        from mp_gym import embodiments

        if "embodiment" not in inspect.signature(module.trial_specs).parameters:
            raise MpGymError(
                f"--embodiment: {name} runs on its own robots; it applies to grasp-robustness"
            )
        embodiments.module(embodiment)  # an unknown or broken robot: its error, before any work
        options["embodiment"] = embodiment
    if strategies is not None:
        valid = getattr(module, "STRATEGIES", None)
        if valid is None:
            raise MpGymError(
                f"--strategies: {name} compares no strategies; it applies to box-empty"
            )
        unknown = [s for s in strategies if s not in valid]
        if unknown or not strategies:
            raise MpGymError(
                f"--strategies: unknown {', '.join(unknown) or '(none given)'}; "
                f"valid: {', '.join(valid)}"
            )
        options["strategies"] = tuple(dict.fromkeys(strategies))
    specs = [spec for s in seed_values for spec in module.trial_specs(n, s, **options)]
    _check_distinct(specs)
    from mp_gym.provenance import provenance

    # the commit and the tree as the trials start: a commit made while they run is not theirs
    origin = provenance(seeds=seed_values, command=command)
    journal = journal_path(out, name) if out is not None else None
    records = _read_journal(journal, origin) if resume else []
    recorded = {_spec_key(r["spec"]): r for r in records}
    reused = [i for i, spec in enumerate(specs) if _spec_key(spec) in recorded]
    skip = set(reused)
    order = [i for i in _schedule(module, specs) if i not in skip]
    cores = os.cpu_count() or 1
    # never more processes than trials or cores: more only share the same cores
    workers = min(cores if workers is None else int(workers), cores, max(1, len(order)))
    origin["workers"] = workers if backend == "local" else "ray"
    log = None
    if journal is not None:
        # the records kept (a cut-short last line dropped), swapped in whole so that a run
        # stopped here loses none of them; then one line per finished trial
        kept = journal.with_name(journal.name + ".partial")
        kept.write_text("".join(json.dumps(r, default=_plain) + "\n" for r in records))
        os.replace(kept, journal)
        log = journal.open("a")

    def finished(i: int, result: dict, wall: float) -> None:
        if log is not None:
            record = {"spec": specs[i], "result": result, "wall_s": round(wall, 3)}
            record |= {k: origin[k] for k in ("commit", "dirty", "cpu")}
            log.write(json.dumps(record, default=_plain) + "\n")
            log.flush()

    start = time.perf_counter()
    try:
        if backend == "ray":
            results, seconds = _ray_map(
                module.run_trial, specs, order, address, progress, name, finished
            )
        else:
            results, seconds = _pool_map(
                module.run_trial, specs, order, workers, progress, name, finished
            )
    finally:
        if log is not None:
            log.close()
    wall = time.perf_counter() - start
    for i in reused:
        record = recorded[_spec_key(specs[i])]
        results[i], seconds[i] = record["result"], float(record["wall_s"])
    for result in results:
        result.pop("wall_s", None)  # not deterministic: only in "timing"
    try:
        summary = module.summarize(results, seed_values)
    except (KeyError, TypeError, ValueError) as exc:
        if not reused:
            raise
        # the trial code wrote them, so only a hand-edited journal gets here
        raise MpGymError(
            f"{journal}: its records do not summarize ({type(exc).__name__}: {exc}); "
            "remove the journal to start over"
        ) from None
    summary["provenance"] = {**origin, "wall_s": round(wall, 2), "backend": backend}
    if reused:
        # wall_s is this run's; the reused trials ran before, maybe on other machines
        summary["provenance"]["resumed"] = {
            "trials": len(reused),
            "cpus": sorted({str(recorded[_spec_key(specs[i])].get("cpu")) for i in reused}),
            "worker_s": round(sum(seconds[i] for i in reused), 2),
        }
    summary["timing"] = {
        "worker_s": round(sum(seconds), 2),
        "trial_wall_s": [round(s, 2) for s in seconds],  # in the order of "trials" / "runs"
    }
    files: list[Path] = []
    if out is not None:
        out_dir = Path(out)
        out_dir.mkdir(parents=True, exist_ok=True)
        path = out_dir / f"{name.replace('-', '_')}.json"
        path.write_text(json.dumps(summary, indent=2) + "\n")
        files = [path, *module.write_report(summary, out_dir), journal]
    return summary, files
