"""ressort: a physics engine for animating 3D objects.

Build systems from numpy arrays, pick an integrator, and step::

    import numpy as np
    import ressort

    chain = ressort.SpringNetwork(positions, springs, mass=0.01, stiffness=100.0, pins=[0])
    sim = ressort.Simulation(chain, integrator="rk45", dt=1 / 60, rtol=1e-6, atol=1e-9)
    sim.advance(2.0)
    print(sim.positions(0), sim.stats())
"""

from __future__ import annotations

import numpy as np

from ressort._ressort import INTEGRATORS, LinearSystem, RigidBody, Simulation, SpringNetwork, World, __version__
from ressort.bake import Bake, open_bake
from ressort.errors import (
    BakeError,
    ConvergenceError,
    ExportError,
    ParameterError,
    RessortError,
    SceneError,
    StabilityWarning,
    StepError,
)

__all__ = [
    "INTEGRATORS",
    "Bake",
    "BakeError",
    "ConvergenceError",
    "ExportError",
    "LinearSystem",
    "ParameterError",
    "Particles",
    "RessortError",
    "RigidBody",
    "SceneError",
    "Simulation",
    "SpringNetwork",
    "StabilityWarning",
    "StepError",
    "World",
    "__version__",
    "open_bake",
]


def Particles(positions, mass, velocities=None, name: str | None = None) -> SpringNetwork:  # noqa: N802
    """Free point masses (a spring network without springs): projectiles, free fall, the lecture's examples."""
    return SpringNetwork(positions, np.empty((0, 2), dtype=np.int64), mass, 0.0, velocities=velocities, name=name)
