//! A validated scene becomes a `World`: objects concatenated into one mechanical system, forces and
//! colliders, the integrator and its options. Command-line overrides apply here.
//!
//! One module per part of a scene: [`settings`] (run settings, overrides, integrator options),
//! [`assembly`] (the mechanical system the objects share), [`points`] (particles and spring networks),
//! [`cloth`] (grid and mesh cloths, pins, bending), [`forces`] (gravity, drag, wind), [`colliders`], and
//! [`particles`] (emitters become particle systems). A new model family is one more module here.

use glam::DVec3;

use ressort_core::{FrameSettings, Keyframes, MechanicalSystem, Simulation, State, World};

use crate::desc::KeyframeDesc;
use crate::error::SceneError;
use crate::parse::ValidScene;

mod assembly;
mod cloth;
mod colliders;
mod forces;
mod particles;
mod points;
mod settings;

pub(crate) use forces::{noise_seed, wind_turbulence};
pub use settings::{run_settings, Overrides, RunSettings, MAX_FRAMES};

/// Builds the world of a validated scene.
pub fn build_world(scene: &ValidScene, overrides: &Overrides) -> Result<(World, RunSettings), SceneError> {
    let settings = run_settings(scene, overrides)?;
    let desc = &scene.desc;
    let internal = |message: String| settings::override_error(&scene.file, "", message);
    let meshes = cloth::load_meshes(scene)?;
    let mut assembly = assembly::Assembly::default();
    points::add_particles(&mut assembly, &desc.particles);
    points::add_spring_networks(&mut assembly, &desc.spring_network);
    cloth::add_cloths(&mut assembly, &desc.cloth, &meshes);

    let mut models = forces::force_models(desc, settings.gravity, settings.seed as u64, &assembly);
    models.extend(cloth::bending_models(&assembly, &desc.cloth));
    if let Some(springs) = assembly.take_springs().map_err(internal)? {
        models.push(Box::new(springs));
    }
    let system = MechanicalSystem::new(std::mem::take(&mut assembly.mass), &assembly.pins, models)
        .map_err(|e| internal(e.to_string()))?;
    let (kind, options) = settings::integrator_options(&settings).map_err(internal)?;
    let threads = overrides.threads.unwrap_or(desc.settings.threads as usize);
    let state = State::new(std::mem::take(&mut assembly.x), std::mem::take(&mut assembly.v));
    let simulation = Simulation::new(Box::new(system), state, kind, &options, settings.dt, threads)
        .map_err(|e| internal(e.to_string()))?;
    let colliders = colliders::colliders(scene)?;
    let particle_systems = particles::build_particle_systems(scene, &settings, kind, &options, threads)?;
    let world = World::new(
        simulation,
        assembly.objects,
        colliders,
        FrameSettings { fps: settings.fps, substeps: settings.substeps },
    )
    .with_particle_systems(particle_systems)
    .with_animated_pins(assembly.animated)
    .with_notes(cloth::weld_notes(scene, &meshes));
    Ok((world, settings))
}

/// A unit vector along a non-zero `v`, scaled by its largest component first so a huge (finite) vector does
/// not overflow.
pub(crate) fn unit(v: [f64; 3]) -> DVec3 {
    let raw = DVec3::from_array(v);
    let scaled = raw / raw.abs().max_element();
    scaled / scaled.length()
}

/// The engine's keyframes of a validated `motion.keyframes` list.
pub(crate) fn keyframes_of(keys: &[KeyframeDesc]) -> Keyframes {
    Keyframes::new(keys.iter().map(|k| (k.time, DVec3::from_array(k.position))).collect())
}
