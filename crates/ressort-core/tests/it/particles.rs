//! Particle systems against the math: birth counts, distributions (Kolmogorov–Smirnov), cones, the
//! lecture's free-fall recursions for every integrator, restitution, capacity, hierarchy, determinism
//! and adaptive restarts when the particle count changes.

use ressort_core::collide::Collider;
use ressort_core::math::{DVec3, Real};
use ressort_core::particles::{
    CurlNoise, Direction, EmitterShape, EmitterSpec, ParentEvent, ParentLink, ParticleDynamics, ParticleField,
    ParticleSystem, Ramp, RateMode, VelocitySpec,
};
use ressort_core::{
    FrameSettings, IntegratorKind, IntegratorOptions, Keyframes, MechanicalSystem, Simulation, State, World,
};

const G: DVec3 = DVec3::new(0.0, -9.81, 0.0);

fn spec() -> EmitterSpec {
    EmitterSpec {
        shape: EmitterShape::Point(DVec3::ZERO),
        motion: Keyframes::default(),
        rate: 0.0,
        rate_mode: RateMode::Accumulate,
        burst: 0,
        lifetime_mean: 1e9,
        lifetime_spread: 0.0,
        velocity: VelocitySpec {
            direction: Direction::Fixed(DVec3::Y),
            speed: 0.0,
            speed_spread: 0.0,
            cone: 0.0,
            jitter: DVec3::ZERO,
        },
        inherit_velocity: 0.0,
        mass: 0.001,
        size: Ramp::constant([0.01]),
        color: Ramp::constant([1.0; 4]),
        max_particles: 1_000_000,
        restitution: None,
        friction: None,
        die_on_collision: false,
        parent: None,
    }
}

fn system(
    spec: EmitterSpec,
    fields: Vec<ParticleField>,
    kind: IntegratorKind,
    dt: Real,
    seed: u64,
    threads: usize,
) -> ParticleSystem {
    let options = IntegratorOptions { rtol: 1e-9, atol: 1e-12, ..IntegratorOptions::default() };
    let dynamics = ParticleDynamics { mass: Vec::new(), fields };
    let mut simulation = Simulation::new(Box::new(dynamics), State::default(), kind, &options, dt, threads).unwrap();
    simulation.set_check_energy(false);
    simulation.use_threads_for(spec.max_particles, threads).unwrap();
    ParticleSystem::new("p".into(), spec, simulation, seed, 0)
}

fn world(systems: Vec<ParticleSystem>, colliders: Vec<Collider>, fps: Real, substeps: usize) -> World {
    let empty = MechanicalSystem::new(Vec::new(), &[], Vec::new()).unwrap();
    let options = IntegratorOptions::default();
    let dt = 1.0 / (fps * substeps as Real);
    let simulation =
        Simulation::new(Box::new(empty), State::default(), IntegratorKind::SymplecticEuler, &options, dt, 1).unwrap();
    World::new(simulation, Vec::new(), colliders, FrameSettings { fps, substeps }).with_particle_systems(systems)
}

fn ground(restitution: Real) -> Collider {
    Collider::plane("ground", DVec3::Y, 0.0, 0.0, restitution)
}

/// Kolmogorov–Smirnov statistic of `samples` against the CDF `cdf`.
fn ks_statistic(mut samples: Vec<Real>, cdf: impl Fn(Real) -> Real) -> Real {
    samples.sort_by(Real::total_cmp);
    let n = samples.len() as Real;
    samples.iter().enumerate().fold(0.0, |d: Real, (i, &x)| {
        let f = cdf(x);
        d.max((f - i as Real / n).abs()).max(((i + 1) as Real / n - f).abs())
    })
}

/// Critical value at significance 0.001: `1.95 / √n`.
fn ks_critical(n: usize) -> Real {
    1.95 / (n as Real).sqrt()
}

