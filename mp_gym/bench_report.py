"""``BENCHMARKS.md``: what :mod:`mp_gym.bench` measured, as markdown tables."""

from __future__ import annotations

from typing import Any

from mp_gym.robot.spec import CONTROL_PERIOD

#: The ratio every env is meant to reach (the project's goal).
GOAL = 0.9


def _kernels(machine: dict[str, Any]) -> str:
    """The OpenBLAS kernels a run used (``mp_gym.numerics``), where its machine record says."""
    numerics = machine.get("numerics") or {}
    if not numerics.get("blas_core"):
        return ""
    return f", OpenBLAS {numerics['blas_core']} kernels ({numerics.get('outcome')})"


def _interpreter(machine: dict[str, Any]) -> str:
    """Which build of Python ran, where the machine record says (records before it do not)."""
    return f" ({machine['interpreter']})" if machine.get("interpreter") else ""


def to_markdown(result: dict[str, Any], before: dict[str, Any] | None = None) -> str:
    """The benchmark as BENCHMARKS.md; ``before``: an earlier run to compare the ratios with."""
    m, s = result["machine"], result["settings"]
    old = {e["env_id"]: e for e in (before or {}).get("envs", [])}
    lines = [
        "# mp-gym benchmarks",
        "",
        "Produced by `mp-gym bench` (`baselines/bench.py`); raw figures in "
        "`baselines/results/bench.json`.",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores (shared: 1-min load {m['load_avg_1m']}), "
        f"{m['os']}; Python {m['python']}{_interpreter(m)}, MuJoCo {m['mujoco']}, "
        f"NumPy {m['numpy']}, "
        f"Gymnasium {m['gymnasium']}{_kernels(m)}; commit {str(m.get('commit'))[:10]}"
        f"{' (uncommitted changes)' if m.get('dirty') else ''}; {m['date']}.",
        "",
        "**ratio** = physics steps/s inside `env.step` (scripted pick, place, release, push, "
        "slide; the step call's wall time, less the raw replay's recording) / raw `mj_step` "
        "steps/s of the same model "
        f"replayed from the env's own states (snapshots every {s['snapshot_every_ticks']} "
        "control ticks, the env's controls replayed tick by tick: the same physics, bitwise); "
        f"median over {s['repeats']} repeats, each pair measured "
        f"back to back in one process per env. Goal {GOAL:g}. Control period "
        f"{1e3 * s.get('control_period_s', CONTROL_PERIOD):g} ms (the controllers' tick; "
        "physics 2 ms).",
        "",
        "**Python us/tick** = the step calls' wall time less what MuJoCo's own step timer "
        "counted in them, per control tick: the controllers, conditions, translation and "
        f"observations; **at {GOAL:g}** = what a ratio of {GOAL:g} leaves for it (raw physics "
        f"per tick x {1.0 / GOAL - 1.0:.3f}).",
        "",
    ]
    head = (
        "| env | ratio | "
        + ("before | " if old else "")
        + f"Python us/tick | at {GOAL:g} | "
        + "env steps/s | raw steps/s | primitives/s | sim s / wall s | make s | reset s | "
        + "peak RSS MB |"
    )
    lines += [head, "|" + "---|" * (head.count("|") - 1)]
    for e in result["envs"]:
        prev = (
            f"{old[e['env_id']]['ratio']:.2f} | " if e["env_id"] in old else ("- | " if old else "")
        )
        lines.append(
            f"| {e['env_id']} | {e['ratio']:.2f} | {prev}"
            f"{e.get('python_us_per_tick', '-')} | {e.get('python_us_per_tick_at_goal', '-')} | "
            f"{e['env_steps_per_s']} | "
            f"{e['raw_steps_per_s']} | {e['primitives_per_s']} | "
            f"{e.get('sim_s_per_wall_s', '-')} | {e['make_s']:.3f} | "
            f"{e['reset_s']:.3f} | {e['peak_rss_mb']} |"
        )
    if before:
        b = before.get("machine", {})
        note = before.get("settings", {}).get("note", "an earlier run")
        lines += ["", f"before: {note} ({b.get('date', '?')}, 1-min load {b.get('load_avg_1m')})."]
    lines += ["", "Mean wall time per primitive (ms) and its mean physics steps:", ""]
    types = sorted({p for e in result["envs"] for p in e["primitives"]})
    lines.append("| env | " + " | ".join(types) + " |")
    lines.append("|" + "---|" * (len(types) + 1))
    for e in result["envs"]:
        cells = []
        for p in types:
            q = e["primitives"].get(p)
            cells.append(f"{q['mean_wall_ms']:.0f} ({q['mean_physics_steps']:.0f})" if q else "-")
        lines.append(f"| {e['env_id']} | " + " | ".join(cells) + " |")
    lines += ["", "Experiments (`run_experiment`, wall seconds per worker count):", ""]
    for x in result["experiments"]:
        if "skipped" in x:
            lines.append(f"- {x['name']}: skipped ({x['skipped']})")
        else:
            walls = ", ".join(f"{n} worker(s) {w} s" for n, w in x["wall_s"].items())
            lines.append(f"- {x['name']}, trials={x['trials']}: {walls}")
    return "\n".join(lines) + "\n"
