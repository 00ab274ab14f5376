"""The ``mp-gym`` command line (DESIGN.md, "CLI contract").

Exit codes: 0 success (valid file, success state reached), 1 a failure state was reached,
2 invalid input or a translation failure (nothing is simulated then). Errors are printed as
``FILE:LINE: element: reason``, never as a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from mp_gym.errors import ASMError, MpGymError, TranslationError
from mp_gym.outputs import check_out_dir, check_output_file

EXIT_OK, EXIT_FAILURE, EXIT_INVALID, EXIT_INTERNAL = 0, 1, 2, 3


def _print_error(exc: MpGymError) -> None:
    if isinstance(exc, ASMError):
        for problem in exc.problems:
            print(problem.location(), file=sys.stderr)
    else:
        print(f"mp-gym: error: {exc}", file=sys.stderr)


def _located(file: str, line: int) -> str:
    """``FILE:LINE`` (``FILE`` where the line is unknown)."""
    return f"{file}:{line}" if line else file


def _cmd_check(args: argparse.Namespace) -> int:
    from mp_gym.asm import load_asm
    from mp_gym.translation import check_bindings

    asm = load_asm(args.file)
    bindings = _parse_set(args.set)
    check_bindings(asm, bindings)  # with or without an embodiment
    # parameters without a default nor a --set value are bound at run time: checked here at a
    # placeholder, so that the rest of the plan is still translated
    unbound = [p.name for p in asm.parameters if p.default is None and p.name not in bindings]
    if args.embodiment is not None:
        from mp_gym.embodiments import check_translatable

        placeholders = dict.fromkeys(unbound, (0.0, 0.0, 0.1))
        try:
            check_translatable(asm, args.embodiment, {**placeholders, **bindings})
        except TranslationError as exc:
            print(f"{_located(args.file, exc.line)}: {exc}", file=sys.stderr)
            return EXIT_INVALID
    target = f" for {args.embodiment}" if args.embodiment is not None else ""
    print(
        f"{args.file}: ok: '{asm.name}', {len(asm.states)} states, "
        f"{len(asm.transitions)} transitions{target}"
        + (f"; bind at run time: {', '.join(unbound)} (--set NAME=x,y,z)" if unbound else "")
    )
    return EXIT_OK


def _embodiment_of(env_id: str) -> str:
    from mp_gym import embodiments

    by_part = {embodiments.env_name(n): n for n in embodiments.names()}
    return by_part.get(env_id.split("-")[1], "")


def _cmd_list(args: argparse.Namespace) -> int:
    from mp_gym import embodiments
    from mp_gym.envs.registration import ENV_IDS
    from mp_gym.paths import library_asms
    from mp_gym.vocabulary import PRIMITIVES, Event, Movement, Preshape

    print("primitives:")
    for spec in PRIMITIVES.values():
        required = ", ".join(spec.required) or "-"
        optional = ", ".join(p.name for p in spec.params if not p.required)
        print(f"  {spec.primitive.value:<10} required: {required:<15} optional: {optional}")
    print("events:      " + ", ".join(e.value for e in Event))
    print("movements:   " + ", ".join(m.value for m in Movement))
    print("preshapes:   " + ", ".join(p.value for p in Preshape))
    refused = embodiments.refused()
    print("embodiments: " + ", ".join(n for n in embodiments.names() if n not in refused))
    for why in refused.values():
        print(f"  refused: {why}")
    print("environments: " + ", ".join(i for i in ENV_IDS if _embodiment_of(i) not in refused))
    print("library ASMs:")
    for path in library_asms():
        print(f"  {path.name}")
    return EXIT_OK


def _parse_set(values: list[str]) -> dict[str, tuple[float, float, float]]:
    from mp_gym.errors import BindingError

    bindings = {}
    for item in values:
        name, sep, value = item.partition("=")
        if name in bindings:  # the last would silently win
            raise BindingError(f"--set {name}: given twice; give each parameter once")
        try:
            xyz = tuple(float(v) for v in value.split(","))
        except ValueError:
            xyz = ()
        if not sep or not name or len(xyz) != 3:
            raise BindingError(
                f"--set {item!r}: expected PARAM=x,y,z (metres), e.g. --set place=0.0,0.14,0.0"
            )
        bindings[name] = xyz
    return bindings


#: What ``--video`` writes (imageio's ffmpeg writer: the container follows the suffix).
VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov", ".webm", ".avi")


def _cmd_run(args: argparse.Namespace) -> int:
    from mp_gym.rollout import run_asm

    if args.video:
        check_output_file(args.video, "--video", VIDEO_SUFFIXES)
    if args.record:
        check_output_file(args.record, "--record", (".npz",))
    trace = run_asm(
        args.file,
        args.embodiment,
        scene=args.scene,
        seed=args.seed,
        bindings=_parse_set(args.set),
        video=args.video,
        record=args.record,
        faults=args.faults,
    )
    if args.json:
        print(trace.to_json())
    if trace.outcome == "error":
        if not args.json:
            where = _located(args.file, trace.error.get("line", 0))
            print(
                f"{where}: {trace.error['kind']} error: {trace.error['message']}", file=sys.stderr
            )
        return EXIT_INVALID
    if not args.json:
        for step in trace.steps:
            print(
                f"{step.state:<16} {step.type:<10} {step.controller:<28} "
                f"-> {step.event!s:<16} {step.sim_time:6.2f} s {step.physics_steps:6d} steps"
                + (f"  ({step.detail})" if step.detail else "")
            )
        print(
            f"{trace.outcome}: {trace.asm} on {trace.embodiment} reached "
            f"'{trace.final_state}' in {sum(s.sim_time for s in trace.steps):.2f} s simulated, "
            f"{trace.wall_time:.2f} s wall"
        )
        if args.video:
            print(f"video written to {args.video}")
        if args.record:
            print(f"timeline recorded to {args.record}")
    return EXIT_OK if trace.outcome == "success" else EXIT_FAILURE


def _cmd_draw(args: argparse.Namespace) -> int:
    from mp_gym.draw import draw

    text = draw(args.file, args.out, trace=args.trace, defaults=not args.no_defaults)
    if args.out is None:
        sys.stdout.write(text)
    else:
        print(f"wrote {args.out}")
    return EXIT_OK


def _cmd_plot(args: argparse.Namespace) -> int:
    from mp_gym.recording import plot_recording

    out = plot_recording(args.file, args.out, states=args.state or None)
    print(f"wrote {out}")
    return EXIT_OK


def _cmd_experiment(args: argparse.Namespace) -> int:
    import shlex

    from mp_gym.experiments import names
    from mp_gym.experiments.runner import run_experiment

    targets = names() if args.name == "all" else (args.name,)
    if args.embodiment is not None and targets != ("grasp-robustness",):
        raise MpGymError(
            "--embodiment applies to grasp-robustness only (box-empty runs the paper's "
            "Tombatossals, cross-embodiment every installed robot)"
        )
    if args.strategies is not None and targets != ("box-empty",):
        raise MpGymError("--strategies applies to box-empty only (the strategies it compares)")
    if args.out is not None:  # before any work, for every experiment of "all"
        for name in targets:
            check_out_dir(args.out, name)
    # the command as given, for the provenance (the same whether main() or the console script)
    argv = ["mp-gym", "experiment", args.name]
    seeds = ",".join(map(str, args.seeds)) if args.seeds is not None else None
    backend = args.backend if args.backend != "local" else None
    for flag, value in (
        ("--trials", args.trials),
        ("--seed", args.seed),
        ("--seeds", seeds),
        ("--workers", args.workers),
        ("--out", args.out),
        ("--backend", backend),
        ("--address", args.address),
        ("--embodiment", args.embodiment),
        ("--strategies", ",".join(args.strategies) if args.strategies is not None else None),
    ):
        if value is not None:
            argv += [flag, str(value)]
    if args.quiet:
        argv.append("--quiet")
    if args.resume:
        argv.append("--resume")
    walls: dict[str, dict] = {}
    for name in targets:
        summary, files = run_experiment(
            name,
            trials=args.trials,
            workers=args.workers,
            seed=args.seed,
            seeds=args.seeds,
            out=args.out,
            backend=args.backend,
            address=args.address,
            progress=not args.quiet,
            command=shlex.join(argv),
            embodiment=args.embodiment,
            strategies=args.strategies,
            resume=args.resume,
        )
        for path in files:
            print(f"wrote {path}")
        provenance = summary["provenance"]
        walls[name] = {
            "wall_s": provenance["wall_s"],
            "workers": provenance["workers"],
            "headline": summary.get("headline", ""),
        }
        print(
            f"{name}: {summary.get('headline', '')} ({provenance['wall_s']} s wall, "
            f"{provenance['workers']} workers)"
        )
    if args.name == "all":
        _sec5(walls, args, shlex.join(argv))
    return EXIT_OK


def _sec5(walls: dict[str, dict], args: argparse.Namespace, command: str) -> None:
    """The whole of Sec. 5: its total wall time, printed and (with ``--out``) in ``sec5.json``."""
    import json
    from pathlib import Path

    from mp_gym.experiments import seed_list
    from mp_gym.provenance import provenance

    total = round(sum(w["wall_s"] for w in walls.values()), 2)
    print(f"Sec. 5: {total} s wall in all")
    if args.out is None:
        return
    seeds = args.seeds if args.seeds is not None else [args.seed if args.seed is not None else 0]
    document = {
        "experiments": walls,
        "total_wall_s": total,
        "provenance": provenance(
            seeds=seed_list(seeds),
            workers=max(w["workers"] for w in walls.values()),
            wall_s=total,
            command=command,
        ),
    }
    path = Path(args.out) / "sec5.json"
    path.write_text(json.dumps(document, indent=2) + "\n")
    print(f"wrote {path}")


def _cmd_bench(args: argparse.Namespace) -> int:
    from mp_gym.bench import run_from_args

    return run_from_args(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mp-gym",
        description="Manipulation primitives: check and run abstract state machines (ASMs) on "
        "simulated embodiments.",
    )
    from mp_gym import __version__

    parser.add_argument("--version", action="version", version=f"mp-gym {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    check = sub.add_parser("check", help="validate an ASM file (and its translation)")
    check.add_argument("file", metavar="FILE")
    check.add_argument("--embodiment", metavar="NAME", help="also translate it for NAME")
    check.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PARAM=x,y,z",
        help="bind a run-time parameter for the translation check (repeatable)",
    )
    check.set_defaults(func=_cmd_check)

    run = sub.add_parser("run", help="execute an ASM on an embodiment in physics")
    run.add_argument("file", metavar="FILE")
    run.add_argument(
        "--embodiment",
        metavar="NAME",
        required=True,
        help="an installed robot (mp-gym list): tombatossals, melfa, a plugin's",
    )
    run.add_argument(
        "--scene", metavar="NAME", help="a registered task scene instead of the ASM's <environment>"
    )
    run.add_argument("--seed", type=int, default=0, metavar="N")
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PARAM=x,y,z",
        help="bind a run-time parameter (repeatable)",
    )
    run.add_argument("--json", action="store_true", help="print the trace as JSON")
    run.add_argument(
        "--video", metavar="OUT.mp4", help="write an offscreen video (state and event overlaid)"
    )
    run.add_argument(
        "--record",
        metavar="OUT.npz",
        help="record the sensor timeline (wrench, tactile, fingers, tcp, state, phase)",
    )
    run.add_argument(
        "--faults",
        metavar="LEVEL",
        choices=("none", "easy", "medium", "hard", "diverge"),
        help="inject faults (mp_gym.faults): none, easy, medium, hard or diverge",
    )
    run.set_defaults(func=_cmd_run)

    draw = sub.add_parser("draw", help="draw an ASM as a graph (SVG/PNG via Graphviz, or Mermaid)")
    draw.add_argument("file", metavar="FILE")
    draw.add_argument(
        "--trace", metavar="TRACE.json", help="highlight the path of a `run --json` trace"
    )
    draw.add_argument(
        "-o",
        "--out",
        metavar="OUT",
        help="OUT.svg, .png, .pdf (Graphviz dot), .dot, .md or .mmd (Mermaid); "
        "default: Mermaid Markdown on stdout",
    )
    draw.add_argument(
        "--no-defaults",
        action="store_true",
        help="leave out the translator's default timeout / hardware_failure edges",
    )
    draw.set_defaults(func=_cmd_draw)

    plot = sub.add_parser("plot", help="plot a timeline recorded with `run --record`")
    plot.add_argument("file", metavar="FILE.npz")
    plot.add_argument(
        "-o", "--out", metavar="OUT.png", required=True, help="the figure (png, svg, pdf)"
    )
    plot.add_argument(
        "--state",
        action="append",
        metavar="NAME",
        help="only the time of this state (repeatable)",
    )
    plot.set_defaults(func=_cmd_plot)

    exp = sub.add_parser("experiment", help="run one of the paper's experiments (Sec. 5)")
    exp.add_argument(
        "name", metavar="NAME", help="grasp-robustness, box-empty, cross-embodiment or all"
    )
    exp.add_argument(
        "--trials",
        type=int,
        metavar="N",
        help="trials per condition and seed (default: the paper's size)",
    )
    exp.add_argument(
        "--workers", type=int, metavar="N", help="worker processes (default: all cores)"
    )

    def seed_list(text: str) -> list[int]:
        from mp_gym.experiments.runner import parse_seeds

        try:
            return parse_seeds(text)
        except MpGymError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    seeding = exp.add_mutually_exclusive_group()
    seeding.add_argument("--seed", type=int, metavar="S", help="the experiment seed (default 0)")
    seeding.add_argument(
        "--seeds",
        type=seed_list,
        metavar="S,...",
        help="several experiment seeds, e.g. 0,1,2: their trials pooled, with 95 %% intervals",
    )
    exp.add_argument("--out", metavar="DIR", help="write JSON, markdown and PNG plots here")
    exp.add_argument("--backend", choices=("local", "ray"), default="local")
    exp.add_argument("--address", metavar="ADDR", help="Ray cluster address (--backend ray)")
    exp.add_argument("--quiet", action="store_true", help="no progress bar")
    exp.add_argument(
        "--resume",
        action="store_true",
        help="run only the trials that --out's journal (NAME.trials.jsonl, one line per finished "
        "trial) does not hold from this commit, e.g. after an interrupted run or to add seeds",
    )
    exp.add_argument(
        "--embodiment",
        metavar="NAME",
        help="grasp-robustness on another installed robot (default: Tombatossals, the paper's)",
    )
    exp.add_argument(
        "--strategies",
        type=lambda text: [name.strip() for name in text.split(",") if name.strip()],
        metavar="NAME,...",
        help="box-empty with only these strategies, e.g. vision (default: random_blind, "
        "blind_exploration, vision)",
    )
    exp.set_defaults(func=_cmd_experiment)

    bench = sub.add_parser("bench", help="physics steps/s of env.step against raw mj_step")
    from mp_gym.bench import add_arguments as add_bench_arguments

    add_bench_arguments(bench)
    bench.set_defaults(func=_cmd_bench)

    listing = sub.add_parser("list", help="primitives, events, embodiments, env IDs, ASMs")
    listing.set_defaults(func=_cmd_list)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except MpGymError as exc:
        _print_error(exc)
        return EXIT_INVALID
    except KeyboardInterrupt:
        print("mp-gym: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not bad input: say so without a traceback
        if os.environ.get("MP_GYM_DEBUG"):
            raise
        print(
            f"mp-gym: internal error: {type(exc).__name__}: {exc} (set MP_GYM_DEBUG=1 for "
            "the traceback, and please report it)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