#[test]
fn accumulated_births_over_t_are_rate_times_t_within_one() {
    for (rate, substeps) in [(1234.5, 3), (20_000.0, 1), (7.3, 4)] {
        let s = EmitterSpec { rate, ..spec() };
        let mut w = world(
            vec![system(s, vec![], IntegratorKind::SymplecticEuler, 1.0 / (60.0 * substeps as Real), 0, 1)],
            vec![],
            60.0,
            substeps,
        );
        for _ in 0..120 {
            w.step_frame().unwrap();
        }
        let born = w.particle_systems()[0].totals().born as Real;
        assert!((born - rate * 2.0).abs() <= 1.0, "rate {rate}: {born} births in 2 s");
    }
}

#[test]
fn poisson_births_are_within_four_sigma_and_vary_with_the_seed() {
    let counts: Vec<Real> = (0..3)
        .map(|seed| {
            let s = EmitterSpec { rate: 500.0, rate_mode: RateMode::Poisson, ..spec() };
            let mut w =
                world(vec![system(s, vec![], IntegratorKind::SymplecticEuler, 1.0 / 60.0, seed, 1)], vec![], 60.0, 1);
            for _ in 0..600 {
                w.step_frame().unwrap();
            }
            w.particle_systems()[0].totals().born as Real
        })
        .collect();
    // λ = 500 · 10 s = 5000, σ = √λ.
    for &n in &counts {
        assert!((n - 5000.0).abs() <= 4.0 * 5000.0_f64.sqrt(), "{n}");
    }
    assert!(counts[0] != counts[1] || counts[1] != counts[2], "{counts:?}");
}

#[test]
fn lifetimes_speeds_and_cone_directions_follow_their_distributions() {
    let axis = DVec3::new(1.0, 1.0, 0.0).normalize();
    let cone = 20.0_f64.to_radians();
    let s = EmitterSpec {
        burst: 20_000,
        lifetime_mean: 2.0,
        lifetime_spread: 0.5,
        velocity: VelocitySpec {
            direction: Direction::Fixed(axis),
            speed: 5.0,
            speed_spread: 1.0,
            cone,
            jitter: DVec3::ZERO,
        },
        ..spec()
    };
    let mut p = system(s, vec![], IntegratorKind::SymplecticEuler, 1.0 / 60.0, 3, 1);
    p.emit(0.0, 1.0 / 60.0, None);
    let n = p.len();
    assert_eq!(n, 20_000);
    let lifetimes = p.lifetimes();
    let d = ks_statistic(lifetimes, |x| ((x - 1.5) / 1.0).clamp(0.0, 1.0));
    assert!(d < ks_critical(n), "lifetimes: D = {d}");
    let v = &p.state().points.v;
    let d = ks_statistic(v.iter().map(|v| v.length()).collect(), |x| ((x - 4.0) / 2.0).clamp(0.0, 1.0));
    assert!(d < ks_critical(n), "speeds: D = {d}");
    // Uniform on the cap: cos θ uniform in [cos θ_max, 1]; every direction inside the cone.
    let cosines: Vec<Real> = v.iter().map(|v| v.normalize().dot(axis)).collect();
    assert!(cosines.iter().all(|&c| c >= cone.cos() - 1e-12));
    let d = ks_statistic(cosines, |c| ((c - cone.cos()) / (1.0 - cone.cos())).clamp(0.0, 1.0));
    assert!(d < ks_critical(n), "cone: D = {d}");
}

