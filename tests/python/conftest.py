"""Shared builders for the Python tests."""

from __future__ import annotations

import numpy as np
import pytest

import ressort
from ressort.lattice import grid_net


def chain(n: int = 20, mass: float = 0.01, stiffness: float = 100.0, rest: float = 0.05, **kwargs):
    """A horizontal chain along x, point 0 pinned."""
    x = np.zeros((n, 3))
    x[:, 0] = rest * np.arange(n)
    springs = np.stack([np.arange(n - 1), np.arange(1, n)], axis=1)
    return ressort.SpringNetwork(x, springs, mass, stiffness, pins=[0], **kwargs)


def grid(n: int, stiffness: float = 1000.0, damping: float = 0.01, total_mass: float = 0.2):
    """An n×n sheet in the xz plane with structural and shear springs, two corners pinned."""
    x, springs = grid_net(n, 1.0 / (n - 1))
    return ressort.SpringNetwork(
        x, springs, total_mass / (n * n), stiffness, damping=damping, pins=[0, n - 1], name="sheet"
    )


@pytest.fixture
def make_chain():
    return chain


@pytest.fixture
def make_grid():
    return grid
