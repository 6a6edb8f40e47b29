"""``ressort view``: the server's API and frame packets, and the page in headless Chromium (Debian's
/usr/bin/chromium through playwright): loads without console errors, draws the objects, follows the slider
and the keyboard, draws 100,000 points, shows a message for a missing or damaged frame, colours soft bodies by
their tets' stress and volume ratio."""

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
from ressort.viewer import ViewerServer, fields, frames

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
            rows = attr.get("rows", obj["count"])  # per-triangle attributes give their own row count
            count = rows * attr["size"]
            obj[name] = np.frombuffer(packet, dtype, count, start + attr["offset"]).reshape(rows, -1)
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


# --- soft bodies coloured by their tets' fields ------------------------------------------------------------------

VIRIDIS_TOP, VIRIDIS_BOTTOM = (0xFD, 0xE7, 0x25), (0x44, 0x01, 0x54)  # the stress ramp's ends (viewer/src/ramps.js)


@pytest.fixture(scope="module")
def cantilever(tmp_path_factory) -> Path:
    """A 1 m beam of 10 × 2 × 2 cells held at x = 0, sagging under gravity (11 frames over 0.5 s): its stress is
    highest near the held end and lowest at the free end; and a crate (a rigid body, no soft body) on the ground
    behind the held end, out of the beam's way."""
    scene = {
        "format": 1,
        "settings": {"duration": 0.5, "fps": 20, "integrator": "implicit_euler"},
        "soft_body": [
            {
                "name": "beam",
                "mesh": {"box": {"size": [1.0, 0.2, 0.2], "cells": [10, 2, 2], "center": [0.5, 1.0, 0.0]}},
                "material": "stable_neo_hookean",
                "youngs_modulus": 1e6,
                "poisson_ratio": 0.4,
                "density": 1000.0,
                "fixed": {"box": {"min": [-0.001, 0.0, -1.0], "max": [0.001, 2.0, 1.0]}},
            }
        ],
        "rigid_body": [{"name": "crate", "shape": {"box": {"size": [0.2, 0.2, 0.2]}}, "position": [-0.4, 0.1, 0.0]}],
        "collider": [{"name": "ground", "shape": {"plane": {"normal": [0, 1, 0]}}}],
    }
    out = tmp_path_factory.mktemp("cantilever") / "bake"
    ressort.World.from_dict(scene).bake(out)
    return out


@pytest.fixture(scope="module")
def jelly_ball(tmp_path_factory) -> Path:
    """A soft ball filled from a surface mesh, dropped: drawn by its embedded surface (jelly.surface)."""
    scene = {
        "format": 1,
        "settings": {"duration": 0.2, "fps": 20, "integrator": "implicit_euler"},
        "soft_body": [
            {
                "name": "jelly",
                "mesh": {"surface": str(SCENES_DIR / "meshes" / "ball.obj"), "resolution": 6},
                "scale": 0.1,
                "youngs_modulus": 2e4,
                "poisson_ratio": 0.4,
            }
        ],
        "collider": [{"name": "ground", "shape": {"plane": {"normal": [0, 1, 0], "offset": -0.1}}}],
    }
    out = tmp_path_factory.mktemp("jelly") / "bake"
    ressort.World.from_dict(scene).bake(out)
    return out


