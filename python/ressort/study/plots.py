"""The integrator study's figures, each drawn from the data its experiment computed
(:mod:`ressort.study.integrators`) and written as a PNG."""

from __future__ import annotations

import math
import pathlib
from typing import TYPE_CHECKING

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from ressort.study.problems import (
    CRITICAL_DAMPING,
    DAMPED_DT,
    DAMPED_MU,
    DAMPED_T,
    ENERGY_DT,
    OMEGA0,
    PEND_K,
    PEND_MASS,
    PEND_REST,
    PEND_T,
    SD_BASE,
    SD_K,
    SD_MASS,
    SD_MU,
    SD_T,
    SPRING_K,
    SPRING_MASS,
    THRESHOLD_BISECTIONS,
    THRESHOLD_DEMO_FACTORS,
    G,
)

if TYPE_CHECKING:
    from ressort.study.integrators import (
        ConvergenceData,
        DampedSpringData,
        FreeFallData,
        SpringEnergyData,
        StabilityThresholdData,
        StepDoublingData,
    )

matplotlib.use("Agg")

__all__ = [
    "plot_convergence",
    "plot_damped_spring",
    "plot_free_fall",
    "plot_spring_energy",
    "plot_stability_threshold",
    "plot_step_doubling",
]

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


def _save(fig: Figure, path: pathlib.Path) -> None:
    fig.savefig(path, dpi=DPI)


# ----------------------------------------------------------------------------------------------------------------
# 1. Free fall
# ----------------------------------------------------------------------------------------------------------------


def plot_free_fall(data: FreeFallData, path: pathlib.Path) -> None:
    dt, n = data.dt, data.steps
    paths, closed, parabola = data.paths, data.closed, data.parabola
    fig = Figure(figsize=(13, 5.6), layout="constrained")
    ax, ax_gap = fig.subplots(1, 2, width_ratios=[1.35, 1])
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
        f"engine vs closed form: max error ≤ {max(data.closed_form_max_error.values()):.1e} m",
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
    ax_gap.set_xlabel(f"step k (t = k · {dt} s)")
    ax_gap.set_ylabel("height error [m]")
    ax_gap.legend(loc="upper left")
    ax_gap.grid(alpha=0.3)
    _save(fig, path)


# ----------------------------------------------------------------------------------------------------------------
# 2. Convergence
# ----------------------------------------------------------------------------------------------------------------


def plot_convergence(data: ConvergenceData, path: pathlib.Path) -> None:
    schemes = data.schemes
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
    for name in ("explicit_euler", "midpoint", "rk4", "rk45"):
        p = schemes[name]["expected_order"]
        dts = np.array(schemes[name]["dt"])
        mid = len(dts) // 2
        e_mid = schemes[name]["error"][mid]
        guide = e_mid * (dts / dts[mid]) ** p
        ax.loglog(dts, guide * 0.3, color="0.5", lw=0.8, ls=":")
        ax.annotate(
            f"$\\propto\\Delta t^{p}$", (dts[-1], guide[-1] * 0.3), fontsize=9, color="0.35", ha="right", va="top"
        )
    for key, w in data.adaptive.items():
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
    _save(fig, path)


# ----------------------------------------------------------------------------------------------------------------
# 3. Undamped spring energy
# ----------------------------------------------------------------------------------------------------------------


def plot_spring_energy(data: SpringEnergyData, path: pathlib.Path) -> None:
    runs, e0, n = data.runs, data.e0, data.steps
    ratio, predicted = data.energy_ratio, data.predicted_energy_ratio
    fig = Figure(figsize=(14, 9), layout="constrained")
    ax_e, ax_zoom, ax_x = fig.subplots(3, 1, height_ratios=[1.3, 1, 1], sharex=True)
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
    ax_x.plot(data.t_exact, data.exact_stretch * 100, color=COLOR["exact"], lw=1, ls="--", label="exact")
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
    _save(fig, path)


# ----------------------------------------------------------------------------------------------------------------
# 4. Damped spring
# ----------------------------------------------------------------------------------------------------------------


def plot_damped_spring(data: DampedSpringData, path: pathlib.Path) -> None:
    t_exact, e0, h_star = data.t_exact, data.e0, data.threshold
    fig = Figure(figsize=(14, 9.5), layout="constrained")
    ax_e, ax_demo = fig.subplots(2, 1)
    sel = t_exact <= DAMPED_T
    ax_e.semilogy(
        t_exact[sel],
        data.exact_energy[sel] / e0,
        color=COLOR["exact"],
        lw=2.5,
        ls="--",
        label=f"exact: E(T)/E₀ = {data.exact_energy_ratio:.2e}",
    )
    for name, r in data.runs.items():
        ax_e.semilogy(
            r["t"], r["e"] / e0, color=COLOR[name], lw=1.3, label=f"{LABEL[name]}: {data.energy_ratio[name]:.2e}"
        )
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
    styles = {THRESHOLD_DEMO_FACTORS[0]: ("tab:cyan", "stable"), THRESHOLD_DEMO_FACTORS[1]: ("tab:red", "UNSTABLE")}
    for near, r in zip(data.near_threshold, data.demos, strict=True):
        f, er = near["factor"], near["energy_ratio"]
        color, word = styles[f]
        ax_demo.plot(
            r["t"],
            r["d"] * 100,
            color=color,
            lw=1.1,
            label=f"explicit Euler, Δt = {f:g} h* = {f * h_star * 1e3:.1f} ms ({word}): E(10 s)/E₀ = {er:.3g}",
        )
    ax_demo.plot(t_exact, data.exact_stretch * 100, color=COLOR["exact"], lw=1.2, ls="--", label="exact")
    ax_demo.set_title(
        f"Explicit Euler at its stability threshold h* = μ/k = {h_star * 1e3:.0f} ms: "
        "just below it decays (far slower than the exact motion), just above it grows"
    )
    ax_demo.set_xlabel("time t [s]")
    ax_demo.set_ylabel("stretch x − L₀ [cm]")
    ax_demo.legend(loc="upper left", fontsize=9)
    ax_demo.grid(alpha=0.3)
    _save(fig, path)


