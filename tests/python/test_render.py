"""``ressort render``: MP4, GIF and PNG frames of the right count and size from the viewer in headless
Chromium; one clear message and exit code 1 for bad input."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run_cli
from PIL import Image
from synthetic_bakes import grid_cloth, particle_cloud, write_bake

from ressort import browser, render
from ressort.errors import ParameterError

needs_chromium = pytest.mark.skipif(
    browser.find_chromium() is None, reason="Chromium is not installed (make build installs Debian's chromium)"
)


@pytest.fixture(scope="module")
def small_bake(tmp_path_factory):
    """A waving cloth and a few particles, 24 frames."""
    out = tmp_path_factory.mktemp("render") / "bake"
    plane = {"name": "ground", "kind": "plane", "normal": [0.0, 1.0, 0.0], "offset": 0.0}
    return write_bake(out, [grid_cloth(12, 24), particle_cloud(20, 24, name="dust")], fps=24, colliders=[plane])


def one_error_line(result) -> str:
    assert result.returncode == 1, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ressort: error: "), result.stderr
    return lines[0]


@needs_chromium
def test_mp4_has_the_frames_and_size_asked_for(small_bake, tmp_path):
    import imageio.v2 as imageio
    import imageio_ffmpeg

    to = tmp_path / "anim.mp4"
    result = run_cli("render", small_bake, "--to", to, "--size", "320x180", "--frames", "2:21", "--camera", "10,30")
    assert result.returncode == 0, result.stderr
    assert "rendered 20 frames, 320x180 at 24 fps" in result.stderr
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(to))
    assert frames == 20
    reader = imageio.get_reader(to, "ffmpeg")
    try:
        meta = reader.get_meta_data()
        assert tuple(meta["size"]) == (320, 180) and meta["fps"] == pytest.approx(24)
        first, last = reader.get_data(0), reader.get_data(19)
    finally:
        reader.close()
    assert first.shape == (180, 320, 3)
    assert np.abs(first.astype(int) - last.astype(int)).max() > 40, "the cloth did not move between frames"
    assert not list(tmp_path.glob(".anim.mp4*")), "the temporary file was left behind"


@needs_chromium
def test_gif_has_the_frames_size_and_delay_asked_for(small_bake, tmp_path):
    to = tmp_path / "anim.gif"
    result = run_cli("render", small_bake, "--to", to, "--size", "240x136", "--frames", "0:23:3", "--fps", "10")
    assert result.returncode == 0, result.stderr
    with Image.open(to) as gif:
        assert gif.n_frames == 8 and gif.size == (240, 136)
        assert gif.info["duration"] == 100 and gif.info.get("loop") == 0


@needs_chromium
def test_png_folder_has_one_file_per_frame(small_bake, tmp_path):
    to = tmp_path / "frames"
    result = run_cli("render", small_bake, "--to", f"{to}/", "--size", "200x120", "--frames", "5:7", "--no-trails")
    assert result.returncode == 0, result.stderr
    files = sorted(to.glob("*.png"))
    assert [f.name for f in files] == ["frame_000000.png", "frame_000001.png", "frame_000002.png"]
    pictures = [np.asarray(Image.open(f).convert("RGB")).astype(int) for f in files]
    assert all(p.shape == (120, 200, 3) for p in pictures)
    assert np.abs(pictures[0] - pictures[2]).max() > 40


@needs_chromium
def test_default_gif_of_a_60_fps_bake_keeps_to_a_rate_gif_players_honour(tmp_path):
    out = write_bake(tmp_path / "bake", [particle_cloud(10, 7)], fps=60)
    result = run_cli("render", out, "--to", tmp_path / "a.gif", "--size", "64x48")
    assert result.returncode == 0, result.stderr
    assert "every 2 frames" in result.stderr
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 4 and gif.info["duration"] == 30  # frames 0, 2, 4, 6 at 30 fps


def test_not_a_bake_is_one_clear_message(tmp_path):
    line = one_error_line(run_cli("render", tmp_path, "--to", tmp_path / "a.mp4", timeout=30))
    assert "not a bake directory" in line


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--to", "{tmp}/a.avi"], "must end in .mp4, .gif, or /"),
        (["--to", "{tmp}/a.mp4", "--size", "321x180"], "even width and height"),
        (["--to", "{tmp}/a.mp4", "--size", "big"], "expected WIDTHxHEIGHT"),
        (["--to", "{tmp}/a.mp4", "--frames", "30:40"], "out of range: the bake has frames 0..23"),
        (["--to", "{tmp}/a.mp4", "--frames", "1:x"], "is not an integer"),
        (["--to", "{tmp}/a.mp4", "--camera", "30"], "AZIMUTH,ELEVATION"),
        (["--to", "{tmp}/a.mp4", "--fps", "0"], "--fps 0"),
        (["--to", "{tmp}/file.txt/a.mp4"], "cannot write there"),
    ],
)
def test_bad_options_are_one_clear_message(small_bake, tmp_path, args, expected):
    (tmp_path / "file.txt").write_text("a file, not a folder")
    line = one_error_line(run_cli("render", small_bake, *[a.format(tmp=tmp_path) for a in args], timeout=30))
    assert expected in line
    assert not (tmp_path / "a.mp4").exists()


@needs_chromium
def test_a_missing_frame_stops_the_render_with_a_message(tmp_path):
    out = write_bake(tmp_path / "bake", [grid_cloth(6, 4)])
    (out / "frames" / "000002.pos.f32").unlink()
    line = one_error_line(run_cli("render", out, "--to", tmp_path / "a.gif", "--size", "64x48", "--quiet"))
    assert "cannot render frame 2" in line and "missing" in line
    assert not (tmp_path / "a.gif").exists() and not list(tmp_path.glob(".a.gif*"))


def test_without_chromium_the_message_says_how_to_install_it(small_bake, tmp_path, monkeypatch):
    monkeypatch.setattr(browser, "find_chromium", lambda: None)
    with pytest.raises(browser.BrowserError, match="apt-get install -y chromium"):
        render.render(small_bake, str(tmp_path / "a.mp4"), render.RenderOptions(quiet=True))
    assert not (tmp_path / "a.mp4").exists()


def test_options_parse_as_documented():
    assert render.parse_frames("2:21", 24) == list(range(2, 22))  # as ressort export: both ends included
    assert render.parse_frames("::2", 5) == [0, 2, 4]
    assert render.parse_size("480x270") == (480, 270)
    assert render.parse_camera("30,20,4.5") == render.Camera(30, 20, 4.5)
    assert render.parse_target("0,0.5,0") == (0.0, 0.5, 0.0)
    with pytest.raises(ParameterError, match="X,Y,Z"):
        render.parse_target("0,1")
