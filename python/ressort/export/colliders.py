"""Static colliders as finite meshes that show where they are: a plane becomes a square sized to the scene,
a mesh collider is its own triangles."""

from __future__ import annotations

import numpy as np

from ressort.errors import BakeError
from ressort.export.normals import vertex_normals

MIN_HALF_SIZE = 0.5  # m


def plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(n, u, v)``: the unit normal and two unit tangents with ``u × v = n`` (a right-handed frame)."""
    n = np.asarray(normal, dtype=np.float64)
    length = float(np.linalg.norm(n))
    if not np.isfinite(length) or length == 0.0:
        raise BakeError(f"a plane collider has the normal {list(map(float, n))}, which has no direction")
    n = n / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)  # u × v = u × (n × u) = n (u·u) − u (u·n) = n
    return n, u, v


def plane_quad(collider: dict, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The plane ``n·x = offset`` as one quad: ``(points (4, 3) float32, faces (1, 4), normal (3,) float32)``.

    Centred on the projection ``c = m − (n·m − offset) n`` of the centre m of the scene bounds [lo, hi] onto
    the plane, with half side ``max(0.75 |hi − lo|, 0.5 m)`` (more than the radius ½|hi − lo| of the bounds, so
    everything in the scene stands over it). Wound counter-clockwise seen from the outside, so its
    right-handed face normal is n."""
    n, u, v = plane_basis(collider.get("normal", (0.0, 1.0, 0.0)))
    offset = float(collider.get("offset", 0.0))
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    centre = 0.5 * (lo + hi)
    centre = centre - (float(n @ centre) - offset) * n
    half = max(0.75 * float(np.linalg.norm(hi - lo)), MIN_HALF_SIZE)
    corners = np.array([-u - v, u - v, u + v, -u + v]) * half + centre
    return corners.astype(np.float32), np.array([[0, 1, 2, 3]], dtype=np.uint32), n.astype(np.float32)


def triangle_mesh(collider: dict, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A mesh collider as the manifest lists it: ``(points (n, 3) float32, faces (m, 3), normals (n, 3)
    float32)``, the normals area-weighted per vertex (the scene bounds are not needed)."""
    points = np.asarray(collider.get("vertices", []), dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(collider.get("triangles", []), dtype=np.uint32).reshape(-1, 3)
    if not len(faces) or not np.isfinite(points).all() or faces.max() >= len(points):
        raise BakeError(f"the mesh collider {collider.get('name')!r} of the manifest has no valid triangles")
    return points.astype(np.float32), faces, vertex_normals(points, faces).astype(np.float32)


def pose_at(collider: dict, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A keyframed collider's pose at time ``t``: ``(R, c, T)`` with ``x = R (p − c) + c + T``, from the manifest's
    ``motion`` (``[time, [x, y, z], [α, β, γ]]`` keys, linear between them and held outside, R = Rz(γ) Ry(β) Rx(α))
    and ``pivot``, as the engine moves it."""
    keys = collider["motion"]
    times = np.array([float(key[0]) for key in keys])

    def lerp(slot: int) -> np.ndarray:
        return np.array([np.interp(t, times, [float(key[slot][axis]) for key in keys]) for axis in range(3)])

    a, b, c = np.radians(lerp(2))
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    return rz @ ry @ rx, np.asarray(collider.get("pivot", [0.0, 0.0, 0.0]), dtype=np.float64), lerp(1)


# Collider kind of the manifest → the function that builds its static mesh from the collider and the scene bounds:
# ``(points, faces, normal)``, one normal (3,) for every point or one per point (n, 3).
MESHES = {"plane": plane_quad, "mesh": triangle_mesh}
