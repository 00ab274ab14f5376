"""A change's own share of the Python per control tick: an older commit against this tree, paired.

``mp-gym bench``'s ``before`` column is an earlier run, in another hour; on a shared machine the
host's speed moves a tick's Python by a third within the hour (``docs/speed.md``), more than most
changes do. This runs the two codes side by side instead: one worker process per tree (``REV``
exported with ``git archive``, and this checkout), each with its envs warm, the bench's scripted
episode (:func:`mp_gym.bench.scripted_actions`) run by one and then the other, seed by seed, so
that each pair meets the same hour::

    python baselines/ab_python.py becc3f7
    python baselines/ab_python.py becc3f7 --envs GraspRobustness-Melfa-v0 --pairs 40
    python baselines/ab_python.py HEAD --old-python OTHER_VENV/bin/python   # two interpreters

Per env it prints the mean Python per tick (the step calls' wall time less MuJoCo's step timer,
as the bench computes it) of each code, their difference with its 95 % bootstrap interval over the
pairs, and whether the two ran the same trajectories (the same physics steps per step and the
same final ``qpos``, bit for bit): a change that moves them is not a speed-up of the same
episodes. ``--json PATH`` writes the figures with their provenance.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

import mp_gym  # noqa: F401 (registers the env IDs)
from mp_gym.envs.registration import env_id_argument
from mp_gym.experiments.stats import bootstrap_mean, rounded
from mp_gym.provenance import provenance

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = Path("examples") / "mpgym_ur5e_sdh"
DEFAULT_ENVS = ("GraspRobustness-Melfa-v0", "PushPick-Melfa-v0", "GraspRobustness-Tombatossals-v0")

# What each worker runs: lines "ENV_ID SEED" in, one JSON line out per episode. It uses only
# what every tree since the bench's Python figure has (mp_gym.bench._episode).
WORKER = r"""
import hashlib, json, sys
import gymnasium as gym
import mp_gym
from mp_gym.bench import _episode
envs = {}
print(json.dumps({"mp_gym": mp_gym.__file__, "python": sys.version.split()[0],
                  "executable": sys.executable}), flush=True)
for line in sys.stdin:
    env_id, seed = line.split()
    if env_id not in envs:
        envs[env_id] = gym.make(env_id)
        _episode(envs[env_id], 0)  # warm-up: the passive checker's first step, caches
    env = envs[env_id]
    records = _episode(env, int(seed))
    u = env.unwrapped
    steps = sum(r[1] for r in records)
    python = sum(r[2] - r[3] for r in records)
    print(json.dumps({
        "python_us_per_tick": 1e6 * python * u.robot.physics_steps_per_tick / steps,
        "steps": [r[1] for r in records],
        "qpos": hashlib.sha256(u.data.qpos.tobytes()).hexdigest(),
    }), flush=True)
