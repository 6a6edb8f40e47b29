"""The progress line of a long export, in the style of ``ressort run``'s (stderr; carriage return on a terminal)."""

from __future__ import annotations

import math
import sys
import time
from typing import TextIO


class Progress:
    """``[#####-----] 60/120 frames  85 frames/s  ETA 0.7 s`` on stderr.

    Silent for ``quiet`` and for exports that end within ``delay`` seconds; on a terminal the line is
    rewritten in place (at most 10 times a second), elsewhere a plain line is printed every 2 seconds."""

    def __init__(
        self, total: int, unit: str = "frames", *, quiet: bool = False, stream: TextIO | None = None, delay: float = 0.5
    ):
        self.total = max(int(total), 0)
        self.unit = unit
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        self.delay = delay
        self.done = 0
        self.started = time.perf_counter()
        self._last_print = -math.inf
        self._printed = False
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def advance(self, count: int = 1) -> None:
        self.done = min(self.done + count, self.total)
        if self.quiet:
            return
        now = time.perf_counter()
        elapsed = now - self.started
        if elapsed < self.delay:
            return
        interval = 0.1 if self._tty else 2.0
        if now - self._last_print < interval and self.done < self.total:
            return
        self._last_print = now
        self._print(self.line(elapsed))

    def line(self, elapsed: float) -> str:
        fraction = self.done / self.total if self.total else 1.0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        width = 30
        bar = "#" * int(width * fraction) + "-" * (width - int(width * fraction))
        tail = f"  ETA {eta:.1f} s" if math.isfinite(eta) else ""
        return f"[{bar}] {self.done}/{self.total} {self.unit}  {rate:,.0f} {self.unit}/s{tail}"

    def _print(self, line: str) -> None:
        self._printed = True
        if self._tty:
            print("\r" + line, end="", file=self.stream, flush=True)
        else:
            print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """Ends the line on a terminal (only if something was printed)."""
        if self._printed and self._tty:
            print(file=self.stream, flush=True)
