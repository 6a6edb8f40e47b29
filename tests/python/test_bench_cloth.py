"""The cloth-hang benchmark's quality measure: the largest stretch of the grid's edges."""

import numpy as np

from ressort.bench_cloth import SIZE, edge_stretch


def grid(n: int) -> np.ndarray:
    h = SIZE / (n - 1)
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    return np.column_stack([i.ravel() * h, np.ones(n * n), j.ravel() * h])


def test_a_flat_grid_is_unstretched_and_a_scaled_one_stretched_by_the_scale():
    x = grid(6)
    assert abs(edge_stretch(x, 6) - 1.0) < 1e-12
    assert abs(edge_stretch(x * np.array([1.1, 1.0, 1.0]), 6) - 1.1) < 1e-12


def test_one_pulled_vertex_stretches_its_edges_only():
    x = grid(5)
    x[12, 1] += 0.25 * SIZE / 4  # the centre vertex, a quarter of an edge out of the plane
    assert abs(edge_stretch(x, 5) - np.hypot(1.0, 0.25)) < 1e-12
