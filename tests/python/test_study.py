"""The integrator study (lecture §2): figures are written and the measured physics matches the lecture."""

from __future__ import annotations

import itertools
import json
import pathlib

import pytest

from ressort import _ressort
from ressort.study import run
from ressort.study.integrators import analytic_threshold

FIGURES = [
    "free_fall.png",
    "convergence.png",
    "spring_energy.png",
    "damped_spring.png",
    "stability_threshold.png",
    "step_doubling.png",
]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
EXPECTED_SLOPES = {
    "explicit_euler": 1,
    "symplectic_euler": 1,
    "implicit_euler": 1,
    "midpoint": 2,
    "rk4": 4,
    "rk45": 5,
}


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[pathlib.Path, dict]:
    out = tmp_path_factory.mktemp("study")
    return out, run(out)


def test_figures_are_valid_pngs(study):
    out, _ = study
    for name in FIGURES:
        path = out / name
        assert path.is_file(), name
        data = path.read_bytes()
        assert data[:8] == PNG_SIGNATURE, name
        assert len(data) > 20_000, f"{name} is only {len(data)} bytes"


def test_study_json_matches_the_returned_dict(study):
    out, result = study
    assert json.loads((out / "study.json").read_text()) == result
    for key in ("free_fall", "convergence", "spring_energy", "damped_spring", "stability_threshold", "step_doubling"):
        assert result[key]["figure"] in FIGURES


def test_free_fall_closed_forms(study):
    _, result = study
    ff = result["free_fall"]
    errors = ff["closed_form_max_error"]
    assert {"explicit_euler", "implicit_euler", "midpoint"} <= set(errors)
    for name, error in {**errors, **ff["closed_form_max_error_linear_system"]}.items():
        assert error < 1e-9, name
    gap = ff["final_height_gap_to_exact"]
    assert gap["explicit_euler"] > 0.1  # above the parabola
    assert gap["implicit_euler"] < -0.1  # below it
    assert abs(gap["midpoint"]) < 1e-9  # on it
    assert gap["explicit_euler"] == pytest.approx(ff["predicted_final_gap"]["explicit_euler"], rel=1e-9)


def test_convergence_orders(study):
    _, result = study
    slopes = result["convergence"]["slopes"]
    for name, order in EXPECTED_SLOPES.items():
        assert abs(slopes[name] - order) <= 0.25, f"{name}: slope {slopes[name]:.3f}, expected {order}"
    for name, scheme in result["convergence"]["schemes"].items():
        assert scheme["expected_order"] == EXPECTED_SLOPES[name] == _ressort.integrator_order(name), name
        errors = scheme["error"]
        assert all(b < a for a, b in itertools.pairwise(errors)), f"{name}: error not decreasing"
        assert scheme["final_error"] == errors[-1] > 0.0


def test_undamped_spring_energy(study):
    _, result = study
    ratio = result["spring_energy"]["energy_ratio"]
    assert ratio["explicit_euler"] > 1.0
    assert ratio["implicit_euler"] < 1.0
    assert abs(ratio["symplectic_euler"] - 1.0) < 0.02
    low, high = result["spring_energy"]["energy_ratio_min_max"]["symplectic_euler"]
    assert 0.98 < low and high < 1.02  # bounded over the whole run, not only at the end
    assert abs(ratio["rk4"] - 1.0) < 1e-6
    predicted = result["spring_energy"]["predicted_energy_ratio"]
    assert ratio["explicit_euler"] == pytest.approx(predicted["explicit_euler"], rel=1e-6)
    assert ratio["implicit_euler"] == pytest.approx(predicted["implicit_euler"], rel=1e-6)


def test_damped_spring(study):
    _, result = study
    damped = result["damped_spring"]
    exact = damped["exact_energy_ratio"]
    assert damped["energy_ratio"]["explicit_euler"] > exact > damped["energy_ratio"]["implicit_euler"]
    assert damped["energy_ratio"]["rk4"] == pytest.approx(exact, rel=1e-3)
    below, above = damped["explicit_euler_near_threshold"]
    assert below["dt"] < damped["threshold"] < above["dt"]
    assert not below["grows"] and below["energy_ratio"] < 1.0
    assert above["grows"] and above["energy_ratio"] > 1.0


def test_stability_thresholds(study):
    _, result = study
    points = result["stability_threshold"]["points"]
    regimes = {p["regime"] for p in points}
    assert {"underdamped", "overdamped"} <= regimes
    for p in points:
        assert p["analytic"] == pytest.approx(analytic_threshold(p["mu"]), rel=1e-12)
        assert abs(p["measured"] - p["analytic"]) <= 0.05 * p["analytic"], p
        assert abs(p["relative_difference"]) <= 0.05


def test_analytic_threshold_formulas():
    # m = 0.1 kg, k = 10 N/m: ω₀ = 10 rad/s, μ_c = 2 N·s/m.
    assert analytic_threshold(0.5) == pytest.approx(0.05)  # μ/k
    gamma = 10.0 / (2 * 0.1)
    assert analytic_threshold(10.0) == pytest.approx(2 / (gamma + (gamma**2 - 100.0) ** 0.5))
    assert analytic_threshold(2.0) == pytest.approx(0.2)  # both formulas meet at critical damping


def test_step_doubling(study):
    _, result = study
    sd = result["step_doubling"]
    assert sd["rejected"] > 0
    assert sd["halvings"] > 0 and sd["doublings"] > 0
    assert sd["accepted"] > sd["rejected"]
    assert sd["accepted"] == sd["stats_steps_accepted"] and sd["rejected"] == sd["stats_steps_rejected"]
    assert 0.0 < sd["dt_min"] < sd["dt_max"]
    assert sd["dt_max"] / sd["dt_min"] >= 16  # the step spans several halvings/doublings
    assert sd["e_min"] == _ressort.step_doubling_e_min(sd["e_max"], sd["base"])  # the engine's own rule
