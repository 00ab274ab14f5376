"""Sec. 5.1 (Table 4, Fig. 12): the robust grasp against the naive grasp, with and without error.

Each trial is one episode of ``GraspRobustness-Tombatossals-v0`` with a fresh seed: the object
stands at a random pose (any yaw), the approach is estimated from the depth point cloud (leftmost
cluster, a top grasp 0.10 m above its highest point: the paper's 20 cm for the palm; the roll
across the cluster's narrow side by PCA, where the paper used a fixed roll on graspably placed
objects) and, in the ``+error`` conditions, perturbed uniformly by up to 5 cm per axis and 15
degrees about each axis, as in the paper. Both controllers get the same estimate. The robust
grasp's state times out after 25 s (it re-centres and retries), the naive grasp's after 10 s.
The scripted sequence is the paper's:
move to the estimated approach (position, direction and roll of the estimate), grasp with the
condition's controller, transport 18 cm up. Success is the env's own: after the transport the
object is held stable (tactile and finger joints) with the hand at least ``lift_height`` above
the table. Both controllers see the same seeds, so the same object poses and the same errors.

Every success rate carries its 95 % Wilson score interval (``ci95``); several experiment seeds
(``--seeds 0,1,2``) pool their trials, and ``per_seed`` keeps each seed's rate.

``--embodiment NAME`` runs it on another robot's ``GraspRobustness-<Robot>-v0``: all four
conditions where its factory offers the naive grasp too (the ``grasp_controller`` option), else
the grasp its factory maps ``grasp`` to, with and without the error (``robust``,
``robust+error``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mp_gym.experiments import provenance_line, seed_list
from mp_gym.experiments.stats import fmt, rounded, wilson

NAME = "grasp-robustness"
DEFAULT_TRIALS = 10  # trials per object per condition: 10 x 10 x 4 = 400 (the paper's Table 4)
CONDITIONS = ("naive", "robust", "naive+error", "robust+error")
#: The paper's robot (Sec. 5.1: Tombatossals, the robust grasp of Sec. 4.1 against a naive one).
DEFAULT_EMBODIMENT = "tombatossals"
ERROR = {"position_m": 0.05, "rotation_deg": 15}
LIFT = 0.18  # m of transport straight up after the grasp
#: Table 4 of the paper (100 attempts per condition).
PAPER = {
    "naive": {"success": 88, "trials": 100},
    "robust": {"success": 99, "trials": 100},
    "naive+error": {"success": 19, "trials": 100},
    "robust+error": {"success": 59, "trials": 100},
}


def _objects() -> tuple[str, ...]:
    from mp_gym.envs.tasks import HOUSEHOLD

    return HOUSEHOLD


def conditions_for(embodiment: str) -> tuple[str, ...]:
    """All four conditions where the embodiment's factory has the naive grasp too (its
    ``grasp_controller`` option), else its own grasp with and without the error."""
    from mp_gym import embodiments

    if "grasp_controller" in embodiments.module(embodiment).Factory.OPTIONS:
        return CONDITIONS
    return ("robust", "robust+error")


def trial_specs(
    trials: int, seed: int, objects=None, embodiment: str = DEFAULT_EMBODIMENT
) -> list[dict]:
    """One spec per (condition, object, trial); the episode seed depends on the object and the
    trial only, so every condition pair meets the same object poses (and, with error, the same
    perturbations)."""
    objects = tuple(objects) if objects is not None else _objects()
    specs = []
    for condition in conditions_for(embodiment):
        for k, obj in enumerate(objects):
            for t in range(trials):
                specs.append(
                    {
                        "condition": condition,
                        "embodiment": embodiment,
                        "object": obj,
                        "trial": t,
                        "seed": int(seed) * 100_000 + k * 1000 + t,
                        "experiment_seed": int(seed),
                    }
                )
    return specs


def expected_cost(spec: dict) -> float:
    """The robust grasp's state may take 25 s of simulated time (it retries), the naive's 10 s:
    the runner starts the robust trials first."""
    return 2.5 if spec["condition"].startswith("robust") else 1.0


def run_trial(spec: dict) -> dict:
    import gymnasium as gym

    import mp_gym  # noqa: F401  (registers the environments)
    from mp_gym.envs.registration import env_id
    from mp_gym.envs.spaces import MAX_YAW_DEG, tilt_to_normalised, to_normalised

    condition = spec["condition"]
    embodiment = spec.get("embodiment", DEFAULT_EMBODIMENT)
    error = (ERROR["position_m"], ERROR["rotation_deg"]) if condition.endswith("+error") else None
    # the controller is chosen where the factory offers the naive grasp too; else its own grasp
    choose = len(conditions_for(embodiment)) == len(CONDITIONS)
    env = gym.make(
        env_id("GraspRobustness", embodiment),
        object=spec["object"],
        approach_error=error,
        **({"grasp_controller": condition.split("+")[0]} if choose else {}),
    )
    try:
        _, info = env.reset(seed=spec["seed"])
        approach = info["approach"]
        target = np.asarray(approach["position"], dtype=float)
        tilt = tilt_to_normalised(approach["direction"])
        yaw = np.array([approach["yaw"] / MAX_YAW_DEG])
        events = []
        move = {"primitive": 0, "position": to_normalised(target), "movement": 0, "preshape": 2}
        move.update(tilt=tilt, yaw=yaw)
        *_, info = env.step(move)
        events.append(info["event"])
        *_, info = env.step({"primitive": 5, "preshape": 2})
        events.append(info["event"])
        trace = info.get("trace") or {}
        robot = env.unwrapped.robot
        here = robot.arm.tcp_pose()[0]
        lift = {"primitive": 1, "position": to_normalised(here + [0.0, 0.0, LIFT])}
        lift.update(movement=1, tilt=tilt, yaw=yaw)
        *_, info = env.step(lift)
        events.append(info["event"])
        return {
            **spec,
            "success": bool(info["is_success"]),
            "events": events,
            "grasp_controller": trace.get("controller", ""),
        }
    finally:
        env.close()


def _count(rows: list[dict]) -> dict:
    success, n = sum(bool(r["success"]) for r in rows), len(rows)
    return {
        "success": success,
        "trials": n,
        "rate": round(success / n, 3) if n else None,
        "ci95": rounded(wilson(success, n)) if n else None,
    }


def summarize(results: list[dict], seeds: int | list[int]) -> dict:
    """The JSON document of ``results`` (the trials of every seed in ``seeds``, pooled)."""
    seeds = seed_list(seeds)
    objects = list(dict.fromkeys(r["object"] for r in results))
    embodiment = results[0].get("embodiment", DEFAULT_EMBODIMENT) if results else DEFAULT_EMBODIMENT
    conditions = {}
    for condition in [c for c in CONDITIONS if any(r["condition"] == c for r in results)]:
        rows = [r for r in results if r["condition"] == condition]
        conditions[condition] = {
            **_count(rows),
            "per_object": {o: _count([r for r in rows if r["object"] == o]) for o in objects},
            "per_seed": {
                str(seed): {k: v for k, v in _count(mine).items() if k != "ci95"}
                for seed in seeds
                if (mine := [r for r in rows if r.get("experiment_seed", seeds[0]) == seed])
            },
        }

    def rate(c: str) -> str:
        entry = conditions[c]
        if not entry["trials"]:
            return "- %"
        return f"{100.0 * entry['rate']:.0f} % {fmt(entry['ci95'], 0, scale=100.0)}"

    from mp_gym.embodiments import env_name

    where = f", seeds {','.join(map(str, seeds))}" if len(seeds) > 1 else ""
    rates = ", ".join(f"{c.replace('+', ' + ')} {rate(c)}" for c in conditions)
    paper = " / ".join(str(PAPER[c]["success"]) for c in conditions)
    headline = (
        f"{env_name(embodiment)}, {len(objects)} objects{where}: {rates} "
        f"(95 % intervals; paper: {paper} %)"
    )
    return {
        "embodiment": embodiment,
        "conditions": conditions,
        "error": dict(ERROR),
        "seeds": seeds,
        **({"seed": seeds[0]} if len(seeds) == 1 else {}),
        "paper": PAPER,
        "headline": headline,
    }


def write_report(summary: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    conditions = summary["conditions"]
    objects = list(next(iter(conditions.values()))["per_object"])
    seeds = summary.get("seeds", [summary.get("seed")])
    lines = [
        "# Grasp robustness (Sec. 5.1, Table 4 and Fig. 12)",
        "",
        summary["headline"],
        "",
        f"Error: uniform, {summary['error']['position_m'] * 100:.0f} cm per axis and "
        f"{summary['error']['rotation_deg']} degrees about each axis; seeds "
        f"{', '.join(map(str, seeds))}. {provenance_line(summary)}",
        "",
        "| condition | stable grasps | failures | success [95 % Wilson interval] | paper |",
        "|---|---|---|---|---|",
    ]
    for c in conditions:
        s, n = conditions[c]["success"], conditions[c]["trials"]
        p = summary["paper"][c]
        pct = 100.0 * s / n if n else 0.0
        ci = fmt(conditions[c].get("ci95"), 0, scale=100.0)
        lines.append(f"| {c} | {s} | {n - s} | {pct:.0f} % {ci} | {p['success']} % |")
    if len(seeds) > 1:
        lines += ["", "Per seed (stable grasps / trials):", ""]
        lines.append("| seed | " + " | ".join(conditions) + " |")
        lines.append("|---|" + "---|" * len(conditions))
        for seed in map(str, seeds):
            cells = []
            for c in conditions:
                t = conditions[c].get("per_seed", {}).get(seed)
                cells.append(f"{t['success']}/{t['trials']}" if t else "-")
            lines.append(f"| {seed} | " + " | ".join(cells) + " |")
    lines += ["", "Per object (stable grasps / trials):", ""]
    lines.append("| object | " + " | ".join(conditions) + " |")
    lines.append("|---|" + "---|" * len(conditions))
    for obj in objects:
        cells = [
            f"{conditions[c]['per_object'][obj]['success']}/"
            f"{conditions[c]['per_object'][obj]['trials']}"
            for c in conditions
        ]
        lines.append(f"| {obj} | " + " | ".join(cells) + " |")
    md = out_dir / "grasp_robustness.md"
    md.write_text("\n".join(lines) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    x = np.arange(len(objects))
    for ax, (naive, robust, title) in zip(
        axes,
        (
            ("naive", "robust", "(a) Grasping performance without error"),
            ("naive+error", "robust+error", "(b) Grasping performance with error"),
        ),
        strict=True,
    ):
        for offset, cond, colour in ((-0.2, naive, "tab:blue"), (0.2, robust, "tab:red")):
            if cond not in conditions:  # a robot with only its own grasp: its bars alone
                continue
            po = conditions[cond]["per_object"]
            values = [po[o]["success"] for o in objects]
            ax.bar(x + offset, values, 0.4, color=colour, label=cond)
        ax.set_xticks(x, objects, rotation=45, ha="right")
        ax.set_title(title, fontsize=10)
        ax.set_ylim(0, max(1, max(po[o]["trials"] for o in objects)))
        ax.legend(fontsize=8, loc="lower left")
    axes[0].set_ylabel("stable grasps")
    fig.suptitle("Fig. 12 (mp-gym): trials per object; blue naive, red robust", fontsize=10)
    fig.tight_layout()
    png = out_dir / "grasp_robustness.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return [md, png]
