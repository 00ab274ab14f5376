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

Several experiment seeds (``--seeds 0,1,2``) run 10 fresh boxes each and are pooled: the mean
attempts per object carries a percentile bootstrap interval over runs, the fraction of removed
objects delivered to the tray a Wilson interval, and ``per_seed`` keeps each seed's numbers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mp_gym.experiments import provenance_line, seed_list
from mp_gym.experiments.stats import bootstrap_mean, bootstrap_ratio, fmt, lowest, rounded, wilson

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
                    "experiment_seed": int(seed),
                }
            )
    return specs


#: Worker seconds of a run per object (measured: the mean run of 5 objects of
#: `mp-gym experiment all --workers 2` at d78414f, AMD EPYC, took random blind 23.4 s, blind
#: exploration 24.4 s, vision 7.1 s): the runner starts the long runs first so that no worker
#: is left with a blind run at the end while the other idles.
_COST = {"random_blind": 4.7, "blind_exploration": 4.9, "vision": 1.4}


def expected_cost(spec: dict) -> float:
    return _COST.get(spec["strategy"], 1.0) * spec["objects"]


def make_env(strategy: str, objects, **env_kwargs):
    """``BoxEmpty-Tombatossals-v0`` holding ``objects`` for a run of ``strategy``: its grasps
    retry as the strategy declares (:attr:`mp_gym.strategies.Strategy.grasp_retries`), unless
    ``env_kwargs`` (the env's other arguments) say otherwise."""
    import gymnasium as gym

    import mp_gym  # noqa: F401  (registers the environments)
    from mp_gym.strategies import STRATEGIES as CLASSES

    env_kwargs.setdefault("grasp_retries", CLASSES[strategy].grasp_retries)
    return gym.make(
        "BoxEmpty-Tombatossals-v0", objects=tuple(objects), max_episode_steps=10**7, **env_kwargs
    )


def trial_setup(spec: dict, **env_kwargs):
    """The env (reset) and the strategy of one trial, and the objects' kinds in the box;
    ``env_kwargs`` go to the env (a profile's ``sleep=False``)."""
    from mp_gym.envs.tasks import HOUSEHOLD
    from mp_gym.strategies import STRATEGIES as CLASSES

    rng = np.random.default_rng(spec["object_seed"])
    objects = tuple(rng.choice(HOUSEHOLD, size=spec["objects"], replace=False).tolist())
    env = make_env(spec["strategy"], objects, **env_kwargs)
    env.reset(seed=spec["seed"])
    strategy = CLASSES[spec["strategy"]](np.random.default_rng(spec["strategy_seed"]))
    return env, strategy, objects


def run_trial(spec: dict) -> dict:
    from mp_gym.strategies import empty_box

    env, strategy, objects = trial_setup(spec)
    result = empty_box(env, strategy, max_attempts=MAX_ATTEMPTS, max_primitives=MAX_PRIMITIVES)
    env.close()
    return {**spec, "object_kinds": list(objects), **result}


def _counted(r: dict) -> int:
    """The attempts of a run counted in the means (its unfinished level's are censored)."""
    return sum(r["attempts_by_remaining"].values())


def _removed(r: dict) -> int:
    return r["objects"] - r["left_in_box"]


def _totals(runs: list[dict]) -> dict:
    removed = sum(_removed(r) for r in runs)
    return {
        "runs": len(runs),
        "emptied": sum(bool(r["emptied"]) for r in runs),
        # of the objects out of the box, how many rest in the tray (the rest were dropped on
        # the way)
        "removed": removed,
        "delivered": sum(r["delivered"] for r in runs),
        "mean_attempts_per_object": (
            round(sum(_counted(r) for r in runs) / removed, 3) if removed else None
        ),
    }


