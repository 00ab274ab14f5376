"""A control tick's instructions by library, counted by valgrind: a figure the host cannot move.

On a shared machine a tick's Python moves by a third within the hour (``docs/speed.md``), so a
cut of a few percent needs many paired episodes to show (``baselines/ab_python.py``).
Instructions are counted, not timed: valgrind's callgrind counts what the process executes,
whatever else the machine runs. This counts the bench's
scripted episodes (:func:`mp_gym.bench.scripted_actions`) twice under callgrind, once with only
the warm-up episode and once with ``--episodes`` more after it, and divides the difference per
shared object by the control ticks of those episodes::

    python baselines/tick_instructions.py GraspRobustness-Melfa-v0
    python baselines/tick_instructions.py PushPick-Melfa-v0 --episodes 2 --json counts.json
    git worktree add /tmp/old REV && python baselines/tick_instructions.py ENV_ID --tree /tmp/old

The counted process imports mp_gym from ``--tree`` (default: this checkout) and runs with a fixed
``PYTHONHASHSEED`` (string sets and dicts iterating in one order). Counts still differ from run to
run: three of one code spread over 0.9 % (``docs/speed.md``), so a count resolves a cut of 1 %
or more.

``libmujoco`` is the physics; the rest (NumPy, the interpreter, MuJoCo's bindings, and libc and
libm, most of whose count is MuJoCo's memset, memcpy and trigonometry) holds a tick's Python. A
count is not a time: what an optimised interpreter saves (its code's layout, its calls) leaves the
count as it was. Needs ``valgrind`` and ``callgrind_annotate`` on the PATH; the two runs, side by
side, take about a minute and a half for three episodes.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import mp_gym.numerics

import mp_gym  # noqa: F401 (registers the env IDs)
from mp_gym.envs.registration import env_id_argument
from mp_gym.provenance import provenance

PHYSICS = "libmujoco"
ROOT = Path(__file__).resolve().parents[1]
PLUGIN = Path("examples") / "mpgym_ur5e_sdh"

# What runs under callgrind: the warm-up episode (seed 0), then seeds 1..N, the ticks of those
# counted by a plant hook and written to the file named last.
WORKER = r"""
import sys
import mp_gym.numerics
import gymnasium as gym
import mp_gym
from mp_gym.bench import _episode
env_id, episodes, ticks_file = sys.argv[1], int(sys.argv[2]), sys.argv[3]
print(mp_gym.__file__, file=open(ticks_file + ".where", "w"))
env = gym.make(env_id)
_episode(env, 0)
ticks = [0]
env.unwrapped.plant.step_hooks.append(lambda plant: ticks.__setitem__(0, ticks[0] + 1))
for seed in range(1, episodes + 1):
    _episode(env, seed)
open(ticks_file, "w").write(str(ticks[0]))
"""

# callgrind_annotate's function lines: "1,234 ( 0.01%)  file:function [/path/to/object.so]"
_LINE = re.compile(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+.*\[(.+)\]\s*$")


def per_object(annotated: str) -> Counter:
    """Instructions per shared object (its file name) in ``callgrind_annotate``'s output."""
    counts: Counter = Counter()
    for line in annotated.splitlines():
        match = _LINE.match(line)
        if match:
            counts[Path(match.group(2)).name] += int(match.group(1).replace(",", ""))
    return counts


def _counted(env_id: str, episodes: int, into: Path, tree: Path) -> tuple[Counter, int]:
    out, ticks_file = into / f"callgrind.{episodes}", into / f"ticks.{episodes}"
    command = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable]
    paths = os.pathsep.join([str(tree), str(tree / PLUGIN)])
    run = subprocess.run(
        [*command, "-c", WORKER, env_id, str(episodes), str(ticks_file)],
        capture_output=True,
        text=True,
        cwd=tree,
        env=dict(os.environ, PYTHONPATH=paths, PYTHONHASHSEED="0"),
    )
    if run.returncode != 0:
        raise RuntimeError(f"the run under valgrind failed:\n{run.stderr[-2000:]}")
    where = Path(Path(f"{ticks_file}.where").read_text().strip()).resolve()
    if tree.resolve() not in where.parents:
        raise RuntimeError(f"the counted run imported mp_gym from {where}, not from {tree}")
    annotated = subprocess.run(
        ["callgrind_annotate", "--threshold=100", str(out)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return per_object(annotated), int(ticks_file.read_text())


def count(env_id: str, episodes: int, tree: Path = ROOT) -> dict:
    """Instructions per control tick by shared object over ``episodes`` scripted episodes of the
    code in ``tree``."""
    # the warm-up alone and with the episodes, side by side
    with (
        tempfile.TemporaryDirectory(prefix="tick_instructions_") as tmp,
        ThreadPoolExecutor(2) as pool,
    ):
        base, full = pool.map(lambda n: _counted(env_id, n, Path(tmp), tree), (0, episodes))
    (before, _), (after, ticks) = base, full
    names = set(after) | set(before)
    objects = {name: (after.get(name, 0) - before.get(name, 0)) / ticks for name in names}
    # callgrind_annotate puts some functions under one library in one run and another in the
    # next, so an object's difference can be negative: the totals count every one of them
    physics = sum(v for k, v in objects.items() if k.startswith(PHYSICS))
    shown = sorted(
        ((k, round(v)) for k, v in objects.items() if abs(v) >= 1), key=lambda kv: -kv[1]
    )
    return {
        "ticks": ticks,
        "episodes": episodes,
        "per_tick": dict(shown),
        "physics_per_tick": round(physics),
        "outside_physics_per_tick": round(sum(objects.values()) - physics),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("env_ids", nargs="+", type=env_id_argument, metavar="ENV_ID")
    parser.add_argument("--episodes", type=int, default=3, help="seeds per env (default 3)")
    parser.add_argument("--json", type=Path, help="write the counts and provenance here")
    parser.add_argument(
        "--tree", type=Path, default=ROOT, help="the checkout whose code is counted (default: this)"
    )
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be at least 1, got {args.episodes}")
    missing = [tool for tool in ("valgrind", "callgrind_annotate") if shutil.which(tool) is None]
    if not (args.tree / "mp_gym" / "__init__.py").is_file():
        parser.error(f"--tree {args.tree}: no mp_gym package there (give a checkout's root)")
    if missing:
        tools = " and ".join(missing)
        parser.error(f"needs {tools} on the PATH (Debian: apt-get install valgrind)")
    results = {}
    for env_id in args.env_ids:
        try:
            r = results[env_id] = count(env_id, args.episodes, args.tree)
        except RuntimeError as exc:
            parser.exit(1, f"{parser.prog}: {env_id}: {exc}\n")
        print(
            f"{env_id}: {r['outside_physics_per_tick']:,} instructions a tick outside "
            f"{PHYSICS}, {r['physics_per_tick']:,} in it ({r['ticks']} ticks)"
        )
        for name, n in list(r["per_tick"].items())[:8]:
            print(f"  {n:>12,}  {name}")
    if args.json:
        record = {
            "envs": results,
            "tree": str(args.tree.resolve()),
            "provenance": provenance(seeds=list(range(args.episodes + 1))),
        }
        args.json.write_text(json.dumps(record, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
