"""Where the robust grasp's simulated time goes, and what faster tunings would cost.

Runs grasp-robustness trials (the two robust conditions of ``mp-gym experiment
grasp-robustness``) or the first attempts of box-emptying runs, counts the control ticks of every
phase of every robust grasp (:class:`~mp_gym.controllers.robust_grasp.RobustGrasp`), and prints
the simulated seconds per grasp and per phase, the grasps that ended within ``retry_time`` of
their time budget (no retry could start any more) and, for grasp robustness, the success rates::

    python baselines/grasp_timing.py --experiment grasp-robustness --seed 0
    python baselines/grasp_timing.py --experiment box-empty --runs 2 --attempts 40

``--set`` is a what-if: ``grasp.NAME=VALUE`` sets an attribute of every robust grasp the
Tombatossals factory builds (a tuning such as ``REPOSITION_SPEED`` or a keyword argument's
attribute such as ``release_time`` or ``time_budget``), ``hand.NAME=VALUE`` one of the hand
(``closing_speed``, ``open_speed``; set as each robust grasp is built, so it holds for the
primitives after it in that env too: a release opens at ``open_speed``), in this process only;
the library's defaults are not touched::

    python baselines/grasp_timing.py --set grasp.REPOSITION_SPEED=0.2 --set hand.closing_speed=1.5
"""

from __future__ import annotations

import argparse
import inspect
import json
import statistics
import sys
from collections import Counter
from pathlib import Path

from mp_gym.controllers.robust_grasp import RobustGrasp
from mp_gym.embodiments import tombatossals
from mp_gym.experiments import box_empty
from mp_gym.experiments import grasp_robustness as gr
from mp_gym.experiments.stats import wilson


def parse_sets(items: list[str]) -> dict[str, dict[str, float]]:
    """``["grasp.NAME=V", "hand.NAME=V"]`` -> {"grasp": {NAME: V}, "hand": {NAME: V}}; a name
    the robust grasp or the hand lacks is an error that names what there is."""
    out: dict[str, dict[str, float]] = {"grasp": {}, "hand": {}}
    hand_names = ("closing_speed", "open_speed")
    for item in items:
        target, _, rest = item.partition(".")
        name, eq, value = rest.partition("=")
        if target not in out or not eq:
            raise ValueError(f"--set {item!r}: expected grasp.NAME=VALUE or hand.NAME=VALUE")
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"--set {item!r}: {value!r} is not a number") from None
        if target == "hand" and name not in hand_names:
            raise ValueError(f"--set {item!r}: the hand's speeds are {', '.join(hand_names)}")
        if target == "grasp" and not _grasp_attribute(name):
            raise ValueError(f"--set {item!r}: the robust grasp has no tuning {name!r}")
        out[target][name] = number
    return out


def _grasp_attribute(name: str) -> bool:
    """A number the robust grasp reads while it runs: a class tuning or an ``__init__`` keyword
    kept as an attribute of the same name."""
    if isinstance(getattr(RobustGrasp, name, None), int | float):
        return True
    parameters = inspect.signature(RobustGrasp.__init__).parameters
    return name in parameters and name not in ("self", "robot", "kwargs")


class Recorder:
    """Wraps the Tombatossals factory's grasp builder: applies the what-ifs and counts the ticks
    of each phase of each robust grasp built."""

    def __init__(self, sets: dict[str, dict[str, float]]) -> None:
        self.sets = sets
        self.grasps: list[dict] = []
        self._original = tombatossals.Factory._grasp

    def __enter__(self) -> Recorder:
        recorder, original = self, self._original

        def build(factory, state):
            controller = original(factory, state)
            if isinstance(controller, RobustGrasp):
                recorder._watch(controller)
            return controller

        tombatossals.Factory._grasp = build
        return self

    def __exit__(self, *exc) -> None:
        tombatossals.Factory._grasp = self._original

    def _watch(self, controller: RobustGrasp) -> None:
        for name, value in self.sets["grasp"].items():
            setattr(controller, name, value)
        for name, value in self.sets["hand"].items():
            setattr(controller.robot.hand, name, value)
        period = controller.robot.control_period
        record = {"phases": Counter(), "period": period, "controller": controller}
        self.grasps.append(record)
        tick = controller.tick

        def counted() -> None:
            if controller.completed or controller.fault:
                return tick()
            record["phases"][controller.phase] += 1
            tick()
            if controller.completed:  # what the detector reads as it ends
                record["held"] = controller.detector.stable()

        controller.tick = counted

    def close(self) -> list[dict]:
        """Per grasp: seconds per phase, total, retries, whether it ended at its budget."""
        rows = []
        for g in self.grasps:
            c, period = g.pop("controller"), g["period"]
            seconds = {p: n * period for p, n in g["phases"].items()}
            total = sum(seconds.values())
            rows.append(
                {
                    "seconds": round(total, 3),
                    "phases": {p: round(s, 3) for p, s in seconds.items()},
                    "retries": c.retries,
                    "recentres": c.recentres,
                    "at_budget": total > c.time_budget - c.retry_time,
                    "held": bool(g.get("held", False)),
                }
            )
        self.grasps.clear()
        return rows


def grasp_robustness(seed: int, trials: int, sets) -> dict:
    out: dict = {}
    for condition in ("robust", "robust+error"):
        specs = [s for s in gr.trial_specs(trials, seed) if s["condition"] == condition]
        successes, grasps, success_seconds = 0, [], []
        for spec in specs:
            with Recorder(sets) as recorder:
                result = gr.run_trial(spec)
            rows = recorder.close()
            grasps += rows
            successes += bool(result["success"])
            if result["success"] and rows:
                success_seconds.append(rows[0]["seconds"])
        lo, hi = wilson(successes, len(specs))
        out[condition] = {
            "success": successes,
            "trials": len(specs),
            "interval": [round(lo, 3), round(hi, 3)],
            "success_seconds_max": round(max(success_seconds, default=0.0), 1),
            "successes_after_12_s": sum(s > 12.0 for s in success_seconds),
            **_grasp_summary(grasps),
            "rows": grasps,
        }
    return out


