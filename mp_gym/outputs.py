"""Where a command will write, checked before any work runs: a bad path then costs nothing.

Both checks make the folder and write a probe file in it, since a permission check alone passes
for root on a read-only or virtual file system (``/proc``).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

from mp_gym.errors import MpGymError


def check_output_file(path: str | os.PathLike, flag: str, suffixes: Sequence[str]) -> None:
    """Raise :class:`MpGymError` unless ``path`` ends in one of ``suffixes`` and can be written
    (its folder made, a probe file written there); ``flag``: the option that named it."""
    target = Path(path)
    if target.suffix.lower() not in suffixes:
        raise MpGymError(
            f"{flag} {path}: unknown file type {target.suffix or '(no suffix)'!r}; "
            f"valid: a path ending {', '.join(suffixes)}"
        )
    if target.is_dir():
        raise MpGymError(f"{flag} {path}: is a directory, not a file")
    for ancestor in target.absolute().parents:
        if ancestor.exists() and not ancestor.is_dir():
            raise MpGymError(f"{flag} {path}: lies under {ancestor}, which is a file")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=target.parent):
            pass
    except OSError as exc:
        raise MpGymError(
            f"{flag} {path}: cannot write there ({exc.strerror or exc}); give a writable path"
        ) from None


def check_out_dir(out: str | os.PathLike, name: str | None = None) -> Path:
    """Make ``out`` (an experiment's ``--out`` directory) and write a probe file in it, or raise
    :class:`MpGymError` naming what is wrong; ``name``: the experiment, whose
    ``<name>.json`` must not be a directory there."""
    path = Path(out)
    for ancestor in (path, *path.absolute().parents):
        if ancestor.exists() and not ancestor.is_dir():
            where = "is a file" if ancestor == path else f"lies under {ancestor}, which is a file"
            raise MpGymError(f"--out {path}: {where}, not a directory")
    if name is not None:
        target = path / f"{name.replace('-', '_')}.json"
        if target.is_dir():
            raise MpGymError(f"--out {path}: {target} is a directory, not a file")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise MpGymError(
            f"--out {path}: cannot write there ({exc.strerror or exc}); give a writable directory"
        ) from None
    return path
