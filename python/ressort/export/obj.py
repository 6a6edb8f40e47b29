"""Wavefront OBJ export: one text file per frame, every object an ``o`` group.

Per object: ``v x y z`` for each point (``%.9g``: nine significant digits give float32 values back exactly),
then for meshes ``vn`` (unit vertex normals, one per vertex) and ``f a//a b//b c//c`` (1-based, the normal of
a vertex has its index); networks add ``l a b`` per spring; points-only objects are ``v`` lines alone.
Indices count from the start of the file; meshes come first, so a face's vertex and normal indices are
equal. Point attributes other than positions have no place in OBJ (use USD, Alembic or PLY for them).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TextIO

import numpy as np

from ressort.export.job import Job
from ressort.export.kinds import MESHES
from ressort.export.shapes import Sample, Shape


def _rows(prefix: str, values: np.ndarray, fmt: str) -> str:
    """``prefix v0 v1 … \\n`` for every row of ``values``, formatted by one vectorised %-format."""
    if not len(values):
        return ""
    row = prefix + " " + " ".join([fmt] * values.shape[1]) + "\n"
    return (row * len(values)) % tuple(values.ravel().tolist())


def _name(shape: Shape) -> str:
    return "_".join(shape.name.split()) or "object"


class _Counters:
    """Running 1-based offsets of ``v`` and ``vn`` lines in the file."""

    def __init__(self) -> None:
        self.v = 0
        self.vn = 0


def _faces(file: TextIO, faces: np.ndarray, v0: int, vn0: int | None) -> None:
    k = faces.shape[1]
    if vn0 is None:
        file.write(_rows("f", faces.astype(np.int64) + v0 + 1, "%d"))
        return
    pairs = np.empty((len(faces), 2 * k), dtype=np.int64)
    pairs[:, 0::2] = faces + v0 + 1
    pairs[:, 1::2] = faces + vn0 + 1
    file.write((("f" + " %d//%d" * k + "\n") * len(faces)) % tuple(pairs.ravel().tolist()))


def write_mesh(file: TextIO, shape: Shape, sample: Sample, at: _Counters) -> None:
    file.write(_rows("v", sample.points.astype(np.float64), "%.9g"))
    if sample.normals is not None:
        file.write(_rows("vn", sample.normals.astype(np.float64), "%.9g"))
    assert shape.faces is not None
    _faces(file, shape.faces, at.v, at.vn if sample.normals is not None else None)
    at.v += len(sample.points)
    if sample.normals is not None:
        at.vn += len(sample.normals)


def write_points(file: TextIO, shape: Shape, sample: Sample, at: _Counters) -> None:
    file.write(_rows("v", sample.points.astype(np.float64), "%.9g"))
    at.v += len(sample.points)


def write_network(file: TextIO, shape: Shape, sample: Sample, at: _Counters) -> None:
    start = at.v
    write_points(file, shape, sample, at)
    if shape.segments is not None and len(shape.segments):
        file.write(_rows("l", shape.segments.astype(np.int64) + start + 1, "%d"))


# geometry (kinds.py) → the function that writes one object of it at one frame
WRITERS: dict[str, Callable[[TextIO, Shape, Sample, _Counters], None]] = {
    "mesh": write_mesh,
    "rigid_mesh": write_mesh,
    "network": write_network,
    "points": write_points,
    "static_mesh": write_mesh,
}


def write_file(job: Job, frame: int, shapes: list[Shape], path: Path) -> None:
    """One frame of every shape into ``path``."""
    at = _Counters()
    with open(path, "w", encoding="utf-8", newline="\n") as file:
        file.write(f"# {job.describe(frame)}\n")
        # meshes first: then every face's vertex and normal indices are equal (``f a//a``), which some readers
        # assume; points and networks follow (they have no normals)
        for shape in sorted(shapes, key=lambda s: s.geometry not in MESHES):
            sample = shape.sample(frame)
            file.write(f"o {_name(shape)}\n# ressort kind {shape.kind}, {len(sample.points)} points\n")
            WRITERS[shape.geometry](file, shape, sample, at)
