"""The integrator study: the lecture's §2 slides, made runnable.

``run(out_dir)`` simulates every example of the section with the engine, writes six figures and
``study.json`` into ``out_dir`` and returns the same numbers as a dict:

1. ``free_fall.png``: explicit Euler above, implicit Euler below and midpoint (RK2) on the exact parabola,
   with the closed forms ``x_k = x₀ + kΔt v₀ + k(k∓1)/2 Δt² g`` checked to round-off.
2. ``convergence.png``: error at ``T`` against ``Δt`` on an elastic pendulum, with the fitted orders
   (1, 1, 1, 2, 4, 5), and the same errors against the cost in function evaluations, adaptive schemes included.
3. ``spring_energy.png``: energy of an undamped spring: explicit Euler gains, implicit Euler loses,
   symplectic Euler oscillates around the right value, RK4 keeps it.
4. ``damped_spring.png``: the damped spring, and explicit Euler just below and above its stability threshold.
5. ``stability_threshold.png``: explicit Euler's threshold measured by bisection against ``μ``, with the
   analytic ``h* = μ/k`` (underdamped) and ``h* = 2/(γ + √(γ² − ω₀²))`` (overdamped).
6. ``step_doubling.png``: step doubling on a stiff damped spring pendulum: the step halves and doubles.

Only the public ``ressort`` API, numpy and matplotlib (Agg) are used. Independent runs are spread over a
few threads (the engine releases the GIL while it steps); every result is the same in any order.
"""

from __future__ import annotations

import json
import math
import pathlib
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure

import ressort

matplotlib.use("Agg")

__all__ = ["run"]

# ----------------------------------------------------------------------------------------------------------------
# Presentation
# ----------------------------------------------------------------------------------------------------------------

FIXED_STEP = ["explicit_euler", "symplectic_euler", "implicit_euler", "midpoint", "rk4", "rk45"]
EXPECTED_ORDER = {"explicit_euler": 1, "symplectic_euler": 1, "implicit_euler": 1, "midpoint": 2, "rk4": 4, "rk45": 5}
LABEL = {
    "explicit_euler": "explicit Euler",
    "symplectic_euler": "symplectic Euler",
    "implicit_euler": "implicit Euler",
    "midpoint": "midpoint (RK2)",
    "rk4": "RK4",
    "rk45": "RK45 Dormand–Prince, fixed step",
    "rk45_adaptive": "RK45 Dormand–Prince, adaptive (rtol sweep)",
    "step_doubling_explicit_euler": "step doubling, explicit Euler base (E_max sweep)",
    "step_doubling_rk4": "step doubling, RK4 base (E_max sweep)",
}
COLOR = {
    "exact": "black",
    "explicit_euler": "tab:red",
    "symplectic_euler": "tab:green",
    "implicit_euler": "tab:blue",
    "midpoint": "tab:orange",
    "rk4": "tab:purple",
    "rk45": "tab:brown",
    "rk45_adaptive": "tab:brown",
    "step_doubling_explicit_euler": "tab:pink",
    "step_doubling_rk4": "tab:gray",
}
MARKER = {"explicit_euler": "o", "symplectic_euler": "D", "implicit_euler": "s", "midpoint": "^", "rk4": "v"}
MARKER.update({"rk45": "P", "rk45_adaptive": "X", "step_doubling_explicit_euler": "*", "step_doubling_rk4": "h"})

DPI = 110
WORKERS = 4

# ----------------------------------------------------------------------------------------------------------------
# Problems (SI units)
# ----------------------------------------------------------------------------------------------------------------

G = 9.81  # [m/s²], the engine's default gravity is (0, -9.81, 0)
NO_GRAVITY = (0.0, 0.0, 0.0)

# §2 free fall: a ball thrown horizontally from 5 m, with a coarse step so that the gap is visible.
FALL_X0 = (0.0, 5.0, 0.0)
FALL_V0 = (2.0, 0.0, 0.0)
FALL_DT = 0.1
FALL_STEPS = 10

# Convergence: elastic pendulum (pinned point at the origin, 0.1 kg on a 50 N/m spring of rest length 1 m,
# released at rest from (1.2, 0, 0) under gravity), error of the free point's position at T = 1 s.
PEND_MASS, PEND_K, PEND_REST, PEND_START, PEND_T = 0.1, 50.0, 1.0, (1.2, 0.0, 0.0), 1.0
REFERENCE_STEPS = 2**15  # rk4 with Δt ≈ 3e-5 s: truncation ≈ 1e-14 m, round-off ≈ 1e-13 m
# Steps over T per scheme, chosen in the asymptotic regime (explicit Euler's error constant grows like
# exp(ω²ΔtT/2) with ω² = 500 /s², so it needs Δt ≲ 5e-4 s) and above the reference's round-off floor.
CONVERGENCE_STEPS = {
    "explicit_euler": [2**k for k in range(11, 16)],
    "symplectic_euler": [2**k for k in range(8, 13)],
    "implicit_euler": [2**k for k in range(11, 16)],
    "midpoint": [2**k for k in range(7, 12)],
    "rk4": [2**k for k in range(7, 12)],
    "rk45": [2**k for k in range(6, 11)],
}
RK45_RTOLS = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
STEP_DOUBLING_E_MAX = {
    "explicit_euler": [1e-3, 1e-4, 1e-5, 1e-6, 1e-7],
    "rk4": [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10],
}

# §3 1D spring along x (no gravity): pinned point at the origin, 0.1 kg on a 10 N/m spring of rest length 1 m,
# released at rest stretched by 0.2 m. ω₀ = 10 rad/s, critical damping μ_c = 2√(km) = 2 N·s/m.
SPRING_MASS, SPRING_K, SPRING_REST, SPRING_STRETCH = 0.1, 10.0, 1.0, 0.2
OMEGA0 = math.sqrt(SPRING_K / SPRING_MASS)
ENERGY_DT, ENERGY_T = 0.002, 4.0  # ω₀Δt = 0.02
DAMPED_MU, DAMPED_DT, DAMPED_T = 0.2, 0.01, 5.0  # ζ = 0.1, threshold μ/k = 0.02 s
THRESHOLD_DEMO_T = 10.0
THRESHOLD_DEMO_FACTORS = (0.9, 1.1)

