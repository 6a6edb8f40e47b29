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

Each experiment is a ``compute_*`` function that runs the engine and returns its data (numpy arrays and
floats); ``summary()`` of that data is the experiment's entry of ``study.json``, and the figure is drawn from
the same data by :mod:`ressort.study.plots`. The problems and their closed forms are
:mod:`ressort.study.problems`; the orders and the step-doubling rule come from the engine.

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
from dataclasses import dataclass
from typing import Any

import numpy as np

import ressort
from ressort import _ressort
from ressort.study import plots
from ressort.study.problems import (
    CONVERGENCE_STEPS,
    CRITICAL_DAMPING,
    DAMPED_DT,
    DAMPED_MU,
    DAMPED_T,
    ENERGY_DT,
    ENERGY_T,
    FALL_DT,
    FALL_STEPS,
    FALL_V0,
    FALL_X0,
    FIXED_STEP,
    FORMS,
    NO_GRAVITY,
    OMEGA0,
    PEND_K,
    PEND_MASS,
    PEND_REST,
    PEND_START,
    PEND_T,
    REFERENCE_STEPS,
    RK45_RTOLS,
    ROUND_OFF_ENERGY,
    SD_BASE,
    SD_E_MAX,
    SD_FIRST_STEP,
    SD_K,
    SD_MASS,
    SD_MU,
    SD_REST,
    SD_T,
    SPRING_K,
    SPRING_MASS,
    SPRING_REST,
    SPRING_STRETCH,
    STEP_DOUBLING_E_MAX,
    THRESHOLD_BISECTIONS,
    THRESHOLD_BRACKET,
    THRESHOLD_DEMO_FACTORS,
    THRESHOLD_DEMO_T,
    THRESHOLD_MUS,
    THRESHOLD_RUN_STEPS,
    THRESHOLD_STRETCH,
    G,
    analytic_threshold,
    exact_spring,
    free_fall_closed_forms,
    pendulum,
    spring_1d,
    stiff_pendulum,
)

__all__ = [
    "ConvergenceData",
    "DampedSpringData",
    "FreeFallData",
    "SpringEnergyData",
    "StabilityThresholdData",
    "StepDoublingData",
    "analytic_threshold",
    "compute_convergence",
    "compute_damped_spring",
    "compute_free_fall",
    "compute_spring_energy",
    "compute_stability_threshold",
    "compute_step_doubling",
    "run",
]

WORKERS = 4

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


def _record_spring(integrator: str, dt: float, n_steps: int, damping: float) -> dict[str, np.ndarray]:
    """Runs the 1D spring and records time, stretch, velocity and total energy after every step."""
    sim = _simulation(spring_1d(SPRING_STRETCH, damping), integrator, dt, gravity=NO_GRAVITY)
    t, d, v, e = (np.empty(n_steps + 1) for _ in range(4))
    for k in range(n_steps + 1):
        if k:
            sim.step()
        t[k] = sim.time
        d[k] = sim.positions()[1, 0] - SPRING_REST
        v[k] = sim.velocities()[1, 0]
        e[k] = sim.energy()["total"]
    return {"t": t, "d": d, "v": v, "e": e}


# ----------------------------------------------------------------------------------------------------------------
# 1. Free fall
# ----------------------------------------------------------------------------------------------------------------

# Which closed form of ``FORMS`` each scheme follows on free fall.
FREE_FALL_FORM = {
    "explicit_euler": "explicit",
    "symplectic_euler": "implicit",
    "implicit_euler": "implicit",
    "midpoint": "exact",
    "rk4": "exact",
    "rk45": "exact",
}


