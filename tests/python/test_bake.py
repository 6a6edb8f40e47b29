"""Bake directories: the reader (``ressort.open_bake``), the format of docs/bake-format.md, checksums, the
lecture's free-fall closed forms through the whole scene → bake → CLI pipeline, failed bakes, and thread
counts that never change a byte. Scenes as files and as dicts build the same world."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import tomllib

import numpy as np
import pytest
from conftest import REPO, SCENES_DIR, bake_files, net_scene, read_manifest, run_cli, sha256_of, write_json_scene

import ressort

G = np.array([0.0, -9.81, 0.0])


@pytest.fixture(scope="module")
def chain_bake(tmp_path_factory):
    """The hanging chain scene, baked through the CLI."""
    out = tmp_path_factory.mktemp("chain") / "bake"
    result = run_cli("run", SCENES_DIR / "hanging_chain.toml", "-o", out, "--quiet")
    assert result.returncode == 0, result.stderr
    return out


@pytest.fixture
def chain_copy(chain_bake, tmp_path):
    """A copy of the chain bake that a test may damage."""
    out = tmp_path / "copy"
    shutil.copytree(chain_bake, out)
    return out


# --- the reader ---------------------------------------------------------------------------------------------


def test_open_bake_reads_fps_frames_objects_positions_and_springs(chain_bake):
    bake = ressort.open_bake(chain_bake)
    scene = tomllib.loads((SCENES_DIR / "hanging_chain.toml").read_text())
    net = scene["spring_network"][0]
    assert bake.fps == 60.0
    assert bake.frame_count == 121 == bake.frames_planned
    assert bake.status == "complete"
    assert bake.objects == ["chain"]
    assert bake.point_count == 20
    x0 = bake.positions("chain", 0)
    assert x0.dtype == np.float32 and x0.shape == (20, 3)
    np.testing.assert_array_equal(x0, np.array(net["positions"], dtype=np.float32))
    last = bake.positions("chain", bake.frame_count - 1)
    assert last.dtype == np.float32 and last.shape == (20, 3)
    np.testing.assert_array_equal(last[0], [0.0, 0.0, 0.0])  # the pin
    assert np.all(np.isfinite(last)) and last[-1, 1] < x0[-1, 1]
    springs = bake.springs("chain")
    assert springs.dtype == np.uint32 and springs.shape == (19, 2)
    np.testing.assert_array_equal(springs, net["springs"])
    np.testing.assert_allclose(bake.times(), np.arange(121) / 60.0, rtol=1e-12, atol=1e-15)
    assert bake.verify() == []
    assert "frames=121/121" in repr(bake)


def test_particles_have_no_springs_and_velocities_are_read_when_written(tmp_path):
    scene = tmp_path / "fall.toml"
    scene.write_text(FREE_FALL_SCENE)
    out = tmp_path / "out"
    assert run_cli("run", scene, "-o", out, "--quiet").returncode == 0
    bake = ressort.open_bake(out)
    assert bake.springs("ball") is None
    v = bake.velocities("ball", 3)
    assert v.dtype == np.float32 and v.shape == (2, 3)
    manifest = read_manifest(out)
    assert manifest["settings"]["velocities"] is True
    assert all(f["velocities"] and f["velocities_sha256"] for f in manifest["frames"])


def test_the_numpy_snippet_of_the_bake_format_document_works_as_written(demo_bake, monkeypatch):
    out, result = demo_bake
    assert result.returncode == 0, result.stderr
    text = (REPO / "docs" / "bake-format.md").read_text()
    match = re.search(r"## Reading it with numpy alone\s*```python\n(.*?)```", text, re.S)
    assert match, "docs/bake-format.md has no numpy snippet"
    snippet = match.group(1)
    assert 'Path("out/demo")' in snippet
    monkeypatch.chdir(out.parent.parent)  # the snippet reads out/demo relative to the working directory
    namespace: dict = {}
    exec(compile(snippet, "docs/bake-format.md", "exec"), namespace)
    bake = ressort.open_bake(out)
    np.testing.assert_array_equal(namespace["sheet_points"], bake.positions("sheet", bake.frame_count - 1))
    np.testing.assert_array_equal(namespace["triangles"], bake.triangles("sheet"))
    assert namespace["points"].shape == (bake.rows_at(bake.frame_count - 1), 3)


def test_the_manifest_checksums_match_the_files(chain_bake):
    manifest = read_manifest(chain_bake)
    assert manifest["format"] == "ressort-bake" and manifest["format_version"] == 1
    assert manifest["engine_version"] == ressort.__version__
    assert [f["index"] for f in manifest["frames"]] == list(range(121))
    for entry in manifest["frames"]:
        path = chain_bake / entry["positions"]
        assert path.stat().st_size == manifest["point_count"] * 3 * 4
        assert sha256_of(path) == entry["positions_sha256"]
        assert entry["positions"] == f"frames/{entry['index']:06d}.pos.f32"
    scene = manifest["scene"]
    assert scene["path"] == str((SCENES_DIR / "hanging_chain.toml").resolve())
    assert scene["sha256"] == sha256_of(SCENES_DIR / "hanging_chain.toml") == sha256_of(chain_bake / scene["copy"])
    topology = manifest["objects"][0]["springs"]
    assert (chain_bake / topology["file"]).stat().st_size == topology["count"] * 2 * 4
    rest = np.fromfile(chain_bake / topology["rest_lengths_file"], dtype="<f4")
    np.testing.assert_allclose(rest, 0.05, rtol=1e-6)
    # the last two checkpoints are kept for --resume
    assert sorted(p.name for p in (chain_bake / "checkpoints").iterdir()) == ["000119.ckpt", "000120.ckpt"]


def test_verify_finds_a_damaged_frame(chain_copy):
    path = chain_copy / "frames" / "000007.pos.f32"
    data = bytearray(path.read_bytes())
    data[5] ^= 0xFF
    path.write_bytes(bytes(data))
    (chain_copy / "frames" / "000011.pos.f32").unlink()
    assert ressort.open_bake(chain_copy).verify() == [7, 11]


# --- bad input: one clear message each ----------------------------------------------------------------------


def test_open_bake_of_a_missing_folder(tmp_path):
    with pytest.raises(ressort.BakeError, match="not a bake directory") as info:
        ressort.open_bake(tmp_path / "nothing")
    assert "\n" not in str(info.value) and "nothing" in str(info.value)


def test_open_bake_of_a_folder_without_manifest(tmp_path):
    with pytest.raises(ressort.BakeError, match=r"not a bake directory \(no manifest.json\)"):
        ressort.open_bake(tmp_path)


def test_open_bake_of_a_manifest_that_is_not_json(chain_copy):
    (chain_copy / "manifest.json").write_text("{ not json")
    with pytest.raises(ressort.BakeError, match="not valid JSON"):
        ressort.open_bake(chain_copy)


def test_open_bake_of_another_format(chain_copy):
    (chain_copy / "manifest.json").write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(ressort.BakeError, match="not a ressort bake manifest"):
        ressort.open_bake(chain_copy)


def test_open_bake_refuses_a_newer_format_version(chain_copy):
    manifest = read_manifest(chain_copy)
    manifest["format_version"] = 5
    (chain_copy / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ressort.BakeError) as info:
        ressort.open_bake(chain_copy)
    message = str(info.value)
    assert "version 5" in message and "reads version 4" in message and "\n" not in message
    # the engine refuses to resume it too, saying why
    result = run_cli("run", "--resume", chain_copy)
    assert result.returncode == 1 and "version 5" in result.stderr and "reads versions 1 to 4" in result.stderr


def test_a_truncated_frame_file_is_a_bake_error_naming_the_file(chain_copy):
    path = chain_copy / "frames" / "000005.pos.f32"
    path.write_bytes(path.read_bytes()[:100])
    bake = ressort.open_bake(chain_copy)
    with pytest.raises(ressort.BakeError, match="truncated frame") as info:
        bake.positions("chain", 5)
    assert "000005.pos.f32" in str(info.value)
    assert bake.verify() == [5]
    assert bake.positions("chain", 4).shape == (20, 3)


def test_a_frame_out_of_range_is_a_parameter_error(chain_bake):
    bake = ressort.open_bake(chain_bake)
    for frame in (121, -1, 10**6):
        with pytest.raises(ressort.ParameterError, match=rf"frame {frame} out of range: the bake has frames 0\.\.120"):
            bake.positions("chain", frame)


def test_an_unknown_object_is_a_parameter_error_listing_the_objects(chain_bake):
    bake = ressort.open_bake(chain_bake)
    with pytest.raises(ressort.ParameterError, match="no object named 'rope'; objects: 'chain'"):
        bake.positions("rope", 0)
    with pytest.raises(ressort.ParameterError, match="no object named 'rope'"):
        bake.springs("rope")


def test_velocities_of_a_bake_without_them_is_a_parameter_error(chain_bake):
    with pytest.raises(ressort.ParameterError, match=r"\[output\] velocities = true"):
        ressort.open_bake(chain_bake).velocities("chain", 0)


# --- free fall through the CLI: the lecture's closed forms --------------------------------------------------

FREE_FALL_SCENE = """\
format = 1