# Threshold bisection: released stretched by 1 mm so that even a growing run stays linear (it is stopped
# once the stretch exceeds 0.1 m); "stable" means the largest energy over the last quarter of the run is
# not above the largest energy over the quarter before (both quarters span many periods near h*).
CRITICAL_DAMPING = 2 * math.sqrt(SPRING_K * SPRING_MASS)
THRESHOLD_MUS = [float(CRITICAL_DAMPING * 10**e) for e in np.linspace(-1.0, 1.0, 11)]  # ζ = 0.1 … 10
ROUND_OFF_ENERGY = 1e-16
THRESHOLD_STRETCH = 1e-3
THRESHOLD_RUN_STEPS = 1200
THRESHOLD_BRACKET = (1e-3, 1.0)
THRESHOLD_BISECTIONS = 13

# Step doubling: a stiff damped spring pendulum (ω = 100 rad/s radially, ζ = 0.1) released stretched by
# 0.17 m: the radial vibration dies out in about half a second, then the pendulum swings smoothly.
SD_MASS, SD_K, SD_MU, SD_REST, SD_START, SD_T = 0.1, 1000.0, 2.0, 1.0, (0.6, -1.0, 0.0), 3.0
SD_BASE, SD_E_MAX, SD_FIRST_STEP = "explicit_euler", 1e-4, 1e-3


# ----------------------------------------------------------------------------------------------------------------
# Small helpers
# ----------------------------------------------------------------------------------------------------------------


def _parallel(fn: Callable[[Any], Any], items: Iterable[Any]) -> list[Any]:
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        return list(pool.map(fn, items))


def _simulation(system: Any, integrator: str, dt: float, gravity: Any = None, **options: Any) -> ressort.Simulation:
    if integrator == "rk45" and "adaptive" not in options:
        options["adaptive"] = False
    if integrator == "implicit_euler":
        options.setdefault("cg_tolerance", 1e-12)
    return ressort.Simulation(
        system, integrator=integrator, dt=dt, gravity=gravity, check_energy=False, threads=1, **options
    )


def _fixed_steps(sim: ressort.Simulation, n_steps: int) -> None:
    """Takes exactly ``n_steps`` steps of ``sim.dt``.

    ``Simulation.advance`` treats ``rk45`` as adaptive even with ``adaptive=False`` and would take one step
    over the whole interval, so fixed-step Dormand–Prince is driven by ``step()``.
    """
    if sim.integrator == "rk45":
        for _ in range(n_steps):
            sim.step()
    else:
        sim.advance(sim.time + n_steps * sim.dt)


def _fit_slope(x: Iterable[float], y: Iterable[float]) -> float:
    slope, _ = np.polyfit(np.log(np.asarray(list(x))), np.log(np.asarray(list(y))), 1)
    return float(slope)


def _save(fig: Figure, path: pathlib.Path) -> str:
    fig.savefig(path, dpi=DPI)
    return path.name


def _pinned_spring(start, mass: float, stiffness: float, rest: float, damping: float = 0.0) -> ressort.SpringNetwork:
    """One point of mass `mass` at `start` on a spring from a pinned point at the origin."""
    return ressort.SpringNetwork(
        [[0.0, 0.0, 0.0], list(start)],
        [[0, 1]],
        mass=mass,
        stiffness=stiffness,
        damping=damping,
        rest_lengths=rest,
        pins=[0],
    )


def _spring_1d(stretch: float, damping: float = 0.0) -> ressort.SpringNetwork:
    return _pinned_spring([SPRING_REST + stretch, 0.0, 0.0], SPRING_MASS, SPRING_K, SPRING_REST, damping)


def _record_spring(integrator: str, dt: float, n_steps: int, damping: float) -> dict[str, np.ndarray]:
    """Runs the 1D spring and records time, stretch, velocity and total energy after every step."""
    sim = _simulation(_spring_1d(SPRING_STRETCH, damping), integrator, dt, gravity=NO_GRAVITY)
    t, d, v, e = (np.empty(n_steps + 1) for _ in range(4))
    for k in range(n_steps + 1):
        if k:
            sim.step()
        t[k] = sim.time
        d[k] = sim.positions()[1, 0] - SPRING_REST
        v[k] = sim.velocities()[1, 0]
        e[k] = sim.energy()["total"]
    return {"t": t, "d": d, "v": v, "e": e}


def _exact_spring(t: np.ndarray, damping: float) -> tuple[np.ndarray, np.ndarray]:
    """Stretch and energy of ``m d'' = −k d − μ d'`` released at rest (underdamped)."""
    gamma = damping / (2 * SPRING_MASS)
    wd = math.sqrt(OMEGA0**2 - gamma**2)
    decay = np.exp(-gamma * t)
    d = SPRING_STRETCH * decay * (np.cos(wd * t) + gamma / wd * np.sin(wd * t))
    v = -SPRING_STRETCH * OMEGA0**2 / wd * decay * np.sin(wd * t)
    return d, 0.5 * SPRING_K * d**2 + 0.5 * SPRING_MASS * v**2


def analytic_threshold(mu: float, k: float = SPRING_K, m: float = SPRING_MASS) -> float:
    """Largest stable step of explicit Euler on ``m x'' = −k x − μ x'`` [s]."""
    gamma, w0_sq = mu / (2 * m), k / m
    if gamma * gamma <= w0_sq:
        return mu / k
    return 2.0 / (gamma + math.sqrt(gamma * gamma - w0_sq))