/// The lecture's free-fall recursions, from a state born at t = 0: explicit Euler
/// `x_k = x₀ + kΔt v₀ + k(k−1)/2 Δt² g`, symplectic and implicit Euler `… + k(k+1)/2 Δt² g`, and the exact
/// parabola `… + k²/2 Δt² g` for midpoint, RK4 and Dormand–Prince.
#[test]
fn ballistic_particles_follow_the_free_fall_recursions_of_every_integrator() {
    let dt = 1.0 / 60.0;
    let kinds = [
        (IntegratorKind::ExplicitEuler, -1.0),
        (IntegratorKind::SymplecticEuler, 1.0),
        (IntegratorKind::ImplicitEuler, 1.0),
        (IntegratorKind::Midpoint, 0.0),
        (IntegratorKind::Rk4, 0.0),
        (IntegratorKind::Rk45, 0.0),
    ];
    for (kind, offset) in kinds {
        let s = EmitterSpec {
            burst: 50,
            shape: EmitterShape::Sphere { center: DVec3::new(0.0, 2.0, 0.0), radius: 0.5, surface: false },
            velocity: VelocitySpec {
                direction: Direction::Fixed(DVec3::Y),
                speed: 5.0,
                speed_spread: 2.0,
                cone: 1.0,
                jitter: DVec3::ZERO,
            },
            ..spec()
        };
        let mut p = system(s, vec![ParticleField::Gravity(G)], kind, dt, 5, 1);
        p.emit(0.0, dt, None);
        let (x0, v0) = (p.state().points.x.clone(), p.state().points.v.clone());
        for k in 1..=60 {
            p.integrate(k as Real * dt, false).unwrap();
            p.retire(k as Real * dt);
            let kf = k as Real;
            for i in 0..p.len() {
                let expected = x0[i] + kf * dt * v0[i] + 0.5 * kf * (kf + offset) * dt * dt * G;
                let error = (p.state().points.x[i] - expected).length();
                assert!(error < 1e-9, "{kind:?} step {k} particle {i}: error {error}");
            }
        }
    }
}

#[test]
fn implicit_euler_solves_drag_exactly_as_backward_euler() {
    // v_{k+1} = (v_k + Δt g) / (1 + c Δt) for a = g − c v.
    let (dt, c) = (0.05, 3.0);
    let s = EmitterSpec { burst: 1, velocity: VelocitySpec { speed: 4.0, ..spec().velocity }, ..spec() };
    let air = ParticleField::Air { coefficient: c, wind: DVec3::ZERO, turbulence: None };
    let mut p = system(s, vec![ParticleField::Gravity(G), air], IntegratorKind::ImplicitEuler, dt, 0, 1);
    p.emit(0.0, dt, None);
    let mut v = DVec3::new(0.0, 4.0, 0.0);
    for k in 1..=40 {
        p.integrate(k as Real * dt, false).unwrap();
        v = (v + dt * G) / (1.0 + c * dt);
        assert!((p.state().points.v[0] - v).length() < 1e-13, "step {k}");
    }
}

#[test]
fn dormand_prince_restarts_when_births_and_deaths_change_the_count() {
    // a = g − c v: each particle follows x(τ) = x₀ + v∞ τ + (v₀ − v∞)(1 − e^{−cτ})/c with v∞ = g/c, τ its age.
    let c = 2.0;
    let s = EmitterSpec {
        rate: 90.0,
        lifetime_mean: 0.4,
        lifetime_spread: 0.2,
        velocity: VelocitySpec {
            direction: Direction::Fixed(DVec3::Y),
            speed: 6.0,
            speed_spread: 1.0,
            cone: 0.8,
            jitter: DVec3::ZERO,
        },
        ..spec()
    };
    let air = ParticleField::Air { coefficient: c, wind: DVec3::ZERO, turbulence: None };
    let mut w = world(
        vec![system(s, vec![ParticleField::Gravity(G), air], IntegratorKind::Rk45, 1.0 / 30.0, 2, 1)],
        vec![],
        30.0,
        1,
    );
    let mut births: std::collections::HashMap<u64, (DVec3, DVec3)> = Default::default();
    let v_inf = G / c;
    let mut checked = 0;
    for _ in 0..45 {
        w.step_frame().unwrap();
        let p = &w.particle_systems()[0];
        for i in 0..p.len() {
            let (x, v, tau) = (p.state().points.x[i], p.state().points.v[i], p.ages()[i]);
            let &mut (x0, v0) = births.entry(p.ids()[i]).or_insert_with(|| {
                // First seen one frame after birth: go back along the closed form to the birth state.
                let decay = (-c * tau).exp();
                let v0 = v_inf + (v - v_inf) / decay;
                (x - v_inf * tau - (v0 - v_inf) * (1.0 - decay) / c, v0)
            });
            let expected = x0 + v_inf * tau + (v0 - v_inf) * (1.0 - (-c * tau).exp()) / c;
            assert!((x - expected).length() < 1e-6, "particle {} at age {tau}", p.ids()[i]);
            assert!(x0.length() < 1e-6, "born at the emitter: {x0}");
            checked += 1;
        }
    }
    assert!(w.particle_systems()[0].totals().died > 50);
    assert!(checked > 500);
}

