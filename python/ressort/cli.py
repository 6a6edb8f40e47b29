"""The ``ressort`` command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import ressort


def _study(args: argparse.Namespace) -> int:
    from ressort.study import integrators

    out = Path(args.output)
    result = integrators.run(out)
    figures = sorted(p.name for p in out.glob("*.png"))
    print(f"integrator study written to {out}/ ({len(figures)} figures, study.json)")
    for name in figures:
        print(f"  {out / name}")
    slopes = result.get("convergence", {}).get("slopes", {})
    if slopes:
        print("  measured orders: " + ", ".join(f"{k} {v:.2f}" for k, v in slopes.items()))
    return 0


def _bench(args: argparse.Namespace) -> int:
    from ressort import bench

    return bench.main(args.name, Path(args.output) if args.output else None, args.repeat)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ressort", description="ressort: physics for animating 3D objects")
    parser.add_argument("--version", action="version", version=f"ressort {ressort.__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    study = commands.add_parser("study", help="reproduce the lecture's studies as plots and figures")
    study.add_argument("topic", choices=["integrators"], help="which study")
    study.add_argument("-o", "--output", default="out/study", help="output folder (default: out/study)")
    study.set_defaults(run=_study)

    bench = commands.add_parser("bench", help="run a whole-scene benchmark against its reference implementation")
    bench.add_argument("name", choices=["rk45-chain"], help="which benchmark")
    bench.add_argument("-o", "--output", default=None, help="write the figures as JSON to this file")
    bench.add_argument("--repeat", type=int, default=7, help="timed repetitions (median reported)")
    bench.set_defaults(run=_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except ressort.RessortError as error:
        print(f"ressort: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("ressort: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
