"""Bad input gets a clear error naming the field, the element and what is valid; blow-ups are caught."""

from __future__ import annotations

import numpy as np
import pytest

import ressort

X2 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"positions": [[0, 0]]}, "positions: expected an (n, 3) array"),
        ({"positions": [[0, 0, np.nan], [1, 0, 0]]}, "positions[0]"),
        ({"positions": "abc"}, "positions: expected numbers"),
        ({"positions": []}, "at least one point"),
        ({"springs": [[0, 5]]}, "springs[0] = [0, 5]: point 5 does not exist (valid: 0..1)"),
        ({"springs": [[0, -1]]}, "springs[0][1] = -1"),
        ({"springs": [[0, 1.5]]}, "non-negative integer"),
        ({"springs": [[0, 0]]}, "to itself"),
        ({"mass": -1.0}, "mass[0] = -1: a mass must be finite and > 0 kg"),
        ({"mass": [1.0, 0.0]}, "mass[1] = 0"),
        ({"mass": [1.0, 2.0, 3.0]}, "mass: expected a number or one value per point (2)"),
        ({"stiffness": -5.0}, "stiffness[0] = -5: must be finite and >= 0 N/m"),
        ({"stiffness": np.inf}, "stiffness[0] = inf"),
        ({"damping": -0.1}, "damping[0] = -0.1"),
        ({"pins": [2]}, "pins[0] = 2: point 2 does not exist"),
        ({"rest_lengths": 0.0}, "rest_lengths[0] = 0"),
        ({"velocities": [[0, 0, 0]]}, "velocities: 1 rows for 2 points"),
    ],
)
def test_spring_network_rejects_bad_input_with_a_precise_message(kwargs, message):
    args = {"positions": X2, "springs": [[0, 1]], "mass": 1.0, "stiffness": 10.0} | kwargs
    with pytest.raises(ressort.ParameterError) as info:
        ressort.SpringNetwork(**args)
    assert message in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, ressort.RessortError)


def test_coincident_points_cannot_make_a_zero_length_spring():
    with pytest.raises(ressort.ParameterError, match="zero-length spring"):
        ressort.SpringNetwork([[0, 0, 0], [0, 0, 0]], [[0, 1]], 1.0, 1.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"integrator": "rk5"}, 'unknown integrator "rk5"; valid: explicit_euler'),
        ({"dt": None}, "dt: the time step [s] is required"),
        ({"dt": -0.1}, "dt: -0.1 is not valid"),
        ({"dt": np.nan}, "dt: NaN is not valid"),
        ({"rtol": -1.0}, "rtol: -1 is not valid"),
        ({"rtol": "tight"}, "rtol: expected a number"),
        ({"dt_min": 1.0, "dt_max": 0.5}, "dt_max: 0.5 must be greater than dt_min = 1"),
        ({"integrator": "step_doubling", "base": "rk45"}, "step_doubling wraps a fixed-step scheme"),
        ({"base": "nope"}, "base: unknown integrator"),
        ({"tolerance": 1e-3}, 'unknown integrator option "tolerance"; valid: rtol, atol'),
        ({"gravity": [0, -9.81]}, "gravity: expected 3 numbers"),
        ({"drag": -1.0}, "drag = -1"),
    ],
)
def test_simulation_rejects_bad_options_with_a_precise_message(kwargs, message):
    args = {"integrator": "rk4", "dt": 0.01} | kwargs
    net = ressort.SpringNetwork(X2, [[0, 1]], 1.0, 10.0)
    with pytest.raises(ressort.ParameterError) as info:
        ressort.Simulation(net, **args)
    assert message in str(info.value)


def test_simulation_rejects_things_that_are_not_systems_and_duplicate_names():
    with pytest.raises(ressort.ParameterError, match=r"systems\[0\]: expected a SpringNetwork"):
        ressort.Simulation([1, 2, 3], dt=0.1)
    a = ressort.Particles([[0, 0, 0]], 1.0, name="same")
    with pytest.raises(ressort.ParameterError, match="used twice"):
        ressort.Simulation(a, a, dt=0.1)
    sim = ressort.Simulation(a, dt=0.1)
    with pytest.raises(ressort.ParameterError, match='no object named "other"; objects: "same"'):
        sim.positions("other")


def stiff_chain(n=20):
    x = np.zeros((n, 3))
    x[:, 0] = 0.05 * np.arange(n)
    springs = np.stack([np.arange(n - 1), np.arange(1, n)], axis=1)
    return ressort.SpringNetwork(x, springs, 0.01, 1e6, pins=[0])


def test_explicit_euler_on_a_stiff_chain_is_stopped_with_advice_and_leaves_no_nan():
    sim = ressort.Simulation(stiff_chain(), integrator="explicit_euler", dt=1 / 60)
    with pytest.raises(ressort.StepError) as info:
        for _ in range(120):
            sim.step()
    message = str(info.value)
    assert "unstable" in message or "non-finite" in message
    assert "symplectic_euler with dt ≤" in message and "implicit_euler" in message
    # The simulation keeps its last good state.
    assert np.isfinite(sim.positions()).all() and np.isfinite(sim.velocities()).all()


def test_implicit_euler_takes_the_same_stiff_chain_in_stride():
    sim = ressort.Simulation(stiff_chain(), integrator="implicit_euler", dt=1 / 60)
    for _ in range(120):
        sim.step()
    x = sim.positions()
    assert np.isfinite(x).all()
    assert np.linalg.norm(x, axis=1).max() < 2.0  # the chain is 0.95 m long and barely stretches
    assert sim.stats()["cg_iterations"] > 0


def test_cg_failure_is_a_convergence_error_naming_iterations_and_residual():
    x = np.zeros((20, 3))
    x[:, 0] = x[:, 1] = 0.05 * np.arange(20)  # diagonal, so gravity couples the axial and transverse blocks
    net = ressort.SpringNetwork(x, np.stack([np.arange(19), np.arange(1, 20)], 1), 0.01, 1e6, pins=[0])
    sim = ressort.Simulation(net, integrator="implicit_euler", dt=1 / 60, cg_max_iterations=1)
    with pytest.raises(ressort.ConvergenceError, match=r"did not converge: relative residual .* after 1 iterations"):
        sim.step()


def test_rk45_with_a_non_finite_right_hand_side_says_so():
    # A LinearSystem whose right-hand side overflows to infinity at the initial state.
    a = np.zeros((6, 6))
    a[3:6, 0:3] = 1e300 * np.eye(3)
    sim = ressort.Simulation(ressort.LinearSystem(a, np.zeros(6), [[1e10, 1e10, 1e10]]), integrator="rk45", dt=1.0)
    with pytest.raises(ressort.StepError) as info:
        sim.step()
    assert "non-finite acceleration at point 0" in str(info.value)
    assert "fell below dt_min" not in str(info.value)


def test_rk45_whose_step_collapses_fails_promptly_instead_of_creeping():
    # Finite but astronomically stiff: the step collapses below dt_min and the run stops at once.
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    a[3:6, 0:3] = -1e300 * np.eye(3)
    sim = ressort.Simulation(ressort.LinearSystem(a, np.zeros(6), [[1.0, 1.0, 1.0]]), integrator="rk45", dt=1.0)
    with pytest.raises(ressort.StepError, match="fell below dt_min"):
        sim.step()