#[test]
fn a_bounce_with_restitution_e_rises_to_e_squared_h() {
    for e in [0.5, 0.8] {
        let s = EmitterSpec { burst: 1, shape: EmitterShape::Point(DVec3::new(0.0, 1.0, 0.0)), ..spec() };
        let substeps = 50;
        let dt = 1.0 / (60.0 * substeps as Real);
        let mut w = world(
            vec![system(s, vec![ParticleField::Gravity(G)], IntegratorKind::Midpoint, dt, 0, 1)],
            vec![ground(e)],
            60.0,
            substeps,
        );
        let (mut bounced, mut apex) = (false, 0.0_f64);
        for _ in 0..60 {
            w.step_frame().unwrap();
            let p = &w.particle_systems()[0];
            let (y, vy) = (p.state().points.x[0].y, p.state().points.v[0].y);
            bounced |= vy > 0.0;
            if bounced {
                apex = apex.max(y);
            }
        }
        assert!((apex - e * e).abs() < 0.01 * e * e, "e = {e}: apex {apex}");
    }
}

#[test]
fn the_alive_count_never_exceeds_max_particles_and_extra_births_are_dropped() {
    let s = EmitterSpec { rate: 6000.0, max_particles: 500, lifetime_mean: 0.5, ..spec() };
    let mut w = world(vec![system(s, vec![], IntegratorKind::SymplecticEuler, 1.0 / 60.0, 0, 1)], vec![], 60.0, 1);
    for _ in 0..90 {
        let report = w.step_frame().unwrap();
        assert!(report.particles_alive[0] <= 500);
    }
    let t = w.particle_systems()[0].totals();
    assert_eq!(t.born + t.dropped, 6000 * 90 / 60);
    assert_eq!(t.born - t.died, w.particle_systems()[0].len() as u64);
    assert!(t.dropped > 0);
}

#[test]
fn children_are_born_where_their_parents_die() {
    let parent = EmitterSpec {
        burst: 10,
        lifetime_mean: 0.5,
        velocity: VelocitySpec { speed: 3.0, cone: 0.5, ..spec().velocity },
        ..spec()
    };
    let child = EmitterSpec {
        parent: Some(ParentLink { parent: 0, event: ParentEvent::Death { count: 7 } }),
        velocity: VelocitySpec { speed: 0.0, ..spec().velocity },
        ..spec()
    };
    let dt = 1.0 / 60.0;
    let fields = vec![ParticleField::Gravity(G)];
    let mut w = world(
        vec![
            system(parent, fields.clone(), IntegratorKind::Midpoint, dt, 0, 1),
            system(child, vec![], IntegratorKind::Midpoint, dt, 0, 1),
        ],
        vec![],
        60.0,
        1,
    );
    for _ in 0..40 {
        w.step_frame().unwrap();
    }
    let (p, c) = (&w.particle_systems()[0], &w.particle_systems()[1]);
    assert_eq!(p.totals().died, 10);
    assert_eq!(c.totals().born, 70);
    // The parents' birth velocities (the same seed draws the same), their places after the step at which the
    // 0.5 s lifetime runs out: x = v₀ τ + ½ g τ² (midpoint is exact on a parabola).
    let mut twin = system(
        EmitterSpec {
            burst: 10,
            lifetime_mean: 0.5,
            velocity: VelocitySpec { speed: 3.0, cone: 0.5, ..spec().velocity },
            ..spec()
        },
        vec![],
        IntegratorKind::Midpoint,
        dt,
        0,
        1,
    );
    twin.emit(0.0, dt, None);
    let steps = (1..).find(|&k| k as Real / 60.0 >= 0.5).unwrap(); // the frame time reaches birth + lifetime
    let tau = steps as Real * dt;
    let places: Vec<DVec3> = twin.state().points.v.iter().map(|&v0| v0 * tau + 0.5 * tau * tau * G).collect();
    // Children have no velocity and no field: they stay where a parent died, 7 at each place.
    for x in &c.state().points.x {
        assert_eq!(c.state().points.x.iter().filter(|y| *y == x).count(), 7);
        assert!(places.iter().any(|p| (*p - *x).length() < 1e-12), "{x} is no parent's place of death");
    }
}

