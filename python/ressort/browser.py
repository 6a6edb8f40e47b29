"""Headless Chromium for ``ressort render``, the viewer benchmark and the viewer tests.

Debian's Chromium (``apt-get install chromium``, which ``make build`` does when it is missing) driven by
Python playwright; no browser is ever downloaded. WebGL runs on SwiftShader (software), which headless
Chromium picks with the flags below on any machine, GPU or not, so pictures are the same everywhere.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from ressort.errors import RessortError

CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows",
]


class BrowserError(RessortError):
    """Headless Chromium or playwright is missing or fails to start (the message says how to install it)."""


def find_chromium() -> str | None:
    """The Chromium executable: $RESSORT_CHROMIUM, /usr/bin/chromium, or chromium / chromium-browser on PATH."""
    for candidate in (os.environ.get("RESSORT_CHROMIUM"), "/usr/bin/chromium"):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return candidate
    return shutil.which("chromium") or shutil.which("chromium-browser")


def launch(playwright):
    """A headless Chromium browser from a started ``sync_playwright()``; BrowserError when there is none."""
    executable = find_chromium()
    if executable is None:
        raise BrowserError(
            "headless rendering needs Chromium, which is not installed: `apt-get install -y chromium` "
            "(or `make build`, which installs it), or set RESSORT_CHROMIUM to a Chromium executable"
        )
    try:
        return playwright.chromium.launch(executable_path=executable, headless=True, args=CHROMIUM_FLAGS)
    except Exception as error:  # playwright raises its own Error with the browser's log
        first = str(error).strip().splitlines()[0] if str(error).strip() else repr(error)
        raise BrowserError(f"{executable} did not start headless: {first}") from None


def sync_playwright():
    """playwright's ``sync_playwright()``; BrowserError when the package is missing."""
    try:
        from playwright.sync_api import sync_playwright as start
    except ImportError:
        raise BrowserError("headless rendering needs the playwright package: pip install playwright") from None
    return start()
