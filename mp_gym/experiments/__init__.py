"""The paper's experiments (Sec. 5) as reproducible, parallel runs: ``mp-gym experiment NAME``.

Each experiment module defines:

- ``NAME`` and ``DEFAULT_TRIALS`` (the paper's size);
- ``trial_specs(trials, seed) -> list[dict]``: one picklable spec per trial, seeds derived from
  the experiment seed so that any trial can be rerun alone, each spec holding its
  ``experiment_seed``; several seeds run the concatenation of their specs;
- ``run_trial(spec) -> dict``: runs one trial in this process (a worker);
- ``summarize(results, seeds) -> dict``: the JSON document, the trials of all seeds pooled (with
  intervals, :mod:`mp_gym.experiments.stats`) and per seed;
- ``write_report(summary, out_dir) -> list[Path]``: the markdown table and the PNG plots;
- optionally ``expected_cost(spec) -> float``: the runner starts the costliest trials first.

The runner adds ``"provenance"`` (:func:`mp_gym.provenance.provenance`) and ``"timing"`` (the
trials' wall times): everything else in the JSON depends on the seeds and trials only.
"""

from __future__ import annotations

import importlib
import numbers
from collections.abc import Sequence
from types import ModuleType

from mp_gym.errors import UnknownNameError, choices

_MODULES = {
    "grasp-robustness": "mp_gym.experiments.grasp_robustness",
    "box-empty": "mp_gym.experiments.box_empty",
    "cross-embodiment": "mp_gym.experiments.cross_embodiment",
}


def seed_list(seeds: int | Sequence[int]) -> list[int]:
    """One seed or several as a list: ``seed_list(3) == [3]``."""
    if isinstance(seeds, numbers.Integral):
        return [int(seeds)]
    return [int(s) for s in seeds]


def provenance_line(summary: dict) -> str:
    """One sentence of a report: the wall time, workers, commit and machine of ``summary``."""
    p = summary.get("provenance") or {}
    if not p:
        return ""
    commit = (p.get("commit") or "no commit")[:10] + (
        " (uncommitted changes)" if p.get("dirty") else ""
    )
    perturb = f"; MPGYM_PERTURB={p['perturb']}" if p.get("perturb") else ""
    return (
        f"{p.get('wall_s')} s wall, workers: {p.get('workers')}; {commit}; {p.get('cpu')}; "
        f"Python {p.get('python')}, MuJoCo {p.get('mujoco')}, NumPy {p.get('numpy')}{perturb}."
    )


def names() -> tuple[str, ...]:
    return tuple(_MODULES)


def experiment(name: str) -> ModuleType:
    if name not in _MODULES:
        raise UnknownNameError(choices(name, names(), "experiment"))
    return importlib.import_module(_MODULES[name])
