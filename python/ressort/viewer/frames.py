"""What the viewer's page sees of a bake: one description and one binary frame packet, whatever the object kinds.

Everything here goes through ``ressort.open_bake`` (``Bake.positions``, ``Bake.triangles``, ``Bake.springs``, for
kinds that carry per-point data ``Bake.attributes``, and for soft bodies ``Bake.tets``, ``Bake.stress`` and
``Bake.volume_ratio`` through fields.py), so a new object kind plugs in at one place: ``KINDS``.

Frame packet (``/api/frame/<k>``), little-endian::

    bytes 0..4    b"RSF1"
    bytes 4..8    uint32 H: length of the JSON header that follows (padded with spaces so the data starts 8-aligned)
    bytes 8..8+H  JSON: {"frame": k, "time": t, "objects": [{"index": i, "count": n,
                          "attributes": {"position": {"offset": o, "dtype": "f32", "size": 3}, ...}}]}
    then          the data section (it starts at 8 + H, a multiple of 8): the attribute blocks, each at its
                  "offset" from the start of the data section, a multiple of 8

Attributes: ``position`` (f32 × 3, always), and where the object has them ``color`` (u8 × 4, rgba, normalised),
``size`` (f32, sprite diameter in metres), ``id`` (u64: a point's identity across frames, for trails when the
point count changes), ``age`` (f32, s). The count may change from frame to frame.

Soft bodies add per-triangle attributes: ``stress`` and ``volume_ratio`` (f32, one value a boundary triangle,
its tet's; see fields.py), whose entries say so with ``"per": "triangle"`` and ``"rows"`` (the triangle count)
in place of the point count.
"""

from __future__ import annotations

import json
import math
import os
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ressort.bake import Bake
from ressort.errors import BakeError, ParameterError
from ressort.viewer import fields

MAGIC = b"RSF1"
ALIGN = 8


@dataclass(frozen=True)
class Kind:
    """How the viewer draws an object kind of the bake format."""

    draw: str  # "mesh" (shaded triangles), "network" (points and springs as lines) or "points" (round sprites)
    attributes: bool = False  # per-point data beside the positions through Bake.attributes(name, frame)
    fields: bool = False  # per-tet fields, sent per boundary triangle (fields.triangle_fields)


# The one place where an object kind of the bake meets the viewer. A kind missing here is drawn from its
# topology: triangles → mesh, springs → network, otherwise points.
KINDS: dict[str, Kind] = {
    "particles": Kind("points"),
    "spring_network": Kind("network"),
    "cloth": Kind("mesh"),
    "particle_system": Kind("points", attributes=True),
    "rigid_body": Kind("mesh"),
    "soft_body": Kind("mesh", fields=True),
    "soft_body_surface": Kind("mesh"),
}

# Names a bake may give per-point attributes, mapped onto the packet's names.
ATTRIBUTE_NAMES = {
    "id": "id",
    "ids": "id",
    "color": "color",
    "colour": "color",
    "colors": "color",
    "colours": "color",
    "rgba": "color",
    "size": "size",
    "sizes": "size",
    "age": "age",
    "ages": "age",
}

# Default colours, by how the object is drawn (cloth warm, particles cool), in the order of the objects.
PALETTES = {
    "mesh": ["#e8904a", "#d9605a", "#c9b458", "#b07cc6"],
    "network": ["#9ccfff", "#ffd27a", "#a5e3b5", "#f0a5c8"],
    "points": ["#4ea1ff", "#5fd39f", "#c08cff", "#ff8f6b"],
}


class FrameError(Exception):
    """A frame that cannot be served (missing, truncated, corrupt): ``status`` is the HTTP status to answer."""

    def __init__(self, message: str, status: int = 500):
        super().__init__(message)
        self.status = status


def _draw_of(obj: dict) -> str:
    kind = KINDS.get(obj.get("kind", ""))
    if kind is not None:
        return kind.draw
    if obj.get("triangles"):
        return "mesh"
    if obj.get("springs"):
        return "network"
    return "points"


def _has_attributes(obj: dict) -> bool:
    kind = KINDS.get(obj.get("kind", ""))
    return bool(kind and kind.attributes)


def _has_fields(obj: dict) -> bool:
    kind = KINDS.get(obj.get("kind", ""))
    return bool(kind and kind.fields and isinstance(obj.get("soft_body"), dict))


