"""NVIDIA Newton VBD (vertex block descent) run of the ``fem-beam`` scene, on the Warp CPU backend.

Scene
-----
A cantilever 1.0 x 0.2 x 0.2 m (x in [0, 1], y in [-0.1, 0.1], z in [-0.1, 0.1]) meshed as a hex grid of
20 x 4 x 4 cells, each cell split into 5 tetrahedra with the split alternating parity between neighbouring cells
so that faces match: 1600 tets, 525 vertices. Stable Neo-Hookean material, E = 1e6 Pa, nu = 0.4,
rho = 1000 kg/m^3. The vertices of the x = 0 face are fixed; gravity is -9.81 m/s^2 along -y (perpendicular to
the beam); the beam starts straight and at rest; 2 s are simulated at 60 fps with no damping. The output per
frame is the mean y displacement of the x = 1 (tip) face vertices relative to their rest positions.

Mapping onto Newton
-------------------
* ``newton.ModelBuilder(up_axis=newton.Axis.Y, gravity=(0, -9.81, 0))``: Newton's default up axis is Z; Y is chosen so
  that gravity acts along -y as in the scene description.
* ``ModelBuilder.add_soft_mesh(vertices=..., indices=..., density=rho, k_mu=mu, k_lambda=lam, k_damp=0)`` with
  the Lame parameters ``mu = E / (2 (1 + nu))`` and ``lam = E nu / ((1 + nu) (1 - 2 nu))``. ``add_soft_mesh``
  lumps ``rho * V_tet / 4`` onto each tet vertex. (``add_soft_grid`` is not used: it gives every grid vertex
  the mass of a whole cell, which overweights the boundary vertices, 525 cell masses for 320 cells.)
* Fixed vertices: their ``particle_mass`` is set to 0 before ``finalize()``. Newton treats zero-mass particles
  as kinematic: ``forward_step`` keeps them at their position and the VBD solve skips them.
* ``ModelBuilder.color()`` (graph colouring required by VBD), ``builder.finalize(device="cpu")``,
  ``newton.solvers.SolverVBD(model, iterations=...)`` with self-contact off; the beam touches nothing, so no
  ground plane or collision pipeline is created and ``contacts=None`` is passed to ``solver.step``.
* Per substep: ``state_0.clear_forces()``, ``solver.step(state_0, state_1, control, None, dt)``, swap states.

Material model
--------------
Newton's VBD tet energy (``evaluate_volumetric_neo_hookean_force_and_hessian``) is the stable Neo-Hookean of
Smith et al. 2018 in its simplified form without the ``log(I_C + 1)`` term,
``Psi = mu_nh / 2 (I_C - 3) + lam_nh / 2 (J - alpha)^2`` with ``alpha = 1 + mu_nh / lam_nh``. It reparameterises
the Lame inputs as ``mu_nh = k_mu`` and ``lam_nh = k_lambda + k_mu``, which makes the small-strain limit match
linear elasticity with Lame parameters ``(k_mu, k_lambda)``; so ``k_mu``/``k_lambda`` are passed as plain Lame
parameters. The 9x9 Hessian used is ``mu_nh I + lam_nh vec(cof F) vec(cof F)^T`` (SPD; the
``s d^2J/dF^2`` term is omitted because it does not contribute to VBD's per-vertex 3x3 blocks). Newton's
kernels run in float32. Velocities are ``(x_new - x_old) / dt`` (implicit Euler), so the integrator is
numerically dissipative although no material damping is set.
"""

from __future__ import annotations

import time
from typing import Any

LENGTH = 1.0
WIDTH = 0.2
CELLS = (20, 4, 4)
YOUNG = 1.0e6
POISSON = 0.4
DENSITY = 1000.0
GRAVITY = 9.81


def lame_parameters(young: float = YOUNG, poisson: float = POISSON) -> tuple[float, float]:
    """Lame parameters (mu, lambda) from Young's modulus and Poisson's ratio."""
    mu = young / (2.0 * (1.0 + poisson))
    lam = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson))
    return mu, lam


