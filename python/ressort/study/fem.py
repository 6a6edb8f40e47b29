"""``ressort study fem``: the finite elements against the math, as figures and ``study.json``.

* **Convergence**: the static tip deflection of a cantilever (1 m × 0.1 m × 0.1 m, E = 1 GPa, ν = 0, ρ = 1000
  kg/m³, its x = 0 face clamped, under its own weight) against Euler–Bernoulli, ``δ = 3 ρ g L⁴ / (2 E h²)``,
  under mesh refinement, for the 5- and 6-tet splits of a cell and the linear and StVK materials.
* **Rotation**: the elastic energy of a cube turned rigidly by an angle θ: zero for the corotational and
  nonlinear models, growing as ``(1 − cos θ)²`` for linear FEM (its strain sees a rotation as a stretch).
* **Locking**: the cantilever's deflection as ν → 0.5 with linear tets: the volume constraint of every tet
  stiffens the mesh far beyond the material (coarse and fine meshes alike).
* **Mass–spring against FEM**: springs along the same tets' edges (stiffness ``E V_e / L_e²``, ``V_e`` the sixth
  of the volumes of the tets around the edge) and FEM on two meshes: FEM's answer converges towards
  Euler–Bernoulli, the springs' depends on the mesh and converges to no material.

Each static state is one implicit Euler step of 10⁴ s solved by Newton to convergence: the inertia term
``M / Δt²`` is then negligible and the step ends at the equilibrium.
"""

from __future__ import annotations

import itertools
import json
import pathlib
import time
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure

import ressort

matplotlib.use("Agg")

LENGTH, SIDE, DENSITY, G = 1.0, 0.1, 1000.0, 9.81
YOUNG = 1.0e9  # small deflections (δ/L ≈ 0.15 %), where every material is linear elasticity
STATIC_STEP = 1.0e4  # [s]
LEVELS = [(10, 1, 1), (20, 2, 2), (40, 4, 4), (80, 8, 8)]


def euler_bernoulli() -> float:
    """The Euler–Bernoulli tip deflection of the cantilever under its own weight [m]."""
    return 3.0 * DENSITY * G * LENGTH**4 / (2.0 * YOUNG * SIDE**2)


def static_settings() -> dict:
    return {
        "duration": STATIC_STEP,
        "fps": 1.0 / STATIC_STEP,
        "implicit": {"iterations": 50},
        "linear_solver": {"kind": "cholesky"},
    }


def beam(cells, split: int = 5, material: str = "linear", poisson: float = 0.0) -> dict:
    return {
        "name": "beam",
        "mesh": {
            "box": {
                "size": [LENGTH, SIDE, SIDE],
                "cells": list(cells),
                "center": [LENGTH / 2, 0, 0],
                "tets_per_cell": split,
            }
        },
        "material": material,
        "youngs_modulus": YOUNG,
        "poisson_ratio": poisson,
        "density": DENSITY,
        "fixed": {"box": {"min": [-1e-6, -1, -1], "max": [1e-6, 1, 1]}},
    }


def tip_deflection(world: ressort.World, name: str) -> float:
    """The equilibrium's mean downward displacement of the x = L face [m]."""
    rest = world.positions(name)
    tip = np.flatnonzero(rest[:, 0] > LENGTH - 1e-9)
    world.step_frame()
    return float(-np.mean(world.positions(name)[tip, 1] - rest[tip, 1]))


def fem_deflection(cells, split: int = 5, material: str = "linear", poisson: float = 0.0) -> float:
    scene = {"format": 1, "settings": static_settings(), "soft_body": [beam(cells, split, material, poisson)]}
    return tip_deflection(ressort.World.from_dict(scene, threads=1), "beam")