# ----------------------------------------------------------------------------------------------------------------
# 1. Free fall
# ----------------------------------------------------------------------------------------------------------------


FORMS = {
    "explicit": "x_k = x0 + k dt v0 + k(k-1)/2 dt^2 g",
    "implicit": "x_k = x0 + k dt v0 + k(k+1)/2 dt^2 g",
    "exact": "x_k = x0 + k dt v0 + (k dt)^2/2 g",
}


def _free_fall(out_dir: pathlib.Path) -> dict[str, Any]:
    x0, v0, g = np.array(FALL_X0), np.array(FALL_V0), np.array([0.0, -G, 0.0])
    dt, n = FALL_DT, FALL_STEPS
    k = np.arange(n + 1)[:, None]
    closed = {
        "explicit": x0 + k * dt * v0 + k * (k - 1) / 2 * dt**2 * g,
        "implicit": x0 + k * dt * v0 + k * (k + 1) / 2 * dt**2 * g,
        "exact": x0 + k * dt * v0 + (k * dt) ** 2 / 2 * g,
    }
    expected = {
        "explicit_euler": "explicit",
        "symplectic_euler": "implicit",
        "implicit_euler": "implicit",
        "midpoint": "exact",
        "rk4": "exact",
        "rk45": "exact",
    }

    def trajectory(system: Any, integrator: str) -> np.ndarray:
        sim = _simulation(system, integrator, dt)
        points = [sim.positions()[0].copy()]
        for _ in range(n):
            sim.step()
            points.append(sim.positions()[0].copy())
        return np.array(points)

    paths = {name: trajectory(ressort.Particles([FALL_X0], 1.0, velocities=[FALL_V0]), name) for name in expected}
    # The lecture's matrix form U' = AU + b, A = [[0, I], [0, 0]], b = (0, g): the same closed forms.
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    b = np.concatenate([np.zeros(3), g])
    linear = {
        name: trajectory(ressort.LinearSystem(a, b, [FALL_X0], velocities=[FALL_V0]), name)
        for name in ("explicit_euler", "implicit_euler", "midpoint")
    }
    errors = {name: float(np.abs(p - closed[expected[name]]).max()) for name, p in paths.items()}
    errors_linear = {name: float(np.abs(p - closed[expected[name]]).max()) for name, p in linear.items()}
    gap = {name: float(p[-1, 1] - closed["exact"][-1, 1]) for name, p in paths.items()}

    fig = Figure(figsize=(13, 5.6), layout="constrained")
    ax, ax_gap = fig.subplots(1, 2, width_ratios=[1.35, 1])
    ts = np.linspace(0.0, n * dt, 200)
    parabola = x0 + ts[:, None] * v0 + ts[:, None] ** 2 / 2 * g
    ax.plot(parabola[:, 0], parabola[:, 1], color=COLOR["exact"], lw=2, label="exact parabola")
    shown = [("explicit_euler", "above"), ("implicit_euler", "below"), ("midpoint", "on the parabola")]
    for name, where in shown:
        p = paths[name]
        ax.plot(
            p[:, 0],
            p[:, 1],
            color=COLOR[name],
            marker=MARKER[name],
            ms=6,
            lw=1.2,
            ls="--",
            label=f"{LABEL[name]} ({where})",
        )
    ax.set_title(f"Free fall from 5 m, thrown at v₀ = 2 m/s horizontally: Δt = {dt} s, {n} steps")
    ax.set_xlabel("horizontal position x [m]")
    ax.set_ylabel("height y [m]")
    ax.legend(loc="lower left")
    ax.grid(alpha=0.3)
    ax.text(
        0.98,
        0.97,
        "closed forms (g = −9.81 ŷ m/s²):\n"
        "explicit Euler:  $x_k = x_0 + k\\Delta t\\, v_0 + \\frac{k(k-1)}{2}\\Delta t^2 g$\n"
        "implicit Euler:  $x_k = x_0 + k\\Delta t\\, v_0 + \\frac{k(k+1)}{2}\\Delta t^2 g$\n"
        "midpoint (RK2):  $x_k = x_0 + k\\Delta t\\, v_0 + \\frac{(k\\Delta t)^2}{2} g$  (exact)\n"
        f"engine vs closed form: max error ≤ {max(errors.values()):.1e} m",
        transform=ax.transAxes,
        ha="right",
        va="top",
        multialignment="left",
        fontsize=9.5,
        bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.9},
    )
    kk = np.arange(n + 1)
    for name in ("explicit_euler", "implicit_euler", "midpoint"):
        ax_gap.plot(
            kk,
            paths[name][:, 1] - closed["exact"][:, 1],
            color=COLOR[name],
            marker=MARKER[name],
            ls="",
            ms=7,
            label=LABEL[name],
        )
    ax_gap.plot(kk, kk / 2 * dt**2 * G, color=COLOR["explicit_euler"], lw=1, label="+k/2 Δt² |g|  (order 1)")
    ax_gap.plot(kk, -kk / 2 * dt**2 * G, color=COLOR["implicit_euler"], lw=1, label="−k/2 Δt² |g|")
    ax_gap.axhline(0.0, color=COLOR["exact"], lw=1)
    ax_gap.set_title("Height error y_k − y(kΔt) = ±(k/2) Δt² |g|\n= ±(t/2) |g| Δt at t = kΔt: first order in Δt")
    ax_gap.set_xlabel("step k (t = k · 0.1 s)")
    ax_gap.set_ylabel("height error [m]")
    ax_gap.legend(loc="upper left")
    ax_gap.grid(alpha=0.3)
    _save(fig, out_dir / "free_fall.png")
    return {
        "figure": "free_fall.png",
        "dt": dt,
        "steps": n,
        "x0": list(FALL_X0),
        "v0": list(FALL_V0),
        "closed_form": {name: FORMS[form] for name, form in expected.items()},
        "closed_form_max_error": errors,
        "closed_form_max_error_linear_system": errors_linear,
        "final_height_gap_to_exact": gap,
        "predicted_final_gap": {"explicit_euler": n / 2 * dt**2 * G, "implicit_euler": -n / 2 * dt**2 * G},
    }


