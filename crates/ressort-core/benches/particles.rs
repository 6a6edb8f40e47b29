//! The particles_fountain scene in Rust alone (the engine's side of `ressort bench particles-fountain`):
//! 20,000 births/s, 2 s lives, ground bounce, symplectic Euler one step per frame, 300 frames.

use criterion::{criterion_group, criterion_main, Criterion};
use ressort_core::collide::Collider;
use ressort_core::math::DVec3;
use ressort_core::particles::{
    Direction, EmitterShape, EmitterSpec, ParticleDynamics, ParticleField, ParticleSystem, Ramp, RateMode, VelocitySpec,
};
use ressort_core::{
    FrameSettings, IntegratorKind, IntegratorOptions, Keyframes, MechanicalSystem, Simulation, State, World,
};

fn fountain() -> World {
    let spec = EmitterSpec {
        shape: EmitterShape::Point(DVec3::new(0.0, 0.1, 0.0)),
        motion: Keyframes::default(),
        rate: 20_000.0,
        rate_mode: RateMode::Accumulate,
        burst: 0,
        lifetime_mean: 2.0,
        lifetime_spread: 0.0,
        velocity: VelocitySpec {
            direction: Direction::Fixed(DVec3::Y),
            speed: 8.0,
            speed_spread: 0.8,
            cone: 0.0,
            jitter: DVec3::new(2.0, 0.0, 2.0),
        },
        inherit_velocity: 0.0,
        mass: 0.001,
        size: Ramp::constant([0.02]),
        color: Ramp::constant([1.0; 4]),
        max_particles: 100_000,
        restitution: Some(0.5),
        friction: Some(0.0),
        die_on_collision: false,
        parent: None,
    };
    let dt = 1.0 / 60.0;
    let options = IntegratorOptions::default();
    let kind = IntegratorKind::SymplecticEuler;
    let dynamics =
        ParticleDynamics { mass: Vec::new(), fields: vec![ParticleField::Gravity(DVec3::new(0.0, -9.81, 0.0))] };
    let mut simulation = Simulation::new(Box::new(dynamics), State::default(), kind, &options, dt, 0).unwrap();
    simulation.set_check_energy(false);
    simulation.use_threads_for(spec.max_particles, 0).unwrap();
    let system = ParticleSystem::new("fountain".into(), spec, simulation, 1, 0);
    let empty = MechanicalSystem::new(Vec::new(), &[], Vec::new()).unwrap();
    let mechanical = Simulation::new(Box::new(empty), State::default(), kind, &options, dt, 1).unwrap();
    let ground = Collider::plane("ground", DVec3::Y, 0.0, 0.0, 0.5);
    World::new(mechanical, Vec::new(), vec![ground], FrameSettings { fps: 60.0, substeps: 1 })
        .with_particle_systems(vec![system])
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("particles");
    group.sample_size(10);
    group.bench_function("fountain_300_frames", |b| {
        b.iter(|| {
            let mut world = fountain();
            let mut particle_steps = 0;
            for _ in 0..300 {
                particle_steps += world.step_frame().unwrap().particles_alive[0];
            }
            particle_steps
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
