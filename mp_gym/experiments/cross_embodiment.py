"""Sec. 5.3 (Fig. 18-19): the same two ASM files, push an object away (a) and pick and place (b),
run unchanged on every installed robot (the paper's two, and any plugin's).

A run executes ``asm/push_away.xml`` then ``asm/pick_and_place.xml`` on one embodiment, each in the
world its ``<environment>`` describes, with the run's seed moving the real objects up to 1 cm off
the believed poses (``mp_gym.rollout``). A run succeeds when both ASMs reach their success state
(the paradigm's own, sensed outcome). Beside it the physics is checked: the pushed object moved
at least 8 cm, and the placed object rests upright in the tray area (``verified``). Each robot's
counts carry their 95 % Wilson intervals; several seeds pool their runs (``per_seed`` apart).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mp_gym.experiments import provenance_line, seed_list
from mp_gym.experiments.stats import fmt, rounded, wilson

NAME = "cross-embodiment"
DEFAULT_TRIALS = 10  # runs per embodiment (the paper showed one of each; 10 is our bar)
ASMS = ("push_away.xml", "pick_and_place.xml")


def robots() -> tuple[str, ...]:
    """The embodiments the ASMs run on: every installed one that loads (a plugin's too)."""
    from mp_gym import embodiments

    return embodiments.usable()


def trial_specs(trials: int, seed: int) -> list[dict]:
    return [
        {"embodiment": e, "run": r, "seed": int(seed) * 1000 + r, "experiment_seed": int(seed)}
        for e in robots()
        for r in range(trials)
    ]


def _final_pose(asm: str, embodiment: str, seed: int, body: str):
    from mp_gym.paths import asm_dir
    from mp_gym.rollout import run_asm

    start: dict = {}
    last: dict = {}

    def on_tick(context, state):
        data = context.controller.robot.data
        pose = (data.body(body).xpos.copy(), data.body(body).xquat.copy())
        start.setdefault("pose", pose)
        last["pose"] = pose

    trace = run_asm(asm_dir() / asm, embodiment, seed=seed, on_tick=on_tick)
    return trace, start.get("pose"), last.get("pose")


def _upright(quat: np.ndarray) -> bool:
    _, x, y, _ = quat
    z_axis_z = 1.0 - 2.0 * (x * x + y * y)  # world z of the body's z axis
    return bool(z_axis_z > np.cos(np.radians(20)))


def run_trial(spec: dict) -> dict:
    embodiment, seed = spec["embodiment"], spec["seed"]
    push, start, end = _final_pose(ASMS[0], embodiment, seed, "blocker")
    pushed = bool(start and end and np.linalg.norm((end[0] - start[0])[:2]) >= 0.08)
    pick, _, end_pick = _final_pose(ASMS[1], embodiment, seed, "can")
    placed = False
    if end_pick is not None:
        pos, quat = end_pick
        placed = bool(abs(pos[0] - 0.0) < 0.11 and abs(pos[1] - 0.14) < 0.05 and _upright(quat))
    return {
        **spec,
        "push_outcome": push.outcome,
        "pick_outcome": pick.outcome,
        "success": push.outcome == "success" and pick.outcome == "success",
        "verified": pushed and placed,
        "steps": [s.state for s in push.steps] + [s.state for s in pick.steps],
    }


def _counts(rows: list[dict]) -> dict:
    return {
        "runs": len(rows),
        "success": sum(bool(r["success"]) for r in rows),
        "verified": sum(bool(r["verified"]) for r in rows),
    }


def summarize(results: list[dict], seeds: int | list[int]) -> dict:
    """The JSON document of ``results`` (the runs of every seed in ``seeds``, pooled)."""
    seeds = seed_list(seeds)
    by = {}
    for embodiment in dict.fromkeys(r["embodiment"] for r in results):
        rows = [r for r in results if r["embodiment"] == embodiment]
        counts = _counts(rows)
        n = counts["runs"]
        by[embodiment] = {
            **counts,
            "success_ci95": rounded(wilson(counts["success"], n)) if n else None,
            "verified_ci95": rounded(wilson(counts["verified"], n)) if n else None,
            "push_success": sum(r["push_outcome"] == "success" for r in rows),
            "pick_success": sum(r["pick_outcome"] == "success" for r in rows),
            "per_seed": {
                str(seed): _counts(mine)
                for seed in seeds
                if (mine := [r for r in rows if r.get("experiment_seed", seeds[0]) == seed])
            },
        }
    headline = ", ".join(
        f"{e} {v['success']}/{v['runs']} {fmt(v['success_ci95'], 0, scale=100.0)} % "
        f"(verified {v['verified']})"
        for e, v in by.items()
    )
    if len(seeds) > 1:
        headline = f"seeds {','.join(map(str, seeds))}: " + headline
    return {
        "asms": [f"asm/{a}" for a in ASMS],
        "embodiments": by,
        "seeds": seeds,
        **({"seed": seeds[0]} if len(seeds) == 1 else {}),
        "paper": "Sec. 5.3: both ASMs ran unchanged on both platforms (one run shown each)",
        "headline": headline,
        "runs": [{k: v for k, v in r.items() if k != "wall_s"} for r in results],
    }


def write_report(summary: dict, out_dir: Path) -> list[Path]:
    lines = [
        "# Cross-embodiment (Sec. 5.3): the same ASM files on every robot",
        "",
        f"ASMs: {', '.join(summary['asms'])} (unchanged); seeds "
        f"{', '.join(map(str, summary.get('seeds', [summary.get('seed')])))}. "
        f"{provenance_line(summary)}",
        "",
        "| embodiment | runs | both ASMs succeeded [95 % Wilson interval] | verified in physics | "
        "push_away | pick_and_place |",
        "|---|---|---|---|---|---|",
    ]
    for name, v in summary["embodiments"].items():
        ci = fmt(v.get("success_ci95"), 0, scale=100.0)
        lines.append(
            f"| {name} | {v['runs']} | {v['success']} ({ci} %) | {v['verified']} | "
            f"{v['push_success']} | {v['pick_success']} |"
        )
    lines += ["", "Paper: one run of each ASM on each platform (Fig. 18-19), both succeeded.", ""]
    path = out_dir / "cross_embodiment.md"
    path.write_text("\n".join(lines))
    return [path]
