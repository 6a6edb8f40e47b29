"""``ressort view``: the server's API and frame packets, and the page in headless Chromium (Debian's
/usr/bin/chromium through playwright): loads without console errors, draws the objects, follows the slider
and the keyboard, draws 100,000 points, shows a message for a missing or damaged frame."""

from __future__ import annotations

import io
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from conftest import SCENES_DIR, run_cli, write_rock_scene
from synthetic_bakes import grid_cloth, particle_cloud, write_bake

import ressort
from ressort import browser
from ressort.viewer import ViewerServer, frames

BACKGROUND = (0x1F, 0x23, 0x2A)  # the page's default background (viewer/src/params.js)
SIZE = {"width": 640, "height": 360}

needs_chromium = pytest.mark.skipif(
    browser.find_chromium() is None, reason="Chromium is not installed (make build installs Debian's chromium)"
)


# --- the API, without a browser ---------------------------------------------------------------------------------


def decode_packet(packet: bytes) -> dict:
    """The frame packet of python/ressort/viewer/frames.py, decoded with numpy."""
    assert packet[:4] == b"RSF1"
    (length,) = struct.unpack("<I", packet[4:8])
    start = 8 + length
    assert start % 8 == 0
    header = json.loads(packet[8:start])
    types = {"f32": "<f4", "u8": "u1", "u64": "<u8"}
    for obj in header["objects"]:
        for name, attr in obj["attributes"].items():
            assert attr["offset"] % 8 == 0
            dtype = np.dtype(types[attr["dtype"]])
            count = obj["count"] * attr["size"]
            obj[name] = np.frombuffer(packet, dtype, count, start + attr["offset"]).reshape(obj["count"], -1)
    return header


def test_frame_packet_holds_each_objects_positions(demo_bake):
    out, result = demo_bake
    assert result.returncode == 0, result.stderr
    bake = ressort.open_bake(out)
    header = decode_packet(frames.frame_packet(bake, 90))
    assert header["frame"] == 90 and header["time"] == pytest.approx(90 / bake.fps)
    counts = [o["count"] for o in header["objects"]]
    assert counts[:2] == [576, 8] and counts == [len(bake.positions(name, 90)) for name in bake.objects]
    for obj, name in zip(header["objects"], bake.objects, strict=True):
        np.testing.assert_array_equal(obj["position"], bake.positions(name, 90))


def test_describe_frames_the_bake_and_summarises_the_report(demo_bake):
    out, _ = demo_bake
    view = frames.describe(ressort.open_bake(out))
    drawn = [(o["name"], o["draw"]) for o in view["objects"]]
    tower = [(f"tower[{k}]", "mesh") for k in range(10)]
    assert drawn == [("sheet", "mesh"), *tower, ("bowler", "mesh"), ("sparks", "points")]
    assert view["objects"][0]["triangles"] == 1058 and view["objects"][1]["triangles"] == 12
    assert [c["kind"] for c in view["colliders"]] == ["sphere", "box", "plane"]
    low, high = np.array(view["bounds"]["min"]), np.array(view["bounds"]["max"])
    assert (high > low).all() and low[1] >= -5e-3 and high[1] == pytest.approx(1.2, abs=1e-3)
    report = view["report"]
    assert report["status"] == "complete" and len(report["energy"]) == view["frame_count"] == 181
    # E₀ = m g y of the cloth (0.2 kg/m² · 0.64 m² at 1.2 m), of the ten 0.5184 kg crates (Σ y = 3 m) and of the
    # 2.513 kg ball thrown from 0.35 m at (−3.5, 1.2, 0) m/s, plus its ½ m v²; no spark is born yet
    g, ball = 9.81, 600 * 4 / 3 * np.pi * 0.1**3
    energy = 0.128 * g * 1.2 + 10 * 300 * 0.12**3 * g * 0.3 + ball * g * 0.35 + 0.5 * ball * (3.5**2 + 1.2**2)
    assert report["energy"][0] == pytest.approx(energy, rel=1e-6)