#[test]
fn bakes_are_bitwise_identical_for_any_thread_count_and_change_with_the_seed() {
    let run = |threads: usize, seed: u64| {
        let s = EmitterSpec {
            rate: 30_000.0,
            lifetime_mean: 1.0,
            lifetime_spread: 0.3,
            velocity: VelocitySpec { speed: 4.0, speed_spread: 1.0, cone: 0.4, ..spec().velocity },
            ..spec()
        };
        let fields = vec![
            ParticleField::Gravity(G),
            ParticleField::Turbulence { strength: 3.0, noise: CurlNoise::new(seed, 0.5, 1.0) },
        ];
        let mut w =
            world(vec![system(s, fields, IntegratorKind::Rk4, 1.0 / 60.0, seed, threads)], vec![ground(0.5)], 60.0, 1);
        for _ in 0..30 {
            w.step_frame().unwrap();
        }
        let p = &w.particle_systems()[0];
        assert!(p.len() > 8000, "the parallel path runs");
        (p.ids().to_vec(), p.state().state_hash())
    };
    let one = run(1, 4);
    assert_eq!(one, run(2, 4));
    assert_eq!(one, run(3, 4));
    assert_ne!(one.1, run(1, 5).1);
}

#[test]
fn the_fused_symplectic_kernel_gives_the_phases_results_bit_for_bit() {
    // On a ground plane alone (tested inline), and with a sphere too (every particle takes the general path).
    let sphere = || {
        let shape = ressort_core::collide::ColliderShape::Sphere { center: DVec3::new(0.3, 0.5, 0.0), radius: 0.4 };
        Collider::new("ball", shape, 0.3, 0.7)
    };
    for colliders in [vec![ground(0.5)], vec![ground(0.5), sphere()]] {
        let run = |fused: bool, threads: usize| {
            let s = EmitterSpec {
                rate: 40_000.0,
                lifetime_mean: 0.6,
                lifetime_spread: 0.2,
                restitution: Some(0.5),
                friction: Some(0.2),
                velocity: VelocitySpec {
                    speed: 4.0,
                    speed_spread: 1.0,
                    cone: 0.6,
                    jitter: DVec3::splat(1.0),
                    ..spec().velocity
                },
                ..spec()
            };
            let mut p =
                system(s, vec![ParticleField::Gravity(G)], IntegratorKind::SymplecticEuler, 1.0 / 60.0, 8, threads);
            p.set_fused(fused);
            let mut w = world(vec![p], colliders.clone(), 60.0, 1);
            let mut contacts = Vec::new();
            let mut lowest = Vec::new();
            for _ in 0..60 {
                lowest.push(w.step_frame().unwrap().min_height);
                contacts.extend_from_slice(w.particle_systems()[0].collision_events());
            }
            let p = &w.particle_systems()[0];
            assert!(p.len() > 16_000 && p.totals().died > 1000, "the parallel path runs, with deaths");
            let exact = p.state().points.x.iter().map(|x| x.y).fold(Real::INFINITY, Real::min);
            assert_eq!(lowest[59], exact, "the reported lowest point is the lowest living particle");
            (p.ids().to_vec(), p.ages(), p.state().state_hash(), lowest, contacts)
        };
        let phases = run(false, 1);
        assert!(phases.4.len() > 1000, "particles touch the colliders");
        for threads in [1, 2, 3] {
            assert_eq!(phases, run(true, threads), "{} colliders, {threads} threads", colliders.len());
        }
    }
}