@dataclass
class FreeFallData:
    dt: float
    steps: int
    x0: np.ndarray  # (3,) [m]
    v0: np.ndarray  # (3,) [m/s]
    g: np.ndarray  # (3,) [m/s²]
    paths: dict[str, np.ndarray]  # scheme → (steps + 1, 3) positions, a particle in the engine
    paths_linear_system: dict[str, np.ndarray]  # the same from the matrix form U' = AU + b
    closed: dict[str, np.ndarray]  # form of FORMS → (steps + 1, 3) positions
    parabola: np.ndarray  # (200, 3) points of the exact trajectory
    closed_form_max_error: dict[str, float]
    closed_form_max_error_linear_system: dict[str, float]
    final_height_gap_to_exact: dict[str, float]

    def summary(self) -> dict[str, Any]:
        n, dt = self.steps, self.dt
        return {
            "dt": dt,
            "steps": n,
            "x0": list(FALL_X0),
            "v0": list(FALL_V0),
            "closed_form": {name: FORMS[form] for name, form in FREE_FALL_FORM.items()},
            "closed_form_max_error": self.closed_form_max_error,
            "closed_form_max_error_linear_system": self.closed_form_max_error_linear_system,
            "final_height_gap_to_exact": self.final_height_gap_to_exact,
            "predicted_final_gap": {"explicit_euler": n / 2 * dt**2 * G, "implicit_euler": -n / 2 * dt**2 * G},
        }


def compute_free_fall() -> FreeFallData:
    x0, v0, g = np.array(FALL_X0), np.array(FALL_V0), np.array([0.0, -G, 0.0])
    dt, n = FALL_DT, FALL_STEPS
    closed = free_fall_closed_forms(x0, v0, g, dt, n)

    def trajectory(system: Any, integrator: str) -> np.ndarray:
        sim = _simulation(system, integrator, dt)
        points = [sim.positions()[0].copy()]
        for _ in range(n):
            sim.step()
            points.append(sim.positions()[0].copy())
        return np.array(points)

    paths = {name: trajectory(ressort.Particles([FALL_X0], 1.0, velocities=[FALL_V0]), name) for name in FREE_FALL_FORM}
    # The lecture's matrix form U' = AU + b, A = [[0, I], [0, 0]], b = (0, g): the same closed forms.
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    b = np.concatenate([np.zeros(3), g])
    linear = {
        name: trajectory(ressort.LinearSystem(a, b, [FALL_X0], velocities=[FALL_V0]), name)
        for name in ("explicit_euler", "implicit_euler", "midpoint")
    }
    ts = np.linspace(0.0, n * dt, 200)
    return FreeFallData(
        dt=dt,
        steps=n,
        x0=x0,
        v0=v0,
        g=g,
        paths=paths,
        paths_linear_system=linear,
        closed=closed,
        parabola=x0 + ts[:, None] * v0 + ts[:, None] ** 2 / 2 * g,
        closed_form_max_error={
            name: float(np.abs(p - closed[FREE_FALL_FORM[name]]).max()) for name, p in paths.items()
        },
        closed_form_max_error_linear_system={
            name: float(np.abs(p - closed[FREE_FALL_FORM[name]]).max()) for name, p in linear.items()
        },
        final_height_gap_to_exact={name: float(p[-1, 1] - closed["exact"][-1, 1]) for name, p in paths.items()},
    )


# ----------------------------------------------------------------------------------------------------------------
# 2. Convergence
# ----------------------------------------------------------------------------------------------------------------


@dataclass
class ConvergenceData:
    reference: np.ndarray  # (3,) the free point's position at T, RK4 with REFERENCE_STEPS steps
    # scheme → {"dt", "error", "function_evaluations": lists, "slope", "expected_order", "final_error"}
    schemes: dict[str, dict[str, Any]]
    # "rk45_adaptive" / "step_doubling_<base>" → {"parameter", "values", "error", "function_evaluations"}
    adaptive: dict[str, dict[str, Any]]

    def summary(self) -> dict[str, Any]:
        schemes = self.schemes
        return {
            "problem": {
                "mass": PEND_MASS,
                "stiffness": PEND_K,
                "rest_length": PEND_REST,
                "start": list(PEND_START),
                "T": PEND_T,
                "error": "euclidean norm of the free point's position error at T [m]",
            },
            "reference": {
                "integrator": "rk4",
                "dt": PEND_T / REFERENCE_STEPS,
                "position": [float(c) for c in self.reference],
            },
            "slopes": {name: s["slope"] for name, s in schemes.items()},
            "final_errors": {name: s["final_error"] for name, s in schemes.items()},
            "final_errors_dt": {name: s["dt"][-1] for name, s in schemes.items()},  # the smallest Δt of each scheme
            "schemes": schemes,
            "adaptive": self.adaptive,
        }