def _strategy(runs: list[dict], seeds: list[int]) -> dict:
    levels: dict[str, list[int]] = {}
    for r in runs:
        for k, v in r["attempts_by_remaining"].items():
            levels.setdefault(str(k), []).append(v)
    n_objects = max(r["objects"] for r in runs)
    order = [str(k) for k in range(n_objects, 0, -1) if str(k) in levels]
    totals = _totals(runs)
    removed, delivered = totals["removed"], totals["delivered"]
    return {
        **totals,
        "mean_attempts_per_object_ci95": rounded(
            bootstrap_ratio([_counted(r) for r in runs], [_removed(r) for r in runs])
        ),
        "delivered_fraction": round(delivered / removed, 3) if removed else None,
        # a dropped object is not delivered: never more than were removed
        "delivered_fraction_ci95": (
            rounded(wilson(min(delivered, removed), removed)) if removed else None
        ),
        "attempts_by_remaining": {
            k: [round(float(np.mean(levels[k])), 3), round(float(np.std(levels[k])), 3)]
            for k in order
        },
        "attempts_by_remaining_ci95": {k: rounded(bootstrap_mean(levels[k])) for k in order},
        "per_seed": {
            str(seed): _totals(mine)
            for seed in seeds
            if (mine := [r for r in runs if r.get("experiment_seed", seeds[0]) == seed])
        },
    }


def summarize(results: list[dict], seeds: int | list[int]) -> dict:
    """The JSON document of ``results`` (the runs of every seed in ``seeds``, pooled)."""
    seeds = seed_list(seeds)
    strategies = {}
    for name in STRATEGIES:
        runs = [r for r in results if r["strategy"] == name]
        if runs:
            strategies[name] = _strategy(runs, seeds)
    keys = (
        "strategy",
        "run",
        "experiment_seed",
        "seed",
        "object_kinds",
        "attempts",
        "emptied",
        "left_in_box",
        "delivered",
        "stopped",
        "primitives",
        "settle_s",
        "attempts_by_remaining",
    )
    return {
        "strategies": strategies,
        "seeds": seeds,
        **({"seed": seeds[0]} if len(seeds) == 1 else {}),
        "paper": PAPER,
        "headline": _headline(strategies, seeds),
        "attempt_bound": MAX_ATTEMPTS,
        "trials": [
            {k: r.get(k, seeds[0] if k == "experiment_seed" else None) for k in keys}
            | {"censored": r["attempts"] - _counted(r)}
            | {"slides": r.get("slides", 0), "lost": r.get("lost", []), "ends": r.get("ends", {})}
            for r in results
        ],
    }


def _label(name: str) -> str:
    return name.replace("_", " ")


def _headline(strategies: dict, seeds: list[int] | None = None) -> str:
    parts = [
        f"{_label(name)} {s['emptied']}/{s['runs']} emptied, "
        f"{_number(s['mean_attempts_per_object'])} "
        f"{fmt(s.get('mean_attempts_per_object_ci95'), 2)} attempts/object"
        for name, s in strategies.items()
    ]
    text = "; ".join(parts)
    if seeds and len(seeds) > 1:
        text = f"seeds {','.join(map(str, seeds))}: " + text
    if {"vision", "random_blind", "blind_exploration"} <= set(strategies):
        verdict, others = lowest(
            {n: s["mean_attempts_per_object"] for n, s in strategies.items()},
            {n: s.get("mean_attempts_per_object_ci95") for n, s in strategies.items()},
            "vision",
        )
        names = " and ".join(_label(o) for o in others)
        if verdict == "disjoint":
            text += " (vision fewest (intervals disjoint), as the paper)"
        elif verdict == "overlap":
            text += f" (vision's mean lowest, intervals overlap with {names})"
        else:
            text += f" (vision NOT fewest: {names} as few or fewer)"
    return text


def _number(value, digits: int = 2) -> str:
    return "?" if value is None or value != value else f"{value:.{digits}f}"


def _slides(summary: dict) -> dict[str, int]:
    """Per strategy, the slides of all its runs."""
    out: dict[str, int] = {name: 0 for name in summary["strategies"]}
    for t in summary.get("trials", []):
        out[t["strategy"]] = out.get(t["strategy"], 0) + t.get("slides", 0)
    return out


def _per_level(s: dict, k: str) -> str:
    v = s["attempts_by_remaining"].get(k)
    if not v:
        return "-"
    ci = s.get("attempts_by_remaining_ci95", {}).get(k)
    return f"{v[0]:.2f} {fmt(ci, 2)}" if ci else f"{v[0]:.2f} ± {v[1]:.2f}"


