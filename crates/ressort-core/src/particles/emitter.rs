//! What an emitter gives birth to, after Reeves (1983, "Particle systems — a technique for modeling a class
//! of fuzzy objects"): how many particles per step, where, how fast and in which direction, how long they
//! live, how heavy, how big and which colour over their life.
//!
//! * **Count.** `accumulate`: `n = ⌊a + rate Δt⌋`, the fraction `a` carried to the next step (exactly
//!   `rate·T` births over `T`, ±1). `poisson`: births of a Poisson process — exponential waiting times of
//!   mean `1/rate` carried across steps, so the count over `T` is Poisson(rate·T). A `burst` is born at the
//!   first step.
//! * **Direction.** Uniform on the spherical cap of half-angle `cone_deg` around the axis (a fixed
//!   direction, the shape's outward normal at the birth place, or the radial direction from its centre):
//!   `cos θ = 1 − u₁ (1 − cos θ_max)`, `φ = 2π u₂` (cap area grows linearly in `cos θ`).
//! * **Speed** uniform in `speed ± speed_spread`; then `jitter` adds a uniform vector of the box
//!   `[−j, j]` per axis, and `inherit_velocity` a fraction of the emitter's (or parent particle's) velocity.
//! * **Lifetime** uniform in `mean ± spread`.

use super::ramp::Ramp;
use super::rng::Rng;
use super::shape::{orthonormal_basis, BirthPlace, EmitterShape};
use crate::keyframes::Keyframes;
use crate::math::{DVec3, Real};

/// How the number of births per step is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateMode {
    Accumulate,
    Poisson,
}

/// The axis of the birth velocity's cone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Direction {
    Fixed(DVec3),
    /// The shape's outward normal at the birth place.
    Normal,
    /// Away from the shape's centre.
    Radial,
}

/// Birth velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocitySpec {
    pub direction: Direction,
    /// [m/s]
    pub speed: Real,
    pub speed_spread: Real,
    /// Half-angle of the cone [rad].
    pub cone: Real,
    /// [m/s] per axis.
    pub jitter: DVec3,
}

/// What makes a child system's particles: Reeves' hierarchy (a system whose particles are systems).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParentEvent {
    /// `count` particles where each parent particle dies (fireworks).
    Death { count: usize },
    /// `count` particles where a parent particle touches a collider (sparks).
    Collision { count: usize },
    /// `rate` particles per second from every living parent particle (trails).
    Life { rate: Real },
}

/// A child system's link to its parent (an earlier system of the world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParentLink {
    pub parent: usize,
    pub event: ParentEvent,
}

/// Everything an emitter decides at birth, and the per-life ramps.
#[derive(Clone, Debug, PartialEq)]
pub struct EmitterSpec {
    /// Where own births happen (children are born where their parent's event happened).
    pub shape: EmitterShape,
    /// Keyframed translation of the shape [m].
    pub motion: Keyframes,
    /// [1/s]
    pub rate: Real,
    pub rate_mode: RateMode,
    pub burst: usize,
    /// [s]
    pub lifetime_mean: Real,
    pub lifetime_spread: Real,
    pub velocity: VelocitySpec,
    /// Fraction of the emitter's velocity (or the parent particle's) added at birth.
    pub inherit_velocity: Real,
    /// [kg]
    pub mass: Real,
    /// Sprite diameter [m] over normalised age.
    pub size: Ramp<1>,
    /// Linear RGBA over normalised age.
    pub color: Ramp<4>,
    /// Births beyond this many living particles are dropped (and counted).
    pub max_particles: usize,
    /// Override the collider's coefficients when set.
    pub restitution: Option<Real>,
    pub friction: Option<Real>,
    pub die_on_collision: bool,
    pub parent: Option<ParentLink>,
}

impl EmitterSpec {
    /// The shape's translation and velocity at time `t`.
    pub fn motion_at(&self, t: Real) -> (DVec3, DVec3) {
        self.motion.at(t)
    }

    /// A birth velocity at `place` (the draws: cone 2 when it has a width, speed 1, jitter 3).
    pub fn sample_velocity(&self, place: &BirthPlace, center: DVec3, rng: &mut Rng) -> DVec3 {
        let spec = &self.velocity;
        let axis = match spec.direction {
            Direction::Fixed(d) => d,
            Direction::Normal => place.normal,
            Direction::Radial => (place.position - center).try_normalize().unwrap_or(place.normal),
        };
        // A cone of zero width is its axis (no draws).
        let direction = if spec.cone > 0.0 {
            let cos_theta = 1.0 - rng.uniform() * (1.0 - spec.cone.cos());
            let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
            let phi = std::f64::consts::TAU * rng.uniform();
            let (t, b) = orthonormal_basis(axis);
            cos_theta * axis + sin_theta * (phi.cos() * t + phi.sin() * b)
        } else {
            axis
        };
        let speed = spec.speed + rng.symmetric(spec.speed_spread);
        let jitter =
            DVec3::new(rng.symmetric(spec.jitter.x), rng.symmetric(spec.jitter.y), rng.symmetric(spec.jitter.z));
        speed * direction + jitter
    }

    /// Whether birth velocities use the shape's normal at the birth place.
    pub fn needs_normal(&self) -> bool {
        !matches!(self.velocity.direction, Direction::Fixed(_))
    }

    /// A lifetime (one draw).
    pub fn sample_lifetime(&self, rng: &mut Rng) -> Real {
        (self.lifetime_mean + rng.symmetric(self.lifetime_spread)).max(0.0)
    }
}
