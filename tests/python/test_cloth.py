"""The canonical cloth scenes (scenes/cloth_*.toml) against closed forms: topology and lumped masses, a flat
drop along implicit Euler's discrete parabola, pins, friction on an incline."""

from __future__ import annotations

import itertools
import math
import tomllib

import numpy as np
import pytest
from conftest import SCENES_DIR

import ressort
from ressort import run

G = 9.81


def _scene(name: str) -> dict:
    return tomllib.loads((SCENES_DIR / f"{name}.toml").read_text())


def _frames(name: str):
    """Steps the scene through ressort.World; yields (world, report) for frame 0 and every frame after it."""
    world = ressort.World.from_file(SCENES_DIR / f"{name}.toml")
    yield world, world.report()
    while world.frame < world.frame_count:
        report = world.step_frame()
        yield world, report


def _grid_counts(nx: int, ny: int) -> tuple[int, int]:
    """Springs (structural + shear + bending) and triangles of an nx × ny grid cloth with all three families."""
    structural = (nx - 1) * ny + nx * (ny - 1)
    shear = 2 * (nx - 1) * (ny - 1)
    bending = (nx - 2) * ny + nx * (ny - 2)
    return structural + shear + bending, 2 * (nx - 1) * (ny - 1)


@pytest.fixture(scope="module")
def drop_bake(tmp_path_factory) -> ressort.Bake:
    out = tmp_path_factory.mktemp("cloth") / "drop"
    assert run.bake(SCENES_DIR / "cloth_drop_on_ground.toml", out, quiet=True) == 0
    return ressort.open_bake(out)


def test_a_grid_cloth_has_the_three_spring_families_and_two_triangles_per_cell(drop_bake):
    for cloth in _scene("cloth_drop_on_ground")["cloth"]:
        nx, ny = cloth["mesh"]["grid"]["resolution"]
        springs, triangles = _grid_counts(nx, ny)
        assert drop_bake.springs(cloth["name"]).shape == (springs, 2)
        assert drop_bake.triangles(cloth["name"]).shape == (triangles, 3)
        assert drop_bake.positions(cloth["name"], 0).shape == (nx * ny, 3)
    # 16 × 16: 480 structural + 450 shear + 448 bending springs
    assert _grid_counts(16, 16) == (1378, 450)


def test_lumped_masses_add_up_to_the_areal_density_times_the_area():
    # Frame 0 of the hanging sheet: flat at y = 1 m and unstretched, so its energy is Σ m_i g y = ρ A g · 1 m.
    cloth = _scene("cloth_hang")["cloth"][0]
    su, sv = cloth["mesh"]["grid"]["size"]
    _, report = next(_frames("cloth_hang"))
    assert report["kinetic_energy"] == 0.0
    assert report["potential_energy"] == pytest.approx(cloth["areal_density"] * su * sv * G * 1.0, rel=1e-12)


def _lengths(x: np.ndarray, springs: np.ndarray) -> np.ndarray:
    return np.linalg.norm(x[springs[:, 1]] - x[springs[:, 0]], axis=1)


