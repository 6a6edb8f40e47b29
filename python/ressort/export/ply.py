"""PLY export: binary little-endian, one object at one frame per file.

- meshes: ``element vertex`` with ``x y z nx ny nz`` (float, unit vertex normals) and ``vx vy vz`` when
  the bake has velocities; ``element face`` with ``list uchar int vertex_indices``;
- points: ``x y z`` and the point's attributes (attributes.py): ``vx vy vz``, ``id`` (``uint`` when every
  id fits 32 bits, else ``uint64``), ``age``, ``size``, ``red green blue`` and ``alpha`` (``uchar``, the
  linear colour and opacity rounded to 1/255), any other attribute as ``float`` properties ``name`` or
  ``name_0 name_1 …``;
- networks: the points, and ``element edge`` with ``int vertex1 vertex2`` per spring (the edge element of
  the PLY specification; Blender and trimesh read it, meshio does not).

The header's ``comment`` lines say where the data comes from: ressort version, bake, frame and time.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ressort.export.job import Job
from ressort.export.shapes import Sample, Shape

# numpy scalar type → (PLY type name, little-endian numpy type); anything else is written as float
PLY_TYPES: dict[type, tuple[str, str]] = {
    np.float32: ("float", "<f4"),
    np.float64: ("double", "<f8"),
    np.int32: ("int", "<i4"),
    np.uint32: ("uint", "<u4"),
    np.uint8: ("uchar", "u1"),
    np.uint64: ("uint64", "<u8"),
}


def _vertex_columns(sample: Sample, with_normals: bool) -> list[tuple[str, np.ndarray]]:
    """The vertex element's properties as (name, column) pairs, in file order."""
    columns: list[tuple[str, np.ndarray]] = [(axis, sample.points[:, k]) for k, axis in enumerate("xyz")]
    if with_normals and sample.normals is not None:
        columns += [(f"n{axis}", sample.normals[:, k]) for k, axis in enumerate("xyz")]
    for name, values in sample.attributes.items():
        if name == "velocity":
            columns += [(f"v{axis}", values[:, k]) for k, axis in enumerate("xyz")]
        elif name == "id":
            fits = not len(values) or int(values.max()) < 2**32
            columns.append(("id", values.astype("<u4" if fits else "<u8")))
        elif name == "color":
            rgb = np.clip(np.rint(np.nan_to_num(values) * 255.0), 0, 255).astype(np.uint8)
            columns += [(channel, rgb[:, k]) for k, channel in enumerate(("red", "green", "blue"))]
        elif name == "opacity":
            columns.append(("alpha", np.clip(np.rint(np.nan_to_num(values) * 255.0), 0, 255).astype(np.uint8)))
        elif values.ndim == 1:
            columns.append((name, values.astype("<f4")))
        else:
            columns += [(f"{name}_{k}", values[:, k].astype("<f4")) for k in range(values.shape[1])]
    return columns


def _type(array: np.ndarray) -> tuple[str, str]:
    return PLY_TYPES.get(array.dtype.type, PLY_TYPES[np.float32])


def _write(path: Path, job: Job, frame: int, shape: Shape, columns, elements: list[tuple[str, str, bytes, int]]):
    """Header and binary body: the vertex element from ``columns``, then ``elements`` (name, header lines,
    bytes, count)."""
    count = len(columns[0][1]) if columns else 0
    dtype = np.dtype([(name, _type(column)[1]) for name, column in columns])
    vertices = np.empty(count, dtype=dtype)
    for name, column in columns:
        vertices[name] = column
    header = [
        "ply",
        "format binary_little_endian 1.0",
        f"comment {job.describe(frame)}",
        f"comment object {shape.name} (ressort kind {shape.kind})",
        f"element vertex {count}",
    ]
    header += [f"property {_type(column)[0]} {name}" for name, column in columns]
    for name, lines, _, n in elements:
        header.append(f"element {name} {n}")
        header.append(lines)
    header.append("end_header")
    with open(path, "wb") as file:
        file.write(("\n".join(header) + "\n").encode("ascii", errors="replace"))
        file.write(vertices.tobytes())
        for _, _, body, _ in elements:
            file.write(body)


def _faces(faces: np.ndarray) -> tuple[str, str, bytes, int]:
    k = faces.shape[1]
    record = np.empty(len(faces), dtype=np.dtype([("n", "u1"), ("v", "<i4", (k,))]))
    record["n"] = k
    record["v"] = faces
    return "face", "property list uchar int vertex_indices", record.tobytes(), len(faces)


def write_mesh(path: Path, job: Job, frame: int, shape: Shape) -> None:
    sample = shape.sample(frame)
    assert shape.faces is not None
    _write(path, job, frame, shape, _vertex_columns(sample, True), [_faces(shape.faces)])


def write_points(path: Path, job: Job, frame: int, shape: Shape) -> None:
    _write(path, job, frame, shape, _vertex_columns(shape.sample(frame), False), [])


def write_network(path: Path, job: Job, frame: int, shape: Shape) -> None:
    segments = shape.segments if shape.segments is not None else np.empty((0, 2), dtype=np.uint32)
    edges = np.ascontiguousarray(segments, dtype="<i4").tobytes()
    element = ("edge", "property int vertex1\nproperty int vertex2", edges, len(segments))
    _write(path, job, frame, shape, _vertex_columns(shape.sample(frame), False), [element])


# geometry (kinds.py) → the function that writes one object of it at one frame
WRITERS: dict[str, Callable[[Path, Job, int, Shape], None]] = {
    "mesh": write_mesh,
    "rigid_mesh": write_mesh,
    "network": write_network,
    "points": write_points,
    "static_mesh": write_mesh,
}


def write_file(job: Job, frame: int, shapes: list[Shape], path: Path) -> None:
    """One object at one frame into ``path`` (the output layout gives PLY files one shape each)."""
    (shape,) = shapes
    WRITERS[shape.geometry](path, job, frame, shape)