def bounds(bake: Bake, samples: int = 5) -> dict:
    """Axis-aligned bounds of every finite point over a few frames spread over the bake (first, last, between).

    Unreadable frames are skipped; with nothing readable the bounds are the unit cube around the origin."""
    n = bake.frame_count
    frames = sorted({round(i * (n - 1) / max(samples - 1, 1)) for i in range(samples)}) if n > 0 else []
    low = np.full(3, np.inf)
    high = np.full(3, -np.inf)
    for frame in frames:
        for name in bake.objects:
            try:
                x = np.asarray(bake.positions(name, frame), dtype=np.float64).reshape(-1, 3)
            except (BakeError, ParameterError, OSError, ValueError):
                continue
            x = x[np.isfinite(x).all(axis=1)]
            if len(x):
                low = np.minimum(low, x.min(axis=0))
                high = np.maximum(high, x.max(axis=0))
    for lo, hi in _solid_collider_bounds(bake.manifest.get("colliders") or []):
        low, high = np.minimum(low, lo), np.maximum(high, hi)
    if not np.isfinite(low).all():
        low, high = np.full(3, -1.0), np.full(3, 1.0)
    return {"min": low.tolist(), "max": high.tolist(), "frames": frames}


def _solid_collider_bounds(colliders: list[dict]) -> list[tuple[np.ndarray, np.ndarray]]:
    """The boxes around the sphere, box, capsule and mesh colliders (planes are unbounded), over the whole
    of a keyframed collider's path, so the camera frames them with the objects."""
    boxes = []
    for c in colliders:
        boxes.extend(_swept(box, c.get("motion"), c.get("pivot")) for box in _collider_bounds(c))
    return boxes


def _swept(box: tuple[np.ndarray, np.ndarray], motion, pivot) -> tuple[np.ndarray, np.ndarray]:
    """``box`` over every key of ``motion`` (``[time, [x, y, z], [α, β, γ]]``), when it has one: a turning box
    is first grown to the ball around ``pivot`` that holds it in any rotation, then moved by each translation."""
    try:
        shifts = np.asarray([key[1] for key in motion or []], dtype=float).reshape(-1, 3)
        turns = np.asarray([key[2] for key in motion or []], dtype=float).reshape(-1, 3)
        centre = np.asarray(pivot if pivot is not None else [0.0, 0.0, 0.0], dtype=float).reshape(3)
    except (TypeError, ValueError, IndexError):
        return box
    if not len(shifts) or not (np.isfinite(shifts).all() and np.isfinite(turns).all() and np.isfinite(centre).all()):
        return box
    lo, hi = box
    if np.any(turns != 0.0):
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        radius = float(np.linalg.norm(corners - centre, axis=1).max())
        lo, hi = centre - radius, centre + radius
    return lo + shifts.min(axis=0), hi + shifts.max(axis=0)


def _collider_bounds(c: dict) -> list[tuple[np.ndarray, np.ndarray]]:
    """The box around one solid collider at its unmoved place (none for a plane or a malformed entry)."""
    try:
        if c["kind"] == "sphere":
            center, r = np.asarray(c["center"], float), float(c["radius"])
            return [(center - r, center + r)]
        if c["kind"] == "capsule":
            a, b, r = np.asarray(c["a"], float), np.asarray(c["b"], float), float(c["radius"])
            return [(np.minimum(a, b) - r, np.maximum(a, b) + r)]
        if c["kind"] == "box":
            # The box's corners turned by its rotation (x, y, z, w): |R| h per axis.
            x, y, z, w = (float(q) for q in c["rotation"])
            rotation = np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                ]
            )
            extent = np.abs(rotation) @ np.asarray(c["half_extents"], float)
            center = np.asarray(c["center"], float)
            return [(center - extent, center + extent)]
        if c["kind"] == "mesh":
            vertices = np.asarray(c["vertices"], float).reshape(-1, 3)
            if len(vertices) and np.isfinite(vertices).all():
                return [(vertices.min(axis=0), vertices.max(axis=0))]
    except (KeyError, TypeError, ValueError):
        pass
    return []