class EmitterBake(ressort.Bake):
    """A bake whose one object is a particle system: the count grows every frame, with ids, colours and sizes
    (what Bake.attributes will return for emitters)."""

    def positions(self, name, frame):
        n = 50 * (frame + 1)
        t = np.linspace(0, 4 * np.pi, n)
        return np.column_stack([np.cos(t) * 0.4, np.linspace(0, 1, n), np.sin(t) * 0.4]).astype(np.float32)

    def attributes(self, name, frame):
        n = 50 * (frame + 1)
        color = np.zeros((n, 4))
        color[:, 0] = 1.0  # pure red, opaque
        color[:, 3] = 1.0
        ids = np.arange(n, dtype=np.uint64) + 2**40
        return {"id": ids, "color": color, "size": np.full(n, 0.05), "age": np.linspace(0.0, 1.0, n)}


@pytest.fixture(scope="module")
def emitter_bake(tmp_path_factory) -> EmitterBake:
    out = tmp_path_factory.mktemp("emitter") / "bake"
    cloud = particle_cloud(1, 4, name="sparks")
    write_bake(out, [{**cloud, "kind": "particle_system"}])
    return EmitterBake(out)


def test_packet_carries_a_varying_count_and_per_point_attributes(emitter_bake):
    header = decode_packet(frames.frame_packet(emitter_bake, 2))
    (sparks,) = header["objects"]
    assert sparks["count"] == 150
    assert sparks["id"].dtype == np.uint64 and sparks["id"][0, 0] == 2**40
    assert sparks["color"].dtype == np.uint8
    assert (sparks["color"] == [255, 0, 0, 255]).all()  # linear red 1.0 is sRGB 255
    assert sparks["size"][:, 0] == pytest.approx(0.05)
    assert sparks["age"].shape == (150, 1)


def test_server_answers_the_api_and_errors_as_json(tmp_path):
    out = write_bake(tmp_path / "bake", [grid_cloth(8, 3)])
    (out / "frames" / "000001.pos.f32").unlink()
    with ViewerServer(out) as server:
        manifest = json.load(urllib.request.urlopen(server.url + "api/manifest"))
        assert manifest["frame_count"] == 3 and manifest["objects"][0]["draw"] == "mesh"
        triangles = urllib.request.urlopen(server.url + "api/topology/0/triangles").read()
        assert len(triangles) == 4 * 3 * 2 * 7 * 7
        assert urllib.request.urlopen(server.url + "api/frame/0").read()[:4] == b"RSF1"
        page = urllib.request.urlopen(server.url).read().decode()
        assert 'src="viewer.js"' in page and 'id="message"' in page
        for path, status, text in [
            ("api/frame/1", 404, "missing"),
            ("api/frame/7", 404, "out of range"),
            ("api/nothing", 404, "no such endpoint"),
            ("../../etc/passwd", 404, "no such file"),
        ]:
            with pytest.raises(urllib.error.HTTPError) as error:
                urllib.request.urlopen(server.url + path)
            assert error.value.code == status
            assert text in json.loads(error.value.read())["error"]


def test_a_connection_reset_by_the_page_prints_nothing(tmp_path, capfd):
    # A kept-alive connection the browser resets while the server waits for its next request (what a
    # renderer's browser does when it quits) used to print socketserver's traceback.
    out = write_bake(tmp_path / "bake", [grid_cloth(4, 2)])
    with ViewerServer(out) as server:
        for _ in range(3):
            connection = socket.create_connection(("127.0.0.1", server.port))
            connection.sendall(b"GET /api/manifest HTTP/1.1\r\nHost: x\r\n\r\n")
            assert connection.recv(4096).startswith(b"HTTP/1.1 200")
            # Close with a reset (SO_LINGER 0) while the handler reads the next request line.
            connection.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            connection.close()
        time.sleep(0.3)
        assert json.load(urllib.request.urlopen(server.url + "api/manifest"))["frame_count"] == 2
    captured = capfd.readouterr()
    assert "Traceback" not in captured.err and captured.err == "", captured.err