def _pendulum_run(job: tuple[str, int, dict[str, Any]]) -> tuple[np.ndarray, int]:
    integrator, n, options = job
    sim = _simulation(pendulum(), integrator, PEND_T / n if n else PEND_T, **options)
    if n:
        _fixed_steps(sim, n)
    else:
        sim.advance(PEND_T)
    return sim.positions()[1].copy(), int(sim.stats()["function_evaluations"])


def compute_convergence() -> ConvergenceData:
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
            "expected_order": _ressort.integrator_order(name),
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
    return ConvergenceData(reference=reference, schemes=schemes, adaptive=work)


# ----------------------------------------------------------------------------------------------------------------
# 3. Undamped spring energy
# ----------------------------------------------------------------------------------------------------------------


@dataclass
class SpringEnergyData:
    steps: int
    runs: dict[str, dict[str, np.ndarray]]  # scheme → {"t", "d", "v", "e"} after every step
    e0: float  # the initial energy [J]
    energy_ratio: dict[str, float]  # E(T)/E₀
    energy_ratio_min_max: dict[str, list[float]]  # [min, max] of E/E₀ over the run
    predicted_energy_ratio: dict[str, float]  # explicit and implicit Euler: (1 + (ωΔt)²)^±steps
    t_exact: np.ndarray
    exact_stretch: np.ndarray  # [m] at t_exact

    def summary(self) -> dict[str, Any]:
        return {
            "dt": ENERGY_DT,
            "T": ENERGY_T,
            "omega_dt": OMEGA0 * ENERGY_DT,
            "energy_ratio": self.energy_ratio,
            "energy_ratio_min_max": self.energy_ratio_min_max,
            "predicted_energy_ratio": self.predicted_energy_ratio,
        }


def compute_spring_energy() -> SpringEnergyData:
    n = round(ENERGY_T / ENERGY_DT)
    runs = dict(zip(FIXED_STEP, _parallel(lambda s: _record_spring(s, ENERGY_DT, n, 0.0), FIXED_STEP), strict=True))
    e0 = runs["rk4"]["e"][0]
    # Per-step amplification of the energy predicted by the linear analysis: 1 + (ωΔt)² and 1/(1 + (ωΔt)²).
    z2 = (OMEGA0 * ENERGY_DT) ** 2
    predicted = {"explicit_euler": (1 + z2) ** n, "implicit_euler": (1 + z2) ** -n}
    t_exact = np.linspace(0, ENERGY_T, 2000)
    exact_d, _ = exact_spring(t_exact, 0.0)
    return SpringEnergyData(
        steps=n,
        runs=runs,
        e0=float(e0),
        energy_ratio={name: float(r["e"][-1] / e0) for name, r in runs.items()},
        energy_ratio_min_max={name: [float(r["e"].min() / e0), float(r["e"].max() / e0)] for name, r in runs.items()},
        predicted_energy_ratio={k: float(v) for k, v in predicted.items()},
        t_exact=t_exact,
        exact_stretch=exact_d,
    )


# ----------------------------------------------------------------------------------------------------------------
# 4. Damped spring
# ----------------------------------------------------------------------------------------------------------------


@dataclass
class DampedSpringData:
    runs: dict[str, dict[str, np.ndarray]]  # scheme → {"t", "d", "v", "e"} at Δt = DAMPED_DT
    threshold: float  # explicit Euler's h* = μ/k [s]
    demos: list[dict[str, np.ndarray]]  # explicit Euler at each of THRESHOLD_DEMO_FACTORS × h*
    near_threshold: list[dict[str, Any]]  # per demo: "dt", "factor", "energy_ratio" (at THRESHOLD_DEMO_T), "grows"
    t_exact: np.ndarray  # over [0, max(DAMPED_T, THRESHOLD_DEMO_T)]
    exact_stretch: np.ndarray
    exact_energy: np.ndarray
    e0: float
    energy_ratio: dict[str, float]  # E(DAMPED_T)/E₀
    exact_energy_ratio: float

    def summary(self) -> dict[str, Any]:
        return {
            "damping": DAMPED_MU,
            "dt": DAMPED_DT,
            "T": DAMPED_T,
            "energy_ratio": self.energy_ratio,
            "exact_energy_ratio": self.exact_energy_ratio,
            "threshold": self.threshold,
            "explicit_euler_near_threshold": self.near_threshold,
        }


