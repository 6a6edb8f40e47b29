"""The integrator study's problems: their parameters (SI units), the systems that pose them, and the closed
forms the engine is measured against."""

from __future__ import annotations

import math

import numpy as np

import ressort

# The schemes every fixed-step experiment compares.
FIXED_STEP = ["explicit_euler", "symplectic_euler", "implicit_euler", "midpoint", "rk4", "rk45"]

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
# Systems
# ----------------------------------------------------------------------------------------------------------------


def pinned_spring(start, mass: float, stiffness: float, rest: float, damping: float = 0.0) -> ressort.SpringNetwork:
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


def spring_1d(stretch: float, damping: float = 0.0) -> ressort.SpringNetwork:
    """The 1D spring along x, released at rest stretched by ``stretch``."""
    return pinned_spring([SPRING_REST + stretch, 0.0, 0.0], SPRING_MASS, SPRING_K, SPRING_REST, damping)


def pendulum() -> ressort.SpringNetwork:
    """The elastic pendulum of the convergence experiment."""
    return pinned_spring(PEND_START, PEND_MASS, PEND_K, PEND_REST)


def stiff_pendulum() -> ressort.SpringNetwork:
    """The stiff damped spring pendulum of the step-doubling experiment."""
    return pinned_spring(SD_START, SD_MASS, SD_K, SD_REST, SD_MU)


# ----------------------------------------------------------------------------------------------------------------
# Closed forms
# ----------------------------------------------------------------------------------------------------------------

# Positions after k steps of Δt from x0 at v0 under g: explicit Euler's, implicit Euler's and the exact one.
FORMS = {
    "explicit": "x_k = x0 + k dt v0 + k(k-1)/2 dt^2 g",
    "implicit": "x_k = x0 + k dt v0 + k(k+1)/2 dt^2 g",
    "exact": "x_k = x0 + k dt v0 + (k dt)^2/2 g",
}


def free_fall_closed_forms(x0: np.ndarray, v0: np.ndarray, g: np.ndarray, dt: float, n: int) -> dict[str, np.ndarray]:
    """The three forms of ``FORMS`` at steps 0 … n, shape (n + 1, 3) each."""
    k = np.arange(n + 1)[:, None]
    return {
        "explicit": x0 + k * dt * v0 + k * (k - 1) / 2 * dt**2 * g,
        "implicit": x0 + k * dt * v0 + k * (k + 1) / 2 * dt**2 * g,
        "exact": x0 + k * dt * v0 + (k * dt) ** 2 / 2 * g,
    }


def exact_spring(t: np.ndarray, damping: float) -> tuple[np.ndarray, np.ndarray]:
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
