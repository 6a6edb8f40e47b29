"""The viewer's local HTTP server: the bundled page (``dist/``) and the bake through a small API.

    GET /                          the page (dist/index.html), then its script and style sheet
    GET /api/manifest              JSON: the bake as the page sees it (frames.describe)
    GET /api/report                JSON: report.json as the run wrote it (404 when there is none)
    GET /api/topology/<i>/<what>   object i's ``triangles`` or ``springs``: little-endian uint32
    GET /api/fields                JSON: the soft bodies' fields, their ranges over the bake (fields.describe_fields)
    GET /api/frame/<k>             frame k's packet (frames.frame_packet); errors are JSON {"error": message}

Frames are read on demand, one request each, so a bake of any size opens at once. The server listens on
127.0.0.1 only, on a free port unless one is given.
"""

from __future__ import annotations

import json
import mimetypes
import os
import socket
import sys
import threading
import webbrowser
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

from ressort.bake import Bake, open_bake
from ressort.errors import RessortError
from ressort.viewer import fields, frames

DIST = Path(__file__).resolve().parent / "dist"
BUNDLE_FILES = ("index.html", "viewer.js", "viewer.css")


class ViewerError(RessortError):
    """The viewer cannot start: no bundle, no bake, no port (the message says what to do)."""


def bundle_dir() -> Path:
    """The bundled page; a ViewerError that says how to build it when it is missing."""
    missing = [name for name in BUNDLE_FILES if not (DIST / name).is_file()]
    if missing:
        raise ViewerError(
            f"the viewer's page is not built ({DIST} lacks {', '.join(missing)}): run `make viewer` "
            "(npm ci --prefix viewer && node viewer/build.mjs), or `make build`"
        )
    return DIST


class _Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"  # keep-alive: the page streams many frames over a few connections
    server: _Server

    def log_message(self, format: str, *args) -> None:
        pass  # no access log on the terminal

    def _send(self, status: int, body: bytes, content_type: str, cache: str = "no-cache") -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", cache)
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, value) -> None:
        self._send(status, json.dumps(value, separators=(",", ":"), allow_nan=False).encode(), "application/json")

    def _error(self, status: int, message: str) -> None:
        self._json(status, {"error": message})

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_GET(self) -> None:
        path = unquote(urlsplit(self.path).path)
        try:
            if path.startswith("/api/"):
                self._api(path.removeprefix("/api/").strip("/").split("/"))
            else:
                self._static(path)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the page went away (reload, closed tab)
        except Exception as error:  # a bug here must answer, not hang the page
            print(f"ressort view: internal error on {path}: {error!r}", file=sys.stderr)
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, f"internal error: {error}")

    def _api(self, parts: list[str]) -> None:
        bake = self.server.bake
        if parts == ["manifest"]:
            self._json(HTTPStatus.OK, self.server.description())
        elif parts == ["fields"]:
            self._json(HTTPStatus.OK, self.server.fields())
        elif parts == ["report"]:
            try:
                self._send(HTTPStatus.OK, (bake.path / "report.json").read_bytes(), "application/json")
            except FileNotFoundError:
                self._error(HTTPStatus.NOT_FOUND, "the bake has no report.json")
        elif len(parts) == 3 and parts[0] == "topology" and parts[1].isdigit():
            try:
                with self.server.lock:
                    body = frames.topology(bake, int(parts[1]), parts[2])
            except frames.FrameError as error:
                self._error(error.status, str(error))
                return
            self._send(HTTPStatus.OK, body, "application/octet-stream")
        elif len(parts) == 2 and parts[0] == "frame" and parts[1].isdigit():
            try:
                with self.server.lock:  # one Bake, read by every handler thread: one reader at a time
                    body = frames.frame_packet(bake, int(parts[1]))
            except frames.FrameError as error:
                self._error(error.status, str(error))
                return
            self._send(HTTPStatus.OK, body, "application/octet-stream")
        else:
            self._error(HTTPStatus.NOT_FOUND, f"no such endpoint: /api/{'/'.join(parts)}")

    def _static(self, path: str) -> None:
        if path == "/favicon.ico":
            self._send(HTTPStatus.NO_CONTENT, b"", "image/x-icon")
            return
        name = "index.html" if path in ("", "/") else path.lstrip("/")
        root = self.server.dist
        file = (root / name).resolve()
        if not file.is_relative_to(root) or not file.is_file():
            self._error(HTTPStatus.NOT_FOUND, f"no such file: {path}")
            return
        content_type = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
        if content_type.startswith("text/") or content_type.endswith("javascript"):
            content_type += "; charset=utf-8"
        self._send(HTTPStatus.OK, file.read_bytes(), content_type)


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = False

    def __init__(self, address, bake: Bake, dist: Path):
        super().__init__(address, _Handler)
        self.bake = bake
        self.dist = dist
        self._description: dict | None = None
        self._fields: dict | None = None
        self.lock = threading.Lock()
        self._connections: set[socket.socket] = set()
        self._connections_lock = threading.Lock()

    def process_request(self, request, client_address) -> None:
        with self._connections_lock:
            self._connections.add(request)
        super().process_request(request, client_address)

    def handle_error(self, request, client_address) -> None:
        """A connection the page dropped while a handler waited for its next request (a reload, a closed tab,
        the renderer's browser quitting) is no error; anything else is said in one line, not a traceback."""
        error = sys.exc_info()[1]
        if isinstance(error, ConnectionError):
            return
        print(f"ressort view: connection from {client_address[0]} failed: {error!r}", file=sys.stderr)

    def shutdown_request(self, request) -> None:
        with self._connections_lock:
            self._connections.discard(request)
        super().shutdown_request(request)

    def close_connections(self) -> None:
        """Ends the kept-alive connections too, so a closed server answers nothing."""
        with self._connections_lock:
            connections = list(self._connections)
        for connection in connections:
            try:
                connection.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def description(self) -> dict:
        with self.lock:  # computed once, on first request (it reads a few frames for the bounds)
            if self._description is None:
                self._description = frames.describe(self.bake)
            return self._description

    def fields(self) -> dict:
        with self.lock:  # computed once, on first request (it reads every frame's field file for the ranges)
            if self._fields is None:
                self._fields = fields.describe_fields(self.bake)
            return self._fields


