//! Tetrahedral FEM against the math: every material is a gradient with exact Hessians, its definite
//! Hessian is positive semi-definite, all materials agree with linear elasticity at small strain, the patch
//! test, rigid motions (force free except for the linear model), the centre of mass in free fall under
//! every integrator, energy conservation, volume under near-incompressibility, recovery from inversion and
//! bitwise identical runs at any thread count.

use ressort_core::fem::linalg::symmetric_eigen;
use ressort_core::fem::{FemSolid, HexSplit, Material, MaterialModel, TetElements, TetMesh};
use ressort_core::math::{DMat3, DQuat, DVec3, Real};
use ressort_core::{
    ForceModel, IntegratorKind, IntegratorOptions, JacobianMode, LinearSolverKind, Mechanical, MechanicalSystem,
    Simulation, State,
};

use crate::jacobians::{check_gradient, check_jacobians, forces};
use crate::support::{gravity, Rng};

const G: Real = 9.81;

const YOUNGS: Real = 1e4;
const POISSON: Real = 0.3;
const DENSITY: Real = 1000.0;

fn material(model: MaterialModel) -> Material {
    Material::from_youngs(model, YOUNGS, POISSON).expect("valid material")
}

fn cube(cells: usize, size: Real) -> TetMesh {
    TetMesh::boxed(DVec3::splat(size), [cells; 3], DVec3::ZERO, HexSplit::Five)
}

/// A mechanical system of one solid on `mesh` (its vertices the rest shape), with `extra` models.
fn solid_system(
    mesh: &TetMesh,
    model: MaterialModel,
    damping: Real,
    pins: &[usize],
    extra: Vec<Box<dyn ForceModel>>,
) -> MechanicalSystem {
    let n = mesh.vertices.len();
    let solid = FemSolid::new(n, TetElements::of_mesh(mesh), material(model), damping);
    let mut models = extra;
    models.push(Box::new(solid));
    MechanicalSystem::new(mesh.lumped_masses(DENSITY), pins, models).expect("valid system")
}

/// The mesh's vertices moved by up to `amount` of their spread in each coordinate.
fn jiggled(mesh: &TetMesh, amount: Real, seed: u64) -> Vec<DVec3> {
    let mut rng = Rng::new(seed);
    mesh.vertices.iter().map(|x| *x + rng.vec3(-amount, amount)).collect()
}

#[test]
fn every_material_is_a_gradient_with_exact_hessians_including_damping() {
    let mesh = TetMesh::boxed(DVec3::new(1.0, 0.5, 0.5), [2, 1, 1], DVec3::ZERO, HexSplit::Five);
    for model in MaterialModel::ALL {
        for seed in [1, 2] {
            let x = jiggled(&mesh, 0.06, seed);
            let mut rng = Rng::new(seed + 10);
            let v: Vec<DVec3> = x.iter().map(|_| rng.vec3(-1.0, 1.0)).collect();
            let system = solid_system(&mesh, model, 0.02, &[], Vec::new());
            check_gradient(model.name(), &system, &State::new(x.clone(), vec![DVec3::ZERO; x.len()]));
            check_jacobians(model.name(), &system, &State::new(x, v));
        }
    }
}