def test_opening_a_long_bake_reads_a_handful_of_frames_not_all(tmp_path, monkeypatch):
    """Frames are streamed: describing a 400-frame bake reads the five frames the camera is framed on, and a frame
    request reads that frame only."""
    out = write_bake(tmp_path / "bake", [particle_cloud(50, 400)])
    read: list[int] = []
    original = ressort.Bake.frame_rows

    def counting(self, frame, key="positions"):
        read.append(frame)
        return original(self, frame, key)

    monkeypatch.setattr(ressort.Bake, "frame_rows", counting)
    with ViewerServer(out) as server:
        started = time.perf_counter()
        manifest = json.load(urllib.request.urlopen(server.url + "api/manifest"))
        assert time.perf_counter() - started < 2.0
        assert manifest["frame_count"] == 400 and len(manifest["times"]) == 400
        assert sorted(set(read)) == [0, 100, 200, 299, 399]
        read.clear()
        urllib.request.urlopen(server.url + "api/frame/250").read()
        assert set(read) == {250}


def test_view_on_a_folder_that_is_not_a_bake_says_so_and_exits_1(tmp_path):
    result = run_cli("view", tmp_path, "--no-browser", timeout=30)
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ressort: error:") and "not a bake directory" in lines[0]
    missing = run_cli("view", tmp_path / "nowhere", "--no-browser", timeout=30)
    assert missing.returncode == 1 and "no such folder" in missing.stderr


def test_view_no_browser_prints_the_url_and_serves_until_interrupted(demo_bake):
    out, _ = demo_bake
    process = subprocess.Popen(
        [sys.executable, "-m", "ressort.cli", "view", str(out), "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        stdin=subprocess.DEVNULL,
    )
    try:
        line = process.stdout.readline()
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert match, line
        manifest = json.load(urllib.request.urlopen(match.group(0) + "api/manifest", timeout=10))
        assert manifest["name"] == "demo" and manifest["frame_count"] == 181
    finally:
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=10)
    assert process.returncode == 0, stderr
    assert "Traceback" not in stdout + stderr and "stopped" in stdout


# --- the page in headless Chromium ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def chromium():
    if browser.find_chromium() is None:
        pytest.skip("Chromium is not installed (make build installs Debian's chromium: apt-get install chromium)")
    with browser.sync_playwright() as playwright:
        instance = browser.launch(playwright)
        yield instance
        instance.close()


class Page:
    """A viewer page on a served bake, with its console errors and uncaught exceptions collected."""

    def __init__(self, chromium, url: str, size=SIZE):
        self.page = chromium.new_page(viewport=size, device_scale_factor=1)
        self.errors: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        self.page.goto(url)
        self.ready = self.page.evaluate("window.ressortViewer.ready")

    def eval(self, script: str, arg=None):
        return self.page.evaluate(script, arg)

    def set_frame(self, k: int) -> dict:
        return self.eval("k => window.ressortViewer.setFrame(k)", k)

    def pixels(self) -> np.ndarray:
        from PIL import Image

        return np.asarray(Image.open(io.BytesIO(self.page.screenshot())).convert("RGB")).astype(np.int16)

    def message(self) -> str | None:
        element = self.page.locator("#message")
        return element.text_content() if element.is_visible() else None

    def close(self):
        self.page.close()


@pytest.fixture
def open_page(chromium):
    pages, servers = [], []

    def open_(bake, query: str = "", size=SIZE) -> Page:
        server = ViewerServer(bake).start()
        servers.append(server)
        page = Page(chromium, server.url + query, size)
        pages.append(page)
        return page

    yield open_
    for page in pages:
        page.close()
    for server in servers:
        server.close()