# ----------------------------------------------------------------------------------------------------------------
# 2. Convergence
# ----------------------------------------------------------------------------------------------------------------


def _pendulum() -> ressort.SpringNetwork:
    return _pinned_spring(PEND_START, PEND_MASS, PEND_K, PEND_REST)


def _pendulum_run(job: tuple[str, int, dict[str, Any]]) -> tuple[np.ndarray, int]:
    integrator, n, options = job
    sim = _simulation(_pendulum(), integrator, PEND_T / n if n else PEND_T, **options)
    if n:
        _fixed_steps(sim, n)
    else:
        sim.advance(PEND_T)
    return sim.positions()[1].copy(), int(sim.stats()["function_evaluations"])


def _convergence(out_dir: pathlib.Path) -> dict[str, Any]:
    jobs: list[tuple[str, int, dict[str, Any]]] = [("rk4", REFERENCE_STEPS, {})]
    jobs += [(name, n, {}) for name, ns in CONVERGENCE_STEPS.items() for n in ns]
    adaptive = [("rk45", 0, {"adaptive": True, "rtol": r, "atol": 1e-2 * r}) for r in RK45_RTOLS]
    adaptive += [
        ("step_doubling", 0, {"base": base, "e_max": e, "first_step": 1e-3})
        for base, es in STEP_DOUBLING_E_MAX.items()
        for e in es
    ]
    results = _parallel(_pendulum_run, [*jobs, *adaptive])
    reference = results[0][0]
    runs = dict(zip([(j[0], j[1]) for j in jobs[1:]], results[1 : len(jobs)], strict=True))

    schemes: dict[str, Any] = {}
    for name, ns in CONVERGENCE_STEPS.items():
        dts = [PEND_T / n for n in ns]
        errs = [float(np.linalg.norm(runs[(name, n)][0] - reference)) for n in ns]
        evals = [runs[(name, n)][1] for n in ns]
        schemes[name] = {
            "dt": dts,
            "error": errs,
            "function_evaluations": evals,
            "slope": _fit_slope(dts, errs),
            "expected_order": EXPECTED_ORDER[name],
            "final_error": errs[-1],
        }
    work: dict[str, Any] = {}
    for job, (x, evals) in zip(adaptive, results[len(jobs) :], strict=True):
        key = "rk45_adaptive" if job[0] == "rk45" else f"step_doubling_{job[2]['base']}"
        entry = work.setdefault(
            key,
            {
                "parameter": "rtol" if job[0] == "rk45" else "e_max",
                "values": [],
                "error": [],
                "function_evaluations": [],
            },
        )
        entry["values"].append(job[2].get("rtol", job[2].get("e_max")))
        entry["error"].append(float(np.linalg.norm(x - reference)))
        entry["function_evaluations"].append(evals)

    fig = Figure(figsize=(14, 7.5), layout="constrained")
    ax, ax_work = fig.subplots(1, 2)
    for name, s in schemes.items():
        dts, errs = np.array(s["dt"]), np.array(s["error"])
        ax.loglog(
            dts,
            errs,
            color=COLOR[name],
            marker=MARKER[name],
            ms=6,
            label=f"{LABEL[name]}: slope {s['slope']:.2f} (order {s['expected_order']})",
        )
        ax_work.loglog(
            s["function_evaluations"], errs, color=COLOR[name], marker=MARKER[name], ms=5, lw=1, label=LABEL[name]
        )
    # Guide triangles: Δt^p through the middle point of each first-order / higher-order family.
    for p, name in ((1, "explicit_euler"), (2, "midpoint"), (4, "rk4"), (5, "rk45")):
        dts = np.array(schemes[name]["dt"])
        mid = len(dts) // 2
        e_mid = schemes[name]["error"][mid]
        guide = e_mid * (dts / dts[mid]) ** p
        ax.loglog(dts, guide * 0.3, color="0.5", lw=0.8, ls=":")
        ax.annotate(
            f"$\\propto\\Delta t^{p}$", (dts[-1], guide[-1] * 0.3), fontsize=9, color="0.35", ha="right", va="top"
        )
    for key, w in work.items():
        ax_work.loglog(
            w["function_evaluations"],
            w["error"],
            color=COLOR[key],
            marker=MARKER[key],
            ms=7,
            lw=1.5,
            ls="--",
            label=LABEL[key],
        )
    ax.set_title(f"Error at T = {PEND_T:g} s against the time step")
    ax.set_xlabel("time step Δt [s]")
    ax.set_ylabel("position error ‖x(T) − x_ref(T)‖ [m]")
    ax.legend(
        loc="upper center",
        bbox_to_anchor=(0.5, -0.11),
        ncol=2,
        fontsize=9,
        title="fitted log–log slope",
        title_fontsize=9,
    )
    ax.grid(alpha=0.3, which="both")
    fig.suptitle(
        f"Elastic pendulum: pinned point + {PEND_MASS} kg on a spring k = {PEND_K:g} N/m, rest length "
        f"{PEND_REST:g} m, released at rest from (1.2, 0, 0) m under gravity; reference: RK4 with "
        "Δt = 2⁻¹⁵ s",
        fontsize=11,
    )
    ax_work.set_title("Same errors against the cost, adaptive schemes included")
    ax_work.set_xlabel("function evaluations over [0, T] (force evaluations)")
    ax_work.set_ylabel("position error ‖x(T) − x_ref(T)‖ [m]")
    ax_work.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2, fontsize=8.5)
    ax_work.grid(alpha=0.3, which="both")
    _save(fig, out_dir / "convergence.png")
    return {
        "figure": "convergence.png",
        "problem": {
            "mass": PEND_MASS,
            "stiffness": PEND_K,
            "rest_length": PEND_REST,
            "start": list(PEND_START),
            "T": PEND_T,
            "error": "euclidean norm of the free point's position error at T [m]",
        },
        "reference": {"integrator": "rk4", "dt": PEND_T / REFERENCE_STEPS, "position": [float(c) for c in reference]},
        "slopes": {name: s["slope"] for name, s in schemes.items()},
        "final_errors": {name: s["final_error"] for name, s in schemes.items()},
        "final_errors_dt": {name: s["dt"][-1] for name, s in schemes.items()},  # the smallest Δt of each scheme
        "schemes": schemes,
        "adaptive": work,
    }