def write_report(summary: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    strategies = summary["strategies"]
    paper = summary["paper"]
    seeds = summary.get("seeds", [summary.get("seed")])
    levels = ("5", "4", "3", "2", "1")
    lines = [
        "# Box emptying (Sec. 5.2, Fig. 17)",
        "",
        f"Seeds {', '.join(map(str, seeds))}; attempt bound {summary.get('attempt_bound')} per "
        f"run. {provenance_line(summary)}",
        "",
        "Intervals are 95 %: attempts per object and the per-level means by a percentile "
        "bootstrap over runs, the delivered fraction by Wilson's score interval.",
        "",
        "| strategy | runs | emptied | removed | delivered (fraction [ci]) "
        "| attempts/object [ci] | " + " | ".join(f"{k} left (mean [ci])" for k in levels) + " |",
        "|---|---|---|---|---|---|" + "---|" * len(levels),
    ]
    for name, s in strategies.items():
        lines.append(
            f"| {name} | {s['runs']} | {s['emptied']}/{s['runs']} | {s['removed']} | "
            f"{s['delivered']} ({_number(s.get('delivered_fraction'))} "
            f"{fmt(s.get('delivered_fraction_ci95'), 2)}) | "
            f"{_number(s['mean_attempts_per_object'])} "
            f"{fmt(s.get('mean_attempts_per_object_ci95'), 2)} | "
            + " | ".join(_per_level(s, k) for k in levels)
            + " |"
        )
    if len(seeds) > 1:
        lines += [
            "",
            "Per seed:",
            "",
            "| strategy | seed | runs | emptied | removed | delivered | attempts/object |",
            "|---|---|---|---|---|---|---|",
        ]
        for name, s in strategies.items():
            for seed, t in s.get("per_seed", {}).items():
                lines.append(
                    f"| {name} | {seed} | {t['runs']} | {t['emptied']}/{t['runs']} | "
                    f"{t['removed']} | {t['delivered']} | "
                    f"{_number(t['mean_attempts_per_object'])} |"
                )
    lines += [
        "",
        f"Paper: all three emptied the box {paper['emptied']['vision']}/"
        f"{paper['runs_per_strategy']}; vision needed the fewest attempts; the random blind "
        f"method's std with one object left was {paper['random_blind_std_one_left']} (the "
        "figure's means are not in the text).",
        "",
        f"**{summary['headline']}**",
        "",
        "Slides (an object slid off a wall with the hook, each counted as an attempt): "
        + ", ".join(f"{_label(name)} {n}" for name, n in _slides(summary).items())
        + ".",
        "",
    ]
    md = out_dir / "box_empty.md"
    md.write_text("\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    # the x axis is inverted (5 objects left first): the first strategy gets the largest offset,
    # so that the bars of a level stand left to right in the legend's order
    width = 0.8 / max(1, len(strategies))
    centre = (len(strategies) - 1) / 2
    for i, (name, s) in enumerate(strategies.items()):
        ks = sorted((int(k) for k in s["attempts_by_remaining"]), reverse=True)
        mean = np.array([s["attempts_by_remaining"][str(k)][0] for k in ks])
        cis = s.get("attempts_by_remaining_ci95", {})
        lo, hi = [], []
        for k, m in zip(ks, mean, strict=True):
            ci = cis.get(str(k))
            std = s["attempts_by_remaining"][str(k)][1]
            a, b = (ci[0], ci[1]) if ci else (m - std, m + std)
            lo.append(max(0.0, m - max(0.0, a)))  # attempts are not negative
            hi.append(max(0.0, b - m))
        ax.bar(
            np.array(ks) + (centre - i) * width,
            mean,
            width=width,
            yerr=[lo, hi],
            capsize=3,
            label=_label(name),
        )
    ax.set_xlabel("objects remaining in the box")
    ax.set_ylabel("attempts per object (mean, 95 % interval)")
    ax.set_title("Box emptying: attempts vs objects remaining (cf. Fig. 17)", fontsize=10)
    ax.set_ylim(0, ax.get_ylim()[1] * 1.15)  # room for the legend above the bars
    ax.invert_xaxis()
    ax.legend(ncols=len(strategies), loc="upper center", fontsize=8)
    fig.tight_layout()
    png = out_dir / "box_empty.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return [md, png]
