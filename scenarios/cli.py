"""The ``wbc`` command line."""

from __future__ import annotations

import argparse
import json
import sys

from wbc.errors import WbcError


def _bench(args) -> int:
    from .bench import format_report, run_benchmark

    report = run_benchmark(args.steps, args.solver, args.backend)
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


def _demo(args) -> int:
    from .demo import run_standing_demo

    result = run_standing_demo(args.robot, args.duration, args.solver)
    print(json.dumps(result, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="wbc", description="Whole-body QP control: scenarios, demo, benchmark")
    sub = parser.add_subparsers(dest="command", required=True)
    bench = sub.add_parser("bench", help="time one control step (state update + build + solve)")
    bench.add_argument("--steps", type=int, default=3000)
    bench.add_argument("--solver", choices=["weighted", "cascade"], default="weighted")
    bench.add_argument("--backend", default=None, help="proxqp, quadprog or a qpsolvers solver")
    bench.add_argument("--json", action="store_true", help="print the figures as JSON")
    bench.set_defaults(func=_bench)
    demo = sub.add_parser("demo", help="standing-balance demo on the model (no simulator)")
    demo.add_argument("--robot", default="huron", choices=["huron", "talos_legs"])
    demo.add_argument("--duration", type=float, default=2.0)
    demo.add_argument("--solver", choices=["weighted", "cascade"], default="weighted")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except WbcError as exc:
        print(f"wbc: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
