"""One export's inputs as every format module receives them."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ressort.export.shapes import Shape


@dataclass
class Job:
    """The shapes to write, the frames (indices into the bake) and what the files record about their source."""

    shapes: list[Shape]
    frames: list[int]
    fps: float  # frames per second of the bake: frame k is at t = k / fps
    times: dict[int, float]  # frame → time [s] as the bake's manifest gives it
    source: Path  # the bake folder
    engine_version: str
    encoding: str | None = None  # a format's sub-format (usd: "usdc" or "usda")

    @property
    def first(self) -> int:
        return self.frames[0]

    @property
    def last(self) -> int:
        return self.frames[-1]

    @property
    def step(self) -> int:
        return self.frames[1] - self.frames[0] if len(self.frames) > 1 else 1

    def describe(self, frame: int | None = None) -> str:
        """A one-line provenance note for file headers."""
        if frame is None:
            where = f"frames {self.first}..{self.last}"
        else:
            where = f"frame {frame}, t = {self.times[frame]:.6g} s"
        return f"ressort {self.engine_version} export of {self.source} ({where}, {self.fps:g} fps, y up, metres)"
