"""Area-weighted vertex normals of a polygon mesh, vectorised with numpy."""

from __future__ import annotations

import numpy as np

FALLBACK = np.array([0.0, 1.0, 0.0])  # the stage's up axis, for a vertex that touches no face of non-zero area


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise u × v of (n, 3) arrays (written out: twice as fast as ``np.cross`` on these shapes)."""
    out = np.empty_like(u)
    out[:, 0] = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
    out[:, 1] = u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2]
    out[:, 2] = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return out


def face_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Un-normalised normals of the faces: for a triangle (a, b, c), ``(b − a) × (c − a)``, whose length is twice
    its area; for a k-gon (k ≥ 4), the sum over its fan triangles (a, v_i, v_{i+1}), which is twice the vector
    area ``½ Σ v_i × v_{i+1}`` of a planar polygon. (F, 3) float64."""
    x = np.asarray(points, dtype=np.float64)
    f = np.asarray(faces, dtype=np.intp)
    a = x[f[:, 0]]
    total = np.zeros((len(f), 3))
    for i in range(1, f.shape[1] - 1):
        total += _cross(x[f[:, i]] - a, x[f[:, i + 1]] - a)
    return total


def vertex_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit vertex normals ``n_v = N_v / |N_v|`` with ``N_v = Σ_{f ∋ v} (b − a) × (c − a)`` over the faces f
    around v: each face's normal weighted by its area (the cross product's length is twice it).

    The faces' winding decides the side: counter-clockwise seen from the side the normal points to
    (right-handed), as USD's default ``orientation`` and OBJ/PLY readers expect. A vertex on no face of
    non-zero area gets the up axis (0, 1, 0). Summed in float64 (one ``np.bincount`` per axis over the face
    corners), returned as (points, 3) float32."""
    f = np.asarray(faces, dtype=np.intp)
    n = len(points)
    accumulated = np.zeros((n, 3))
    if len(f):
        per_face = face_normals(points, f)
        corners = f.ravel()
        weights = np.repeat(per_face, f.shape[1], axis=0)
        for axis in range(3):
            accumulated[:, axis] = np.bincount(corners, weights=weights[:, axis], minlength=n)
    length = np.sqrt(np.einsum("ij,ij->i", accumulated, accumulated))
    good = length > 0.0
    out = np.empty((n, 3), dtype=np.float32)
    out[good] = accumulated[good] / length[good, None]
    out[~good] = FALLBACK
    return out
