//! Particle systems after Reeves (1983): emitters give birth to particles that move under force fields,
//! collide, age and die — fire, sparks, smoke, fountains, fireworks.
//!
//! * [`EmitterSpec`] — births: count, place ([`EmitterShape`]), velocity, lifetime, mass, size and colour
//!   ramps ([`Ramp`]), capacity, collisions, hierarchy ([`ParentLink`]).
//! * [`ParticleField`] — gravity, air drag and wind with curl-noise turbulence ([`CurlNoise`]), turbulence,
//!   attractor, vortex: accelerations with exact Jacobians.
//! * [`ParticleDynamics`] — the [`crate::System`] every integrator steps.
//! * [`ParticleSystem`] — the living system: ids, ages, the phases emit → integrate → collide → retire.

mod curl_noise;
mod dynamics;
mod emitter;
mod fields;
mod fused_step;
mod particle_system;
mod ramp;
mod rng;
mod shape;

pub use curl_noise::CurlNoise;
pub use dynamics::ParticleDynamics;
pub use emitter::{Direction, EmitterSpec, ParentEvent, ParentLink, RateMode, VelocitySpec};
pub use fields::ParticleField;
pub use particle_system::{
    empty_dynamics, ParticleAttributes, ParticleEvent, ParticleSystem, ParticleSystemCheckpoint, ParticleTotals,
};
pub use ramp::{Ramp, RampError};
pub use rng::Rng;
pub use shape::{orthonormal_basis, BirthPlace, EmitterShape, MeshShapeError, TriangleSampler};
