//! `[[emitter]]` sections become the world's particle systems: emitter specs, the force fields each
//! one feels, and a simulation per system with the scene's integrator and step.

use glam::DVec3;
use ressort_core::particles::{
    CurlNoise, Direction, EmitterShape, EmitterSpec, ParentEvent, ParentLink, ParticleDynamics, ParticleField,
    ParticleSystem, Ramp, RateMode, TriangleSampler, VelocitySpec,
};
use ressort_core::{IntegratorKind, IntegratorOptions, Simulation, State};

use super::{keyframes_of, noise_seed, unit, wind_turbulence, RunSettings};
use crate::desc::{DirectionDesc, EmitterDesc, EmitterShapeDesc, ParentEventDesc, RampDesc, RateModeDesc, SceneDesc};
use crate::error::{SceneError, SceneIssue};
use crate::obj::read_obj;
use crate::parse::ValidScene;

fn ramp<const N: usize>(desc: &Option<RampDesc<N>>, default: [f64; N]) -> Ramp<N> {
    match desc {
        None => Ramp::constant(default),
        Some(RampDesc::Constant(v)) => Ramp::constant(*v),
        Some(RampDesc::Linear { start, end }) => Ramp::linear(*start, *end),
        Some(RampDesc::Keys(keys)) => Ramp::from_keys(keys.clone()).expect("validated key positions"),
    }
}

fn shape(scene: &ValidScene, path: &str, desc: Option<&EmitterShapeDesc>) -> Result<EmitterShape, SceneError> {
    Ok(match desc {
        None => EmitterShape::Point(DVec3::ZERO),
        Some(EmitterShapeDesc::Point(p)) => EmitterShape::Point(DVec3::from_array(*p)),
        Some(EmitterShapeDesc::Sphere(s)) => {
            EmitterShape::Sphere { center: DVec3::from_array(s.center), radius: s.radius, surface: s.surface }
        }
        Some(EmitterShapeDesc::Disc(d)) => EmitterShape::Disc {
            center: DVec3::from_array(d.center),
            normal: unit(d.normal),
            radius: d.radius,
            inner_radius: d.inner_radius,
        },
        Some(EmitterShapeDesc::Box(b)) => {
            EmitterShape::Box { min: DVec3::from_array(b.min), max: DVec3::from_array(b.max) }
        }
        Some(EmitterShapeDesc::Mesh(m)) => {
            let error = |message: String| SceneError {
                file: scene.file.clone(),
                issues: vec![SceneIssue { path: format!("{path}.mesh.file"), message, line: None, column: None }],
            };
            let mesh = read_obj(&scene.base_dir.join(&m.file)).map_err(|e| error(e.to_string()))?;
            let translate = DVec3::from_array(m.translate);
            let vertices = mesh.vertices.iter().map(|&v| m.scale * DVec3::from_array(v) + translate).collect();
            let sampler = TriangleSampler::new(vertices, mesh.triangles)
                .map_err(|e| error(format!("{}: {e:?}; the mesh must have triangles of non-zero area", m.file)))?;
            EmitterShape::Mesh(sampler)
        }
    })
}

fn spec(scene: &ValidScene, path: &str, e: &EmitterDesc, emitters: &[EmitterDesc]) -> Result<EmitterSpec, SceneError> {
    let v = &e.velocity;
    let direction = match &v.direction {
        DirectionDesc::Vector(d) => Direction::Fixed(unit(*d)),
        DirectionDesc::Normal => Direction::Normal,
        DirectionDesc::Radial => Direction::Radial,
    };
    let parent = e.parent.as_ref().map(|p| ParentLink {
        parent: emitters.iter().position(|o| o.name == p.emitter).expect("validated parent"),
        event: match p.on {
            ParentEventDesc::Death => ParentEvent::Death { count: p.count as usize },
            ParentEventDesc::Collision => ParentEvent::Collision { count: p.count as usize },
            ParentEventDesc::Life => ParentEvent::Life { rate: p.rate },
        },
    });
    Ok(EmitterSpec {
        shape: shape(scene, &format!("{path}.shape"), e.shape.as_ref())?,
        motion: keyframes_of(e.motion.as_ref().map_or(&[][..], |m| &m.keyframes)),
        rate: e.rate,
        rate_mode: match e.rate_mode {
            RateModeDesc::Accumulate => RateMode::Accumulate,
            RateModeDesc::Poisson => RateMode::Poisson,
        },
        burst: e.burst as usize,
        lifetime_mean: e.lifetime.mean,
        lifetime_spread: e.lifetime.spread,
        velocity: VelocitySpec {
            direction,
            speed: v.speed,
            speed_spread: v.speed_spread,
            cone: v.cone_deg.to_radians(),
            jitter: DVec3::from_array(v.jitter),
        },
        inherit_velocity: e.inherit_velocity,
        mass: e.mass,
        size: ramp(&e.size, [0.02]),
        color: ramp(&e.color, [1.0, 1.0, 1.0, 1.0]),
        max_particles: e.max_particles as usize,
        restitution: e.restitution,
        friction: e.friction,
        die_on_collision: e.die_on_collision,
        parent,
    })
}

