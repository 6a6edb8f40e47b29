"""Shared builders for the Python tests."""

from __future__ import annotations

import numpy as np
import pytest

import ressort


def chain(n: int = 20, mass: float = 0.01, stiffness: float = 100.0, rest: float = 0.05, **kwargs):
    """A horizontal chain along x, point 0 pinned."""
    x = np.zeros((n, 3))
    x[:, 0] = rest * np.arange(n)
    springs = np.stack([np.arange(n - 1), np.arange(1, n)], axis=1)
    return ressort.SpringNetwork(x, springs, mass, stiffness, pins=[0], **kwargs)


def grid(n: int, stiffness: float = 1000.0, damping: float = 0.01, total_mass: float = 0.2):
    """An n×n sheet in the xz plane with structural and shear springs, two corners pinned."""
    idx = np.arange(n * n).reshape(n, n)
    h = 1.0 / (n - 1)
    # Vertex (i, j) has index j*n + i: i along x, j along z.
    x = np.column_stack([np.tile(np.arange(n) * h, n), np.ones(n * n), np.repeat(np.arange(n) * h, n)])
    pairs = [
        np.stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()], 1),
        np.stack([idx[:-1, :].ravel(), idx[1:, :].ravel()], 1),
        np.stack([idx[:-1, :-1].ravel(), idx[1:, 1:].ravel()], 1),
        np.stack([idx[:-1, 1:].ravel(), idx[1:, :-1].ravel()], 1),
    ]
    springs = np.concatenate(pairs)
    return ressort.SpringNetwork(
        x, springs, total_mass / (n * n), stiffness, damping=damping, pins=[0, n - 1], name="sheet"
    )


@pytest.fixture
def make_chain():
    return chain


@pytest.fixture
def make_grid():
    return grid