def compute_convergence() -> dict:
    exact = euler_bernoulli()
    runs = {}
    for split in (5, 6):
        for material in ("linear", "stvk"):
            ratios = [fem_deflection(cells, split, material) / exact for cells in LEVELS]
            errors = [1.0 - r for r in ratios]
            orders = [float(np.log2(a / b)) for a, b in itertools.pairwise(errors)]
            runs[f"{split} tets, {material}"] = {"deflection_ratio": ratios, "orders": orders}
    return {"euler_bernoulli_m": exact, "cells": [list(c) for c in LEVELS], "runs": runs}


def compute_rotation() -> dict:
    angles = np.linspace(0.0, 90.0, 10)
    energies: dict[str, list[float]] = {}
    for material in ("linear", "corotational", "stvk", "stable_neo_hookean"):
        body = beam((2, 2, 2), material=material, poisson=0.3)
        body["mesh"]["box"].update(size=[0.2, 0.2, 0.2], center=[0, 0, 0])
        del body["fixed"]
        scene = {"format": 1, "settings": {"gravity": [0, 0, 0]}, "soft_body": [body]}
        world = ressort.World.from_dict(scene, threads=1)
        rest = world.positions("beam")
        series = []
        for angle in np.radians(angles):
            c, s = np.cos(angle), np.sin(angle)
            turn = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
            world.set_positions("beam", rest @ turn.T)
            series.append(float(world.report()["potential_energy"]))
        energies[material] = series
    return {"angles_deg": angles.tolist(), "energy_j": energies}


def compute_locking() -> dict:
    ratios = [0.0, 0.2, 0.3, 0.4, 0.45, 0.49, 0.499]
    exact = euler_bernoulli()
    result = {}
    for cells in [(20, 2, 2), (40, 4, 4)]:
        result[f"{cells[0]}×{cells[1]}×{cells[2]}"] = [fem_deflection(cells, 5, "linear", nu) / exact for nu in ratios]
    return {"poisson_ratio": ratios, "deflection_ratio": result}


def edge_springs(positions: np.ndarray, tets: np.ndarray) -> tuple[list[list[int]], list[float]]:
    """The tets' edges as springs of stiffness ``E V_e / L_e²``."""
    volumes = {}
    for tet in tets:
        a, b, c, d = positions[tet]
        volume = abs(np.dot(b - a, np.cross(c - a, d - a))) / 6.0
        for i in range(4):
            for j in range(i + 1, 4):
                edge = (min(tet[i], tet[j]), max(tet[i], tet[j]))
                volumes[edge] = volumes.get(edge, 0.0) + volume / 6.0
    edges = sorted(volumes)
    stiffness = [YOUNG * volumes[e] / float(np.sum((positions[e[1]] - positions[e[0]]) ** 2)) for e in edges]
    return [list(map(int, e)) for e in edges], stiffness


def spring_deflection(cells) -> float:
    fem = ressort.World.from_dict({"format": 1, "soft_body": [beam(cells)]}, threads=1)
    positions, tets = fem.positions("beam"), fem.tets("beam")
    springs, stiffness = edge_springs(positions, tets)
    masses = np.zeros(len(positions))
    for tet in tets:
        a, b, c, d = positions[tet]
        masses[tet] += DENSITY * abs(np.dot(b - a, np.cross(c - a, d - a))) / 24.0
    pins = np.flatnonzero(positions[:, 0] < 1e-9).tolist()
    network = {"name": "beam", "positions": positions.tolist(), "mass": masses.tolist(), "springs": springs,
               "stiffness": stiffness, "pins": pins}  # fmt: skip
    world = ressort.World.from_dict({"format": 1, "settings": static_settings(), "spring_network": [network]})
    return tip_deflection(world, "beam")


def compute_springs() -> dict:
    exact = euler_bernoulli()
    levels = [(20, 2, 2), (40, 4, 4)]
    return {
        "cells": [list(c) for c in levels],
        "fem": [fem_deflection(c) / exact for c in levels],
        "springs": [spring_deflection(c) / exact for c in levels],
    }