def test_each_boundary_triangle_is_matched_to_the_one_tet_it_is_a_face_of(cantilever):
    bake = ressort.open_bake(cantilever)
    tets, triangles = bake.tets("beam").astype(np.int64), bake.triangles("beam").astype(np.int64)
    owner = fields.bake_triangle_tets(bake, "beam")
    assert owner.shape == (len(triangles),) == (176,)
    # Brute force: the tets holding all three corners of each triangle; there is exactly one, the one found.
    holds = (tets[None, :, :, None] == triangles[:, None, None, :]).any(axis=2).all(axis=2)
    assert (holds.sum(axis=1) == 1).all()
    np.testing.assert_array_equal(owner, holds.argmax(axis=1))
    two_tets = np.array([[0, 1, 2, 3], [1, 2, 3, 4]])
    with pytest.raises(ValueError, match=r"triangle 0 \[3, 2, 1\] is a face of 2 tets"):
        fields.triangle_tets(two_tets, [[3, 2, 1]])  # the face they share: inside, no boundary
    with pytest.raises(ValueError, match=r"triangle 1 \[0, 1, 4\] is a face of no tet"):
        fields.triangle_tets(two_tets, [[0, 2, 1], [0, 1, 4]])
    np.testing.assert_array_equal(fields.triangle_tets(two_tets, [[4, 3, 2], [0, 2, 1]]), [1, 0])


def test_frame_packets_carry_each_triangles_tet_stress_and_volume_ratio(cantilever):
    bake = ressort.open_bake(cantilever)
    view = frames.describe(bake)
    assert [(o["name"], o["fields"]) for o in view["objects"]] == [("beam", True), ("crate", False)]
    owner = fields.bake_triangle_tets(bake, "beam")
    for k in (0, 6):
        beam, crate = decode_packet(frames.frame_packet(bake, k))["objects"]
        assert beam["attributes"]["stress"]["per"] == "triangle" and beam["attributes"]["stress"]["rows"] == 176
        np.testing.assert_array_equal(beam["stress"][:, 0], bake.stress("beam", k)[owner].astype(np.float32))
        np.testing.assert_array_equal(
            beam["volume_ratio"][:, 0], bake.volume_ratio("beam", k)[owner].astype(np.float32)
        )
        np.testing.assert_array_equal(beam["position"], bake.positions("beam", k))
        assert set(crate["attributes"]) == {"position"}
    assert np.all(decode_packet(frames.frame_packet(bake, 6))["objects"][0]["stress"] > 0)


def test_the_fields_range_spans_the_whole_bake(cantilever, jelly_ball):
    bake = ressort.open_bake(cantilever)
    stress = np.array([bake.stress("beam", k) for k in range(bake.frame_count)])
    ratio = np.array([bake.volume_ratio("beam", k) for k in range(bake.frame_count)])
    with ViewerServer(cantilever) as server:
        served = json.load(urllib.request.urlopen(server.url + "api/fields"))
    assert served == fields.describe_fields(bake)
    assert served["frames"] == served["frame_count"] == 11
    assert served["objects"] == [{"index": 0, "name": "beam", "tets": 200, "triangles": 176, "surface": None}]
    s = served["fields"]["stress"]
    assert (s["label"], s["unit"], s["centre"]) == ("von Mises stress", "Pa", None)
    assert s["min"] == stress.min() and s["max"] == stress.max() and s["range"] == [s["min"], s["max"]]
    assert s["min"] < 1e-3 and s["max"] > 5e4  # at rest at frame 0, sagging later
    j = served["fields"]["volume_ratio"]
    assert (j["label"], j["unit"], j["centre"]) == ("volume ratio J", "", 1.0)
    assert j["min"] == ratio.min() and j["max"] == ratio.max()
    half = max(1 - ratio.min(), ratio.max() - 1)
    assert j["range"] == pytest.approx([1 - half, 1 + half], abs=1e-12) and half > 0.01
    # A ball drawn by its embedded surface: the soft body names it.
    ball = fields.describe_fields(ressort.open_bake(jelly_ball))
    assert ball["objects"][0]["name"] == "jelly" and ball["objects"][0]["surface"] == 1
    assert ressort.open_bake(jelly_ball).objects[1] == "jelly.surface"


def on_canvas(page: Page, covers=("#legend", "#panel", "#controls")) -> np.ndarray:
    """The pixels of the page's screenshot that show the canvas: none under the legend, panel or controls."""
    mask = np.ones((SIZE["height"], SIZE["width"]), dtype=bool)
    for selector in covers:
        box = page.page.locator(selector).bounding_box()  # None while hidden
        if box:
            x, y = int(box["x"]), int(box["y"])
            mask[max(y - 2, 0) : y + int(box["height"]) + 3, max(x - 2, 0) : x + int(box["width"]) + 3] = False
    return mask


