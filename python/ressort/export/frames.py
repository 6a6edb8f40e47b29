"""``--frames A:B[:step]``: which frames of a bake an export writes."""

from __future__ import annotations

from ressort.errors import ParameterError

SYNTAX = "A (one frame), A:B (A to B, both included), A:B:STEP, A: (A to the last), :B"


def parse_frames(text: str | None, frame_count: int) -> list[int]:
    """The frame indices that ``text`` selects from a bake of ``frame_count`` frames (0 .. frame_count − 1).

    ``None`` or ``""`` selects every frame. ``A:B`` includes both ends, as frame ranges do in Blender and
    Houdini; ``STEP`` ≥ 1 keeps every STEP-th frame from A. A bad range is a ParameterError that names the
    range the bake has."""
    if frame_count <= 0:
        raise ParameterError("the bake has no frames to export")
    last = frame_count - 1
    if text is None or text.strip() == "":
        return list(range(frame_count))
    parts = text.strip().split(":")
    if len(parts) > 3:
        raise ParameterError(f"--frames {text!r}: too many ':'; write {SYNTAX}")

    def number(part: str, what: str, default: int) -> int:
        part = part.strip()
        if part == "":
            return default
        try:
            return int(part)
        except ValueError:
            raise ParameterError(f"--frames {text!r}: {what} {part!r} is not an integer; write {SYNTAX}") from None

    start = number(parts[0], "start", 0)
    stop = number(parts[1], "end", last) if len(parts) > 1 else start
    step = number(parts[2], "step", 1) if len(parts) > 2 else 1
    ends = ((start, "frame"),) if len(parts) == 1 else ((start, "start frame"), (stop, "end frame"))
    for value, what in ends:
        if not 0 <= value <= last:
            raise ParameterError(f"--frames {text!r}: {what} {value} is out of range: the bake has frames 0..{last}")
    if step < 1:
        raise ParameterError(f"--frames {text!r}: step {step} must be at least 1")
    if stop < start:
        raise ParameterError(f"--frames {text!r}: the end frame {stop} comes before the start frame {start}")
    return list(range(start, stop + 1, step))
