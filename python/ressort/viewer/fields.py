"""The soft bodies' per-tet fields as the viewer colours them (``/api/fields`` and the frame packets).

A soft body's boundary triangles (``Bake.triangles``) are faces of its tets (``Bake.tets``), each a face of
exactly one tet, so a triangle takes that tet's value: its von Mises stress [Pa] (``Bake.stress``) or its
volume ratio J = det F (``Bake.volume_ratio``). The colour range is fixed over the whole bake, so colours
compare across frames and bodies: the stress from its smallest to its largest value over every frame and soft
body, the volume ratio centred on 1 (``1 ± max |J − 1|``).

A soft body's embedded surface (``<name>.surface``) is not coloured: the bake stores its vertices' positions
but not which tet carries each of them, so the viewer shows the body's boundary in its place while the
colouring is on.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

from ressort.bake import Bake
from ressort.errors import BakeError, ParameterError


@dataclass(frozen=True)
class Field:
    """A per-tet field of the bake format: how the legend names it and the Bake method that reads it."""

    label: str
    unit: str  # "" for a ratio
    read: str  # Bake method: (name, frame) → (tets,) float64
    centre: float | None = None  # the value the range is centred on, if any


FIELDS: dict[str, Field] = {
    "stress": Field("von Mises stress", "Pa", "stress"),
    "volume_ratio": Field("volume ratio J", "", "volume_ratio", centre=1.0),
}

# The faces of tet (a, b, c, d): the triangles opposite each of its vertices.
TET_FACES = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])


def soft_bodies(bake: Bake) -> list[str]:
    """Names of the bake's soft bodies (the objects with tets and per-tet fields), in the manifest's order."""
    return [o["name"] for o in bake.manifest["objects"] if isinstance(o.get("soft_body"), dict)]


def triangle_tets(tets: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """For each triangle, the tet it is a face of: (triangles,) int64.

    Triangles and tet faces are matched as vertex sets (orientation aside). A triangle that is no face of any
    tet, or a face of two (an interior face), is a ValueError: a boundary triangle is a face of exactly one."""
    tets = np.asarray(tets, dtype=np.int64).reshape(-1, 4)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    # Every tet face and every triangle as its sorted vertex triple, numbered by np.unique: a triangle and the
    # faces with its number have the same three vertices.
    faces = np.sort(tets[:, TET_FACES].reshape(-1, 3), axis=1)  # row 4 t + j: face j of tet t
    keys, number = np.unique(np.concatenate([faces, np.sort(triangles, axis=1)]), axis=0, return_inverse=True)
    number = number.reshape(-1)
    face_number, triangle_number = number[: len(faces)], number[len(faces) :]
    tet_of = np.full(len(keys), -1, dtype=np.int64)
    tet_of[face_number] = np.arange(len(faces)) // 4
    tets_sharing = np.bincount(face_number, minlength=len(keys))[triangle_number]
    wrong = np.flatnonzero(tets_sharing != 1)
    if len(wrong):
        k = int(wrong[0])
        what = "a face of no tet" if tets_sharing[k] == 0 else f"a face of {tets_sharing[k]} tets"
        raise ValueError(f"triangle {k} {triangles[k].tolist()} is {what}, not of exactly one")
    return tet_of[triangle_number]


_TRIANGLE_TETS: weakref.WeakKeyDictionary[Bake, dict[str, np.ndarray]] = weakref.WeakKeyDictionary()


def bake_triangle_tets(bake: Bake, name: str) -> np.ndarray:
    """``triangle_tets`` of soft body ``name``'s boundary, computed once per Bake."""
    cache = _TRIANGLE_TETS.setdefault(bake, {})
    if name not in cache:
        triangles = bake.triangles(name)
        if triangles is None:
            raise BakeError(f"{name}: a soft body without boundary triangles (the bake is damaged)")
        try:
            cache[name] = triangle_tets(bake.tets(name), triangles)
        except ValueError as error:
            raise BakeError(f"{name}: the boundary does not match the tets ({error})") from None
    return cache[name]


def triangle_fields(bake: Bake, name: str, frame: int) -> dict[str, np.ndarray]:
    """Soft body ``name``'s fields at ``frame``, one value a boundary triangle (its tet's): float32 arrays."""
    owner = bake_triangle_tets(bake, name)
    return {key: getattr(bake, field.read)(name, frame)[owner].astype("<f4") for key, field in FIELDS.items()}


def _display_range(field: Field, low: float, high: float) -> list[float]:
    """The range the colour ramp spans: [low, high], or centred on the field's centre to hold both; never empty."""
    if field.centre is not None:
        half = max(abs(low - field.centre), abs(high - field.centre), 1e-6)
        return [field.centre - half, field.centre + half]
    if high <= low:
        return [low, low + max(abs(low) * 1e-3, 1.0)]  # one value throughout: a range of at least 1 unit
    return [low, high]


def describe_fields(bake: Bake) -> dict:
    """``/api/fields``: each field's label, unit and range over every frame and soft body of the bake, and the
    soft bodies with their embedded surfaces. Frames whose field file cannot be read are left out (``frames``
    says how many were read); non-finite values are ignored."""
    names = soft_bodies(bake)
    index = {name: k for k, name in enumerate(bake.objects)}
    low = dict.fromkeys(FIELDS, math.inf)
    high = dict.fromkeys(FIELDS, -math.inf)
    frames_read = 0
    for frame in range(bake.frame_count if names else 0):
        try:
            values = {key: [getattr(bake, f.read)(name, frame) for name in names] for key, f in FIELDS.items()}
        except (BakeError, ParameterError, OSError, ValueError):
            continue
        frames_read += 1
        for key, arrays in values.items():
            finite = np.concatenate(arrays)
            finite = finite[np.isfinite(finite)]
            if len(finite):
                low[key] = min(low[key], float(finite.min()))
                high[key] = max(high[key], float(finite.max()))
    fields = {}
    for key, field in FIELDS.items():
        found = math.isfinite(low[key])
        fields[key] = {
            "label": field.label,
            "unit": field.unit,
            "centre": field.centre,
            "min": low[key] if found else None,
            "max": high[key] if found else None,
            "range": _display_range(field, low[key], high[key]) if found else None,
        }
    objects = []
    for name in names:
        entry = next(o for o in bake.manifest["objects"] if o["name"] == name)
        surface = entry["soft_body"].get("surface")
        objects.append(
            {
                "index": index[name],
                "name": name,
                "tets": int(entry["soft_body"]["tet_count"]),
                "triangles": int((entry.get("triangles") or {}).get("count") or 0),
                "surface": index.get(surface) if surface else None,
            }
        )
    return {"fields": fields, "objects": objects, "frames": frames_read, "frame_count": bake.frame_count}