#[test]
fn definite_hessians_are_symmetric_positive_semidefinite_where_tangents_are_not() {
    let mesh = TetMesh::boxed(DVec3::new(1.0, 0.5, 0.5), [2, 1, 1], DVec3::ZERO, HexSplit::Six);
    // Squashed along x and jiggled, or squashed along x and stretched along y: far from rest.
    let deformed = |scale: DVec3| -> State {
        let x: Vec<DVec3> = jiggled(&mesh, 0.05, 3).into_iter().map(|p| p * scale).collect();
        State::new(x, vec![DVec3::ZERO; mesh.vertices.len()])
    };
    let states = [deformed(DVec3::new(0.3, 1.0, 1.0)), deformed(DVec3::new(0.5, 1.8, 1.0))];
    let n = 3 * mesh.vertices.len();
    let quadratic = |m: &[Vec<Real>], y: &[Real]| -> Real {
        m.iter().zip(y).map(|(row, yr)| yr * row.iter().zip(y).map(|(a, b)| a * b).sum::<Real>()).sum()
    };
    for (model, state) in MaterialModel::ALL.into_iter().flat_map(|m| states.iter().map(move |s| (m, s))) {
        let system = solid_system(&mesh, model, 0.0, &[], Vec::new());
        let mut definite = system.new_jacobian(JacobianMode::Definite);
        system.assemble_jacobian(state, &mut definite);
        let k = definite.stiffness.to_dense();
        let norm = k.iter().flatten().map(|v| v.abs()).fold(0.0, Real::max);
        for (r, row) in k.iter().enumerate() {
            for (c, value) in row.iter().enumerate() {
                assert!((value - k[c][r]).abs() <= 1e-12 * norm, "{}: definite K not symmetric", model.name());
            }
        }
        let mut rng = Rng::new(4);
        for _ in 0..500 {
            let y: Vec<Real> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let y2: Real = y.iter().map(|a| a * a).sum();
            assert!(quadratic(&k, &y) >= -1e-12 * norm * y2, "{}: yᵀKy < 0 in definite mode", model.name());
        }
    }
    // The projection is needed: each nonlinear model's tangent ∂P/∂F has negative eigenvalues somewhere
    // (compressed, stretched or, for the invertible models, inverted); the linear model's never does.
    let deformations =
        [DVec3::new(0.3, 1.0, 1.0), DVec3::new(0.5, 1.8, 1.0), DVec3::new(2.0, 1.0, 1.0), DVec3::new(1.0, 1.0, -0.5)];
    for model in MaterialModel::ALL {
        let lowest = deformations
            .iter()
            .filter(|d| d.z > 0.0 || matches!(model, MaterialModel::Corotational | MaterialModel::StableNeoHookean))
            .map(|d| {
                let f = DMat3::from_quat(DQuat::from_rotation_y(0.3)) * DMat3::from_diagonal(*d);
                let (values, _) = symmetric_eigen(material(model).at(f).tangent());
                values.into_iter().fold(Real::INFINITY, Real::min)
            })
            .fold(Real::INFINITY, Real::min);
        if model == MaterialModel::Linear {
            assert!(lowest > -1e-9 * YOUNGS, "linear: lowest eigenvalue {lowest}");
        } else {
            assert!(lowest < -1e-3 * YOUNGS, "{}: ∂P/∂F has no negative eigenvalue ({lowest})", model.name());
        }
    }
}

#[test]
fn every_material_is_linear_elasticity_at_small_strain() {
    let linear = material(MaterialModel::Linear).at(DMat3::IDENTITY).tangent();
    for model in MaterialModel::ALL {
        let point = material(model).at(DMat3::IDENTITY);
        assert!(point.energy_density().abs() < 1e-9 * YOUNGS, "{}: Ψ(I) = {}", model.name(), point.energy_density());
        let p = point.stress().to_cols_array();
        assert!(p.iter().all(|v| v.abs() < 1e-9 * YOUNGS), "{}: P(I) = {p:?}", model.name());
        let tangent = point.tangent();
        for r in 0..9 {
            for c in 0..9 {
                let diff = (tangent[r][c] - linear[r][c]).abs();
                assert!(
                    diff < 1e-9 * YOUNGS,
                    "{}: ∂P/∂F({r},{c}) = {} at rest, linear {}",
                    model.name(),
                    tangent[r][c],
                    linear[r][c]
                );
            }
        }
    }
}

