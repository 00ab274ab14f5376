"""Sec. 5.2 (Fig. 14-17): empty a box of 5 unknown objects with three approach-vector strategies.

Each trial is one run of ``BoxEmpty-Tombatossals-v0``: 5 of the 10 household objects at random
poses in the box, emptied into the tray by the pick and place loop of
:func:`mp_gym.strategies.empty_box` with one strategy (random blind, blind exploration, vision).
Run ``k`` draws its objects and their poses from the experiment seed and ``k`` only, so the three
strategies meet the same 10 boxes. The record per run: the attempts (grasp and lift) made while
``n`` objects remained, for ``n`` = 5 .. 1 (Fig. 17), and whether the box ended empty.

A run is bounded by ``MAX_ATTEMPTS`` attempts (and ``MAX_PRIMITIVES`` primitives); a run that
reaches the bound is not emptied, and its unfinished level is left out of the means (its count is
a lower bound; ``trials`` holds it as ``censored``). The random blind strategy's end is the
paper's "person": the ground truth that the box is empty.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

NAME = "box-empty"
DEFAULT_TRIALS = 10  # runs per strategy (the paper: 10 x 3 = 30)
STRATEGIES = ("random_blind", "blind_exploration", "vision")
OBJECTS = 5
#: The paper's runs had no bound (a person watched until the box was empty; the random blind
#: method's attempts on the last object had a standard deviation of 39): this bound only ends a
#: run that cannot finish.
MAX_ATTEMPTS = 300
MAX_PRIMITIVES = 12000
#: What the paper reports (Sec. 5.2, Fig. 17): all emptied 10 / 10; the figure's means are not
#: given in the text, only the ranking and the random blind method's standard deviation with one
#: object left.
PAPER = {
    "runs_per_strategy": 10,
    "objects": 5,
    "emptied": {"random_blind": 10, "blind_exploration": 10, "vision": 10},
    "ranking": "vision needs the fewest attempts per object",
    "random_blind_std_one_left": 39.32,
}


def trial_specs(
    trials: int, seed: int, objects: int = OBJECTS, strategies=STRATEGIES
) -> list[dict]:
    specs = []
    for strategy in strategies:
        for run in range(trials):
            specs.append(
                {
                    "strategy": strategy,
                    "run": run,
                    "objects": int(objects),
                    "object_seed": int(seed) * 1000 + run,  # which objects
                    "seed": int(seed) * 1000 + run,  # their poses, sensor noise
                    "strategy_seed": int(seed) * 1000 + 500 + run,
                }
            )
    return specs


def run_trial(spec: dict) -> dict:
    import time

    import gymnasium as gym

    import mp_gym  # noqa: F401  (registers the environments)
    from mp_gym.envs.tasks import HOUSEHOLD
    from mp_gym.strategies import STRATEGIES as CLASSES
    from mp_gym.strategies import empty_box

    rng = np.random.default_rng(spec["object_seed"])
    objects = tuple(rng.choice(HOUSEHOLD, size=spec["objects"], replace=False).tolist())
    env = gym.make("BoxEmpty-Tombatossals-v0", objects=objects, max_episode_steps=10**7)
    env.reset(seed=spec["seed"])
    strategy = CLASSES[spec["strategy"]](np.random.default_rng(spec["strategy_seed"]))
    start = time.perf_counter()
    result = empty_box(env, strategy, max_attempts=MAX_ATTEMPTS, max_primitives=MAX_PRIMITIVES)
    env.close()
    return {
        **spec,
        "object_kinds": list(objects),
        **result,
        "wall_s": round(time.perf_counter() - start, 1),
    }


def summarize(results: list[dict], seed: int) -> dict:
    strategies = {}
    for name in STRATEGIES:
        runs = [r for r in results if r["strategy"] == name]
        if not runs:
            continue
        levels: dict[str, list[int]] = {}
        for r in runs:
            for k, v in r["attempts_by_remaining"].items():
                levels.setdefault(k, []).append(v)
        removed = sum(r["objects"] - r["left_in_box"] for r in runs)
        counted = sum(sum(r["attempts_by_remaining"].values()) for r in runs)
        n_objects = max(r["objects"] for r in runs)
        strategies[name] = {
            "runs": len(runs),
            "emptied": sum(bool(r["emptied"]) for r in runs),
            # of the objects out of the box, how many were placed in the tray (the rest were
            # dropped on the way)
            "removed": removed,
            "in_tray": sum(r["delivered"] for r in runs),
            "mean_attempts_per_object": round(counted / removed, 3) if removed else float("nan"),
            "attempts_by_remaining": {
                str(k): [
                    round(float(np.mean(levels[str(k)])), 3),
                    round(float(np.std(levels[str(k)])), 3),
                ]
                for k in range(n_objects, 0, -1)
                if str(k) in levels
            },
        }
    return {
        "strategies": strategies,
        "seed": seed,
        "paper": PAPER,
        "headline": _headline(strategies),
        "attempt_bound": MAX_ATTEMPTS,
        "trials": [
            {
                k: r[k]
                for k in (
                    "strategy",
                    "run",
                    "object_kinds",
                    "attempts",
                    "emptied",
                    "left_in_box",
                    "delivered",
                    "stopped",
                    "primitives",
                    "slides",
                    "wall_s",
                    "attempts_by_remaining",
                )
            }
            | {"censored": r["attempts"] - sum(r["attempts_by_remaining"].values())}
            | {"slides": r.get("slides", 0)}
            for r in results
        ],
    }


def _headline(strategies: dict) -> str:
    parts = [
        f"{name.replace('_', ' ')} {s['emptied']}/{s['runs']} emptied, "
        f"{s['mean_attempts_per_object']:.2f} attempts/object"
        for name, s in strategies.items()
    ]
    text = "; ".join(parts)
    if {"vision", "random_blind", "blind_exploration"} <= set(strategies):
        v = strategies["vision"]["mean_attempts_per_object"]
        fewest = all(
            v < strategies[o]["mean_attempts_per_object"]
            for o in ("random_blind", "blind_exploration")
        )
        text += " (vision fewest, as the paper)" if fewest else " (vision NOT fewest)"
    return text


def _slides(summary: dict) -> dict[str, int]:
    """Per strategy, the slides of all its runs."""
    out: dict[str, int] = {name: 0 for name in summary["strategies"]}
    for t in summary.get("trials", []):
        out[t["strategy"]] = out.get(t["strategy"], 0) + t.get("slides", 0)
    return out


def write_report(summary: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    strategies = summary["strategies"]
    paper = summary["paper"]
    lines = [
        "# Box emptying (Sec. 5.2, Fig. 17)",
        "",
        f"Seed {summary['seed']}; attempt bound {summary.get('attempt_bound')} per run; "
        f"{summary.get('wall_time_s', '?')} s wall on {summary.get('workers', '?')} workers.",
        "",
        "| strategy | emptied | paper | attempts / object | "
        + " | ".join(f"{k} left (mean ± std)" for k in ("5", "4", "3", "2", "1"))
        + " | removed: in the tray |",
        "|---|---|---|---|" + "---|" * 6,
    ]
    for name, s in strategies.items():
        cells = []
        for k in ("5", "4", "3", "2", "1"):
            v = s["attempts_by_remaining"].get(k)
            cells.append(f"{v[0]:.2f} ± {v[1]:.2f}" if v else "-")
        lines.append(
            f"| {name} | {s['emptied']}/{s['runs']} | {paper['emptied'][name]}/"
            f"{paper['runs_per_strategy']} | {s['mean_attempts_per_object']:.2f} | "
            + " | ".join(cells)
            + f" | {s.get('removed', '?')}: {s.get('in_tray', '?')} |"
        )
    lines += [
        "",
        f"Paper: all three emptied the box 10/10; vision needed the fewest attempts; the random "
        f"blind method's std with one object left was {paper['random_blind_std_one_left']} (the "
        "figure's means are not in the text).",
        "",
        f"**{summary['headline']}**",
        "",
        "Slides (an object slid off a wall with the hook, each counted as an attempt): "
        + ", ".join(f"{name.replace('_', ' ')} {n}" for name, n in _slides(summary).items())
        + ".",
        "",
    ]
    md = out_dir / "box_empty.md"
    md.write_text("\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    offsets = {"random_blind": -0.2, "blind_exploration": 0.0, "vision": 0.2}
    for name, s in strategies.items():
        ks = sorted((int(k) for k in s["attempts_by_remaining"]), reverse=True)
        mean = [s["attempts_by_remaining"][str(k)][0] for k in ks]
        std = [s["attempts_by_remaining"][str(k)][1] for k in ks]
        ax.bar(
            np.array(ks) + offsets.get(name, 0.0),
            mean,
            width=0.2,
            # attempts are not negative: the lower bar stops at zero
            yerr=[np.minimum(std, mean), std],
            capsize=3,
            label=name.replace("_", " "),
        )
    ax.set_xlabel("objects remaining in the box")
    ax.set_ylabel("attempts per object (mean, std)")
    ax.set_title("Box emptying: attempts vs objects remaining (cf. Fig. 17)")
    ax.set_ylim(bottom=0)
    ax.invert_xaxis()
    ax.legend()
    fig.tight_layout()
    png = out_dir / "box_empty.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return [md, png]
