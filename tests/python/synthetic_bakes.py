"""Bake folders written with numpy alone, following docs/bake-format.md (for the viewer and render tests)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np


def write_bake(
    out: Path,
    objects: list[dict],
    fps: float = 60.0,
    colliders: list[dict] | None = None,
    status: str = "complete",
    report: dict | None = None,
) -> Path:
    """Writes a bake: ``objects`` are dicts with ``name``, ``kind`` and ``positions`` (frames, points, 3), and
    optionally ``triangles`` (m, 3) or ``springs`` (m, 2). Every object has the same number of frames."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "frames").mkdir(exist_ok=True)
    (out / "topology").mkdir(exist_ok=True)
    frame_count = len(objects[0]["positions"])
    entries, first = [], 0
    for k, obj in enumerate(objects):
        positions = np.asarray(obj["positions"], dtype=np.float32)
        entry = {"name": obj["name"], "kind": obj["kind"], "first_point": first, "point_count": positions.shape[1]}
        for key, width in (("springs", 2), ("triangles", 3)):
            if obj.get(key) is not None:
                indices = np.asarray(obj[key], dtype="<u4").reshape(-1, width)
                file = f"topology/{k}.{key}.u32"
                (out / file).write_bytes(indices.tobytes())
                entry[key] = {"file": file, "count": len(indices)}
        entries.append(entry)
        first += positions.shape[1]
    frames = []
    for f in range(frame_count):
        rows = np.concatenate([np.asarray(o["positions"][f], dtype="<f4").reshape(-1, 3) for o in objects])
        data = rows.astype("<f4").tobytes()
        file = f"frames/{f:06d}.pos.f32"
        (out / file).write_bytes(data)
        frames.append(
            {"index": f, "time": f / fps, "positions": file, "positions_sha256": hashlib.sha256(data).hexdigest()}
        )
    manifest = {
        "format": "ressort-bake",
        "format_version": 1,
        "engine_version": "0.1.0",
        "scene": {"path": None, "copy": None, "sha256": None},
        "overrides": {"integrator": None, "substeps": None, "frames": None},
        "settings": {"fps": fps, "frame_count": frame_count - 1, "integrator": "synthetic", "substeps": 1},
        "point_count": first,
        "objects": entries,
        "colliders": colliders or [],
        "frames_planned": frame_count,
        "frames_complete": frame_count,
        "status": status,
        "frames": frames,
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1))
    if report is not None:
        (out / "report.json").write_text(json.dumps(report))
    return out


def grid_cloth(n: int, frames: int, size: float = 1.0, height: float = 0.5, wave: float = 0.15) -> dict:
    """An n × n cloth in the xz plane centred on the origin at ``height``, a travelling wave in y: an object
    for write_bake with its triangles."""
    u = np.linspace(-size / 2, size / 2, n)
    x, z = np.meshgrid(u, u)
    positions = np.empty((frames, n * n, 3), dtype=np.float32)
    for f in range(frames):
        phase = 2 * np.pi * f / max(frames, 1)
        y = height + wave * np.sin(2 * np.pi * x / size + phase) * np.cos(np.pi * z / size)
        positions[f] = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    triangles = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])
    return {"name": "sheet", "kind": "cloth", "positions": positions, "triangles": triangles}


def particle_cloud(count: int, frames: int, seed: int = 0, name: str = "cloud") -> dict:
    """``count`` particles in the unit cube, drifting upwards a little each frame."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(-0.5, 0.5, size=(count, 3)).astype(np.float32)
    positions = np.stack([start + np.float32(0.01 * f) * np.array([0, 1, 0], np.float32) for f in range(frames)])
    return {"name": name, "kind": "particles", "positions": positions}