def beam_mesh(length: float = LENGTH, width: float = WIDTH, cells: tuple[int, int, int] = CELLS) -> tuple[Any, Any]:
    """Hex grid on [0, length] x [-width/2, width/2]^2, each cell split into 5 positively oriented tets.

    The split alternates with the parity of ``x + y + z`` of the cell index so that neighbouring cells share
    matching face diagonals. Returns ``(vertices (n, 3) float64, tets (m, 4) int64)``.
    """
    import numpy as np

    nx, ny, nz = cells
    xs = np.linspace(0.0, length, nx + 1)
    ys = np.linspace(-0.5 * width, 0.5 * width, ny + 1)
    zs = np.linspace(-0.5 * width, 0.5 * width, nz + 1)
    gx, gy, gz = np.meshgrid(xs, ys, zs, indexing="ij")
    vertices = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)

    def vid(i: int, j: int, k: int) -> int:
        return (i * (ny + 1) + j) * (nz + 1) + k

    tets = []
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                c = [vid(i + (n & 1), j + ((n >> 1) & 1), k + ((n >> 2) & 1)) for n in range(8)]
                # c[n]: corner with offsets (n & 1, n >> 1 & 1, n >> 2 & 1)
                if (i + j + k) % 2 == 0:
                    # central tet on corners 0, 3, 5, 6 (offset sums even)
                    tets += [
                        (c[0], c[1], c[3], c[5]),
                        (c[0], c[3], c[2], c[6]),
                        (c[0], c[5], c[6], c[4]),
                        (c[3], c[6], c[5], c[7]),
                        (c[0], c[3], c[6], c[5]),
                    ]
                else:
                    # central tet on corners 1, 2, 4, 7 (offset sums odd)
                    tets += [
                        (c[1], c[0], c[2], c[4]),
                        (c[1], c[3], c[7], c[2]),
                        (c[1], c[7], c[5], c[4]),
                        (c[2], c[7], c[6], c[4]),
                        (c[1], c[2], c[7], c[4]),
                    ]
    return vertices, _orient_positive(vertices, np.asarray(tets, dtype=np.int64))


def _orient_positive(vertices: Any, tets: Any) -> Any:
    """Swap two indices of every tet with negative signed volume."""
    import numpy as np

    tets = np.array(tets, dtype=np.int64, copy=True)
    p = vertices[tets]
    vol = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
    if np.any(np.abs(vol) <= 1e-15 * max(1.0, float(np.abs(vol).max(initial=0.0)))):
        raise ValueError("degenerate tetrahedron in mesh")
    neg = vol < 0.0
    tets[neg, 1], tets[neg, 2] = tets[neg, 2].copy(), tets[neg, 1].copy()
    return tets


