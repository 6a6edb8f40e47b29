"""The benchmarks of ``ressort bench``: each name with its runner and the line the CLI's help shows.

A runner is ``main(out, repeats) -> exit code`` in a module of the package; it prints the figures and writes
them as JSON to ``out`` when that is given. The module is imported only when its benchmark runs, so that
listing the benchmarks (``ressort bench --help``) imports neither SciPy, pxr nor playwright.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import ressort

Runner = Callable[[Path | None, int], int]


@dataclass(frozen=True)
class Benchmark:
    description: str  # one line, for the CLI's help
    module: str  # under ``ressort``
    function: str = "main"

    def runner(self) -> Runner:
        return getattr(importlib.import_module(f"ressort.{self.module}"), self.function)


BENCHMARKS: dict[str, Benchmark] = {
    "rk45-chain": Benchmark("Dormand–Prince on a 100-mass chain against SciPy's solve_ivp", "bench", "main_rk45_chain"),
    "bake-cost": Benchmark("cost of writing frames on a 10,000-point net", "bench", "main_bake_cost"),
    "cloth-hang": Benchmark(
        "the lecture's cloth hanging from two corners, every integrator, against numpy", "bench_cloth"
    ),
    "particles-fountain": Benchmark("20,000 births/s, ≈ 40,000 alive, against numpy", "bench_particles"),
    "export-usd": Benchmark("128² cloth, 121 frames to USD (target < 3 s)", "bench_export"),
    "rigid-pile": Benchmark("512 boxes dropped on the ground, 4 s at 240 Hz, against PyBullet", "bench_rigid"),
    "fem-beam": Benchmark(
        "a 1600-tet rubber cantilever, 2 s, against a converged reference and Newton's VBD", "bench_fem"
    ),
    "viewer-cloth": Benchmark("the viewer playing a 128² cloth in headless Chromium: frame times", "bench_viewer"),
}


def run(name: str, out: Path | None, repeats: int) -> int:
    """Runs the benchmark ``name`` ``repeats`` times; its figures go to ``out`` (a file, or a folder for
    ``<name>.json``), a path that cannot be written being refused before any run."""
    from ressort.bench import results_path

    benchmark = BENCHMARKS.get(name)
    if benchmark is None:
        raise ressort.ParameterError(f"unknown benchmark {name!r}; valid: {', '.join(BENCHMARKS)}")
    return benchmark.runner()(results_path(out, name), repeats)


def help_text() -> str:
    """The benchmarks, one a line with what each measures."""
    width = max(map(len, BENCHMARKS))
    return "\n".join(f"  {name:<{width}}  {b.description}" for name, b in BENCHMARKS.items())
