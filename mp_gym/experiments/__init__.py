"""The paper's experiments (Sec. 5) as reproducible, parallel runs: ``mp-gym experiment NAME``.

Each experiment module defines:

- ``NAME`` and ``DEFAULT_TRIALS`` (the paper's size);
- ``trial_specs(trials, seed) -> list[dict]``: one picklable spec per trial, seeds derived from
  the experiment seed so that any trial can be rerun alone;
- ``run_trial(spec) -> dict``: runs one trial in this process (a worker);
- ``summarize(results, seed) -> dict``: the JSON document;
- ``write_report(summary, out_dir) -> list[Path]``: the markdown table and the PNG plots.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from mp_gym.errors import UnknownNameError, choices

_MODULES = {
    "grasp-robustness": "mp_gym.experiments.grasp_robustness",
    "box-empty": "mp_gym.experiments.box_empty",
    "cross-embodiment": "mp_gym.experiments.cross_embodiment",
}


def names() -> tuple[str, ...]:
    return tuple(_MODULES)


def experiment(name: str) -> ModuleType:
    if name not in _MODULES:
        raise UnknownNameError(choices(name, names(), "experiment"))
    return importlib.import_module(_MODULES[name])