# ----------------------------------------------------------------------------------------------------------------
# 3. Undamped spring energy
# ----------------------------------------------------------------------------------------------------------------


def _spring_energy(out_dir: pathlib.Path) -> dict[str, Any]:
    n = round(ENERGY_T / ENERGY_DT)
    runs = dict(zip(FIXED_STEP, _parallel(lambda s: _record_spring(s, ENERGY_DT, n, 0.0), FIXED_STEP), strict=True))
    e0 = runs["rk4"]["e"][0]
    ratio = {name: float(r["e"][-1] / e0) for name, r in runs.items()}
    band = {name: [float(r["e"].min() / e0), float(r["e"].max() / e0)] for name, r in runs.items()}
    # Per-step amplification of the energy predicted by the linear analysis: 1 + (ωΔt)² and 1/(1 + (ωΔt)²).
    z2 = (OMEGA0 * ENERGY_DT) ** 2
    predicted = {"explicit_euler": (1 + z2) ** n, "implicit_euler": (1 + z2) ** -n}

    fig = Figure(figsize=(14, 9), layout="constrained")
    ax_e, ax_zoom, ax_x = fig.subplots(3, 1, height_ratios=[1.3, 1, 1], sharex=True)
    t_exact = np.linspace(0, ENERGY_T, 2000)
    for name, r in runs.items():
        lw = 2.2 if name in ("explicit_euler", "implicit_euler", "symplectic_euler", "rk4") else 1.2
        label = f"{LABEL[name]}: {ratio[name]:.4f}"
        if name in predicted:
            power = "k" if name == "explicit_euler" else "−k"
            label += f"\n  (predicted (1 + (ωΔt)²)^{power} = {predicted[name]:.4f}, k = {n})"
        ax_e.plot(r["t"], r["e"] / e0, color=COLOR[name], lw=lw, label=label)
        ax_zoom.plot(r["t"], r["e"] / e0, color=COLOR[name], lw=1.4, label=LABEL[name])
        ax_x.plot(r["t"], r["d"] * 100, color=COLOR[name], lw=1.1, label=LABEL[name])
    ax_e.axhline(1.0, color=COLOR["exact"], lw=1, ls="--", label="exact: E = E₀")
    ax_zoom.axhline(1.0, color=COLOR["exact"], lw=1, ls="--")
    ax_zoom.set_ylim(1 - 0.02, 1 + 0.02)
    exact_d, _ = _exact_spring(t_exact, 0.0)
    ax_x.plot(t_exact, exact_d * 100, color=COLOR["exact"], lw=1, ls="--", label="exact")
    ax_e.set_title(
        f"Undamped spring (k = {SPRING_K:g} N/m, m = {SPRING_MASS} kg, ω = {OMEGA0:g} rad/s), "
        f"Δt = {ENERGY_DT} s (ωΔt = {OMEGA0 * ENERGY_DT:g}): total energy"
    )
    ax_e.set_ylabel("total energy E / E₀")
    ax_e.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, title="E(T)/E₀ at T = 4 s", title_fontsize=9)
    ax_zoom.set_title("Zoom around E₀: symplectic Euler oscillates within ±ωΔt/2 but does not drift")
    ax_zoom.set_ylabel("E / E₀")
    ax_zoom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    ax_x.set_title("Position: explicit Euler's amplitude grows, implicit Euler's shrinks")
    ax_x.set_xlabel("time t [s]")
    ax_x.set_ylabel("stretch x − L₀ [cm]")
    ax_x.legend(
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=9,
        title="symplectic Euler, midpoint,\nRK4 and RK45 lie on the exact curve",
        title_fontsize=8.5,
    )
    for a in (ax_e, ax_zoom, ax_x):
        a.grid(alpha=0.3)
    _save(fig, out_dir / "spring_energy.png")
    return {
        "figure": "spring_energy.png",
        "dt": ENERGY_DT,
        "T": ENERGY_T,
        "omega_dt": OMEGA0 * ENERGY_DT,
        "energy_ratio": ratio,
        "energy_ratio_min_max": band,
        "predicted_energy_ratio": {k: float(v) for k, v in predicted.items()},
    }


# ----------------------------------------------------------------------------------------------------------------
# 4. Damped spring
# ----------------------------------------------------------------------------------------------------------------


