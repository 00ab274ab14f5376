"""Sec. 5.3 (Fig. 18-19): the same two ASM files, push an object away (a) and pick and place (b),
run unchanged on both robots.

A run executes ``asm/push_away.xml`` then ``asm/pick_and_place.xml`` on one embodiment, each in the
world its ``<environment>`` describes, with the run's seed moving the real objects up to 1 cm off
the believed poses (``mp_gym.rollout``). A run succeeds when both ASMs reach their success state
(the paradigm's own, sensed outcome). Beside it the physics is checked: the pushed object moved
at least 8 cm, and the placed object rests upright in the tray area (``verified``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

NAME = "cross-embodiment"
DEFAULT_TRIALS = 10  # runs per embodiment (the paper showed one of each; 10 is our bar)
ASMS = ("push_away.xml", "pick_and_place.xml")
EMBODIMENTS = ("tombatossals", "melfa")


def trial_specs(trials: int, seed: int) -> list[dict]:
    return [
        {"embodiment": e, "run": r, "seed": seed * 1000 + r}
        for e in EMBODIMENTS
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
        "wall_s": round(push.wall_time + pick.wall_time, 3),
        "steps": [s.state for s in push.steps] + [s.state for s in pick.steps],
    }


def summarize(results: list[dict], seed: int) -> dict:
    by = {}
    for embodiment in EMBODIMENTS:
        rows = [r for r in results if r["embodiment"] == embodiment]
        by[embodiment] = {
            "runs": len(rows),
            "success": sum(r["success"] for r in rows),
            "verified": sum(r["verified"] for r in rows),
            "push_success": sum(r["push_outcome"] == "success" for r in rows),
            "pick_success": sum(r["pick_outcome"] == "success" for r in rows),
        }
    headline = ", ".join(
        f"{e} {v['success']}/{v['runs']} (verified {v['verified']})" for e, v in by.items()
    )
    return {
        "asms": [f"asm/{a}" for a in ASMS],
        "embodiments": by,
        "seed": seed,
        "paper": "Sec. 5.3: both ASMs ran unchanged on both platforms (one run shown each)",
        "headline": headline,
        "runs": results,
    }


def write_report(summary: dict, out_dir: Path) -> list[Path]:
    lines = [
        "# Cross-embodiment (Sec. 5.3): the same ASM files on both robots",
        "",
        f"ASMs: {', '.join(summary['asms'])} (unchanged); seed {summary['seed']}.",
        "",
        "| embodiment | runs | both ASMs succeeded | verified in physics | push_away | "
        "pick_and_place |",
        "|---|---|---|---|---|---|",
    ]
    for name, v in summary["embodiments"].items():
        lines.append(
            f"| {name} | {v['runs']} | {v['success']} | {v['verified']} | "
            f"{v['push_success']} | {v['pick_success']} |"
        )
    lines += ["", "Paper: one run of each ASM on each platform (Fig. 18-19), both succeeded.", ""]
    path = out_dir / "cross_embodiment.md"
    path.write_text("\n".join(lines))
    return [path]
