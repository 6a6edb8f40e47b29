"""The canonical scenes of scenes/*.toml bake and meet their own [expect] blocks; a few closed forms on top."""

from __future__ import annotations

import itertools
import json
import tomllib

import numpy as np
import pytest
from conftest import SCENES_DIR, canonical_scenes, run_cli

import ressort
from ressort import run

G = 9.81
SCENE_NAMES = [p.stem for p in canonical_scenes()]


def test_the_canonical_scenes_are_all_there():
    expected = {
        "free_fall",
        "hanging_chain",
        "bouncing_balls",
        "stiff_net_rk45",
        "damped_spring_drag",
        "windy_particles",
    }
    assert expected <= set(SCENE_NAMES)


@pytest.fixture(scope="module")
def baked(tmp_path_factory) -> dict[str, tuple[int, ressort.Bake, dict]]:
    """Every canonical scene baked once in-process through ``ressort.run.bake``: (exit code, bake, report)."""
    root = tmp_path_factory.mktemp("scenes")
    result = {}
    for scene in canonical_scenes():
        out = root / scene.stem
        code = run.bake(scene, out, quiet=True)
        result[scene.stem] = (code, ressort.open_bake(out), json.loads((out / "report.json").read_text()))
    return result


@pytest.mark.parametrize("name", SCENE_NAMES)
def test_scene_has_an_expect_block_and_meets_it(name, baked):
    expect = tomllib.loads((SCENES_DIR / f"{name}.toml").read_text()).get("expect")
    assert expect, f"{name}.toml has no [expect] block"
    code, bake, report = baked[name]
    assert report["expect_failures"] == []
    assert code == 0
    assert report["status"] == "complete" and bake.status == "complete"
    assert report["expect"] == expect
    assert bake.frame_count == expect["frames"] + 1 == bake.frames_planned
    assert bake.verify() == []


@pytest.mark.parametrize("name", SCENE_NAMES)
def test_scene_expect_frames_is_duration_times_fps(name):
    scene = tomllib.loads((SCENES_DIR / f"{name}.toml").read_text())
    settings = scene["settings"]
    assert scene["expect"]["frames"] == round(settings["duration"] * settings["fps"])


def test_a_canonical_scene_runs_through_the_cli_too(tmp_path):
    result = run_cli("run", SCENES_DIR / "free_fall.toml", "-o", tmp_path / "out", "--quiet")
    assert result.returncode == 0, result.stderr
    assert result.stdout == result.stderr == ""
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["expect_failures"] == []


def test_free_fall_scene_follows_the_parabola(baked):
    _, bake, _ = baked["free_fall"]
    scene = tomllib.loads((SCENES_DIR / "free_fall.toml").read_text())["particles"][0]
    x0, v0 = np.array(scene["positions"]), np.array(scene["velocities"])
    g = np.array([0.0, -G, 0.0])
    for frame in range(bake.frame_count):
        t = frame / bake.fps
        exact = (x0 + v0 * t + 0.5 * g * t * t).astype(np.float32)
        np.testing.assert_allclose(bake.positions("projectiles", frame), exact, rtol=1e-6, atol=1e-6)


def test_bouncing_balls_never_go_through_the_ground_and_rebound_to_a_quarter_of_their_height(baked):
    _, bake, _ = baked["bouncing_balls"]
    heights = np.stack([bake.positions("balls", f)[:, 1] for f in range(bake.frame_count)])  # (frames, balls)
    assert heights.min() >= 0.0
    h0 = heights[0]
    times = bake.times()
    for ball, h in enumerate(h0):
        first_impact = np.sqrt(2 * h / G)
        second_impact = first_impact + 2 * (0.5 * np.sqrt(2 * G * h)) / G
        between = (times > first_impact + 0.02) & (times < second_impact - 0.02)
        apex = heights[between, ball].max()
        # restitution 0.5: half the impact speed, a quarter of the height (within the frame sampling)
        assert apex == pytest.approx(0.25 * h, rel=0.06), (ball, apex, h)


def test_windy_particles_wind_acts_on_the_leaves_only(baked):
    _, bake, _ = baked["windy_particles"]
    scene = tomllib.loads((SCENES_DIR / "windy_particles.toml").read_text())
    wind = scene["force"][0]["wind"]
    w, c = wind["velocity"][0], wind["coefficient"]
    leaves0 = np.array(scene["particles"][0]["positions"])
    pebbles0 = np.array(scene["particles"][1]["positions"])
    for frame in range(bake.frame_count):
        t = frame / bake.fps
        decay = 1.0 - np.exp(-c * t)
        leaves = leaves0 + np.array([w * t - w / c * decay, -G / c * t + G / c**2 * decay, 0.0])
        pebbles = pebbles0 + np.array([0.0, -0.5 * G * t * t, 0.0])
        np.testing.assert_allclose(bake.positions("leaves", frame), leaves, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(bake.positions("pebbles", frame), pebbles, rtol=1e-6, atol=1e-6)


def _hanging_equilibrium(n: int, m: float, k: float, rest: float) -> np.ndarray:
    """Heights of a vertical chain of n masses hanging from point 0 at y = 0, at rest."""
    extension = [(n - j) * m * G / k for j in range(1, n)]
    return -np.concatenate([[0.0], np.cumsum(rest + np.array(extension))])


def test_damped_chain_settles_into_its_static_shape(baked):
    _, bake, report = baked["damped_spring_drag"]
    net = tomllib.loads((SCENES_DIR / "damped_spring_drag.toml").read_text())["spring_network"][0]
    y_eq = _hanging_equilibrium(len(net["positions"]), net["mass"], net["stiffness"], 0.05)
    y_end = bake.positions("chain", bake.frame_count - 1)[:, 1]
    # drag c = 3 /s: after 2 s the oscillation is down by at least e^(−3) in amplitude from ≤ 22 mm
    np.testing.assert_allclose(y_end, y_eq, atol=0.022 * np.exp(-3.0))
    energies = [f["energy"] for f in report["frames"]]
    assert all(b <= a + 1e-9 for a, b in itertools.pairwise(energies)), "drag must not add energy"


def test_hanging_chain_oscillates_about_its_static_shape(baked):
    _, bake, _ = baked["hanging_chain"]
    net = tomllib.loads((SCENES_DIR / "hanging_chain.toml").read_text())["spring_network"][0]
    y_eq = _hanging_equilibrium(len(net["positions"]), net["mass"], net["stiffness"], 0.05)
    y = np.stack([bake.positions("chain", f)[:, 1] for f in range(bake.frame_count)])
    # the bottom point moves between its rest position and (at most) twice the static elongation below it
    static_drop = -0.95 - y_eq[-1]
    assert y[:, -1].max() <= -0.95 + 1e-6
    assert y[:, -1].min() >= -0.95 - 2 * static_drop - 1e-6
    # the time average over the run is close to the static shape (implicit Euler damps towards it)
    assert y[len(y) // 2 :, -1].mean() == pytest.approx(y_eq[-1], abs=0.5 * static_drop)
