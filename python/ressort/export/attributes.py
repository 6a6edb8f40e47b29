"""Per-point attributes as exporters see them: one canonical name, dtype and shape each.

A bake gives them through ``Bake.attributes(name, frame)`` (particle systems) and ``Bake.velocities``; the
names a bake may use are mapped onto these, so every format writes the same thing:

- ``velocity``: (n, 3) float32, m/s. USD ``velocities``; PLY ``vx vy vz``; Alembic ``.velocities``.
- ``id``: (n,) uint64, a particle's identifier for life. USD ``ids`` (int64); PLY ``id`` (``uint`` when every id
  fits 32 bits, else ``uint64``); Alembic ``.pointIds``.
- ``age``: (n,) float32, seconds since emission. USD ``primvars:age``; PLY ``age``; Alembic ``age``.
- ``size``: (n,) float32, diameter in m. USD ``widths``; PLY ``size``; Alembic ``.widths``.
- ``color``: (n, 3) float32, linear RGB in [0, 1]. USD ``primvars:displayColor``; PLY ``red green blue``
  (uchar, rounded); Alembic ``Cd``.
- ``opacity``: (n,) float32 in [0, 1], the alpha of an RGBA colour. USD ``primvars:displayOpacity``; PLY
  ``alpha`` (uchar); Alembic ``Alpha``.

Any other numeric attribute is kept under its own name, as float32 (n,) or (n, k).
"""

from __future__ import annotations

import numpy as np

from ressort.errors import BakeError

ALIASES = {
    "velocity": "velocity",
    "velocities": "velocity",
    "vel": "velocity",
    "v": "velocity",
    "id": "id",
    "ids": "id",
    "age": "age",
    "ages": "age",
    "size": "size",
    "sizes": "size",
    "color": "color",
    "colour": "color",
    "colors": "color",
    "colours": "color",
    "rgb": "color",
    "rgba": "color",
}


def _table(array: np.ndarray, count: int) -> np.ndarray:
    """``array`` as (count, k) rows (also for count 0, where reshape(count, -1) is ambiguous)."""
    width = int(np.prod(array.shape[1:])) if array.ndim > 1 else 1
    return array.reshape(count, width)


def canonical(name: str, values: np.ndarray, count: int, where: str) -> tuple[str, np.ndarray] | None:
    """``(canonical name, array)`` for one attribute of ``count`` points, or None for a non-numeric one.

    Colours given as bytes (0..255) are scaled to [0, 1]; their alpha channel is left to ``normalise``. A row
    count other than ``count`` is a BakeError naming ``where`` (object and frame)."""
    key = ALIASES.get(name.lower(), name)
    array = np.asarray(values)
    if array.dtype.kind not in "fiub":
        return None
    if len(array) != count:
        raise BakeError(f"{where}: attribute {name!r} has {len(array)} rows for {count} points")
    if key == "id":
        if array.dtype.kind == "f" or (array.dtype.kind == "i" and array.size and array.min() < 0):
            raise BakeError(f"{where}: attribute {name!r} must hold non-negative integers")
        return key, np.ascontiguousarray(array.reshape(count), dtype=np.uint64)
    if key == "color":
        rgb = _table(array, count)
        if rgb.shape[1] not in (3, 4):
            raise BakeError(f"{where}: attribute {name!r} must be (points, 3) or (points, 4), not {array.shape}")
        rgb = rgb[:, :3].astype(np.float32)
        if array.dtype == np.uint8:
            rgb /= 255.0
        return key, np.ascontiguousarray(rgb)
    if key == "velocity":
        return key, np.ascontiguousarray(array.reshape(count, 3), dtype=np.float32)
    if key in ("age", "size"):
        return key, np.ascontiguousarray(array.reshape(count), dtype=np.float32)
    flat = _table(array, count).astype(np.float32)
    return key, np.ascontiguousarray(flat[:, 0] if flat.shape[1] == 1 else flat)


def normalise(attributes: dict[str, np.ndarray], count: int, where: str) -> dict[str, np.ndarray]:
    """Every numeric attribute under its canonical name (the first of two aliases of one name wins); the alpha
    of an RGBA colour becomes ``opacity``."""
    out: dict[str, np.ndarray] = {}
    for name, values in attributes.items():
        converted = canonical(name, values, count, where)
        if converted is None or converted[0] in out:
            continue
        out[converted[0]] = converted[1]
        array = np.asarray(values)
        if converted[0] == "color" and array.ndim == 2 and array.shape[1] == 4 and "opacity" not in out:
            alpha = array[:, 3].astype(np.float32)
            out["opacity"] = alpha / 255.0 if array.dtype == np.uint8 else alpha
    return out