# ----------------------------------------------------------------------------------------------------------------
# 5. Stability threshold of explicit Euler
# ----------------------------------------------------------------------------------------------------------------


def plot_stability_threshold(data: StabilityThresholdData, path: pathlib.Path) -> None:
    points, mus, curve = data.points, data.mus, data.analytic
    mu_c = CRITICAL_DAMPING
    under, over = mus <= mu_c, mus >= mu_c
    measured_mu = [p["mu"] for p in points]

    fig = Figure(figsize=(11, 8.5), layout="constrained")
    ax, ax_rel = fig.subplots(2, 1, sharex=True, height_ratios=[3, 1])
    ax.fill_between(mus, curve, 1.0, color="tab:red", alpha=0.10, lw=0)
    ax.fill_between(mus, 1e-3, curve, color="tab:blue", alpha=0.10, lw=0)
    ax.loglog(mus[under], data.mu_over_k[under], color="tab:blue", lw=2.2, label="analytic, underdamped: h* = μ/k")
    ax.loglog(
        mus[over],
        curve[over],
        color="tab:green",
        lw=2.2,
        label="analytic, overdamped: h* = 2 / (γ + √(γ² − ω₀²))",
    )
    ax.loglog(
        mus[over],
        data.mu_over_k[over],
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
        label="measured: largest Δt whose energy does not grow\n"
        f"(bisection over Δt, {THRESHOLD_BISECTIONS} halvings of the bracket)",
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
        f"(measured − analytic) / analytic: largest |difference| {100 * data.max_relative_difference:.2f} % "
        "(at critical damping the double eigenvalue grows linearly at h*)",
        fontsize=10,
    )
    ax_rel.set_xlabel("damping coefficient μ [N·s/m]  (log; γ = μ/2m, ω₀² = k/m)")
    ticks = [0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0]
    ax_rel.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax_rel.set_ylabel("relative difference [%]")
    ax_rel.grid(alpha=0.3, which="both")
    _save(fig, path)


# ----------------------------------------------------------------------------------------------------------------
# 6. Step doubling
# ----------------------------------------------------------------------------------------------------------------


def plot_step_doubling(data: StepDoublingData, path: pathlib.Path) -> None:
    t, dt, err, accepted, doubling = data.t, data.dt, data.error, data.accepted, data.doublings
    e_max, e_min, h_star = data.e_max, data.e_min, data.radial_threshold

    fig = Figure(figsize=(14, 10), layout="constrained")
    ax_m, ax_dt, ax_err = fig.subplots(3, 1, sharex=True, height_ratios=[1, 1.4, 1])
    ax_m.plot(data.motion_t, data.motion_stretch * 100, color="tab:blue", lw=1.2, label="spring stretch l − L₀ [cm]")
    ax_m.plot(data.motion_t, data.motion_angle, color="tab:orange", lw=1.8, label="pendulum angle from vertical [°]")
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
        f"Step doubling around {LABEL[SD_BASE]} (E_max = {e_max:g}, E_min = E_max/{e_max / e_min:.3g} = "
        f"{e_min:g}): step size"
    )
    ax_dt.set_ylabel("time step Δt [s] (log)")
    ax_dt.legend(loc="center right", fontsize=9)
    ax_dt.grid(alpha=0.3, which="both")

    ax_err.semilogy(t[accepted], err[accepted], ".", color="tab:green", ms=3, label="accepted")
    ax_err.semilogy(t[~accepted], err[~accepted], "x", color="tab:red", ms=6, mew=1.5, label="rejected")
    ax_err.axhline(e_max, color="tab:red", lw=1, ls="--", label="E_max: halve Δt and retry above")
    ax_err.axhline(e_min, color="tab:purple", lw=1, ls="--", label="E_min: double Δt below")
    ax_err.set_title("Error estimate e = ‖u₁ − u₂‖∞ (one Δt step against two Δt/2 steps, 3 evaluations per step)")
    ax_err.set_xlabel("time t [s]")
    ax_err.set_ylabel("e [m, m/s] (log)")
    ax_err.set_ylim(max(err[err > 0].min(), e_max * 1e-5), err.max() * 3)
    ax_err.legend(loc="lower right", fontsize=9, ncol=2)
    ax_err.grid(alpha=0.3, which="both")
    _save(fig, path)