#[test]
fn patch_test_a_linear_displacement_gives_constant_strain_and_no_interior_force() {
    let mesh = cube(3, 1.0);
    let a =
        DMat3::from_cols(DVec3::new(1.05, 0.02, -0.01), DVec3::new(0.03, 0.97, 0.02), DVec3::new(-0.02, 0.01, 1.04));
    let x: Vec<DVec3> = mesh.vertices.iter().map(|p| a * *p + DVec3::new(0.3, -0.2, 0.1)).collect();
    let elements = TetElements::of_mesh(&mesh);
    for t in 0..elements.len() {
        let f = elements.deformation_gradient(t, &x);
        assert!((f - a).to_cols_array().iter().all(|d| d.abs() < 1e-13), "tet {t}: F = {f:?}");
    }
    let interior: Vec<usize> = (0..x.len()).filter(|&i| mesh.vertices[i].abs().max_element() < 0.5 - 1e-9).collect();
    assert_eq!(interior.len(), 8);
    for model in MaterialModel::ALL {
        let system = solid_system(&mesh, model, 0.0, &[], Vec::new());
        let f = forces(&system, &State::new(x.clone(), vec![DVec3::ZERO; x.len()]));
        let scale = f.iter().map(|v| v.abs()).fold(0.0, Real::max);
        assert!(scale > 0.0);
        for &i in &interior {
            let fi = DVec3::from_slice(&f[3 * i..3 * i + 3]).length();
            assert!(
                fi < 1e-11 * scale,
                "{}: interior vertex {i} feels {fi:e} N (boundary scale {scale:e})",
                model.name()
            );
        }
    }
}

#[test]
fn rigid_motion_is_force_free_for_every_material_but_linear() {
    let mesh = cube(2, 1.0);
    let rotation = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.3).normalize(), 0.5);
    let moved: Vec<DVec3> = mesh.vertices.iter().map(|p| rotation * *p + DVec3::new(2.0, 1.0, -1.0)).collect();
    // The force scale of a 1 % stretch along x.
    let stretched: Vec<DVec3> = mesh.vertices.iter().map(|p| *p * DVec3::new(1.01, 1.0, 1.0)).collect();
    let at = |system: &MechanicalSystem, x: &[DVec3]| {
        let f = forces(system, &State::new(x.to_vec(), vec![DVec3::ZERO; x.len()]));
        f.iter().map(|v| v.abs()).fold(0.0, Real::max)
    };
    for model in MaterialModel::ALL {
        let system = solid_system(&mesh, model, 0.0, &[], Vec::new());
        let (rigid, strain) = (at(&system, &moved), at(&system, &stretched));
        let energy = system.potential_energy(&State::new(moved.clone(), vec![DVec3::ZERO; moved.len()]));
        if model == MaterialModel::Linear {
            // A 0.5 rad turn looks to the linear model like a strain of 1 − cos 0.5 ≈ 12 %.
            assert!(rigid > 5.0 * strain, "linear: rotated force {rigid:e} vs 1 % stretch {strain:e}");
            assert!(energy > 0.0);
        } else {
            assert!(rigid < 1e-9 * strain, "{}: rigid motion force {rigid:e} (1 % stretch: {strain:e})", model.name());
            assert!(energy.abs() < 1e-9 * YOUNGS, "{}: rigid motion energy {energy:e}", model.name());
        }
    }
}

/// The centre of mass of `state` over masses `m`.
fn centre_of_mass(x: &[DVec3], m: &[Real]) -> DVec3 {
    x.iter().zip(m).map(|(x, m)| *x * *m).sum::<DVec3>() / m.iter().sum::<Real>()
}

#[test]
fn the_centre_of_mass_of_a_wobbling_solid_falls_freely_under_every_integrator() {
    let mesh = cube(2, 0.2);
    let x = jiggled(&mesh, 0.01, 5);
    let masses = mesh.lumped_masses(DENSITY);
    let start = centre_of_mass(&x, &masses);
    let (dt, steps) = (1e-3, 200);
    let t = dt * steps as Real;
    for kind in IntegratorKind::ALL {
        let system = solid_system(&mesh, MaterialModel::StableNeoHookean, 0.01, &[], vec![gravity()]);
        let options = IntegratorOptions { newton_iterations: 10, ..Default::default() };
        let state = State::new(x.clone(), vec![DVec3::ZERO; x.len()]);
        let mut sim = Simulation::new(Box::new(system), state, kind, &options, dt, 1).expect("valid");
        for _ in 0..steps {
            sim.step().unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
        }
        let drop = start.y - centre_of_mass(sim.state().dof_positions(), &masses).y;
        // ½ g t², up to each scheme's first-order error in the uniform field (g t Δt at most).
        let expected = 0.5 * G * t * t;
        assert!((drop - expected).abs() <= G * t * dt, "{}: fell {drop} m, ½gt² = {expected}", kind.name());
        let wobble = centre_of_mass(sim.state().dof_positions(), &masses) - start;
        // Internal forces sum to zero; implicit Euler's iterative solves leave a residual of 1e-8 m here.
        assert!(wobble.x.abs() < 1e-7 && wobble.z.abs() < 1e-7, "{}: drifted sideways {wobble}", kind.name());
    }
}