def test_a_flat_cloth_falls_along_the_discrete_parabola_lands_at_once_and_never_stretches(drop_bake):
    scene = _scene("cloth_drop_on_ground")
    settings = scene["settings"]
    dt = 1.0 / (settings["fps"] * settings["substeps"])
    thickness = scene["cloth"][0]["thickness"]
    y0 = scene["cloth"][0]["mesh"]["grid"]["center"][1]
    springs = drop_bake.springs("flat").astype(np.int64)
    world = ressort.World.from_file(SCENES_DIR / "cloth_drop_on_ground.toml")
    x0 = world.positions("flat")
    rest = _lengths(x0, springs)
    landed = None
    for frame in range(world.frame_count + 1):
        if frame > 0:
            world.step_frame()
        x = world.positions("flat")
        k = frame * settings["substeps"]
        # implicit Euler on free fall: v_k = −g k dt, y_k = y_0 − g dt² k (k + 1) / 2; on the ground: thickness
        expected = max(y0 - G * dt * dt * k * (k + 1) / 2, thickness)
        np.testing.assert_allclose(x[:, 1], expected, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(x[:, [0, 2]], x0[:, [0, 2]])
        np.testing.assert_allclose(_lengths(x, springs), rest, rtol=1e-12)
        if landed is None and expected == thickness:
            landed = frame
    # first substep k with y_k < thickness: k (k + 1) / 2 > (y_0 − thickness) / (g dt²)
    first = math.ceil((-1 + math.sqrt(1 + 8 * (y0 - thickness) / (G * dt * dt))) / 2)
    assert landed == math.ceil(first / settings["substeps"])


def test_the_tilted_cloth_ends_at_rest_flat_on_the_ground_and_energy_never_rises(drop_bake):
    thickness = _scene("cloth_drop_on_ground")["cloth"][1]["thickness"]
    world = ressort.World.from_file(SCENES_DIR / "cloth_drop_on_ground.toml")
    energies = [world.report()["energy"]]
    while world.frame < world.frame_count:
        report = world.step_frame()
        energies.append(report["energy"])
        assert report["min_height"] >= thickness - 1e-12
    x = world.positions("tilted")
    springs = drop_bake.springs("tilted").astype(np.int64)
    rest = _lengths(drop_bake.positions("tilted", 0).astype(np.float64), springs)
    np.testing.assert_allclose(x[:, 1], thickness, atol=1e-9)
    np.testing.assert_array_equal(world.velocities("tilted"), 0.0)
    # Landing vertices are held by friction where they touch down, a little before their neighbours, so the
    # springs end within 0.2% of their rest lengths rather than exactly at them.
    np.testing.assert_allclose(_lengths(x, springs), rest, rtol=2e-3)
    # at rest on the ground, all 0.1 kg at the thickness: E = M g h
    # Potential energy M g h at rest on the ground, plus the little elastic energy of the springs friction
    # holds slightly off their rest lengths.
    assert 0.1 * G * thickness <= energies[-1] <= 0.1 * G * thickness * (1 + 2e-3)
    rises = [b - a for a, b in itertools.pairwise(energies) if b > a]
    assert max(rises, default=0.0) < 1e-15, rises


def test_the_hanging_cloth_keeps_its_pins_and_only_loses_energy():
    frames = _frames("cloth_hang")
    world, report = next(frames)
    n = _scene("cloth_hang")["cloth"][0]["mesh"]["grid"]["resolution"][0]
    pins = [0, n - 1]
    x0 = world.positions("sheet").copy()
    energies = [report["energy"]]
    for world, report in frames:
        np.testing.assert_array_equal(world.positions("sheet")[pins], x0[pins])
        np.testing.assert_array_equal(world.velocities("sheet")[pins], 0.0)
        energies.append(report["energy"])
    assert all(b <= a + 1e-12 for a, b in itertools.pairwise(energies)), "damping and drag only remove energy"
    assert world.positions("sheet")[:, 1].min() < 0.5, "it hangs well below the pins"


def test_the_hanging_cloth_stays_mirror_symmetric():
    # The scene is symmetric under x → −x, i.e. vertex (i, j) ↔ (n − 1 − i, j). CG keeps the symmetry only to
    # within its tolerance (the scene's 1e-3 gives millimetres), so solve tightly here.
    scene = _scene("cloth_hang")
    scene["settings"]["linear_solver"]["tolerance"] = 1e-10
    n = scene["cloth"][0]["mesh"]["grid"]["resolution"][0]
    mirror = np.arange(n * n).reshape(n, n)[:, ::-1].ravel()
    world = ressort.World.from_dict(scene)
    asymmetry = 0.0
    while world.frame < world.frame_count:
        world.step_frame()
        x = world.positions("sheet")
        asymmetry = max(asymmetry, np.abs(x[mirror] * [-1, 1, 1] - x).max())
    assert asymmetry < 1e-8, asymmetry


def test_friction_on_the_incline_holds_the_sticky_patch_and_lets_the_slippery_one_slide():
    scene = _scene("cloth_incline")
    theta = math.radians(20.0)
    down = np.array([-math.cos(theta), -math.sin(theta), 0.0])
    mu_collider = scene["collider"][0]["friction"]
    mu = {c["name"]: math.sqrt(c["friction"] * mu_collider) for c in scene["cloth"]}
    assert mu["sticky"] == pytest.approx(0.5) and mu["slippery"] == pytest.approx(0.2)
    assert mu["slippery"] < math.tan(theta) < mu["sticky"]
    frames = _frames("cloth_incline")
    world, _ = next(frames)
    start = {name: world.positions(name).mean(axis=0) for name in mu}
    a = G * (math.sin(theta) - mu["slippery"] * math.cos(theta))
    for world, report in frames:
        t = report["time"]
        # every vertex of the sticky patch is stopped by friction after each substep
        np.testing.assert_array_equal(world.velocities("sticky"), 0.0)
        # the slippery one gains (g sin θ − μ g cos θ) dt along the slope per substep: v = a t
        v = world.velocities("slippery") @ down
        np.testing.assert_allclose(v, a * t, rtol=1e-6)
    T = world.time
    creep = (world.positions("sticky").mean(axis=0) - start["sticky"]) @ down
    # Friction takes back the slide of each step it stops, so the stuck patch does not creep at all.
    assert abs(creep) < 1e-12
    slid = (world.positions("slippery").mean(axis=0) - start["slippery"]) @ down
    assert slid == pytest.approx(0.5 * a * T * T, rel=0.01)
