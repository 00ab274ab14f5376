"""Where a result came from: the commit, the machine, the versions, the seeds and the command.

:func:`provenance` is the one builder; the experiments put its dict under ``"provenance"`` in
their JSON (bench and training may do the same). Nothing here fails for want of git or of a
checkout: the commit is then ``None``.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mp_gym import numerics
from mp_gym.seeding import perturbation

#: The repository the package lives in when it is a source checkout (editable install).
_CHECKOUT = Path(__file__).resolve().parent.parent


def _git(*args: str, cwd: Path) -> str | None:
    try:
        done = subprocess.run(
            ["git", *args],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
            # a read-only look: never take the index lock of a checkout others work in
            env={**os.environ, "GIT_OPTIONAL_LOCKS": "0"},
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def git_state(path: str | os.PathLike | None = None) -> tuple[str | None, bool | None]:
    """``(commit, dirty)`` of the checkout at ``path`` (default: the package's own).

    ``dirty``: tracked files have uncommitted changes. ``(None, None)`` when git is missing,
    the folder is not the top of a checkout (an installed wheel inside someone else's
    repository is not its checkout) or git refuses.
    """
    root = Path(path) if path is not None else _CHECKOUT
    if not (root / ".git").exists():
        return None, None
    head = _git("rev-parse", "HEAD", cwd=root)
    if head is None or not head.strip():
        return None, None
    status = _git("status", "--porcelain", "--untracked-files=no", cwd=root)
    return head.strip(), (None if status is None else bool(status.strip()))


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what :mod:`platform` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def _version(module: str) -> str | None:
    try:
        return __import__(module).__version__
    except Exception:  # not installed or broken: record that, do not fail the run
        return None


def provenance(
    *,
    seeds: Sequence[int] | None = None,
    workers: int | str | None = None,
    wall_s: float | None = None,
    command: str | None = None,
) -> dict[str, Any]:
    """The provenance of a result: ``commit``, ``dirty``, ``command`` (default: this process's
    ``sys.argv``), ``cpu``, ``python``, ``mujoco`` and ``numpy`` versions, ``numerics`` (the
    CPU-chosen kernels this process runs, :func:`mp_gym.numerics.status`), ``seeds``,
    ``workers``, ``wall_s`` and ``perturb`` (``MPGYM_PERTURB``'s N, or ``None``)."""
    commit, dirty = git_state()
    return {
        "commit": commit,
        "dirty": dirty,
        "command": command if command is not None else " ".join(sys.argv),
        "cpu": cpu_model(),
        "python": platform.python_version(),
        "mujoco": _version("mujoco"),
        "numpy": _version("numpy"),
        "numerics": numerics.status(),
        "seeds": None if seeds is None else [int(s) for s in seeds],
        "workers": workers,
        "wall_s": None if wall_s is None else round(float(wall_s), 2),
        "perturb": perturbation(),
    }