#[test]
fn keyframed_emitters_move_their_births_and_pass_on_their_velocity() {
    // From x = 0 at t = 0 to x = 2 at t = 1: births at (2t, 0, 0) with v = 3 ŷ + 1.0 · (2, 0, 0).
    let s = EmitterSpec {
        rate: 60.0,
        motion: Keyframes::new(vec![(0.0, DVec3::ZERO), (1.0, DVec3::new(2.0, 0.0, 0.0))]),
        inherit_velocity: 1.0,
        velocity: VelocitySpec { speed: 3.0, ..spec().velocity },
        ..spec()
    };
    let dt = 1.0 / 60.0;
    let mut p = system(s, vec![], IntegratorKind::Midpoint, dt, 0, 1);
    for k in 0..30 {
        let t = k as Real * dt;
        p.emit(t, dt, None);
        let newest = p.len() - 1;
        assert!((p.state().points.x[newest] - DVec3::new(2.0 * t, 0.0, 0.0)).length() < 1e-12, "step {k}");
        assert_eq!(p.state().points.v[newest], DVec3::new(2.0, 3.0, 0.0));
        p.integrate(t + dt, false).unwrap();
        p.retire(t + dt);
    }
    assert_eq!(p.totals().born, 30);
}

#[test]
fn radial_and_normal_directions_point_away_from_the_shape() {
    let ring =
        EmitterShape::Disc { center: DVec3::new(0.0, 1.0, 0.0), normal: DVec3::Y, radius: 2.0, inner_radius: 2.0 };
    let sphere = EmitterShape::Sphere { center: DVec3::new(1.0, 0.0, 0.0), radius: 0.5, surface: true };
    for (shape, direction) in [(ring, Direction::Radial), (sphere, Direction::Normal)] {
        let center = shape.center();
        let s = EmitterSpec {
            burst: 500,
            shape,
            velocity: VelocitySpec { direction, speed: 1.0, ..spec().velocity },
            ..spec()
        };
        let mut p = system(s, vec![], IntegratorKind::Rk4, 0.01, 0, 1);
        p.emit(0.0, 0.01, None);
        for (x, v) in p.state().points.x.iter().zip(&p.state().points.v) {
            let away = (*x - center).normalize();
            assert!((v.dot(away) - 1.0).abs() < 1e-12, "{direction:?}: v = {v}, away = {away}");
        }
    }
}

#[test]
fn fast_particles_do_not_go_through_a_thin_mesh_and_those_beside_it_fall_past() {
    use ressort_core::collide::{ColliderShape, TriangleMesh};
    // A 1 m square shelf at y = 0.5, one triangle pair thick; particles shot down at 20 m/s move 0.33 m a step.
    let v = vec![
        DVec3::new(-0.5, 0.5, -0.5),
        DVec3::new(-0.5, 0.5, 0.5),
        DVec3::new(0.5, 0.5, 0.5),
        DVec3::new(0.5, 0.5, -0.5),
    ];
    let shelf = TriangleMesh::new(v, vec![[0, 1, 2], [0, 2, 3]]).unwrap();
    for kind in [IntegratorKind::SymplecticEuler, IntegratorKind::Midpoint] {
        let down = VelocitySpec { direction: Direction::Fixed(DVec3::NEG_Y), speed: 20.0, ..spec().velocity };
        let over =
            EmitterSpec { burst: 1, shape: EmitterShape::Point(DVec3::new(0.1, 1.0, 0.0)), velocity: down, ..spec() };
        let beside = EmitterSpec { shape: EmitterShape::Point(DVec3::new(0.8, 1.0, 0.0)), ..over.clone() };
        let collider = Collider::new("shelf", ColliderShape::Mesh(shelf.clone()), 0.5, 0.0);
        let dt = 1.0 / 60.0;
        let systems = vec![
            system(over, vec![ParticleField::Gravity(G)], kind, dt, 0, 1),
            system(beside, vec![ParticleField::Gravity(G)], kind, dt, 1, 1),
        ];
        let mut w = world(systems, vec![collider], 60.0, 1);
        for _ in 0..30 {
            w.step_frame().unwrap();
            let y = w.particle_systems()[0].state().points.x[0].y;
            assert!(y >= 0.5 - 1e-12, "{kind}: the particle went through the shelf to y = {y}");
        }
        let fallen = w.particle_systems()[1].state().points.x[0].y;
        assert!(fallen < -3.0, "{kind}: the particle beside the shelf falls past it (y = {fallen})");
    }
}
