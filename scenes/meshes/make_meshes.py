"""Writes the closed surfaces the soft-body scenes fill with tets:

- ``bunny.obj``: a stylised rabbit (body, head, ears, paws and tail as a smooth union of ellipsoids), the level
  set ``f(x) = 0`` of the union extracted by marching cubes on a 44³ grid, about 1.3 units tall with its paws
  at y = 0 (needs scikit-image: ``pip install scikit-image``);
- ``ball.obj``: a unit sphere, an icosahedron subdivided three times (642 vertices, 1280 triangles).

Faces are counter-clockwise seen from outside. The OBJ files it writes are part of the repository.
"""

from pathlib import Path

import numpy as np


def ellipsoid(p: np.ndarray, centre, radii, tilt_deg: float = 0.0) -> np.ndarray:
    """An approximate signed distance to an ellipsoid (exact on its axes), turned by ``tilt_deg`` about z."""
    q = p - np.asarray(centre)
    t = np.radians(tilt_deg)
    c, s = np.cos(t), np.sin(t)
    q = np.stack([c * q[..., 0] + s * q[..., 1], -s * q[..., 0] + c * q[..., 1], q[..., 2]], axis=-1)
    r = np.asarray(radii)
    return (np.linalg.norm(q / r, axis=-1) - 1.0) * r.min()


def smooth_union(a: np.ndarray, b: np.ndarray, k: float = 0.08) -> np.ndarray:
    """The polynomial smooth minimum of two distances (blends them over a width ``k``)."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b * (1 - h) + a * h - k * h * (1 - h)


def bunny(p: np.ndarray) -> np.ndarray:
    parts = [
        ellipsoid(p, (0.0, 0.38, 0.0), (0.46, 0.36, 0.34)),  # body
        ellipsoid(p, (0.40, 0.74, 0.0), (0.24, 0.21, 0.20)),  # head
        ellipsoid(p, (0.30, 1.06, 0.09), (0.07, 0.27, 0.05), tilt_deg=18.0),  # ears
        ellipsoid(p, (0.30, 1.06, -0.09), (0.07, 0.27, 0.05), tilt_deg=18.0),
        ellipsoid(p, (0.36, 0.08, 0.13), (0.13, 0.08, 0.07)),  # front paws
        ellipsoid(p, (0.36, 0.08, -0.13), (0.13, 0.08, 0.07)),
        ellipsoid(p, (-0.12, 0.10, 0.20), (0.24, 0.10, 0.10)),  # hind feet
        ellipsoid(p, (-0.12, 0.10, -0.20), (0.24, 0.10, 0.10)),
        ellipsoid(p, (-0.47, 0.42, 0.0), (0.10, 0.10, 0.10)),  # tail
    ]
    d = parts[0]
    for part in parts[1:]:
        d = smooth_union(d, part)
    return d


def write_obj(name: str, vertices: np.ndarray, faces: np.ndarray, what: str) -> None:
    lines = [f"# {what}, {len(faces)} triangles: see make_meshes.py"]
    lines += [f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    Path(__file__).with_name(name).write_text("\n".join(lines) + "\n")


def icosphere(levels: int) -> tuple[np.ndarray, np.ndarray]:
    """A unit sphere: the icosahedron with each triangle split in four ``levels`` times, pushed onto the sphere."""
    t = (1.0 + 5.0**0.5) / 2.0
    vertices = [
        (-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
        (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1),
    ]  # fmt: skip
    vertices = [np.array(v, dtype=float) / np.linalg.norm(v) for v in vertices]
    faces = [
        (0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
        (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
        (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1),
    ]  # fmt: skip

    def midpoint(a: int, b: int, middle: dict[tuple[int, int], int]) -> int:
        key = (min(a, b), max(a, b))
        if key not in middle:
            m = vertices[a] + vertices[b]
            vertices.append(m / np.linalg.norm(m))
            middle[key] = len(vertices) - 1
        return middle[key]

    for _ in range(levels):
        middle: dict[tuple[int, int], int] = {}

        split = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b, middle), midpoint(b, c, middle), midpoint(c, a, middle)
            split += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = split
    return np.array(vertices), np.array(faces)


def main() -> None:
    vertices, faces = icosphere(3)
    write_obj("ball.obj", vertices, faces, "a unit sphere")
    from skimage.measure import marching_cubes

    n = 44
    low, high = np.array([-0.7, -0.1, -0.5]), np.array([0.8, 1.45, 0.5])
    axes = [np.linspace(low[a], high[a], n) for a in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    spacing = tuple((high - low) / (n - 1))
    vertices, faces, _, _ = marching_cubes(bunny(grid), level=0.0, spacing=spacing)
    vertices += low
    vertices[:, 1] -= vertices[:, 1].min()
    # marching_cubes winds faces towards increasing values (outside): counter-clockwise from outside.
    write_obj("bunny.obj", vertices, faces, "a stylised rabbit")


if __name__ == "__main__":
    main()