#[test]
fn symplectic_euler_conserves_the_energy_of_an_undamped_solid() {
    let mesh = cube(2, 0.2);
    let x: Vec<DVec3> = mesh.vertices.iter().map(|p| *p * DVec3::new(1.05, 0.97, 1.0)).collect();
    let mut rng = Rng::new(6);
    let v: Vec<DVec3> = x.iter().map(|_| rng.vec3(-0.05, 0.05)).collect();
    let system = solid_system(&mesh, MaterialModel::StableNeoHookean, 0.0, &[], Vec::new());
    let energy = |system: &dyn ressort_core::System, s: &State| {
        let e = system.energy(s).expect("a mechanical system has an energy");
        e.kinetic + e.potential
    };
    let state = State::new(x, v);
    let dt = 2e-4;
    let e0 = energy(&system, &state);
    let mut sim =
        Simulation::new(Box::new(system), state, IntegratorKind::SymplecticEuler, &IntegratorOptions::default(), dt, 1)
            .expect("valid");
    let mut worst: Real = 0.0;
    for step in 1..=(10.0 / dt) as usize {
        sim.step().expect("stable");
        if step % 100 == 0 {
            worst = worst.max((energy(sim.system(), sim.state()) - e0).abs() / e0);
        }
    }
    assert!(worst < 0.01, "energy drifted by {worst:.2e} of {e0:e} J over 10 s");
}

/// The static equilibrium reached from `state` (at rest): one implicit Euler step of 10⁴ s, fully
/// converged by Newton, minimises `½ vᵀMv / Δt² + Φ(x)`, whose inertia term is negligible at that step.
fn static_equilibrium(system: MechanicalSystem, state: State) -> State {
    let options = IntegratorOptions {
        newton_iterations: 50,
        newton_tolerance: 1e-10,
        linear_solver: LinearSolverKind::Cholesky,
        ..Default::default()
    };
    let mut sim = Simulation::new(Box::new(system), state, IntegratorKind::ImplicitEuler, &options, 1e4, 1).unwrap();
    sim.step().expect("the static solve converges");
    sim.state().clone()
}

/// A cantilever of length 1 m and square section `h`, fixed at x = 0, bending under its own weight: the
/// mean vertical displacement of its free end's vertices at static equilibrium, found by one implicit
/// Euler step so long (10⁴ s) that inertia is negligible.
fn cantilever_tip_deflection(model: MaterialModel, cells: [usize; 3], split: HexSplit, youngs: Real) -> Real {
    let h = 0.1;
    let mesh = TetMesh::boxed(DVec3::new(1.0, h, h), cells, DVec3::new(0.5, 0.0, 0.0), split);
    let pins: Vec<usize> = (0..mesh.vertices.len()).filter(|&i| mesh.vertices[i].x < 1e-9).collect();
    let tip: Vec<usize> = (0..mesh.vertices.len()).filter(|&i| mesh.vertices[i].x > 1.0 - 1e-9).collect();
    let n = mesh.vertices.len();
    let solid = FemSolid::new(n, TetElements::of_mesh(&mesh), Material::from_youngs(model, youngs, 0.0).unwrap(), 0.0);
    let system = MechanicalSystem::new(mesh.lumped_masses(DENSITY), &pins, vec![gravity(), Box::new(solid)]).unwrap();
    let state = static_equilibrium(system, State::new(mesh.vertices.clone(), vec![DVec3::ZERO; n]));
    let x = state.dof_positions();
    -tip.iter().map(|&i| x[i].y - mesh.vertices[i].y).sum::<Real>() / tip.len() as Real
}

/// Euler–Bernoulli: `δ = q L⁴ / (8 E I)` with `q = ρ g h²`, `I = h⁴/12`, so `δ = 3 ρ g L⁴ / (2 E h²)`.
fn euler_bernoulli_tip(youngs: Real) -> Real {
    3.0 * DENSITY * G / (2.0 * youngs * 0.1 * 0.1)
}

