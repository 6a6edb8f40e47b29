"""Same system, same binary: bitwise identical results at any thread count."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.mark.parametrize("integrator", ["symplectic_euler", "rk4", "implicit_euler", "rk45"])
def test_one_and_two_threads_give_bitwise_identical_states(integrator, make_grid):
    import ressort

    # 60×60 sheet: 3600 points and ~14,000 springs, above the parallel threshold of the force kernels.
    hashes = []
    for threads in (1, 2):
        sim = ressort.Simulation(make_grid(60), integrator=integrator, dt=1e-3, threads=threads, rtol=1e-3)
        for _ in range(3):
            sim.step()
        hashes.append((sim.state_hash(), sim.positions().tobytes()))
    assert hashes[0] == hashes[1]


def test_different_initial_state_changes_the_hash(make_chain):
    import ressort

    a = ressort.Simulation(make_chain(5), dt=1e-3)
    b = ressort.Simulation(make_chain(5, mass=0.02), dt=1e-3)
    a.step()
    b.step()
    assert a.state_hash() != b.state_hash()
    assert not np.array_equal(a.positions(), b.positions())
