"""Whether a change left every trajectory bitwise the same: a fingerprint of the envs' steps.

Runs the bench's scripted sequence (:func:`mp_gym.bench.scripted_actions`: a pick, a place, a
release, a push and a slide) and a few random actions on every registered env for each seed, and
hashes each step's observation, reward, flags and info with the physics state after it (qpos,
qvel, ctrl, sensordata). Write one before a refactor, one after, and compare them::

    python baselines/fingerprint.py --out before.json
    # ... the change ...
    python baselines/fingerprint.py --out after.json --compare before.json

``--compare`` prints, per env and seed, the first step whose hash differs (exit status 1 if any
does). Equal fingerprints mean the same floating-point results with the same kernels and
versions: the file keeps its provenance, and a comparison with one made under other kernels
(``numerics``) or other NumPy / MuJoCo versions says so, since those take other trajectories.
``baselines/results/fingerprint.json`` is this commit's, on the AMD EPYC of the committed
results, with the pinned kernels of :mod:`mp_gym.numerics` and the versions of
``constraints.txt``: another machine with both should find every episode bitwise the same.

A 1-ulp change of the arm's joint-speed scaling moves 16 of the 18 episodes of the default run;
a change inside a phase that none of them reaches is invisible here, so add the experiment that
runs it (e.g. ``mp-gym experiment box-empty --strategies vision`` against the committed
records).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import numpy as np

RANDOM_ACTIONS = 6


def _numbers(value) -> list[float]:
    """Every number in an observation or info value, in a fixed order (strings by their length:
    an info's event and primitive names differ when their numbers do)."""
    if isinstance(value, dict):
        return [x for key in sorted(value) for x in _numbers(value[key])]
    if isinstance(value, (list, tuple)):
        return [x for item in value for x in _numbers(item)]
    if isinstance(value, np.ndarray):
        return value.astype(float).ravel().tolist()
    if isinstance(value, (bool, int, float, np.number, np.bool_)):
        return [float(value)]
    return [0.0] if value is None else [float(len(str(value)))]


def _digest(*parts) -> str:
    h = hashlib.sha1()
    for part in parts:
        h.update(np.ascontiguousarray(part, dtype=float).tobytes())
    return h.hexdigest()[:16]


def fingerprint(env_ids, seeds) -> dict[str, list[str]]:
    """``"ENV/SEED"`` -> one hash per step."""
    import gymnasium as gym

    import mp_gym  # noqa: F401  (registers the envs)
    from mp_gym.bench import scripted_actions

    out: dict[str, list[str]] = {}
    for env_id in env_ids:
        env = gym.make(env_id)
        u = env.unwrapped
        for seed in seeds:
            _, info = env.reset(seed=seed)
            env.action_space.seed(seed)
            actions = scripted_actions(env, info)
            actions += [env.action_space.sample() for _ in range(RANDOM_ACTIONS)]
            rows = []
            for action in actions:
                obs, reward, terminated, truncated, info = env.step(action)
                d = u.data
                rows.append(
                    _digest(
                        _numbers(obs),
                        [reward, terminated, truncated],
                        _numbers({k: v for k, v in info.items() if k != "timing"}),
                        d.qpos,
                        d.qvel,
                        d.ctrl,
                        d.sensordata,
                    )
                )
                if terminated or truncated:
                    env.reset(seed=seed + 100)
            out[f"{env_id}/{seed}"] = rows
        env.close()
    return out


def differences(now: dict[str, list[str]], before: dict[str, list[str]]) -> dict[str, str]:
    """Per episode of ``now``, what differs from ``before``: the first step whose hash does, the
    step counts, or that ``before`` lacks the episode (episodes only ``before`` has are not
    asked: a run of fewer envs compares what it ran)."""
    found = {}
    for key in sorted(now):
        if key not in before:
            found[key] = "not in the other fingerprint"
            continue
        a, b = now[key], before[key]
        first = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), None)
        if first is not None:
            found[key] = f"differs from step {first}"
        elif len(a) != len(b):
            found[key] = f"{len(a)} steps against {len(b)}"
    return found


#: What a fingerprint's trajectories depend on besides the code (its provenance's entries).
MACHINE_KEYS = ("numpy", "mujoco", "python")


def _episodes(document) -> dict | None:
    """The episode -> hashes map of a fingerprint file (``--out``'s, or the bare map that files
    before provenance held); None for anything else."""
    if isinstance(document, dict) and set(document) == {"episodes", "provenance"}:
        document = document["episodes"]
    ok = isinstance(document, dict) and all(
        isinstance(v, list) and all(isinstance(h, str) for h in v) for v in document.values()
    )
    return document if ok else None


def _numerics(origin: dict) -> dict:
    value = origin.get("numerics")
    return value if isinstance(value, dict) else {}  # a hand-edited file: nothing to read


def machine_differences(now: dict, before: dict) -> list[str]:
    """What the two provenances differ in that moves trajectories: the versions, the BLAS kernels
    and NumPy's SIMD targets."""
    found = [
        f"{k} {before.get(k)} against {now.get(k)}"
        for k in MACHINE_KEYS
        if now.get(k) != before.get(k)
    ]
    a, b = _numerics(now), _numerics(before)
    for key in ("blas_core", "numpy_simd"):
        if a.get(key) != b.get(key):
            found.append(f"{key} {b.get(key)} against {a.get(key)}")
    return found


def main(argv=None) -> int:
    from mp_gym.envs import ENV_IDS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the fingerprint here (JSON)")
    parser.add_argument("--compare", type=Path, help="an earlier fingerprint to compare with")
    parser.add_argument("--env", action="append", help="env ID (repeatable; default: all)")
    parser.add_argument("--seeds", default="0,1", help="comma-separated (default 0,1)")
    args = parser.parse_args(argv)
    try:
        seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError:
        parser.error(f"--seeds {args.seeds!r}: expected comma-separated integers, e.g. 0,1")
    unknown = sorted(set(args.env or ()) - set(ENV_IDS))
    if unknown:
        parser.error(f"--env {unknown[0]}: not registered; one of {', '.join(ENV_IDS)}")
    before, before_origin = None, {}
    if args.compare is not None:
        try:
            document = json.loads(args.compare.read_text())
        except (OSError, ValueError) as exc:
            parser.error(f"--compare {args.compare}: not a fingerprint file ({exc})")
        before = _episodes(document)
        if before is None:
            parser.error(f"--compare {args.compare}: expected what --out writes, episode -> hashes")
        if isinstance(document.get("provenance"), dict):
            before_origin = document["provenance"]
    from mp_gym.provenance import provenance

    prints = fingerprint(args.env or ENV_IDS, seeds)
    origin = provenance(seeds=seeds)
    steps = sum(len(v) for v in prints.values())
    if args.out is not None:
        document = {"episodes": prints, "provenance": origin}
        args.out.write_text(json.dumps(document, indent=0) + "\n")
        print(f"wrote {args.out}: {len(prints)} episodes, {steps} steps")
    if before is None:
        return 0
    found = differences(prints, before)
    for key, what in found.items():
        print(f"{key}: {what}")
    print("bitwise the same" if not found else f"{len(found)} of {len(prints)} episodes differ")
    machine = machine_differences(origin, before_origin) if before_origin else []
    if machine:
        # the versions and kernels can move trajectories as code does; where they did not, say so
        told = "which can move trajectories" if found else "and its trajectories are these"
        print(f"the other fingerprint ran on other numerics, {told}: " + "; ".join(machine))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