#[test]
fn a_cantilever_converges_to_euler_bernoulli_at_second_order() {
    // Linear elements, ν = 0 (no Poisson stiffening at the clamped end), a load small enough (δ/L = 0.15 %)
    // that linear and nonlinear models agree.
    let youngs = 1e9;
    let exact = euler_bernoulli_tip(youngs);
    let deflections: Vec<Real> = [[20, 2, 2], [40, 4, 4], [80, 8, 8]]
        .into_iter()
        .map(|cells| cantilever_tip_deflection(MaterialModel::Linear, cells, HexSplit::Five, youngs))
        .collect();
    let errors: Vec<Real> = deflections.iter().map(|d| (exact - d) / exact).collect();
    // Linear tets are too stiff in bending and converge from below as h²: 35 %, 12 %, 2.6 %.
    assert!(errors[2] > 0.0 && errors[2] < 0.03, "80×8×8: δ = {:e} m, Euler–Bernoulli {exact:e} m", deflections[2]);
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(order > 1.5, "observed order {order:.2} (errors {errors:?})");
    }
    // The finest mesh with a nonlinear material gives the same answer.
    let snh = cantilever_tip_deflection(MaterialModel::StableNeoHookean, [80, 8, 8], HexSplit::Five, youngs);
    assert!((snh - deflections[2]).abs() < 0.005 * exact, "stable Neo-Hookean {snh:e} vs linear {:e}", deflections[2]);
}

/// `Σ V J` over the tets: the deformed volume [m³].
fn deformed_volume(mesh: &TetMesh, x: &[DVec3]) -> Real {
    let elements = TetElements::of_mesh(mesh);
    (0..elements.len()).map(|t| elements.rest_volume[t] * elements.deformation_gradient(t, x).determinant()).sum()
}

#[test]
fn a_nearly_incompressible_cube_keeps_its_volume_under_compression() {
    // A 0.2 m cube, its bottom face held, its top face pushed down by 10 % and held there.
    let mesh = cube(4, 0.2);
    let squeeze = |p: DVec3| DVec3::new(p.x, p.y - 0.1 * (p.y + 0.1), p.z);
    let x: Vec<DVec3> = mesh.vertices.iter().map(|p| squeeze(*p)).collect();
    let held: Vec<usize> = (0..x.len()).filter(|&i| mesh.vertices[i].y.abs() > 0.1 - 1e-9).collect();
    let volume_ratio = |poisson: Real| {
        let solid = FemSolid::new(
            x.len(),
            TetElements::of_mesh(&mesh),
            Material::from_youngs(MaterialModel::StableNeoHookean, 1e5, poisson).unwrap(),
            0.0,
        );
        let system = MechanicalSystem::new(mesh.lumped_masses(DENSITY), &held, vec![Box::new(solid)]).unwrap();
        let end = static_equilibrium(system, State::new(x.clone(), vec![DVec3::ZERO; x.len()]));
        deformed_volume(&mesh, end.dof_positions()) / 0.008
    };
    let (incompressible, compressible) = (volume_ratio(0.49), volume_ratio(0.3));
    assert!((incompressible - 1.0).abs() < 0.01, "ν = 0.49: volume ratio {incompressible}");
    // The test can tell: at ν = 0.3 the same squeeze loses several per cent.
    assert!(compressible < 0.98, "ν = 0.3: volume ratio {compressible}");
}

