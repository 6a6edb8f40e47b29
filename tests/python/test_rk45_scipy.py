"""Dormand–Prince against SciPy's solve_ivp(method="RK45") on the same problems and tolerances."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import ressort
from ressort import bench

M, K, REST = 0.1, 50.0, 1.0
G = np.array([0.0, -9.81, 0.0])
T = 2.0


def pendulum_rhs(_t, y):
    """Elastic pendulum: a point of mass M on a spring (K, REST) from the origin, under gravity."""
    x, v = y[:3], y[3:]
    length = np.linalg.norm(x)
    force = -K * (length - REST) * x / length + M * G
    return np.concatenate([v, force / M])


def pendulum_ressort(rtol, atol):
    net = ressort.SpringNetwork([[0.0, 0.0, 0.0], [1.2, 0.0, 0.3]], [[0, 1]], M, K, pins=[0], rest_lengths=REST)
    sim = ressort.Simulation(net, integrator="rk45", dt=T, gravity=G, rtol=rtol, atol=atol)
    sim.advance(T)
    return sim.positions(0)[1], sim.velocities(0)[1], sim.stats()


# The pinned point adds six zero unknowns to ressort's state; SciPy's norm divides by the unknown count,
# so give SciPy the same twelve unknowns (the pin's position and velocity, constant).
def pendulum_scipy(rtol, atol, method="RK45"):
    def rhs(t, y):
        rate = pendulum_rhs(t, np.concatenate([y[3:6], y[9:12]]))
        out = np.zeros(12)
        out[3:6], out[9:12] = rate[:3], rate[3:]
        return out

    y0 = np.array([0, 0, 0, 1.2, 0, 0.3, 0, 0, 0, 0, 0, 0], dtype=float)
    sol = solve_ivp(rhs, (0.0, T), y0, method=method, rtol=rtol, atol=atol)
    assert sol.success
    return sol.y[3:6, -1], sol.y[9:12, -1], sol.nfev


@pytest.fixture(scope="module")
def reference():
    x, v, _ = pendulum_scipy(1e-13, 1e-14, method="DOP853")
    return x, v


@pytest.mark.parametrize(("rtol", "atol"), [(1e-3, 1e-6), (1e-6, 1e-9), (1e-9, 1e-12)])
def test_dormand_prince_matches_scipy_error_and_cost(rtol, atol, reference):
    x_ref, _ = reference
    x_ours, _, stats = pendulum_ressort(rtol, atol)
    x_scipy, _, nfev_scipy = pendulum_scipy(rtol, atol)
    err_ours = np.abs(x_ours - x_ref).max()
    err_scipy = np.abs(x_scipy - x_ref).max()
    # Same order of accuracy (within a factor 10 either way), same cost within 20%.
    assert 0.1 < err_ours / err_scipy < 10.0, (err_ours, err_scipy)
    assert abs(stats["function_evaluations"] - nfev_scipy) <= 0.2 * nfev_scipy, (stats, nfev_scipy)
    assert stats["steps_rejected"] >= 0 and stats["steps_accepted"] > 10


def test_tighter_tolerance_gives_smaller_error(reference):
    x_ref, _ = reference
    errors = [np.abs(pendulum_ressort(rtol, rtol * 1e-3)[0] - x_ref).max() for rtol in (1e-4, 1e-6, 1e-8)]
    assert errors[0] > errors[1] > errors[2]


def test_benchmark_chain_same_cost_and_accuracy_as_scipy():
    x_ours, nfev_ours, _ = bench.run_ressort()
    x_scipy, nfev_scipy, _ = bench.run_scipy()
    x_ref, _, _ = bench.run_scipy("DOP853", rtol=1e-12, atol=1e-14)
    assert abs(nfev_ours - nfev_scipy) <= 0.2 * nfev_scipy
    err_ours, err_scipy = np.abs(x_ours - x_ref).max(), np.abs(x_scipy - x_ref).max()
    assert 0.1 < err_ours / err_scipy < 10.0
