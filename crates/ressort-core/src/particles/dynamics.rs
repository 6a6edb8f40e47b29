//! The equations of motion of a particle system: independent point masses under force fields,
//! `ẋᵢ = vᵢ`, `v̇ᵢ = Σ_f a_f(xᵢ, vᵢ, t)`. The number of particles changes between steps (births and
//! deaths); integrators see an ordinary [`System`] of the current size.

use rayon::prelude::*;

use super::fields::ParticleField;
use crate::math::{DMat3, DVec3, Real};
use crate::state::{State, StateDot};
use crate::system::{Energy, IndependentPoints, System};

/// Above this many particles the accelerations are computed in parallel chunks (each particle on its own:
/// the result does not depend on the split).
const PARALLEL_MIN_PARTICLES: usize = 4096;
const CHUNK: usize = 1024;

/// Masses and the fields acting on them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleDynamics {
    /// [kg], one per living particle, in the order of the state.
    pub mass: Vec<Real>,
    pub fields: Vec<ParticleField>,
}

impl ParticleDynamics {
    /// `Σ_f a_f(x, v, t)`.
    pub fn acceleration(&self, x: DVec3, v: DVec3, t: Real) -> DVec3 {
        self.fields.iter().fold(DVec3::ZERO, |a, f| a + f.acceleration(x, v, t))
    }

    /// `(∂a/∂x, ∂a/∂v)` summed over the fields.
    pub fn jacobian(&self, x: DVec3, v: DVec3, t: Real) -> (DMat3, DMat3) {
        self.fields.iter().fold((DMat3::ZERO, DMat3::ZERO), |(ax, av), f| {
            let (jx, jv) = f.jacobian(x, v, t);
            (ax + jx, av + jv)
        })
    }

    /// Whether every field is uniform and velocity-independent (gravity alone): the acceleration is one
    /// constant vector.
    pub fn constant_acceleration(&self) -> Option<DVec3> {
        self.fields
            .iter()
            .try_fold(DVec3::ZERO, |a, f| if let ParticleField::Gravity(g) = f { Some(a + *g) } else { None })
    }
}

impl System for ParticleDynamics {
    fn particle_count(&self) -> usize {
        self.mass.len()
    }

    fn eval(&self, state: &State, rate: &mut StateDot) {
        rate.points.dx.copy_from_slice(&state.points.v);
        let t = state.time;
        if let Some(g) = self.constant_acceleration() {
            rate.points.dv.fill(g);
            return;
        }
        let kernel = |(dv, (x, v)): (&mut [DVec3], (&[DVec3], &[DVec3]))| {
            for ((a, x), v) in dv.iter_mut().zip(x).zip(v) {
                *a = self.acceleration(*x, *v, t);
            }
        };
        if state.particle_count() >= PARALLEL_MIN_PARTICLES {
            rate.points
                .dv
                .par_chunks_mut(CHUNK)
                .zip(state.points.x.par_chunks(CHUNK).zip(state.points.v.par_chunks(CHUNK)))
                .for_each(kernel);
        } else {
            kernel((&mut rate.points.dv, (&state.points.x, &state.points.v)));
        }
    }

    fn energy(&self, state: &State) -> Option<Energy> {
        let mut e = Energy::default();
        for ((m, x), v) in self.mass.iter().zip(&state.points.x).zip(&state.points.v) {
            e.kinetic += 0.5 * m * v.length_squared();
            e.potential += m * self.fields.iter().map(|f| f.potential(*x)).sum::<Real>();
        }
        Some(e)
    }

    fn particle_mass(&self) -> Option<&[Real]> {
        Some(&self.mass)
    }

    fn independent_points(&self) -> Option<&dyn IndependentPoints> {
        Some(self)
    }
}

impl IndependentPoints for ParticleDynamics {
    fn acceleration(&self, x: DVec3, v: DVec3, t: Real) -> DVec3 {
        ParticleDynamics::acceleration(self, x, v, t)
    }

    fn jacobian(&self, x: DVec3, v: DVec3, t: Real) -> (DMat3, DMat3) {
        ParticleDynamics::jacobian(self, x, v, t)
    }
}