[settings]
duration = 2.0
fps = 10
integrator = "explicit_euler"
substeps = 4

[output]
velocities = true

[[particles]]
name = "ball"
positions = [[0.0, 10.0, 0.0], [-1.0, 4.0, 2.0]]
velocities = [[1.5, 2.0, 0.0], [0.0, 0.0, -0.75]]
mass = 0.5
"""


def closed_form(integrator: str, n: np.ndarray, dt: float) -> np.ndarray:
    """The coefficient c(n) of g dt² in x_n = x0 + n dt v0 + c(n) dt² g after n steps of dt."""
    return {
        "explicit_euler": n * (n - 1) / 2,  # x uses the old velocity
        "symplectic_euler": n * (n + 1) / 2,  # x uses the new velocity
        "implicit_euler": n * (n + 1) / 2,  # v_{n+1} = v_n + dt g, x_{n+1} = x_n + dt v_{n+1}
        "midpoint": n * n / 2,  # exact for a constant force
        "rk4": n * n / 2,
        "rk45": n * n / 2,
    }[integrator]


@pytest.mark.parametrize(
    "integrator", ["explicit_euler", "symplectic_euler", "implicit_euler", "midpoint", "rk4", "rk45"]
)
def test_free_fall_through_the_cli_matches_the_lecture_closed_forms(tmp_path, integrator):
    scene = tmp_path / "fall.toml"
    scene.write_text(FREE_FALL_SCENE)
    out = tmp_path / "out"
    result = run_cli("run", scene, "-o", out, "--quiet", "--integrator", integrator)
    assert result.returncode == 0, result.stderr
    bake = ressort.open_bake(out)
    fps, substeps = 10, 4
    dt = 1.0 / (fps * substeps)
    assert read_manifest(out)["settings"]["dt"] == pytest.approx(dt, rel=1e-15)
    x0 = np.array([[0.0, 10.0, 0.0], [-1.0, 4.0, 2.0]])
    v0 = np.array([[1.5, 2.0, 0.0], [0.0, 0.0, -0.75]])
    assert bake.frame_count == 21
    for frame in range(bake.frame_count):
        n = substeps * frame  # steps taken by frame `frame`
        x = x0 + n * dt * v0 + closed_form(integrator, n, dt) * dt * dt * G
        v = v0 + n * dt * G
        np.testing.assert_allclose(bake.positions("ball", frame), x.astype(np.float32), rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(bake.velocities("ball", frame), v.astype(np.float32), rtol=1e-6, atol=1e-6)


# --- scenes as files and as dicts ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["hanging_chain", "windy_particles", "bouncing_balls", "stiff_net_rk45"])
def test_world_from_file_and_from_dict_give_the_same_positions(name):
    path = SCENES_DIR / f"{name}.toml"
    from_file = ressort.World.from_file(path)
    from_dict = ressort.World.from_dict(tomllib.loads(path.read_text()))
    assert from_file.objects == from_dict.objects
    assert from_file.fps == from_dict.fps and from_file.frame_count == from_dict.frame_count
    for _ in range(5):
        a, b = from_file.step_frame(), from_dict.step_frame()
        assert a == b
        for obj in from_file.objects:
            np.testing.assert_array_equal(from_file.positions(obj), from_dict.positions(obj))
            np.testing.assert_array_equal(from_file.velocities(obj), from_dict.velocities(obj))
    assert from_file.frame == 5 and from_file.time == pytest.approx(5 / from_file.fps)


def test_world_from_dict_with_overrides():
    scene = tomllib.loads((SCENES_DIR / "free_fall.toml").read_text())
    world = ressort.World.from_dict(scene, integrator="explicit_euler", substeps=1, frames=3)
    assert world.frame_count == 3
    world.step_frame()
    x0 = np.array(scene["particles"][0]["positions"])
    v0 = np.array(scene["particles"][0]["velocities"])
    np.testing.assert_allclose(world.positions("projectiles"), x0 + v0 / 30, rtol=1e-12)  # explicit: no g yet


def test_world_from_dict_with_a_bad_value_raises_scene_error_with_the_field_path():
    scene = tomllib.loads((SCENES_DIR / "hanging_chain.toml").read_text())
    scene["spring_network"][0]["stiffness"] = -5.0
    scene["settings"]["fps"] = 0
    with pytest.raises(ressort.SceneError) as info:
        ressort.World.from_dict(scene)
    error = info.value
    assert isinstance(error, ressort.RessortError) and isinstance(error, ValueError)
    message = str(error)
    assert "spring_network[0].stiffness" in message and "settings.fps" in message
    assert isinstance(error.issues, list) and len(error.issues) == 2 == len(message.splitlines())
    for issue in error.issues:
        assert isinstance(issue, dict)
        assert set(issue) == {"file", "line", "column", "path", "message"}
    paths = {issue["path"] for issue in error.issues}
    assert paths == {"spring_network[0].stiffness", "settings.fps"}
    stiffness = next(i for i in error.issues if i["path"] == "spring_network[0].stiffness")
    assert "-5.0 is not valid" in stiffness["message"]


def test_world_from_file_with_a_bad_scene_names_file_line_and_field(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('format = 1\n[[particles]]\nname = "a"\npositions = [[0.0, 0.0, 0.0]]\nmass = "heavy"\n')
    with pytest.raises(ressort.SceneError) as info:
        ressort.World.from_file(path)
    (issue,) = info.value.issues
    assert issue["path"] == "particles[0].mass" and issue["line"] == 5
    assert str(info.value).startswith(f"{path}:5:")


# --- a bake that blows up -----------------------------------------------------------------------------------

BLOW_UP_SCENE = """\
format = 1

