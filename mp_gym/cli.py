"""The ``mp-gym`` command line (DESIGN.md, "CLI contract").

Exit codes: 0 success (valid file, success state reached), 1 a failure state was reached,
2 invalid input or a translation failure (nothing is simulated then). Errors are printed as
``FILE:LINE: element: reason``, never as a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from mp_gym.errors import ASMError, MpGymError

EXIT_OK, EXIT_FAILURE, EXIT_INVALID = 0, 1, 2


def _print_error(exc: MpGymError) -> None:
    if isinstance(exc, ASMError):
        for problem in exc.problems:
            print(problem.location(), file=sys.stderr)
    else:
        print(f"mp-gym: error: {exc}", file=sys.stderr)


def _cmd_check(args: argparse.Namespace) -> int:
    from mp_gym.asm import load_asm

    asm = load_asm(args.file)
    if args.embodiment:
        from mp_gym.embodiments import check_translatable

        check_translatable(asm, args.embodiment)
    target = f" for {args.embodiment}" if args.embodiment else ""
    print(
        f"{args.file}: ok: '{asm.name}', {len(asm.states)} states, "
        f"{len(asm.transitions)} transitions{target}"
    )
    return EXIT_OK


def _cmd_list(args: argparse.Namespace) -> int:
    from mp_gym import embodiments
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
    print("embodiments: " + ", ".join(embodiments.names()))
    env_ids = embodiments.env_ids()
    if env_ids:
        print("environments: " + ", ".join(env_ids))
    print("library ASMs:")
    for path in library_asms():
        print(f"  {path.name}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mp-gym",
        description="Manipulation primitives: check and run abstract state machines (ASMs) on "
        "simulated embodiments.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    check = sub.add_parser("check", help="validate an ASM file (and its translation)")
    check.add_argument("file", metavar="FILE")
    check.add_argument("--embodiment", metavar="NAME", help="also translate it for NAME")
    check.set_defaults(func=_cmd_check)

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


if __name__ == "__main__":
    sys.exit(main())