class ViewerServer:
    """The viewer's server for one bake, on 127.0.0.1 and a free port (or ``port``)::

    with ViewerServer("out/demo") as server:   # serving in a background thread
        print(server.url)
    """

    def __init__(self, bake: str | Path | Bake, host: str = "127.0.0.1", port: int = 0):
        # Opened from a path, every frame read is checked against its checksum (a corrupt frame is an error).
        self.bake = bake if isinstance(bake, Bake) else open_bake(bake, verify=True)
        dist = bundle_dir()
        try:
            self._server = _Server((host, port), self.bake, dist)
        except OSError as error:
            raise ViewerError(f"cannot listen on {host}:{port} ({error.strerror or error})") from None
        self._thread: threading.Thread | None = None

    @property
    def port(self) -> int:
        return int(self._server.server_address[1])

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/"

    def start(self) -> ViewerServer:
        """Serves in a background (daemon) thread."""
        self._thread = threading.Thread(target=self._server.serve_forever, name="ressort-view", daemon=True)
        self._thread.start()
        return self

    def serve_forever(self) -> None:
        self._server.serve_forever()

    def close(self) -> None:
        if self._thread is not None:
            self._server.shutdown()
            self._thread.join()
            self._thread = None
        self._server.close_connections()
        self._server.server_close()

    def __enter__(self) -> ViewerServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()


def view(out: Path, open_browser: bool = True, port: int = 0) -> int:
    """``ressort view OUT``: serves the bake until Ctrl-C; prints the URL and opens it in the browser."""
    server = ViewerServer(out, port=port)
    print(f"ressort view: {server.bake.path} ({server.bake.frame_count} frames) at {server.url}", flush=True)
    print("press Ctrl-C to stop", flush=True)
    if open_browser:
        display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        headless = sys.platform.startswith("linux") and not display  # a browser would only print errors
        try:
            opened = not headless and webbrowser.open(server.url)
        except Exception:  # webbrowser can fail in odd environments; the URL is printed anyway
            opened = False
        if not opened:
            print("(no browser opened here: open the URL above in one, over ssh after forwarding the port)", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        print("\nressort view: stopped", flush=True)
    finally:
        server.close()
    return 0