def differs_from(pixels: np.ndarray, colour, tolerance: int = 12) -> np.ndarray:
    return np.abs(pixels - np.array(colour)).max(axis=2) > tolerance


@needs_chromium
def test_page_loads_without_console_errors_and_fills_the_panel(open_page, demo_bake):
    out, _ = demo_bake
    page = open_page(out)  # as a person opens it: playing, looping
    assert page.ready == {"ok": True, "frame": 0}
    page.page.wait_for_function("window.ressortViewer.stats().frame >= 20", timeout=20_000)
    page.eval("window.ressortViewer.pause()")
    page.eval("window.ressortViewer.setFrame(100)")
    assert page.errors == []
    panel = page.page.locator("#panel").inner_text()
    for text in ("demo", "complete", "sparks", "sheet", "rigid_body, 8 points", "cloth, 576 points", "implicit_euler"):
        assert text in panel
    assert page.page.locator("#energy-readout").inner_text().endswith(" J")
    assert page.message() is None
    stats = page.eval("window.ressortViewer.stats()")
    assert stats["frame"] == 100 and stats["error"] is None
    assert [o["points"] for o in stats["objects"]][:2] == [576, 8]


@needs_chromium
def test_canvas_shows_the_object_where_it_projects(open_page, tmp_path):
    """A cloth centred on the camera's target with grid and colliders off: the middle of the canvas is cloth,
    the corners are background; hiding the cloth leaves background only."""
    out = write_bake(tmp_path / "bake", [grid_cloth(16, 2, wave=0.0)])
    page = open_page(out, "?ui=0&play=0&grid=0&colliders=0&elevation=60")
    assert page.ready["ok"], page.ready
    shown = page.pixels()
    h, w, _ = shown.shape
    centre = shown[h // 2 - 20 : h // 2 + 20, w // 2 - 20 : w // 2 + 20]
    assert differs_from(centre, BACKGROUND).all(), "the cloth is not drawn in the middle of the canvas"
    assert not differs_from(shown[:8, :8], BACKGROUND).any(), "the corner is not background"
    page.eval("window.ressortViewer.setVisible('sheet', false)")
    page.eval("window.ressortViewer.redraw()")
    assert not differs_from(page.pixels(), BACKGROUND).any(), "something is drawn with the cloth hidden"
    assert page.errors == []


@needs_chromium
def test_slider_and_keyboard_move_through_the_frames(open_page, demo_bake):
    out, _ = demo_bake
    page = open_page(out, "?play=0")
    before = page.pixels()
    slide = "() => { const s = document.getElementById('slider'); s.value = 150; s.dispatchEvent(new Event('input')); }"
    page.eval(slide)
    page.page.wait_for_function("window.ressortViewer.stats().frame === 150")
    page.eval("window.ressortViewer.redraw()")
    after = page.pixels()
    assert differs_from(after, before).mean() > 0.005, "the picture did not change with the slider"
    assert page.page.locator("#slider-label").inner_text() == "150 / 180"
    keys = page.page.keyboard
    page.page.locator("#view").click()  # focus the page, not a control
    for key, frame in (("ArrowRight", 151), ("ArrowLeft", 150), ("Shift+ArrowRight", 160), ("End", 180), ("Home", 0)):
        keys.press(key)
        page.page.wait_for_function(f"window.ressortViewer.stats().frame === {frame}")
    keys.press(" ")
    page.page.wait_for_function("window.ressortViewer.stats().playing && window.ressortViewer.stats().frame > 0")
    keys.press(" ")
    page.page.wait_for_function("!window.ressortViewer.stats().playing")
    assert page.errors == []


@needs_chromium
def test_wireframe_trails_and_visibility_change_the_picture(open_page, demo_bake):
    out, _ = demo_bake
    page = open_page(out, "?ui=0&play=0&frame=40")
    assert page.ready == {"ok": True, "frame": 40}
    plain = page.pixels()
    page.eval("window.ressortViewer.setWireframe(true)")
    page.eval("window.ressortViewer.redraw()")
    wire = page.pixels()
    assert differs_from(wire, plain).mean() > 0.002, "the wireframe toggle changed nothing"
    page.eval("window.ressortViewer.setWireframe(false)")
    page.eval("window.ressortViewer.setTrails(false)")
    page.eval("window.ressortViewer.redraw()")
    untrailed = page.pixels()
    assert differs_from(untrailed, plain, tolerance=6).any(), "the sparks' trails were not drawn"
    page.eval("window.ressortViewer.setVisible('sparks', false)")
    page.eval("window.ressortViewer.redraw()")
    assert differs_from(page.pixels(), untrailed).any(), "hiding the sparks changed nothing"
    assert page.errors == []


@needs_chromium
def test_a_spring_network_is_drawn_as_points_and_springs(open_page, tmp_path):
    cloth = grid_cloth(10, 2)
    idx = np.arange(100).reshape(10, 10)
    springs = np.concatenate(
        [np.stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()], 1), np.stack([idx[:-1].ravel(), idx[1:].ravel()], 1)]
    )
    net = {"name": "net", "kind": "spring_network", "positions": cloth["positions"], "springs": springs}
    page = open_page(write_bake(tmp_path / "bake", [net]), "?ui=0&play=0&grid=0&colliders=0&elevation=50")
    assert page.ready["ok"], page.ready
    assert page.eval("window.ressortViewer.stats()")["objects"][0] == {
        "name": "net",
        "draw": "network",
        "points": 100,
        "visible": True,
        "trail": None,
    }
    drawn = differs_from(page.pixels(), BACKGROUND)
    assert 0.01 < drawn.mean() < 0.5, f"{drawn.mean():.1%} of the canvas drawn"  # lines and nodes, not a filled sheet
    assert page.errors == []