def box(seed: int, runs: int, attempts: int, strategies, sets) -> dict:
    from mp_gym.strategies import empty_box

    out: dict = {}
    for strategy in strategies:
        specs = box_empty.trial_specs(runs, seed, strategies=(strategy,))
        grasps, removed, delivered, made, emptied, simulated = [], 0, 0, 0, 0, 0.0
        for spec in specs:
            with Recorder(sets) as recorder:
                env, chosen, _ = box_empty.trial_setup(spec)
                result = empty_box(
                    env, chosen, max_attempts=attempts, max_primitives=box_empty.MAX_PRIMITIVES
                )
                simulated += env.unwrapped.plant.time
                env.close()
            grasps += recorder.close()
            removed += spec["objects"] - result["left_in_box"]
            delivered += result["delivered"]
            made += result["attempts"]
            emptied += bool(result["emptied"])
        out[strategy] = {
            "runs": len(specs),
            "emptied": emptied,
            "attempts": made,
            "removed": removed,
            "delivered": delivered,
            "sim_s": round(simulated, 1),
        }
        out[strategy].update(_grasp_summary(grasps))
        out[strategy]["rows"] = grasps
    return out


#: Budgets (s) of the counterfactual in :func:`_per_held`.
BUDGETS = (8, 12, 16, 20, 24)


def _per_held(grasps: list[dict], budget: float) -> float | None:
    """Grasp seconds per held grasp had every grasp stopped after ``budget`` s: each costs at most
    that, and only those held by then count. A first-order estimate (what the attempt after a cut
    grasp does is not simulated): where it does not fall below the full budget's, a shorter one
    buys nothing per object."""
    held = sum(g["held"] and g["seconds"] <= budget for g in grasps)
    if not held:
        return None
    return round(sum(min(g["seconds"], budget) for g in grasps) / held, 1)


def _grasp_summary(grasps: list[dict]) -> dict:
    if not grasps:
        return {"grasps": 0}
    phases: Counter = Counter()
    for g in grasps:
        phases.update(g["phases"])
    total = sum(g["seconds"] for g in grasps)
    return {
        "grasps": len(grasps),
        "sim_s_per_grasp": round(total / len(grasps), 2),
        "sim_s_median": round(statistics.median(g["seconds"] for g in grasps), 2),
        "at_budget": sum(g["at_budget"] for g in grasps),
        "held": sum(g["held"] for g in grasps),
        "per_held_if_stopped_at": {
            b: v for b in BUDGETS if (v := _per_held(grasps, b)) is not None
        },
        "phase_share": {p: round(s / total, 3) for p, s in phases.most_common()},
    }


def _line(name: str, f: dict) -> str:
    if "trials" in f:
        head = f"{name}: {f['success']}/{f['trials']} held {f['interval']}, "
        head += f"slowest success {f['success_seconds_max']} s, "
        head += f"{f['successes_after_12_s']} after 12 s; "
    else:
        head = f"{name}: {f['runs']} run(s), {f['emptied']} emptied, {f['attempts']} attempts, "
        head += f"{f['removed']} removed, {f['delivered']} delivered, {f['sim_s']} sim s; "
    if not f.get("grasps"):
        return head + "no robust grasp"
    shares = ", ".join(f"{p} {100 * v:.0f} %" for p, v in f["phase_share"].items() if v >= 0.01)
    curve = ", ".join(f"{b} s: {v}" for b, v in f["per_held_if_stopped_at"].items())
    curve = curve or "any budget: none held"
    return (
        head
        + f"{f['grasps']} grasps, {f['sim_s_per_grasp']} sim s each (median {f['sim_s_median']}), "
        + f"{f['held']} held, {f['at_budget']} at the budget; {shares}\n"
        + f"  grasp seconds per held grasp had every grasp stopped at {curve}"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--experiment", choices=("grasp-robustness", "box-empty"), default="grasp-robustness"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--trials", type=int, default=10, help="grasp robustness: per object")
    ap.add_argument("--runs", type=int, default=1, help="box emptying: runs per strategy")
    ap.add_argument(
        "--attempts",
        type=int,
        default=40,
        help=f"box emptying: attempts per run (the experiment's bound: {box_empty.MAX_ATTEMPTS})",
    )
    ap.add_argument("--strategies", nargs="+", default=list(box_empty.STRATEGIES))
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="WHAT.NAME=V")
    ap.add_argument("--json", type=Path, help="also write the figures there")
    args = ap.parse_args(argv)
    try:
        sets = parse_sets(args.sets)
        if args.trials < 1 or args.runs < 1 or args.attempts < 1:
            raise ValueError("--trials, --runs and --attempts must be at least 1")
        unknown = set(args.strategies) - set(box_empty.STRATEGIES)
        if unknown:
            raise ValueError(f"unknown strategies {sorted(unknown)}; known: {box_empty.STRATEGIES}")
    except ValueError as exc:
        ap.error(str(exc))
    if args.experiment == "grasp-robustness":
        figures = grasp_robustness(args.seed, args.trials, sets)
    else:
        figures = box(args.seed, args.runs, args.attempts, args.strategies, sets)
    doc = {"experiment": args.experiment, "seed": args.seed, "set": sets, "results": figures}
    for name, f in figures.items():
        print(_line(name, f))
    if args.json:
        args.json.write_text(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