def luminance(colors: np.ndarray) -> np.ndarray:
    return colors @ np.array([0.2126, 0.7152, 0.0722])


@needs_chromium
def test_soft_bodies_are_coloured_by_stress_and_volume_ratio_per_frame(open_page, cantilever):
    bake = ressort.open_bake(cantilever)
    owner = fields.bake_triangle_tets(bake, "beam")
    rest_x = bake.positions("beam", 0)[bake.triangles("beam")].mean(axis=1)[:, 0]
    peak = int(np.argmax([bake.stress("beam", k).max() for k in range(bake.frame_count)]))
    top = max(bake.stress("beam", k).max() for k in range(bake.frame_count))
    page = open_page(cantilever, f"?play=0&frame={peak}&grid=0")
    assert page.ready == {"ok": True, "frame": peak}
    plain = page.pixels()
    hook = "window.ressortViewer"
    assert page.eval(f"{hook}.coloring()") == {
        "mode": "none",
        "available": True,
        "range": None,
        "unit": None,
        "legend": None,
    }
    assert page.page.locator("#coloring").input_value() == "none"
    assert page.page.locator("#coloring-section").is_visible()
    assert page.eval(f"{hook}.faceColors('beam')")["shown"] is False

    # The panel's choice: von Mises stress.
    page.page.select_option("#coloring", "stress")
    page.page.wait_for_function(f"{hook}.coloring().mode === 'stress'")
    page.eval(f"{hook}.redraw()")
    state = page.eval(f"{hook}.coloring()")
    assert state["range"] == [0.0, pytest.approx(top, rel=1e-6)] and state["unit"] == "Pa"
    legend = page.page.locator("#legend")
    assert legend.is_visible()
    text = legend.inner_text()
    assert "von Mises stress [kPa]" in text, text
    reached = re.search(r"bake: 0 to ([\d.]+) kPa over all 11 frames", text)
    assert reached and float(reached.group(1)) == pytest.approx(top / 1e3, rel=5e-3), text
    painted = page.eval(f"{hook}.faceColors('beam')")
    assert painted["shown"] is True
    np.testing.assert_allclose(painted["values"], bake.stress("beam", peak)[owner], rtol=1e-6)
    colors = np.array(painted["colors"], dtype=float)
    # The bake's largest stress, near the held end, is the ramp's top; the free end is at its bottom.
    assert rest_x[np.argmax(painted["values"])] < 0.2
    assert np.abs(colors[np.argmax(painted["values"])] - VIRIDIS_TOP).max() <= 1
    assert np.abs(colors[rest_x > 0.9] - VIRIDIS_BOTTOM).max() < 20
    assert luminance(colors[rest_x < 0.2]).max() > 3 * luminance(colors[rest_x > 0.9]).max()
    # Brighter for higher stress, triangle by triangle (viridis brightens along the ramp).
    by_value = luminance(colors[np.argsort(painted["values"])])
    assert np.all(np.diff(by_value) > -2)
    assert differs_from(page.pixels(), plain)[on_canvas(page)].mean() > 0.005, "the colouring changed nothing"
    # The crate (a rigid body) is no soft body: drawn as before.
    assert page.eval(f"{hook}.faceColors('crate')") is None

    # Another frame: the colours follow it, on the same range.
    assert page.set_frame(2)["ok"]
    early = page.eval(f"{hook}.faceColors('beam')")
    np.testing.assert_allclose(early["values"], bake.stress("beam", 2)[owner], rtol=1e-6)
    assert luminance(np.array(early["colors"], dtype=float)).mean() < luminance(colors).mean() - 10
    assert page.eval(f"{hook}.coloring()")["range"] == state["range"]
    # Playing: every frame shown is painted with its own values.
    page.eval(f"{hook}.play()")
    page.page.wait_for_function(f"{hook}.stats().frame >= 5")
    page.eval(f"{hook}.pause()")
    shown = page.eval(f"{hook}.stats()")["frame"]
    played = page.eval(f"{hook}.faceColors('beam')")["values"]
    np.testing.assert_allclose(played, bake.stress("beam", shown)[owner], rtol=1e-6)
    assert page.set_frame(2)["ok"]

    # The volume ratio, by the key C: a ramp centred on 1.
    page.page.locator("#view").click()
    page.page.keyboard.press("c")
    page.page.wait_for_function(f"{hook}.coloring().mode === 'volume_ratio'")
    assert page.page.locator("#coloring").input_value() == "volume_ratio"
    low, high = page.eval(f"{hook}.coloring()")["range"]
    assert (low + high) / 2 == pytest.approx(1.0, abs=1e-12) and high > 1.01
    text = legend.inner_text()
    assert "volume ratio J" in text and "\n1\n" in f"\n{text}\n".replace("\t", "\n"), text
    assert "Pa" not in text and "compressed" in text, text
    ratio = page.eval(f"{hook}.faceColors('beam')")
    np.testing.assert_allclose(ratio["values"], bake.volume_ratio("beam", 2)[owner], rtol=1e-6)
    assert ratio["colors"] != early["colors"]

    # Back to none: the plain material and no legend.
    page.page.select_option("#coloring", "none")
    page.page.wait_for_function(f"{hook}.coloring().mode === 'none'")
    assert page.set_frame(peak)["ok"]
    assert not legend.is_visible()
    assert page.eval(f"{hook}.faceColors('beam')")["shown"] is False
    page.eval(f"{hook}.redraw()")
    # Left of the panel (whose fps readout changes): the canvas and where the legend was, as before.
    # On the canvas, the legend gone, as before.
    assert not differs_from(page.pixels(), plain)[on_canvas(page)].any(), "the plain material did not come back"
    assert page.errors == []