def compute_damped_spring() -> DampedSpringData:
    n = round(DAMPED_T / DAMPED_DT)
    h_star = analytic_threshold(DAMPED_MU)
    jobs: list[tuple[str, float, int]] = [(name, DAMPED_DT, n) for name in FIXED_STEP]
    jobs += [("explicit_euler", f * h_star, round(THRESHOLD_DEMO_T / (f * h_star))) for f in THRESHOLD_DEMO_FACTORS]
    results = _parallel(lambda j: _record_spring(j[0], j[1], j[2], DAMPED_MU), jobs)
    runs = dict(zip(FIXED_STEP, results[: len(FIXED_STEP)], strict=True))
    demos = results[len(FIXED_STEP) :]
    t_exact = np.linspace(0, max(DAMPED_T, THRESHOLD_DEMO_T), 4000)
    exact_d, exact_e = exact_spring(t_exact, DAMPED_MU)
    e0 = exact_e[0]
    _, exact_end = exact_spring(np.array([DAMPED_T]), DAMPED_MU)
    near = []
    for f, r in zip(THRESHOLD_DEMO_FACTORS, demos, strict=True):
        er = float(r["e"][-1] / e0)
        near.append({"dt": f * h_star, "factor": f, "energy_ratio": er, "grows": bool(er > 1.0)})
    return DampedSpringData(
        runs=runs,
        threshold=h_star,
        demos=demos,
        near_threshold=near,
        t_exact=t_exact,
        exact_stretch=exact_d,
        exact_energy=exact_e,
        e0=float(e0),
        energy_ratio={name: float(r["e"][-1] / e0) for name, r in runs.items()},
        exact_energy_ratio=float(exact_end[0] / e0),
    )


# ----------------------------------------------------------------------------------------------------------------
# 5. Stability threshold of explicit Euler
# ----------------------------------------------------------------------------------------------------------------


@dataclass
class StabilityThresholdData:
    # per μ of THRESHOLD_MUS: "mu", "zeta", "regime", "measured", "analytic", "relative_difference", "bracket"
    points: list[dict[str, Any]]
    mus: np.ndarray  # a fine sweep of μ over and beyond the measured ones
    analytic: np.ndarray  # h*(μ) over mus
    mu_over_k: np.ndarray  # μ/k over mus, the underdamped formula continued
    max_relative_difference: float

    def summary(self) -> dict[str, Any]:
        return {
            "stiffness": SPRING_K,
            "mass": SPRING_MASS,
            "critical_damping": CRITICAL_DAMPING,
            "criterion": f"max energy over the last {THRESHOLD_RUN_STEPS // 4} of {THRESHOLD_RUN_STEPS} steps "
            "<= max energy over the quarter before",
            "points": self.points,
            "max_relative_difference": self.max_relative_difference,
        }


def _explicit_euler_stable(mu: float, dt: float) -> bool:
    """Whether explicit Euler at ``dt`` keeps the energy of the damped spring from growing."""
    sim = _simulation(spring_1d(THRESHOLD_STRETCH, mu), "explicit_euler", dt, gravity=NO_GRAVITY)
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


def compute_stability_threshold() -> StabilityThresholdData:
    points = _parallel(_measure_threshold, THRESHOLD_MUS)
    mus = np.geomspace(THRESHOLD_MUS[0] / 1.5, THRESHOLD_MUS[-1] * 1.5, 400)
    return StabilityThresholdData(
        points=points,
        mus=mus,
        analytic=np.array([analytic_threshold(m) for m in mus]),
        mu_over_k=mus / SPRING_K,
        max_relative_difference=max(abs(p["relative_difference"]) for p in points),
    )


# ----------------------------------------------------------------------------------------------------------------
# 6. Step doubling
# ----------------------------------------------------------------------------------------------------------------