@needs_chromium
def test_a_frame_of_100000_points_renders(open_page, tmp_path):
    out = write_bake(tmp_path / "bake", [particle_cloud(100_000, 2)])
    started = time.perf_counter()
    page = open_page(out, "?ui=0&play=0&grid=0&colliders=0")
    assert page.ready["ok"], page.ready
    assert page.set_frame(1) == {"ok": True, "frame": 1}
    elapsed = time.perf_counter() - started
    stats = page.eval("window.ressortViewer.stats()")
    assert stats["objects"][0]["points"] == 100_000
    assert stats["objects"][0]["trail"] is False  # too many points for trails: switched off, not a stall
    covered = differs_from(page.pixels(), BACKGROUND).mean()
    assert covered > 0.2, f"only {covered:.1%} of the canvas shows points"
    assert page.errors == []
    assert elapsed < 20


@needs_chromium
def test_varying_count_with_per_point_colour_is_drawn(open_page, emitter_bake):
    page = open_page(emitter_bake, "?ui=0&play=0&grid=0&colliders=0")
    assert page.ready["ok"]
    for k in (0, 3, 1):
        assert page.set_frame(k)["ok"]
        assert page.eval("window.ressortViewer.stats()")["objects"][0]["points"] == 50 * (k + 1)
    pixels = page.pixels()
    red = (pixels[..., 0] > 120) & (pixels[..., 1] < 60) & (pixels[..., 2] < 60)
    assert red.mean() > 0.002, "the per-point colour (red) is not used"
    assert page.errors == []


def damaged_bake(tmp_path: Path, damage: str) -> Path:
    out = write_bake(tmp_path / damage, [grid_cloth(8, 4)])
    frame = out / "frames" / "000002.pos.f32"
    if damage == "missing":
        frame.unlink()
    elif damage == "truncated":
        frame.write_bytes(frame.read_bytes()[:100])
    elif damage == "corrupt":
        data = bytearray(frame.read_bytes())
        data[:16] = b"\xff" * 16  # NaNs, and the checksum no longer matches
        frame.write_bytes(bytes(data))
    return out