/// The fields acting on emitter `e`: the scene's gravity (times `gravity_scale`) and every `[[force]]` whose
/// `objects` include it (or that has no `objects`). Noise seeds derive from the scene seed and the force index.
fn fields(desc: &SceneDesc, e: &EmitterDesc, gravity: DVec3, seed: u64) -> Vec<ParticleField> {
    let mut fields = Vec::new();
    if gravity != DVec3::ZERO && e.gravity_scale != 0.0 {
        fields.push(ParticleField::Gravity(e.gravity_scale * gravity));
    }
    for (k, f) in desc.force.iter().enumerate() {
        if !f.objects.as_ref().is_none_or(|names| names.contains(&e.name)) {
            continue;
        }
        let noise_seed = noise_seed(seed, k);
        if let Some(drag) = &f.drag {
            fields.push(ParticleField::Air { coefficient: drag.coefficient, wind: DVec3::ZERO, turbulence: None });
        }
        if let Some(w) = &f.wind {
            fields.push(ParticleField::Air {
                coefficient: w.coefficient,
                wind: DVec3::from_array(w.velocity),
                turbulence: wind_turbulence(seed, k, w),
            });
        }
        if let Some(a) = &f.attractor {
            fields.push(ParticleField::Attractor {
                center: DVec3::from_array(a.center),
                strength: a.strength,
                softening: a.softening,
            });
        }
        if let Some(v) = &f.vortex {
            fields.push(ParticleField::Vortex {
                center: DVec3::from_array(v.center),
                axis: unit(v.axis),
                strength: v.strength,
                softening: v.softening,
            });
        }
        if let Some(t) = &f.turbulence {
            fields.push(ParticleField::Turbulence {
                strength: t.strength,
                noise: CurlNoise::new(noise_seed, t.scale, t.frequency),
            });
        }
    }
    fields
}

/// One particle system per `[[emitter]]`, in file order (parents come first: the validator checks it).
pub(super) fn build_particle_systems(
    scene: &ValidScene,
    settings: &RunSettings,
    kind: IntegratorKind,
    options: &IntegratorOptions,
    threads: usize,
) -> Result<Vec<ParticleSystem>, SceneError> {
    let desc = &scene.desc;
    let seed = settings.seed as u64;
    let gravity = DVec3::from_array(settings.gravity);
    let internal = |message: String| SceneError {
        file: scene.file.clone(),
        issues: vec![SceneIssue { path: "emitter".into(), message, line: None, column: None }],
    };
    let mut systems = Vec::new();
    for (k, e) in desc.emitter.iter().enumerate() {
        let path = format!("emitter[{k}]");
        let spec = spec(scene, &path, e, &desc.emitter)?;
        let dynamics = ParticleDynamics { mass: Vec::new(), fields: fields(desc, e, gravity, seed) };
        let mut simulation = Simulation::new(Box::new(dynamics), State::default(), kind, options, settings.dt, threads)
            .map_err(|e| internal(e.to_string()))?;
        // Births add energy: the runaway-energy check is for closed systems. Non-finite values are still caught.
        simulation.set_check_energy(false);
        simulation.use_threads_for(spec.max_particles, threads).map_err(|e| internal(e.to_string()))?;
        systems.push(ParticleSystem::new(e.name.clone(), spec, simulation, seed, k as u64));
    }
    Ok(systems)
}