def _report_summary(path: Path, frame_count: int) -> dict | None:
    """The run's report (report.json) cut to what the info panel shows: status, warnings, energy per frame."""
    try:
        report = json.loads((path / "report.json").read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(report, dict):
        return None
    series: dict[str, list] = {key: [None] * frame_count for key in ("energy", "kinetic_energy", "potential_energy")}
    for entry in report.get("frames", []) or []:
        k = entry.get("frame")
        if isinstance(k, int) and 0 <= k < frame_count:
            for key, values in series.items():
                value = entry.get(key)
                values[k] = value if isinstance(value, int | float) and math.isfinite(value) else None
    keep = (
        "status",
        "failure",
        "wall_time_s",
        "integrator",
        "steps_accepted",
        "steps_rejected",
        "cg_iterations",
        "energy_relative_spread",
        "warnings",
        "expect_failures",
    )
    return {**{key: report.get(key) for key in keep}, **series}


def describe(bake: Bake) -> dict:
    """The page's view of the bake (``/api/manifest``): settings, objects with how to draw them, colliders,
    times, the bounds to frame the camera on, and the report summary."""
    manifest = bake.manifest
    diagonal_box = bounds(bake)
    diagonal = float(np.linalg.norm(np.subtract(diagonal_box["max"], diagonal_box["min"]))) or 1.0
    objects = []
    drawn: dict[str, int] = {}
    for index, obj in enumerate(manifest["objects"]):
        draw = _draw_of(obj)
        palette = PALETTES[draw]
        color = palette[drawn.get(draw, 0) % len(palette)]
        drawn[draw] = drawn.get(draw, 0) + 1
        count = int(obj.get("point_count", 0))
        # A sprite diameter that reads well: about 3 % of the scene for a few points, smaller for a crowd.
        size = diagonal * 0.03 / max(1.0, (max(count, 1) / 100.0) ** (1 / 3)) if draw == "points" else None
        objects.append(
            {
                "index": index,
                "name": obj["name"],
                "kind": obj.get("kind", "unknown"),
                "draw": draw,
                "point_count": count,
                "triangles": (obj.get("triangles") or {}).get("count"),
                "springs": (obj.get("springs") or {}).get("count"),
                "attributes": _has_attributes(obj),
                "color": color,
                "size": size,
                # A soft body that carries a fine surface is drawn by it (its tet boundary can be turned on).
                "hidden": bool((obj.get("soft_body") or {}).get("surface")),
                # Whether the frame packets carry its per-triangle fields (the colouring by stress, by J).
                "fields": _has_fields(obj),
            }
        )
    frames_meta = manifest.get("frames", [])
    return {
        "format": "ressort-view",
        "version": 1,
        "name": bake.path.resolve().name,
        "path": str(bake.path.resolve()),
        "engine_version": manifest.get("engine_version"),
        "fps": bake.fps,
        "frame_count": bake.frame_count,
        "frames_planned": bake.frames_planned,
        "status": bake.status,
        "failure": manifest.get("failure"),
        "point_count": bake.point_count,
        "integrator": manifest.get("settings", {}).get("integrator"),
        "substeps": manifest.get("settings", {}).get("substeps"),
        "gravity": manifest.get("settings", {}).get("gravity"),
        "times": [float(f.get("time", i / bake.fps)) for i, f in enumerate(frames_meta[: bake.frame_count])],
        "bounds": diagonal_box,
        "objects": objects,
        "colliders": manifest.get("colliders", []) or [],
        "report": _report_summary(bake.path, bake.frame_count),
    }


def topology(bake: Bake, index: int, what: str) -> bytes:
    """Object ``index``'s ``triangles`` or ``springs`` as little-endian uint32 (empty when it has none)."""
    names = bake.objects
    if not 0 <= index < len(names):
        raise FrameError(f"no object {index}: the bake has objects 0..{len(names) - 1}", 404)
    if what not in ("triangles", "springs"):
        raise FrameError(f"unknown topology {what!r}: triangles or springs", 404)
    try:
        data = bake.triangles(names[index]) if what == "triangles" else bake.springs(names[index])
    except (OSError, ValueError) as error:
        raise FrameError(f"{names[index]}: {what} cannot be read ({error})") from None
    if data is None:
        return b""
    return np.ascontiguousarray(data, dtype="<u4").tobytes()


def _check_frame_file(bake: Bake, frame: int) -> None:
    """A FrameError (404) when the frame's file is not there; reading it (size, checksum) is the Bake's job."""
    entry = bake.manifest["frames"][frame]
    if not (bake.path / entry["positions"]).is_file():
        raise FrameError(f"frame {frame}: {entry['positions']} is missing from the bake", 404)


def _as_color(values: np.ndarray) -> np.ndarray:
    """rgb or rgba → (n, 4) uint8 sRGB: floats are linear in [0, 1] (the Bake API's colours; alpha stays
    linear), bytes are taken as sRGB already."""
    values = np.asarray(values)
    if values.ndim != 2 or values.shape[1] not in (3, 4):
        raise ValueError(f"colour must be (n, 3) or (n, 4), got {values.shape}")
    if values.dtype != np.uint8:
        linear = np.clip(np.nan_to_num(values.astype(np.float64)), 0.0, 1.0)
        rgb = linear[:, :3]
        srgb = np.where(rgb <= 0.0031308, 12.92 * rgb, 1.055 * rgb ** (1 / 2.4) - 0.055)
        values = (np.column_stack([srgb, linear[:, 3:]]) * 255.0 + 0.5).astype(np.uint8)
    if values.shape[1] == 3:
        values = np.column_stack([values, np.full(len(values), 255, dtype=np.uint8)])
    return values


def _encode(name: str, values: np.ndarray, count: int) -> tuple[np.ndarray, str, int] | None:
    """One attribute as (array, dtype tag, components), or None for one the viewer has no use for."""
    values = np.asarray(values)
    if len(values) != count:
        raise ValueError(f"attribute {name!r} has {len(values)} rows for {count} points")
    if name == "color":
        return _as_color(values), "u8", 4
    if name == "id":
        return np.ascontiguousarray(values.reshape(-1), dtype="<u8"), "u64", 1
    if values.dtype.kind not in "fiu":
        return None
    components = 1 if values.ndim == 1 else int(np.prod(values.shape[1:]))
    return np.ascontiguousarray(values.reshape(count, components), dtype="<f4"), "f32", components


def object_frame(bake: Bake, obj: dict, frame: int) -> dict[str, tuple[np.ndarray, str, int]]:
    """One object's arrays at ``frame``: position, and the per-point attributes its kind carries."""
    positions = np.ascontiguousarray(bake.positions(obj["name"], frame), dtype="<f4").reshape(-1, 3)
    arrays = {"position": (positions, "f32", 3)}
    if _has_attributes(obj) and hasattr(bake, "attributes"):
        extra = bake.attributes(obj["name"], frame) or {}
        for key, values in extra.items():
            name = ATTRIBUTE_NAMES.get(key, key)
            encoded = _encode(name, values, len(positions))
            if encoded is not None:
                arrays[name] = encoded
    return arrays


def frame_packet(bake: Bake, frame: int) -> bytes:
    """The binary packet of ``frame`` (layout in the module docstring); a FrameError when it cannot be read."""
    if not 0 <= frame < bake.frame_count:
        raise FrameError(f"frame {frame} out of range: the bake has frames 0..{bake.frame_count - 1}", 404)
    _check_frame_file(bake, frame)
    blocks: list[tuple[int, bytes]] = []
    objects = []
    offset = 0  # from the start of the data section
    for index, obj in enumerate(bake.manifest["objects"]):
        try:
            arrays = object_frame(bake, obj, frame)
            per_triangle = fields.triangle_fields(bake, obj["name"], frame) if _has_fields(obj) else {}
        except (BakeError, ParameterError, OSError, ValueError) as error:
            # The Bake's message names the file; shown relative to the bake it reads better in the page.
            text = str(error).replace(f"{bake.path}{os.sep}", "")
            where = "" if "frames/" in text else f"{obj['name']}: "
            raise FrameError(f"frame {frame}: {where}{text}") from None
        count = len(arrays["position"][0])
        attributes = {}
        for name, (array, dtype, components) in arrays.items():
            data = array.tobytes()
            attributes[name] = {"offset": offset, "dtype": dtype, "size": components}
            blocks.append((offset, data))
            offset += -(-len(data) // ALIGN) * ALIGN
        for name, values in per_triangle.items():
            data = values.tobytes()
            attributes[name] = {"offset": offset, "dtype": "f32", "size": 1, "rows": len(values), "per": "triangle"}
            blocks.append((offset, data))
            offset += -(-len(data) // ALIGN) * ALIGN
        objects.append({"index": index, "count": count, "attributes": attributes})
    time = float(bake.manifest["frames"][frame].get("time", frame / bake.fps))
    header = json.dumps({"frame": frame, "time": time, "objects": objects}, separators=(",", ":")).encode()
    header += b" " * (-(8 + len(header)) % ALIGN)  # the data section starts 8-aligned
    start = 8 + len(header)
    packet = bytearray(start + offset)
    packet[0:8] = MAGIC + struct.pack("<I", len(header))
    packet[8:start] = header
    for position, data in blocks:
        packet[start + position : start + position + len(data)] = data
    return bytes(packet)