"""


class _Worker:
    """A ``python`` process importing mp_gym from ``tree``, answering episodes one at a time."""

    def __init__(self, tree: Path, python: str = sys.executable) -> None:
        self.tree = tree
        paths = [str(tree), str(tree / PLUGIN)]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(paths))
        self.proc = subprocess.Popen(
            [python, "-c", WORKER],
            cwd=tree,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            self.info = self._read()
            where = Path(self.info["mp_gym"]).resolve()
            if tree.resolve() not in where.parents:
                raise RuntimeError(f"the worker for {tree} imported mp_gym from {where}")
        except BaseException:
            self.close()
            raise

    def _read(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the worker for {self.tree} ended (its error is above)")
        try:
            return json.loads(line)
        except json.JSONDecodeError:  # something in that tree printed to stdout
            raise RuntimeError(f"the worker for {self.tree} printed {line.strip()!r}") from None

    def episode(self, env_id: str, seed: int) -> dict:
        try:
            self.proc.stdin.write(f"{env_id} {seed}\n")
            self.proc.stdin.flush()
        except BrokenPipeError:
            raise RuntimeError(f"the worker for {self.tree} ended (its error is above)") from None
        return self._read()

    def close(self) -> None:
        """End the worker (its stdin closed ends its loop); one that does not end is killed."""
        with contextlib.suppress(BrokenPipeError):
            self.proc.stdin.close()
        self.proc.stdout.close()
        try:
            self.proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def export(rev: str, into: Path) -> str:
    """``rev``'s files (``git archive``) under ``into``; its full commit hash."""
    commit = subprocess.run(
        ["git", "rev-parse", "--verify", f"{rev}^{{commit}}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if commit.returncode != 0:
        raise ValueError(f"{rev!r} is not a commit of {ROOT} (try a hash from `git log`)")
    archive = into / "rev.tar"
    subprocess.run(
        ["git", "archive", "-o", str(archive), commit.stdout.strip()], cwd=ROOT, check=True
    )
    with tarfile.open(archive) as tar:
        # the "data" filter (Python 3.11.4 and later) refuses links out of the tree; the archive
        # is this repository's own, so where Python lacks it, plain extraction is as safe
        safe = {"filter": "data"} if hasattr(tarfile, "data_filter") else {}
        tar.extractall(into / "tree", **safe)
    return commit.stdout.strip()


def compare(old_tree: Path, envs, pairs: int, old_python: str = sys.executable) -> dict[str, dict]:
    """Per env (``envs``): both codes' Python per tick over ``pairs`` seeds, run alternately;
    the old code under ``old_python``, the new under this interpreter (``interpreters``: each
    side's version and executable)."""
    out: dict[str, dict] = {}
    with contextlib.ExitStack() as workers:  # each worker closed, whatever fails
        old = workers.enter_context(contextlib.closing(_Worker(old_tree, old_python)))
        new = workers.enter_context(contextlib.closing(_Worker(ROOT)))
        interpreters = {
            side: {k: worker.info[k] for k in ("python", "executable")}
            for side, worker in (("old", old), ("new", new))
        }
        for env_id in envs:
            olds, news, same = [], [], True
            for seed in range(pairs):
                # which code runs first alternates, so neither always follows the other's caches
                first, second = (old, new) if seed % 2 == 0 else (new, old)
                a, b = first.episode(env_id, seed), second.episode(env_id, seed)
                o, n = (a, b) if first is old else (b, a)
                olds.append(o["python_us_per_tick"])
                news.append(n["python_us_per_tick"])
                same = same and o["steps"] == n["steps"] and o["qpos"] == n["qpos"]
            diffs = [x - y for x, y in zip(olds, news, strict=True)]
            out[env_id] = {
                "old_us_per_tick": round(statistics.fmean(olds), 2),
                "new_us_per_tick": round(statistics.fmean(news), 2),
                "saved_us_per_tick": round(statistics.fmean(diffs), 2),
                "saved_interval": rounded(bootstrap_mean(diffs), 2),
                "pairs": pairs,
                "same_trajectories": same,
            }
    return {"envs": out, "interpreters": interpreters}


def _env_ids(text: str) -> list[str]:
    """An argparse ``type``: comma-separated registered env IDs."""
    ids = [env_id_argument(e.strip()) for e in text.split(",") if e.strip()]
    if not ids:
        raise argparse.ArgumentTypeError("name at least one env ID, e.g. GraspRobustness-Melfa-v0")
    return ids


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the older commit, e.g. becc3f7 (compared with this tree)")
    parser.add_argument(
        "--envs",
        type=_env_ids,
        default=list(DEFAULT_ENVS),
        help=f"env IDs, comma-separated (default {','.join(DEFAULT_ENVS)})",
    )
    parser.add_argument("--pairs", type=int, default=20, help="seeds per env (default 20)")
    parser.add_argument("--json", type=Path, help="write the figures and provenance here")
    parser.add_argument(
        "--old-python",
        default=sys.executable,
        metavar="PATH",
        help="the interpreter that runs REV, with mp-gym's dependencies installed (default: "
        "this one); with REV HEAD, two interpreters on the same code",
    )
    args = parser.parse_args(argv)
    if args.pairs < 2:
        parser.error(f"--pairs must be at least 2 (an interval needs two pairs), got {args.pairs}")
    if shutil.which(args.old_python) is None:
        parser.error(f"--old-python {args.old_python!r} is no executable (give a python's path)")
    with tempfile.TemporaryDirectory(prefix="ab_python_") as tmp:
        try:
            commit = export(args.rev, Path(tmp))
        except ValueError as exc:
            parser.error(str(exc))
        try:
            compared = compare(Path(tmp) / "tree", args.envs, args.pairs, args.old_python)
        except RuntimeError as exc:  # e.g. a commit older than the bench's mp_gym.bench._episode
            parser.exit(1, f"{parser.prog}: {exc}\n")
    results, interpreters = compared["envs"], compared["interpreters"]
    old, new = interpreters["old"], interpreters["new"]
    print(f"Python per control tick, {commit[:10]} (old) against this tree (new), paired:")
    if old != new:
        print(
            f"  old under {old['executable']} ({old['python']}), new under {new['executable']} "
            f"({new['python']})"
        )
    for env_id, r in results.items():
        lo, hi = r["saved_interval"]
        print(
            f"  {env_id:32s} old {r['old_us_per_tick']:6.1f}  new {r['new_us_per_tick']:6.1f} us"
            f"  saved {r['saved_us_per_tick']:5.2f} [{lo:.2f}, {hi:.2f}] ({r['pairs']} pairs)"
            f"  same trajectories: {'yes' if r['same_trajectories'] else 'NO'}"
        )
    if args.json:
        record = {
            "old_commit": commit,
            "envs": results,
            "interpreters": interpreters,
            "provenance": provenance(),
        }
        args.json.write_text(json.dumps(record, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