@needs_chromium
def test_an_embedded_surface_gives_way_to_the_coloured_boundary(open_page, jelly_ball, tmp_path):
    page = open_page(jelly_ball, "?play=0&frame=3&color=volume_ratio")
    assert page.ready["ok"], page.ready
    hook = "window.ressortViewer"
    visible = {o["name"]: o["visible"] for o in page.eval(f"{hook}.stats()")["objects"]}
    assert visible == {"jelly": True, "jelly.surface": False}
    boxes = page.page.locator("#objects input[type=checkbox]")
    assert [boxes.nth(i).is_checked() for i in range(2)] == [True, False]
    state = page.eval(f"{hook}.coloring()")
    assert state["mode"] == "volume_ratio"
    assert "jelly: coloured on its tet boundary, shown in place of jelly.surface" in state["legend"]
    assert page.eval(f"{hook}.faceColors('jelly')")["shown"] is True
    assert page.eval(f"{hook}.faceColors('jelly.surface')") is None
    result = page.eval(f"{hook}.setColoring('none')")
    assert result == {"ok": True, "mode": "none"}
    visible = {o["name"]: o["visible"] for o in page.eval(f"{hook}.stats()")["objects"]}
    assert visible == {"jelly": False, "jelly.surface": True}
    assert [boxes.nth(i).is_checked() for i in range(2)] == [False, True]
    assert page.errors == []
    # A bake without soft bodies: no control, and asking for a colouring says why.
    cloth = open_page(write_bake(tmp_path / "cloth", [grid_cloth(8, 2)]), "?play=0")
    assert cloth.ready["ok"]
    assert not cloth.page.locator("#coloring-section").is_visible()
    refused = cloth.eval(f"{hook}.setColoring('stress')")
    assert refused["ok"] is False and "no soft body" in refused["error"]
    assert cloth.eval(f"{hook}.coloring()")["mode"] == "none" and cloth.errors == []