def _damped_spring(out_dir: pathlib.Path) -> dict[str, Any]:
    n = round(DAMPED_T / DAMPED_DT)
    h_star = analytic_threshold(DAMPED_MU)
    jobs: list[tuple[str, float, int]] = [(name, DAMPED_DT, n) for name in FIXED_STEP]
    jobs += [("explicit_euler", f * h_star, round(THRESHOLD_DEMO_T / (f * h_star))) for f in THRESHOLD_DEMO_FACTORS]
    results = _parallel(lambda j: _record_spring(j[0], j[1], j[2], DAMPED_MU), jobs)
    runs = dict(zip(FIXED_STEP, results[: len(FIXED_STEP)], strict=True))
    demos = results[len(FIXED_STEP) :]
    t_exact = np.linspace(0, max(DAMPED_T, THRESHOLD_DEMO_T), 4000)
    exact_d, exact_e = _exact_spring(t_exact, DAMPED_MU)
    e0 = exact_e[0]
    _, exact_end = _exact_spring(np.array([DAMPED_T]), DAMPED_MU)
    ratio = {name: float(r["e"][-1] / e0) for name, r in runs.items()}

    fig = Figure(figsize=(14, 9.5), layout="constrained")
    ax_e, ax_demo = fig.subplots(2, 1)
    sel = t_exact <= DAMPED_T
    ax_e.semilogy(
        t_exact[sel],
        exact_e[sel] / e0,
        color=COLOR["exact"],
        lw=2.5,
        ls="--",
        label=f"exact: E(T)/E₀ = {exact_end[0] / e0:.2e}",
    )
    for name, r in runs.items():
        ax_e.semilogy(r["t"], r["e"] / e0, color=COLOR[name], lw=1.3, label=f"{LABEL[name]}: {ratio[name]:.2e}")
    ax_e.set_title(
        f"Damped spring (k = {SPRING_K:g} N/m, m = {SPRING_MASS} kg, μ = {DAMPED_MU} N·s/m, ζ = "
        f"{DAMPED_MU / (2 * math.sqrt(SPRING_K * SPRING_MASS)):.2f}), Δt = {DAMPED_DT} s = h*/2: "
        "energy"
    )
    ax_e.set_xlabel("time t [s]")
    ax_e.set_ylabel("total energy E / E₀ (log)")
    ax_e.legend(loc="lower left", fontsize=9, ncol=2, title="E(T)/E₀ at T = 5 s", title_fontsize=9)
    ax_e.text(
        0.99,
        0.97,
        "explicit Euler damps too little, implicit Euler too much;\n"
        "midpoint, RK4, RK45 and symplectic Euler follow the exact decay",
        transform=ax_e.transAxes,
        ha="right",
        va="top",
        multialignment="left",
        fontsize=9.5,
        bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.9},
    )
    ax_e.grid(alpha=0.3, which="both")
    demo_out = []
    styles = {THRESHOLD_DEMO_FACTORS[0]: ("tab:cyan", "stable"), THRESHOLD_DEMO_FACTORS[1]: ("tab:red", "UNSTABLE")}
    for f, r in zip(THRESHOLD_DEMO_FACTORS, demos, strict=True):
        color, word = styles[f]
        er = float(r["e"][-1] / e0)
        ax_demo.plot(
            r["t"],
            r["d"] * 100,
            color=color,
            lw=1.1,
            label=f"explicit Euler, Δt = {f:g} h* = {f * h_star * 1e3:.1f} ms ({word}): E(10 s)/E₀ = {er:.3g}",
        )
        demo_out.append({"dt": f * h_star, "factor": f, "energy_ratio": er, "grows": bool(er > 1.0)})
    ax_demo.plot(t_exact, exact_d * 100, color=COLOR["exact"], lw=1.2, ls="--", label="exact")
    ax_demo.set_title(
        f"Explicit Euler at its stability threshold h* = μ/k = {h_star * 1e3:.0f} ms: "
        "just below it decays (far slower than the exact motion), just above it grows"
    )
    ax_demo.set_xlabel("time t [s]")
    ax_demo.set_ylabel("stretch x − L₀ [cm]")
    ax_demo.legend(loc="upper left", fontsize=9)
    ax_demo.grid(alpha=0.3)
    _save(fig, out_dir / "damped_spring.png")
    return {
        "figure": "damped_spring.png",
        "damping": DAMPED_MU,
        "dt": DAMPED_DT,
        "T": DAMPED_T,
        "energy_ratio": ratio,
        "exact_energy_ratio": float(exact_end[0] / e0),
        "threshold": h_star,
        "explicit_euler_near_threshold": demo_out,
    }


# ----------------------------------------------------------------------------------------------------------------
# 5. Stability threshold of explicit Euler
# ----------------------------------------------------------------------------------------------------------------


def _explicit_euler_stable(mu: float, dt: float) -> bool:
    """Whether explicit Euler at ``dt`` keeps the energy of the damped spring from growing."""
    sim = _simulation(_spring_1d(THRESHOLD_STRETCH, mu), "explicit_euler", dt, gravity=NO_GRAVITY)
    n = THRESHOLD_RUN_STEPS
    quarter = n // 4
    energy = np.empty(n)
    limit = 100 * THRESHOLD_STRETCH
    for k in range(n):
        try:
            sim.step()
        except ressort.StepError:
            return False
        d = sim.positions()[1, 0] - SPRING_REST
        if abs(d) > limit:
            return False
        v = sim.velocities()[1, 0]
        energy[k] = 0.5 * SPRING_K * d * d + 0.5 * SPRING_MASS * v * v
    last, before = energy[-quarter:].max(), energy[-2 * quarter : -quarter].max()
    # A run that decayed to round-off (x is stored near 1 m, so its stretch is quantised at ~1e-16 m) is
    # stable whatever the noise does.
    return bool(last <= before or last <= ROUND_OFF_ENERGY * energy[0])


def _measure_threshold(mu: float) -> dict[str, Any]:
    lo, hi = THRESHOLD_BRACKET
    for _ in range(THRESHOLD_BISECTIONS):
        mid = math.sqrt(lo * hi)
        if _explicit_euler_stable(mu, mid):
            lo = mid
        else:
            hi = mid
    measured = math.sqrt(lo * hi)
    analytic = analytic_threshold(mu)
    zeta = mu / CRITICAL_DAMPING
    return {
        "mu": mu,
        "zeta": zeta,
        "regime": "underdamped" if zeta < 1 else "overdamped" if zeta > 1 else "critical",
        "measured": measured,
        "analytic": analytic,
        "relative_difference": (measured - analytic) / analytic,
        "bracket": [lo, hi],
    }


