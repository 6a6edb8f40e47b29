"""Particle systems from scene files to bakes: determinism (seed, threads), per-particle attributes, ids,
resume, and the Python view of a running world."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest
from conftest import SCENES_DIR, run_cli

import ressort
from ressort import run


def bake_digest(out) -> str:
    """SHA-256 over every frame and attribute file of a bake, in frame order."""
    manifest = json.loads((out / "manifest.json").read_text())
    digest = hashlib.sha256()
    for frame in manifest["frames"]:
        digest.update(frame["positions_sha256"].encode())
        for key in sorted(frame.get("attributes", {})):
            digest.update(frame["attributes"][key]["sha256"].encode())
    return digest.hexdigest()


def small_fountain(seed: int = 1) -> dict:
    return {
        "format": 1,
        "settings": {"duration": 1.0, "fps": 30, "integrator": "rk4", "seed": seed},
        "emitter": [
            {
                "name": "jet",
                "shape": {"sphere": {"center": [0, 0.5, 0], "radius": 0.1}},
                "rate": 3000.0,
                "rate_mode": "poisson",
                "lifetime": {"mean": 0.5, "spread": 0.2},
                "velocity": {"direction": [0, 1, 0], "speed": 3.0, "cone_deg": 30.0},
                "size": {"start": 0.02, "end": 0.0},
                "color": {"start": [1, 1, 1, 1], "end": [1, 0, 0, 0]},
            }
        ],
        "force": [{"turbulence": {"strength": 2.0, "scale": 0.3}}],
        "collider": [{"name": "ground", "shape": {"plane": {"normal": [0, 1, 0]}}, "restitution": 0.5}],
    }


def write_scene(tmp_path, scene: dict, name: str = "scene.json"):
    path = tmp_path / name
    path.write_text(json.dumps(scene))
    return path


def test_same_seed_same_bake_any_threads_and_another_seed_another_bake(tmp_path):
    scene = write_scene(tmp_path, small_fountain(1))
    other = write_scene(tmp_path, small_fountain(2), "other.json")
    digests = {}
    for label, path, threads in [("one", scene, 1), ("two", scene, 2), ("again", scene, 1), ("seed2", other, 1)]:
        out = tmp_path / label
        assert run_cli("run", path, "-o", out, "--threads", threads, "--quiet").returncode == 0
        digests[label] = bake_digest(out)
    assert digests["one"] == digests["two"] == digests["again"]
    assert digests["seed2"] != digests["one"]


def test_attributes_follow_the_ramps_and_ids_are_stable_across_frames(tmp_path):
    out = tmp_path / "bake"
    assert run.bake(write_scene(tmp_path, small_fountain()), out, quiet=True) == 0
    bake = ressort.open_bake(out)
    assert bake.verify() == []
    assert bake.kind("jet") == "particle_system"
    previous = None
    for frame in range(1, bake.frame_count):
        x = bake.positions("jet", frame)
        a = bake.attributes("jet", frame)
        assert len(a["ids"]) == len(x) == len(a["age"]) == len(a["size"]) == len(a["color"])
        assert len(np.unique(a["ids"])) == len(a["ids"])
        # Lifetimes are within 0.5 ± 0.2 s; the size ramp 0.02 → 0 and colour ramp are linear in age/lifetime,
        # so size/0.02 = 1 − s = green = blue = alpha.
        s = 1.0 - a["size"] / 0.02
        assert np.all(a["age"] <= 0.7 + 1e-6)
        np.testing.assert_allclose(a["color"][:, 1], 1.0 - s, atol=1e-6)
        np.testing.assert_allclose(a["color"][:, 0], 1.0)
        if previous is not None:
            # A particle alive in both frames is one frame older.
            common, i, j = np.intersect1d(previous[0], a["ids"], return_indices=True)
            assert len(common) > 0
            np.testing.assert_allclose(a["age"][j] - previous[1][i], 1 / 30, atol=1e-5)
        previous = (a["ids"], a["age"])


@pytest.mark.parametrize("integrator", ["rk4", "rk45"])
def test_a_particle_bake_resumes_byte_identical(tmp_path, integrator):
    # rk45 carries its last stage (FSAL) and step between calls: each frame starts afresh, so a resumed bake
    # matches; a burst with long lives keeps frames without births or deaths.
    fountain = small_fountain()
    fountain["settings"]["integrator"] = integrator
    fountain["emitter"].append(
        {
            "name": "cloud",
            "shape": {"point": [0, 1, 0]},
            "burst": 50,
            "lifetime": {"mean": 10.0},
            "velocity": {"speed": 1.0, "cone_deg": 180.0},
        }
    )
    scene = write_scene(tmp_path, fountain)
    full, part = tmp_path / "full", tmp_path / "part"
    assert run_cli("run", scene, "-o", full, "--quiet").returncode == 0
    assert run_cli("run", scene, "-o", part, "--frames", 12, "--quiet").returncode == 0
    manifest = json.loads((part / "manifest.json").read_text())
    manifest["frames_planned"] = 31
    manifest["overrides"]["frames"] = None
    manifest["settings"]["frame_count"] = 30
    manifest["status"] = "interrupted"
    (part / "manifest.json").write_text(json.dumps(manifest))
    result = run_cli("run", "--resume", part, "--quiet")
    assert result.returncode == 0, result.stderr
    assert bake_digest(part) == bake_digest(full)


def test_the_world_shows_particles_and_their_attributes_while_it_runs():
    world = ressort.World.from_file(SCENES_DIR / "fireworks.toml")
    assert world.objects == ["rockets", "trails", "stars"]
    for _ in range(90):
        report = world.step_frame()
    rockets = world.attributes("rockets")
    assert len(world.positions("rockets")) == len(rockets["ids"]) == report["particles_alive"][0]
    stars = world.attributes("stars")
    assert stars["born"] == 200 * world.attributes("rockets")["died"] - stars["dropped"]
    with pytest.raises(ressort.ParameterError, match='no particle system named "ground"'):
        world.attributes("ground")