@needs_chromium
@pytest.mark.parametrize(
    ("damage", "text"),
    [("missing", "missing"), ("truncated", "truncated"), ("corrupt", "checksum")],
)
def test_a_damaged_frame_shows_a_message_not_a_blank_page(open_page, tmp_path, damage, text):
    page = open_page(damaged_bake(tmp_path, damage), "?play=0")
    assert page.ready["ok"]
    assert page.message() is None
    result = page.set_frame(2)
    assert result["ok"] is False
    message = page.message()
    assert message is not None and "frame 2" in message and text in message, message
    assert differs_from(page.pixels(), BACKGROUND).mean() > 0.01, "the page went blank"
    assert page.set_frame(3)["ok"]
    assert page.message() is None, "the message stays after a good frame"


@needs_chromium
def test_an_unreadable_first_frame_shows_a_message(open_page, tmp_path):
    out = write_bake(tmp_path / "bake", [grid_cloth(8, 2)])
    (out / "frames" / "000000.pos.f32").unlink()
    page = open_page(out, "?play=0")
    assert page.ready["ok"] is False
    message = page.message()
    assert message is not None and "frame 0" in message and "missing" in message, message


@needs_chromium
def test_without_webgl_the_page_says_so(chromium, tmp_path):
    with ViewerServer(write_bake(tmp_path / "bake", [grid_cloth(8, 2)])) as server:
        page = chromium.new_page(viewport=SIZE)
        try:
            page.add_init_script("HTMLCanvasElement.prototype.getContext = () => null;")  # a browser without WebGL
            page.goto(server.url)
            ready = page.evaluate("window.ressortViewer.ready")
            assert ready["ok"] is False and "WebGL is not available" in ready["error"]
            message = page.locator("#message")
            assert message.is_visible() and "WebGL is not available" in message.text_content()
        finally:
            page.close()


@needs_chromium
def test_a_server_that_went_away_is_reported(chromium, tmp_path):
    server = ViewerServer(write_bake(tmp_path / "bake", [grid_cloth(8, 40)])).start()
    page = Page(chromium, server.url + "?play=0")
    try:
        assert page.ready["ok"]
        server.close()
        result = page.set_frame(30)
        assert result["ok"] is False
        message = page.message()
        assert message is not None and "cannot be reached" in message, message
    finally:
        page.close()


def test_bundle_is_built_for_the_viewer():
    from ressort.viewer import bundle_dir

    dist = bundle_dir()
    build = json.loads((dist / "build.json").read_text())
    assert build["three"] == "0.187.0"
    script = (dist / "viewer.js").read_text()
    assert not re.search(r"""from\s*["']three""", script), "three.js is bundled, not imported"
    assert not re.search(r"https?://(cdn|unpkg|esm\.sh)", script), "the page must not load anything from the network"
    assert os.path.getsize(dist / "viewer.js") < 2_000_000