def _stability_threshold(out_dir: pathlib.Path) -> dict[str, Any]:
    points = _parallel(_measure_threshold, THRESHOLD_MUS)
    mu_c = CRITICAL_DAMPING
    mus = np.geomspace(THRESHOLD_MUS[0] / 1.5, THRESHOLD_MUS[-1] * 1.5, 400)
    under, over = mus[mus <= mu_c], mus[mus >= mu_c]

    curve = np.array([analytic_threshold(m) for m in mus])
    worst = max(abs(p["relative_difference"]) for p in points)
    measured_mu = [p["mu"] for p in points]

    fig = Figure(figsize=(11, 8.5), layout="constrained")
    ax, ax_rel = fig.subplots(2, 1, sharex=True, height_ratios=[3, 1])
    ax.fill_between(mus, curve, 1.0, color="tab:red", alpha=0.10, lw=0)
    ax.fill_between(mus, 1e-3, curve, color="tab:blue", alpha=0.10, lw=0)
    ax.loglog(under, under / SPRING_K, color="tab:blue", lw=2.2, label="analytic, underdamped: h* = μ/k")
    ax.loglog(
        over,
        [analytic_threshold(m) for m in over],
        color="tab:green",
        lw=2.2,
        label="analytic, overdamped: h* = 2 / (γ + √(γ² − ω₀²))",
    )
    ax.loglog(
        mus[mus >= mu_c],
        mus[mus >= mu_c] / SPRING_K,
        color="tab:blue",
        lw=0.9,
        ls=":",
        label="μ/k continued (no longer the threshold)",
    )
    ax.loglog(
        measured_mu,
        [p["measured"] for p in points],
        "o",
        color="tab:red",
        ms=9,
        mfc="none",
        mew=2,
        label="measured: largest Δt whose energy does not grow\n(bisection over Δt, 13 halvings of the bracket)",
    )
    ax.axvline(mu_c, color="0.4", ls="--", lw=1)
    ax.text(mu_c * 1.05, 2.0e-3, f"critical damping\nμ_c = 2√(km) = {mu_c:g} N·s/m", fontsize=9, color="0.3")
    ax.text(6.0, 0.25, "UNSTABLE\n(amplitude grows)", fontsize=12, color="tab:red", ha="center")
    ax.text(0.35, 3.0e-3, "STABLE", fontsize=12, color="tab:blue", ha="center")
    ax.set_title(
        f"Stability threshold of explicit Euler on m x'' = −k x − μ x' (k = {SPRING_K:g} N/m, "
        f"m = {SPRING_MASS} kg, ω₀ = {OMEGA0:g} rad/s)"
    )
    ax.set_ylabel("largest stable time step h* [s]")
    ax.set_ylim(1.5e-3, 0.6)
    ax.set_xlim(mus[0], mus[-1])
    ax.legend(loc="upper left", fontsize=9.5)
    ax.grid(alpha=0.3, which="both")
    ax_rel.semilogx(
        measured_mu, [100 * p["relative_difference"] for p in points], "o-", color="tab:red", mfc="none", mew=2
    )
    ax_rel.axhline(0.0, color="black", lw=1)
    ax_rel.axvline(mu_c, color="0.4", ls="--", lw=1)
    ax_rel.set_ylim(-1.0, 1.0)
    ax_rel.set_title(
        f"(measured − analytic) / analytic: largest |difference| {100 * worst:.2f} % "
        "(at critical damping the double eigenvalue grows linearly at h*)",
        fontsize=10,
    )
    ax_rel.set_xlabel("damping coefficient μ [N·s/m]  (log; γ = μ/2m, ω₀² = k/m)")
    ticks = [0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0]
    ax_rel.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax_rel.set_ylabel("relative difference [%]")
    ax_rel.grid(alpha=0.3, which="both")
    _save(fig, out_dir / "stability_threshold.png")
    return {
        "figure": "stability_threshold.png",
        "stiffness": SPRING_K,
        "mass": SPRING_MASS,
        "critical_damping": mu_c,
        "criterion": f"max energy over the last {THRESHOLD_RUN_STEPS // 4} of {THRESHOLD_RUN_STEPS} steps "
        "<= max energy over the quarter before",
        "points": points,
        "max_relative_difference": worst,
    }


# ----------------------------------------------------------------------------------------------------------------
# 6. Step doubling
# ----------------------------------------------------------------------------------------------------------------


def _stiff_pendulum() -> ressort.SpringNetwork:
    return _pinned_spring(SD_START, SD_MASS, SD_K, SD_REST, SD_MU)