def run_newton_vbd_beam(
    frames: int = 120,
    fps: float = 60.0,
    substeps: int = 10,
    iterations: int = 10,
    vertices: Any | None = None,
    tets: Any | None = None,
) -> dict:
    """Simulate the fem-beam scene with Newton's ``SolverVBD`` on the Warp CPU device.

    ``vertices`` (n, 3) and ``tets`` (m, 4), if given, replace the built-in 5-tet beam mesh; the fixed face is
    the set of vertices with minimum x and the tip face those with maximum x (within 1e-9 of the extent).

    Returns ``{"wall_time_s": stepping loop only (after a warm-up frame that compiles the kernels and a state
    reset), "setup_time_s": mesh + model build + colouring + solver construction, "warmup_time_s": the warm-up
    frame including kernel compilation or cache load, "tip": len frames + 1 list of the tip
    face's mean y displacement in metres (frame 0 = 0.0, negative = down), "solver": "newton <version> VBD",
    "device": "cpu", ...}``.
    """
    try:
        import newton
        import numpy as np
        import warp as wp
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "run_newton_vbd_beam needs NVIDIA Newton and Warp: pip install newton warp-lang numpy"
        ) from exc

    t_setup = time.perf_counter()
    wp.init()
    device = "cpu"

    if vertices is None or tets is None:
        verts, tet_idx = beam_mesh()
    else:
        verts = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        tet_idx = _orient_positive(verts, np.asarray(tets, dtype=np.int64).reshape(-1, 4))

    mu, lam = lame_parameters()
    x = verts[:, 0]
    span = float(x.max() - x.min())
    fixed = np.flatnonzero(x <= x.min() + 1e-9 * max(span, 1.0))
    tip = np.flatnonzero(x >= x.max() - 1e-9 * max(span, 1.0))

    builder = newton.ModelBuilder(up_axis=newton.Axis.Y, gravity=(0.0, -GRAVITY, 0.0))
    builder.add_soft_mesh(
        pos=wp.vec3(0.0, 0.0, 0.0),
        rot=wp.quat_identity(),
        scale=1.0,
        vel=wp.vec3(0.0, 0.0, 0.0),
        vertices=[wp.vec3(*map(float, v)) for v in verts],
        indices=[int(i) for i in tet_idx.ravel()],
        density=DENSITY,
        k_mu=mu,
        k_lambda=lam,
        k_damp=0.0,
        add_surface_mesh_edges=False,
    )
    for i in fixed:
        builder.particle_mass[int(i)] = 0.0
    builder.color()
    model = builder.finalize(device=device)
    if model.tet_count != len(tet_idx):
        raise RuntimeError(f"Newton kept {model.tet_count} of {len(tet_idx)} tetrahedra")

    solver = newton.solvers.SolverVBD(model, iterations=iterations, particle_enable_self_contact=False)
    state_0 = model.state()
    state_1 = model.state()
    control = model.control()
    frame_dt = 1.0 / fps
    dt = frame_dt / substeps

    rest_y = model.particle_q.numpy()[tip, 1].astype(np.float64)

    def simulate_frame(s0, s1):
        for _ in range(substeps):
            s0.clear_forces()
            solver.step(s0, s1, control, None, dt)
            s0, s1 = s1, s0
        return s0, s1

    setup_time = time.perf_counter() - t_setup

    # warm-up: compile every kernel on the step path, then restore the rest state
    t_warm = time.perf_counter()
    state_0, state_1 = simulate_frame(state_0, state_1)
    wp.synchronize_device(device)
    warmup_tip = float(np.mean(state_0.particle_q.numpy()[tip, 1] - rest_y))
    for s in (state_0, state_1):
        s.particle_q.assign(model.particle_q)
        s.particle_qd.assign(model.particle_qd)
    warmup_time = time.perf_counter() - t_warm

    tip_disp = [0.0]
    t0 = time.perf_counter()
    for _ in range(frames):
        state_0, state_1 = simulate_frame(state_0, state_1)
        wp.synchronize_device(device)
        tip_disp.append(float(np.mean(state_0.particle_q.numpy()[tip, 1] - rest_y)))
    wall = time.perf_counter() - t0

    q = state_0.particle_q.numpy()
    return {
        "wall_time_s": wall,
        "setup_time_s": setup_time,
        "warmup_time_s": warmup_time,
        "warmup_frame_tip": warmup_tip,
        "tip": tip_disp,
        "solver": f"newton {newton.__version__} VBD",
        "device": device,
        "warp": wp.__version__,
        "material": "stable Neo-Hookean (Smith et al. 2018, no log term), mu_nh = mu, lambda_nh = lambda + mu",
        "frames": frames,
        "fps": fps,
        "substeps": substeps,
        "iterations": iterations,
        "vertices": int(model.particle_count),
        "tets": int(model.tet_count),
        "fixed_vertices": len(fixed),
        "tip_vertices": len(tip),
        "mu": mu,
        "lambda": lam,
        "finite": bool(np.isfinite(q).all()),
    }


if __name__ == "__main__":  # pragma: no cover
    import json
    import sys

    # usage: python -m ressort.peers.newton_fem [substeps [iterations]]
    opts = dict(zip(("substeps", "iterations"), (int(a) for a in sys.argv[1:3]), strict=False))
    out = run_newton_vbd_beam(**opts)
    print(json.dumps({k: v for k, v in out.items() if k != "tip"}, indent=1))
    tips = out["tip"]
    print({f: round(tips[f], 6) for f in (0, 30, 60, 90, 120) if f < len(tips)}, "min", min(tips))