@needs_chromium
def test_an_engine_bake_of_emitters_and_shaped_colliders_is_drawn(open_page, tmp_path):
    """Fireworks from the engine (frame 0 has no particle yet; three systems, one a child of another) and a
    cloth over a ball, box and capsule: every frame shows the engine's counts, and the solids are drawn."""
    fireworks = tmp_path / "fireworks"
    # Cut to 40 frames: the bake completes (its [expect] frames = 180 no longer holds, hence no check of the code).
    run_cli("run", SCENES_DIR / "fireworks.toml", "-o", fireworks, "--frames", 40, "--quiet")
    bake = ressort.open_bake(fireworks)
    assert bake.status == "complete" and bake.frame_count == 41
    page = open_page(fireworks, "?ui=0&play=0")
    assert page.ready["ok"]
    for k in (0, 25, 40):
        assert page.set_frame(k)["ok"]
        shown = [o["points"] for o in page.eval("window.ressortViewer.stats()")["objects"]]
        assert shown == [len(bake.positions(name, k)) for name in bake.objects]
    assert page.errors == []
    scene = tmp_path / "solids.toml"
    scene.write_text(
        "format = 1\n[settings]\nduration = 0.1\n"
        '[[particles]]\nname = "dot"\npositions = [[0.0, 2.0, 0.0]]\nmass = 1.0\n'
        '[[collider]]\nname = "ball"\nshape = { sphere = { center = [-0.6, 0.3, 0.0], radius = 0.3 } }\n'
        '[[collider]]\nname = "crate"\nshape = { box = { center = [0.0, 0.2, 0.0], size = [0.4, 0.4, 0.4], '
        "rotate_deg = [0.0, 30.0, 0.0] } }\n"
        '[[collider]]\nname = "pole"\nshape = { capsule = { center = [0.6, 0.3, 0.0], radius = 0.1, height = 0.4 } }\n'
    )
    solids = tmp_path / "solids"
    assert run_cli("run", scene, "-o", solids, "--quiet").returncode == 0
    with_colliders = open_page(solids, "?ui=0&play=0&grid=0").pixels()
    without = open_page(solids, "?ui=0&play=0&grid=0&colliders=0").pixels()
    changed = np.abs(with_colliders - without).sum(axis=2) > 30
    assert changed.mean() > 0.01, "the ball, the crate and the pole are not drawn"
    rock = write_rock_scene(tmp_path / "rock.toml", duration=0.1)
    rock_bake = tmp_path / "rock"
    assert run_cli("run", rock, "-o", rock_bake, "--quiet").returncode == 0
    assert ressort.open_bake(rock_bake).colliders[0]["kind"] == "mesh"
    drawn = open_page(rock_bake, "?ui=0&play=0&grid=0").pixels()
    hidden = open_page(rock_bake, "?ui=0&play=0&grid=0&colliders=0").pixels()
    assert (np.abs(drawn - hidden).sum(axis=2) > 30).mean() > 0.01, "the mesh collider is not drawn"
    # Keyframed: the rock moves 0.6 m sideways over the bake, the dot stays (no gravity); frames 0 and 6 differ.
    rock.write_text(
        rock.read_text().replace("duration = 0.1", "duration = 0.1\ngravity = [0.0, 0.0, 0.0]")
        + "motion = { keyframes = [{ time = 0.0, position = [-0.3, 0.0, 0.0] }, "
        + "{ time = 0.1, position = [0.3, 0.0, 0.0] }] }\n"
    )
    rock_bake = tmp_path / "moving_rock"
    assert run_cli("run", rock, "-o", rock_bake, "--quiet").returncode == 0
    assert ressort.open_bake(rock_bake).colliders[0]["motion"][1] == [0.1, [0.3, 0.0, 0.0], [0.0, 0.0, 0.0]]
    page = open_page(rock_bake, "?ui=0&play=0&grid=0")
    first = page.pixels()
    assert page.set_frame(6)["ok"]
    assert (np.abs(page.pixels() - first).sum(axis=2) > 30).mean() > 0.01, "the keyframed rock does not move"
    assert page.errors == []
    # Turning in place about its centre (a quarter turn): the flattened, bumpy rock shows another outline.
    rock.write_text(
        rock.read_text()
        .replace(
            "motion = { keyframes",
            "motion = { pivot = [0.0, 0.3, 0.0], keyframes",
        )
        .replace("position = [-0.3, 0.0, 0.0] }", "}")
        .replace("position = [0.3, 0.0, 0.0] }", "rotate_deg = [90.0, 0.0, 0.0] }")
    )
    turning = tmp_path / "turning_rock"
    assert run_cli("run", rock, "-o", turning, "--quiet").returncode == 0
    page = open_page(turning, "?ui=0&play=0&grid=0")
    first = page.pixels()
    assert page.set_frame(6)["ok"]
    assert (np.abs(page.pixels() - first).sum(axis=2) > 30).mean() > 0.005, "the turning rock does not turn"
    assert page.errors == []
