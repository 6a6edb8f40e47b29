"""Point lattices for scenes and tests: an n×n net with structural and shear springs."""

from __future__ import annotations

import numpy as np


def grid_net(n: int, spacing: float, height: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n², 3) of an n×n horizontal net at y = height, and its springs (m, 2): structural (along x
    and z) and shear (both diagonals). Point (i, j) has index j·n + i, i along x, j along z."""
    idx = np.arange(n * n).reshape(n, n)
    x = np.column_stack(
        [np.tile(np.arange(n) * spacing, n), np.full(n * n, height), np.repeat(np.arange(n) * spacing, n)]
    )
    springs = np.concatenate(
        [
            np.stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()], 1),
            np.stack([idx[:-1, :].ravel(), idx[1:, :].ravel()], 1),
            np.stack([idx[:-1, :-1].ravel(), idx[1:, 1:].ravel()], 1),
            np.stack([idx[:-1, 1:].ravel(), idx[1:, :-1].ravel()], 1),
        ]
    )
    return x, springs