def _axes() -> tuple[Figure, Any]:
    fig = Figure(figsize=(7, 5), dpi=100)
    return fig, fig.subplots()


def _save(fig: Figure, path: pathlib.Path) -> None:
    fig.tight_layout()
    fig.savefig(path)


def plot_convergence(data: dict, path: pathlib.Path) -> None:
    fig, ax = _axes()
    h = [LENGTH / c[0] for c in data["cells"]]
    for label, run in data["runs"].items():
        ax.loglog(
            h, [1 - r for r in run["deflection_ratio"]], marker="o", label=f"{label} (order {run['orders'][-1]:.2f})"
        )
    ax.loglog(h, [0.5 * (x / h[-1]) ** 2 * (1 - data["runs"]["5 tets, linear"]["deflection_ratio"][-1]) for x in h],
              "k--", linewidth=0.8, label="h²")  # fmt: skip
    ax.set(xlabel="cell size h [m]", ylabel="1 − δ / δ_Euler–Bernoulli", title="Cantilever: static tip deflection")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    _save(fig, path)


def plot_rotation(data: dict, path: pathlib.Path) -> None:
    fig, ax = _axes()
    for material, energy in data["energy_j"].items():
        ax.plot(data["angles_deg"], energy, marker="o", label=material)
    ax.set(xlabel="rigid rotation θ [°]", ylabel="elastic energy [J]", title="A 0.2 m cube turned rigidly")
    ax.grid(alpha=0.3)
    ax.legend()
    _save(fig, path)


def plot_locking(data: dict, path: pathlib.Path) -> None:
    fig, ax = _axes()
    for label, ratios in data["deflection_ratio"].items():
        ax.plot(data["poisson_ratio"], ratios, marker="o", label=f"linear tets, {label} cells")
    ax.axhline(1.0, color="0.5", linestyle="--", linewidth=0.8, label="Euler–Bernoulli")
    ax.set(xlabel="Poisson's ratio ν", ylabel="δ / δ_Euler–Bernoulli", title="Locking as ν → 0.5")
    ax.grid(alpha=0.3)
    ax.legend()
    _save(fig, path)


def plot_springs(data: dict, path: pathlib.Path) -> None:
    fig, ax = _axes()
    labels = [f"{c[0]}×{c[1]}×{c[2]}" for c in data["cells"]]
    x = np.arange(len(labels))
    ax.bar(x - 0.2, data["fem"], 0.4, label="FEM (linear tets)")
    ax.bar(x + 0.2, data["springs"], 0.4, label="springs on the tets' edges")
    ax.axhline(1.0, color="0.5", linestyle="--", linewidth=0.8, label="Euler–Bernoulli")
    ax.set_xticks(x, labels)
    ax.set(ylabel="δ / δ_Euler–Bernoulli", title="Mass–spring against FEM, the same meshes")
    ax.legend()
    _save(fig, path)


EXPERIMENTS = {
    "convergence": (compute_convergence, plot_convergence, "fem_convergence.png"),
    "rotation": (compute_rotation, plot_rotation, "fem_rotation.png"),
    "locking": (compute_locking, plot_locking, "fem_locking.png"),
    "springs": (compute_springs, plot_springs, "fem_springs.png"),
}


def run(out_dir: pathlib.Path) -> dict[str, Any]:
    """Runs the study, writes its four PNGs and ``out_dir / "study.json"``, and returns the same dict."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result: dict[str, Any] = {"ressort_version": ressort.__version__}
    timings = {}
    for key, (compute, plot, figure) in EXPERIMENTS.items():
        started = time.perf_counter()
        data = compute()
        plot(data, out_dir / figure)
        result[key] = {"figure": figure, **data}
        timings[key] = time.perf_counter() - started
    result["runtime_s"] = timings
    (out_dir / "study.json").write_text(json.dumps(result, indent=2) + "\n")
    return result