[settings]
duration = 2.0
fps = 60
integrator = "explicit_euler"
substeps = 1

[[spring_network]]
name = "chain"
positions = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0], [0.3, 0.0, 0.0], [0.4, 0.0, 0.0]]
springs = [[0, 1], [1, 2], [2, 3], [3, 4]]
mass = 0.01
stiffness = 1e6
pins = [0]
"""


def test_a_bake_that_blows_up_fails_clearly_and_keeps_its_good_frames(tmp_path):
    scene = tmp_path / "stiff.toml"
    scene.write_text(BLOW_UP_SCENE)
    out = tmp_path / "out"
    result = run_cli("run", scene, "-o", out)
    assert result.returncode == 1
    manifest = read_manifest(out)
    assert manifest["status"] == "failed"
    failed_frame = manifest["frames_complete"]  # frames 0 .. failed_frame − 1 are good
    assert 1 <= failed_frame < manifest["frames_planned"]
    message = result.stderr
    assert f"frame {failed_frame}" in message
    assert re.search(r"dt ≤ [0-9.e+-]+ s", message), message
    assert "implicit_euler" in message or "symplectic_euler" in message
    assert manifest["failure"] and f"frame {failed_frame}" in manifest["failure"]
    assert f"{failed_frame} good frames kept in {out}" in message
    # The kept frames and the summary count the same frames (the initial state is frame 0).
    assert f"(the initial state and frames 1 to {failed_frame - 1})" in message
    assert f"failed: {failed_frame - 1} frames after the initial state" in result.stdout + message
    assert [f["index"] for f in manifest["frames"]] == list(range(failed_frame))
    for entry in manifest["frames"]:
        data = (out / entry["positions"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == entry["positions_sha256"]
        assert np.all(np.isfinite(np.frombuffer(data, dtype="<f4")))
    assert not (out / "frames" / f"{failed_frame:06d}.pos.f32").exists()
    bake = ressort.open_bake(out)
    assert bake.status == "failed" and bake.verify() == []
    assert bake.positions("chain", 0).shape == (5, 3)
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "failed" and report["failure"] == manifest["failure"]
    assert report["expect_failures"] == []


def test_a_failed_bake_can_be_rerun_with_another_integrator(tmp_path):
    scene = tmp_path / "stiff.toml"
    scene.write_text(BLOW_UP_SCENE)
    out = tmp_path / "out"
    assert run_cli("run", scene, "-o", out, "--quiet").returncode == 1
    result = run_cli("run", scene, "-o", out, "--quiet", "--force", "--integrator", "implicit_euler", "--frames", "10")
    assert result.returncode == 0, result.stderr
    assert read_manifest(out)["status"] == "complete"


# --- threads never change a byte ----------------------------------------------------------------------------


@pytest.mark.parametrize(("integrator", "substeps"), [("implicit_euler", 2), ("rk4", 10)])
def test_thread_count_gives_byte_identical_bakes(tmp_path, integrator, substeps):
    # 36 × 36 = 1296 points and 4970 springs: above the thresholds of the parallel kernels (1024, 4096)
    scene = net_scene(36, integrator=integrator, duration=8 / 60, substeps=substeps)
    assert len(scene["spring_network"][0]["springs"]) > 4096
    assert len(scene["spring_network"][0]["positions"]) > 1024
    path = write_json_scene(tmp_path / "net.json", scene)
    for threads in (1, 2):
        result = run_cli("run", path, "-o", tmp_path / f"t{threads}", "--quiet", "--threads", threads)
        assert result.returncode == 0, result.stderr
    one, two = bake_files(tmp_path / "t1"), bake_files(tmp_path / "t2")
    assert "manifest.json" in one and "frames/000008.pos.f32" in one
    assert one.keys() == two.keys()
    different = [name for name in one if one[name] != two[name]]
    assert different == []
    # and it did move
    bake = ressort.open_bake(tmp_path / "t1")
    assert not np.array_equal(bake.positions("net", 0), bake.positions("net", 8))


def test_resume_removes_checkpoints_an_uninterrupted_bake_does_not_have(chain_bake, tmp_path):
    """A kill between a frame's manifest and the removal of the checkpoint two frames back leaves an extra
    checkpoint: the resumed bake ends with exactly the files of an uninterrupted one."""
    part = tmp_path / "part"
    # 40 frames of the 120 (its [expect] frames then fails, hence no check of the exit code)
    run_cli("run", SCENES_DIR / "hanging_chain.toml", "-o", part, "--frames", 40, "--quiet")
    full_manifest = read_manifest(chain_bake)
    manifest = read_manifest(part)
    assert manifest["status"] == "complete" and manifest["frames_complete"] == 41
    manifest["frames_planned"] = full_manifest["frames_planned"]
    manifest["overrides"]["frames"] = None
    manifest["settings"]["frame_count"] = full_manifest["settings"]["frame_count"]
    manifest["status"] = "interrupted"
    (part / "manifest.json").write_text(json.dumps(manifest))
    stale = part / "checkpoints" / "000038.ckpt"
    shutil.copy(part / "checkpoints" / "000040.ckpt", stale)
    resumed = run_cli("run", "--resume", part, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert not stale.exists()
    files, reference = bake_files(part), bake_files(chain_bake)
    assert files.keys() == reference.keys()
    assert [f for f in files if files[f] != reference[f]] == []
