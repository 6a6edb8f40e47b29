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
    out = Path(args.output) if args.output else None
    if args.name == "cloth-hang":
        from ressort import bench_cloth

        return bench_cloth.main(out, args.repeat)
    if args.name == "particles-fountain":
        from ressort import bench_particles

        return bench_particles.main(out, args.repeat)
    from ressort import bench

    return bench.main(args.name, out, args.repeat)


def _check(args: argparse.Namespace) -> int:
    from ressort import run

    return run.check(Path(args.scene))


def _run(args: argparse.Namespace) -> int:
    from ressort import run

    if args.resume is not None:
        if args.scene is not None or args.output is not None:
            raise ressort.ParameterError("--resume OUT continues a bake: give no SCENE and no -o")
        out = Path(args.resume)
        return run.bake(None, out, resume=True, threads=args.threads, quiet=args.quiet)
    if args.scene is None or args.output is None:
        raise ressort.ParameterError("usage: ressort run SCENE -o OUT   (or: ressort run --resume OUT)")
    return run.bake(
        Path(args.scene),
        Path(args.output),
        force=args.force,
        integrator=args.integrator,
        substeps=args.substeps,
        frames=args.frames,
        threads=args.threads,
        quiet=args.quiet,
    )


def _demo(args: argparse.Namespace) -> int:
    from ressort import demo, run

    out = Path(args.output)
    scene = demo.write_demo_scene(out.parent / f"{out.name}-scene.toml")
    code = run.bake(scene, out, force=True, quiet=args.quiet)
    if code == 0:
        print(
            f"demo baked into {out}/ from {scene}\n"
            f"look at it from Python:\n"
            f"  import ressort\n"
            f"  bake = ressort.open_bake({str(out)!r})\n"
            f"  bake.positions('sheet', bake.frame_count - 1)   # (576, 3) float32, metres\n"
            f"or with numpy alone: see docs/bake-format.md"
        )
    return code


def _bounded_int(low: int, high: int, meaning: str):
    """An argparse type for an integer in [low, high], with a message that says what is valid."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{value} is not valid: must be at least {low} ({meaning})")
        if value > high:
            raise argparse.ArgumentTypeError(f"{value} is not valid: must be at most {high} ({meaning})")
        return value

    return parse


MAX_FRAMES = 100_000_000
_substeps = _bounded_int(1, 1_000_000, "substeps per frame")
_frames = _bounded_int(0, MAX_FRAMES, "frames after the initial one")
_threads = _bounded_int(0, 1024, "worker threads, 0 = all cores")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ressort", description="ressort: physics for animating 3D objects")
    parser.add_argument("--version", action="version", version=f"ressort {ressort.__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    study = commands.add_parser("study", help="reproduce the lecture's studies as plots and figures")
    study.add_argument("topic", choices=["integrators"], help="which study")
    study.add_argument("-o", "--output", default="out/study", help="output folder (default: out/study)")
    study.set_defaults(run=_study)

    check = commands.add_parser("check", help="validate a scene file: every problem with file, line and field")
    check.add_argument("scene", help="scene file (.toml or .json)")
    check.set_defaults(run=_check)

    run = commands.add_parser("run", help="bake a scene into a folder of frames (crash-safe, resumable)")
    run.add_argument("scene", nargs="?", help="scene file (.toml or .json)")
    run.add_argument("-o", "--output", help="bake folder to create")
    run.add_argument("--resume", metavar="OUT", help="continue the interrupted bake in OUT")
    run.add_argument("--force", action="store_true", help="overwrite an existing bake folder")
    run.add_argument("--integrator", choices=ressort.INTEGRATORS, help="override [settings] integrator")
    run.add_argument("--substeps", type=_substeps, help="override [settings] substeps")
    run.add_argument("--frames", type=_frames, help="bake this many frames instead of duration × fps")
    run.add_argument("--threads", type=_threads, help="worker threads (0 = all cores; results never change)")
    run.add_argument("--quiet", action="store_true", help="no progress line and no summary")
    run.set_defaults(run=_run)

    demo = commands.add_parser("demo", help="bake the built-in demo scene and say how to look at it")
    demo.add_argument("-o", "--output", default="out/demo", help="bake folder (default: out/demo)")
    demo.add_argument("--quiet", action="store_true", help="no progress line")
    demo.set_defaults(run=_demo)

    bench = commands.add_parser("bench", help="run a whole-scene benchmark against its reference implementation")
    bench.add_argument(
        "name", choices=["rk45-chain", "bake-cost", "cloth-hang", "particles-fountain"], help="which benchmark"
    )
    bench.add_argument("-o", "--output", default=None, help="write the figures as JSON to this file")
    bench.add_argument(
        "--repeat", type=_bounded_int(1, 1000, "repetitions"), default=7, help="timed repetitions (median reported)"
    )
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