#[test]
fn invertible_materials_recover_a_cube_turned_inside_out() {
    // The cube squashed through itself: z mirrored to −30 % and jiggled, so most tets are inverted.
    let mesh = cube(2, 0.2);
    let x: Vec<DVec3> = jiggled(&mesh, 0.01, 7).into_iter().map(|p| p * DVec3::new(1.0, 1.0, -0.3)).collect();
    let elements = TetElements::of_mesh(&mesh);
    let inverted = (0..elements.len()).filter(|&t| elements.deformation_gradient(t, &x).determinant() < 0.0).count();
    assert!(inverted > elements.len() / 2, "{inverted} of {} tets inverted", elements.len());
    for model in [MaterialModel::StableNeoHookean, MaterialModel::Corotational] {
        let system = solid_system(&mesh, model, 0.05, &[], Vec::new());
        let options = IntegratorOptions { newton_iterations: 20, ..Default::default() };
        let state = State::new(x.clone(), vec![DVec3::ZERO; x.len()]);
        let mut sim =
            Simulation::new(Box::new(system), state, IntegratorKind::ImplicitEuler, &options, 0.01, 1).unwrap();
        for _ in 0..300 {
            sim.step().unwrap_or_else(|e| panic!("{}: {e}", model.name()));
        }
        let end = sim.state().dof_positions();
        for t in 0..elements.len() {
            let f = elements.deformation_gradient(t, end);
            let strain =
                (f.transpose() * f - DMat3::IDENTITY).to_cols_array().iter().map(|v| v.abs()).fold(0.0, Real::max);
            assert!(strain < 0.02, "{}: tet {t} still strained by {strain} (J = {})", model.name(), f.determinant());
        }
    }
}

#[test]
fn soft_bodies_are_bitwise_identical_at_any_thread_count() {
    // 6×6×6 cells, 1080 tets: above the parallel threshold of the force and Hessian passes.
    let mesh = cube(6, 0.3);
    let x = jiggled(&mesh, 0.005, 8);
    let run = |kind: IntegratorKind, threads: usize| {
        let system = solid_system(&mesh, MaterialModel::StableNeoHookean, 0.01, &[0, 1, 2], vec![gravity()]);
        let options = IntegratorOptions { newton_iterations: 4, ..Default::default() };
        let state = State::new(x.clone(), vec![DVec3::ZERO; x.len()]);
        let mut sim = Simulation::new(Box::new(system), state, kind, &options, 2e-3, threads).unwrap();
        for _ in 0..20 {
            sim.step().expect("stable");
        }
        sim.state().state_hash()
    };
    for kind in [IntegratorKind::ImplicitEuler, IntegratorKind::Rk4] {
        let one = run(kind, 1);
        assert_eq!(one, run(kind, 2), "{}: 1 vs 2 threads", kind.name());
        assert_eq!(one, run(kind, 3), "{}: 1 vs 3 threads", kind.name());
    }
}

#[test]
fn the_closed_form_definite_tangent_is_the_eigenvalue_clamped_tangent() {
    let mut rng = Rng::new(9);
    for model in MaterialModel::ALL {
        for trial in 0..40 {
            let invertible = matches!(model, MaterialModel::Corotational | MaterialModel::StableNeoHookean);
            // Random stretches (some inverted for the invertible models) between two random rotations.
            let mut stretch = DVec3::new(rng.uniform(0.3, 1.8), rng.uniform(0.3, 1.8), rng.uniform(0.3, 1.8));
            if trial % 5 == 1 {
                stretch.y = stretch.x; // repeated singular values
            }
            if invertible && trial % 3 == 0 {
                // Inverted, away from σ₂ + σ₃ = 0, where the polar decomposition has no derivative.
                stretch.z = -0.3 * stretch.x.min(stretch.y);
            }
            let turn = |rng: &mut Rng| {
                DMat3::from_quat(DQuat::from_axis_angle(rng.vec3(-1.0, 1.0).normalize(), rng.uniform(0.0, 3.0)))
            };
            let f = turn(&mut rng) * DMat3::from_diagonal(stretch) * turn(&mut rng);
            let point = material(model).at(f);
            let closed = point.definite_tangent();
            let clamped = ressort_core::fem::linalg::project_positive(&point.tangent());
            let scale = clamped.iter().flatten().map(|v| v.abs()).fold(0.0, Real::max);
            for r in 0..9 {
                for c in 0..9 {
                    let diff = (closed[r][c] - clamped[r][c]).abs();
                    assert!(
                        diff <= 1e-7 * scale + 1e-9 * YOUNGS,
                        "{} trial {trial} (σ = {stretch}): entry ({r},{c}) {} vs {}",
                        model.name(),
                        closed[r][c],
                        clamped[r][c]
                    );
                }
            }
        }
    }
}