@dataclass
class StepDoublingData:
    e_max: float
    e_min: float  # the engine's default for SD_BASE
    t: np.ndarray  # start of each attempted step [s]
    dt: np.ndarray  # its size [s]
    error: np.ndarray  # its error estimate e
    accepted: np.ndarray  # bool
    halvings: np.ndarray  # indices of the steps half the size of the one before
    doublings: np.ndarray  # indices of the steps twice the size of the one before
    stats: dict[str, Any]  # Simulation.stats() at the end
    motion_t: np.ndarray  # an accurate adaptive run sampled every 5 ms
    motion_stretch: np.ndarray  # [m]
    motion_angle: np.ndarray  # [°] from the vertical
    radial_threshold: float  # explicit Euler's h* of the radial mode [s]

    def summary(self) -> dict[str, Any]:
        dt, accepted = self.dt, self.accepted
        return {
            "base": SD_BASE,
            "e_max": self.e_max,
            "e_min": self.e_min,
            "T": SD_T,
            "accepted": int(accepted.sum()),
            "rejected": int((~accepted).sum()),
            "halvings": len(self.halvings),
            "doublings": len(self.doublings),
            "dt_min": float(dt.min()),
            "dt_max": float(dt.max()),
            "dt_min_accepted": float(dt[accepted].min()),
            "dt_max_accepted": float(dt[accepted].max()),
            "function_evaluations": int(self.stats["function_evaluations"]),
            "stats_steps_accepted": int(self.stats["steps_accepted"]),
            "stats_steps_rejected": int(self.stats["steps_rejected"]),
            "explicit_euler_radial_threshold": self.radial_threshold,
        }


def compute_step_doubling() -> StepDoublingData:
    sim = _simulation(stiff_pendulum(), "step_doubling", SD_T, base=SD_BASE, e_max=SD_E_MAX, first_step=SD_FIRST_STEP)
    sim.advance(SD_T)
    log = np.asarray(sim.step_log())
    t, dt, err, accepted = log[:, 0], log[:, 1], log[:, 2], log[:, 3] > 0.5
    ratio = dt[1:] / dt[:-1]

    # The motion itself, from an accurate adaptive run sampled every 5 ms.
    ref = _simulation(stiff_pendulum(), "rk45", 0.005, adaptive=True, rtol=1e-9, atol=1e-12)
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
    return StepDoublingData(
        e_max=SD_E_MAX,
        e_min=_ressort.step_doubling_e_min(SD_E_MAX, SD_BASE),
        t=t,
        dt=dt,
        error=err,
        accepted=accepted,
        halvings=np.flatnonzero(np.isclose(ratio, 0.5, rtol=1e-9)) + 1,
        doublings=np.flatnonzero(np.isclose(ratio, 2.0, rtol=1e-9)) + 1,
        stats=sim.stats(),
        motion_t=np.array(times),
        motion_stretch=np.array(stretch),
        motion_angle=np.array(angle),
        radial_threshold=analytic_threshold(SD_MU, SD_K, SD_MASS),
    )


# ----------------------------------------------------------------------------------------------------------------
# Entry point
# ----------------------------------------------------------------------------------------------------------------

# study.json key → (computation, drawing, figure file name), in the order they run.
EXPERIMENTS: dict[str, tuple[Callable[[], Any], Callable[[Any, pathlib.Path], None], str]] = {
    "free_fall": (compute_free_fall, plots.plot_free_fall, "free_fall.png"),
    "convergence": (compute_convergence, plots.plot_convergence, "convergence.png"),
    "spring_energy": (compute_spring_energy, plots.plot_spring_energy, "spring_energy.png"),
    "damped_spring": (compute_damped_spring, plots.plot_damped_spring, "damped_spring.png"),
    "stability_threshold": (compute_stability_threshold, plots.plot_stability_threshold, "stability_threshold.png"),
    "step_doubling": (compute_step_doubling, plots.plot_step_doubling, "step_doubling.png"),
}


def run(out_dir: pathlib.Path) -> dict[str, Any]:
    """Runs the study, writes the six PNGs and ``out_dir / "study.json"``, and returns the same dict."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    result: dict[str, Any] = {"ressort_version": ressort.__version__}
    timings: dict[str, float] = {}
    for key, (compute, plot, figure) in EXPERIMENTS.items():
        t0 = time.perf_counter()
        data = compute()
        plot(data, out_dir / figure)
        result[key] = {"figure": figure, **data.summary()}
        timings[key] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - start
    result["runtime_s"] = timings
    result = json.loads(json.dumps(result))  # plain floats, ints, lists and dicts only
    (out_dir / "study.json").write_text(json.dumps(result, indent=2) + "\n")
    return result