def _step_doubling(out_dir: pathlib.Path) -> dict[str, Any]:
    sim = _simulation(_stiff_pendulum(), "step_doubling", SD_T, base=SD_BASE, e_max=SD_E_MAX, first_step=SD_FIRST_STEP)
    sim.advance(SD_T)
    log = np.asarray(sim.step_log())
    stats = sim.stats()
    t, dt, err, accepted = log[:, 0], log[:, 1], log[:, 2], log[:, 3] > 0.5
    ratio = dt[1:] / dt[:-1]
    halving = np.flatnonzero(np.isclose(ratio, 0.5, rtol=1e-9)) + 1
    doubling = np.flatnonzero(np.isclose(ratio, 2.0, rtol=1e-9)) + 1
    e_min = SD_E_MAX / 2 ** (1 + 2)  # the engine's default for an order-1 base: e_max / 2^(p+2)

    # The motion itself, from an accurate adaptive run sampled every 5 ms.
    ref = _simulation(_stiff_pendulum(), "rk45", 0.005, adaptive=True, rtol=1e-9, atol=1e-12)
    times, stretch, angle = [0.0], [], []

    def sample() -> None:
        p = ref.positions()[1]
        stretch.append(np.linalg.norm(p) - SD_REST)
        angle.append(math.degrees(math.atan2(p[0], -p[1])))

    sample()
    while ref.time < SD_T - 1e-12:
        ref.step()
        times.append(ref.time)
        sample()
    h_star = analytic_threshold(SD_MU, SD_K, SD_MASS)

    fig = Figure(figsize=(14, 10), layout="constrained")
    ax_m, ax_dt, ax_err = fig.subplots(3, 1, sharex=True, height_ratios=[1, 1.4, 1])
    ax_m.plot(times, np.array(stretch) * 100, color="tab:blue", lw=1.2, label="spring stretch l − L₀ [cm]")
    ax_m.plot(times, angle, color="tab:orange", lw=1.8, label="pendulum angle from vertical [°]")
    ax_m.set_title(
        f"Stiff damped spring pendulum (k = {SD_K:g} N/m, μ = {SD_MU:g} N·s/m, m = {SD_MASS} kg): "
        "fast radial vibration that dies out, then a smooth swing"
    )
    ax_m.set_ylabel("stretch [cm] / angle [°]")
    ax_m.legend(loc="upper right", fontsize=9)
    ax_m.grid(alpha=0.3)

    ax_dt.semilogy(t[accepted], dt[accepted], ".", color="tab:green", ms=3, label=f"accepted step ({accepted.sum()})")
    ax_dt.semilogy(
        t[~accepted],
        dt[~accepted],
        "x",
        color="tab:red",
        ms=6,
        mew=1.5,
        label=f"rejected step, e > E_max, Δt halved ({(~accepted).sum()})",
    )
    ax_dt.semilogy(
        t[doubling],
        dt[doubling],
        "^",
        color="tab:purple",
        ms=4,
        mfc="none",
        label=f"doubled after e < E_min ({len(doubling)})",
    )
    ax_dt.axhline(h_star, color="0.3", ls="--", lw=1)
    ax_dt.text(
        0.02 * SD_T,
        h_star * 1.15,
        f"explicit Euler stability limit of the radial mode h* = μ/k = {h_star * 1e3:.0f} ms",
        fontsize=9,
        color="0.3",
    )
    ax_dt.text(
        0.36,
        0.06,
        "fast transient: small steps, halved whenever e > E_max.\n"
        "smooth swing: Δt doubles while e < E_min, up to 4 ms. But 4 ms > h*: the radial mode, damped out\n"
        "by then, regrows under explicit Euler until e > E_max, and Δt falls back to h* = 2 ms (stiffness).",
        transform=ax_dt.transAxes,
        fontsize=9,
        va="bottom",
        ha="left",
        multialignment="left",
        bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.9},
    )
    ax_dt.set_title(
        f"Step doubling around {LABEL[SD_BASE]} (E_max = {SD_E_MAX:g}, E_min = E_max/8 = {e_min:g}): step size"
    )
    ax_dt.set_ylabel("time step Δt [s] (log)")
    ax_dt.legend(loc="center right", fontsize=9)
    ax_dt.grid(alpha=0.3, which="both")

    ax_err.semilogy(t[accepted], err[accepted], ".", color="tab:green", ms=3, label="accepted")
    ax_err.semilogy(t[~accepted], err[~accepted], "x", color="tab:red", ms=6, mew=1.5, label="rejected")
    ax_err.axhline(SD_E_MAX, color="tab:red", lw=1, ls="--", label="E_max: halve Δt and retry above")
    ax_err.axhline(e_min, color="tab:purple", lw=1, ls="--", label="E_min: double Δt below")
    ax_err.set_title("Error estimate e = ‖u₁ − u₂‖∞ (one Δt step against two Δt/2 steps, 3 evaluations per step)")
    ax_err.set_xlabel("time t [s]")
    ax_err.set_ylabel("e [m, m/s] (log)")
    ax_err.set_ylim(max(err[err > 0].min(), SD_E_MAX * 1e-5), err.max() * 3)
    ax_err.legend(loc="lower right", fontsize=9, ncol=2)
    ax_err.grid(alpha=0.3, which="both")
    _save(fig, out_dir / "step_doubling.png")
    return {
        "figure": "step_doubling.png",
        "base": SD_BASE,
        "e_max": SD_E_MAX,
        "e_min": e_min,
        "T": SD_T,
        "accepted": int(accepted.sum()),
        "rejected": int((~accepted).sum()),
        "halvings": len(halving),
        "doublings": len(doubling),
        "dt_min": float(dt.min()),
        "dt_max": float(dt.max()),
        "dt_min_accepted": float(dt[accepted].min()),
        "dt_max_accepted": float(dt[accepted].max()),
        "function_evaluations": int(stats["function_evaluations"]),
        "stats_steps_accepted": int(stats["steps_accepted"]),
        "stats_steps_rejected": int(stats["steps_rejected"]),
        "explicit_euler_radial_threshold": h_star,
    }


# ----------------------------------------------------------------------------------------------------------------
# Entry point
# ----------------------------------------------------------------------------------------------------------------


def run(out_dir: pathlib.Path) -> dict[str, Any]:
    """Runs the study, writes the six PNGs and ``out_dir / "study.json"``, and returns the same dict."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    result: dict[str, Any] = {"ressort_version": ressort.__version__}
    timings: dict[str, float] = {}
    for key, fn in (
        ("free_fall", _free_fall),
        ("convergence", _convergence),
        ("spring_energy", _spring_energy),
        ("damped_spring", _damped_spring),
        ("stability_threshold", _stability_threshold),
        ("step_doubling", _step_doubling),
    ):
        t0 = time.perf_counter()
        result[key] = fn(out_dir)
        timings[key] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - start
    result["runtime_s"] = timings
    result = json.loads(json.dumps(result))  # plain floats, ints, lists and dicts only
    (out_dir / "study.json").write_text(json.dumps(result, indent=2) + "\n")
    return result
