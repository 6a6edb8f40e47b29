//! The simulated state, as blocks of degrees of freedom, and its time derivative.
//!
//! Two blocks: point masses ([`Points`]: a position and a velocity per point) and rigid bodies ([`Bodies`]:
//! the lecture's x, q, P, L per body, whose combination renormalises q). Every operation an
//! integrator or a solver performs goes through the state, which hands it to each block ([`Block`]): stage
//! combinations (`u ← u₀ + h Σ bᵢ kᵢ`), the separate velocity and position updates of symplectic Euler, the
//! increments of implicit solves, error-norm differences, the hash, the non-finite check and the checkpoint
//! encoding. A new kind of degree of freedom is a new block: its file, and its field in [`State`] and
//! [`StateDot`] with one line in each operation below. No integrator reads a block's fields
//! (`tests/it/state_layout.rs` checks the sources).

mod block;
mod bodies;
mod combine;
mod points;

pub use block::Block;
pub use bodies::{normalize_orientations, Bodies, BodyRates};
pub use points::{PointRates, Points};

use crate::math::{DVec3, Real};

/// Every block's unknowns at one time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Simulated time [s].
    pub time: Real,
    /// Point masses.
    pub points: Points,
    /// Rigid bodies.
    pub bodies: Bodies,
}

/// `du/dt` for a [`State`], block by block.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateDot {
    pub points: PointRates,
    pub bodies: BodyRates,
}

/// Whether an index names a point or a rigid body.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ElementKind {
    #[default]
    Point,
    Body,
}

impl ElementKind {
    /// "point" or "body".
    pub fn name(self) -> &'static str {
        match self {
            Self::Point => "point",
            Self::Body => "body",
        }
    }
}

/// Where a non-finite value was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonFiniteAt {
    /// Index of the point (or of the body, when `kind` says so).
    pub particle: usize,
    /// Which quantity: "position", "velocity", "position rate" or "acceleration" (points), "position",
    /// "orientation", "momentum", "angular momentum" and their rates (bodies).
    pub quantity: &'static str,
    pub kind: ElementKind,
}

impl NonFiniteAt {
    /// A quantity of point `particle`.
    pub fn point(particle: usize, quantity: &'static str) -> Self {
        Self { particle, quantity, kind: ElementKind::Point }
    }
}

/// Number of flat parts of a state (and of its rate), in layout order.
pub const PARTS: usize = <Points as Block>::PARTS + <Bodies as Block>::PARTS;

/// The coordinates of a slice of points as one flat slice (`x₀ y₀ z₀ x₁ …`).
pub fn flat(points: &[DVec3]) -> &[Real] {
    bytemuck::cast_slice(points)
}

/// Mutable flat view of a slice of points.
pub fn flat_mut(points: &mut [DVec3]) -> &mut [Real] {
    bytemuck::cast_slice_mut(points)
}

fn collect_parts<'a>(visit: impl FnOnce(&mut dyn FnMut(&'a [Real]))) -> [&'a [Real]; PARTS] {
    let mut parts = [&[][..]; PARTS];
    let mut k = 0;
    visit(&mut |part| {
        parts[k] = part;
        k += 1;
    });
    parts
}

impl StateDot {
    /// A zero derivative for `n` points (and no bodies).
    pub fn zeros(n: usize) -> Self {
        let mut rate = Self::default();
        Points::reserve_rate(&mut rate.points, n);
        rate
    }

    /// A zero derivative shaped like `state`.
    pub fn zeros_like(state: &State) -> Self {
        let mut rate = Self::default();
        rate.reset(state);
        rate
    }

    /// Makes room for every element of `state` (points and bodies). Entries are left as they are:
    /// [`crate::System::eval`] overwrites all.
    pub fn reset(&mut self, state: &State) {
        Points::reserve_rate(&mut self.points, state.particle_count());
        Bodies::reserve_rate(&mut self.bodies, state.body_count());
    }

    /// Number of points the rate holds.
    pub fn particle_count(&self) -> usize {
        Points::rate_len(&self.points)
    }

    /// Number of rigid bodies the rate holds.
    pub fn body_count(&self) -> usize {
        Bodies::rate_len(&self.bodies)
    }

    /// First non-finite entry, if any.
    pub fn find_non_finite(&self) -> Option<NonFiniteAt> {
        Points::rate_non_finite(&self.points).or_else(|| Bodies::rate_non_finite(&self.bodies))
    }

    /// The flat parts, pairing up with [`State::parts`].
    pub fn parts(&self) -> [&[Real]; PARTS] {
        collect_parts(|f| {
            Points::rate_parts(&self.points, f);
            Bodies::rate_parts(&self.bodies, f);
        })
    }

    /// Every rate component in layout order (`ẋ`, `v̇`, then the bodies' `ẋ`, `q̇`, `Ṗ`, `L̇`).
    pub fn to_flat(&self) -> Vec<Real> {
        self.parts().concat()
    }
}

impl State {
    /// A state at time 0.
    pub fn new(particle_x: Vec<DVec3>, particle_v: Vec<DVec3>) -> Self {
        debug_assert_eq!(particle_x.len(), particle_v.len());
        Self { time: 0.0, points: Points { x: particle_x, v: particle_v }, bodies: Bodies::default() }
    }

    /// This state with rigid bodies.
    pub fn with_bodies(mut self, bodies: Bodies) -> Self {
        self.bodies = bodies;
        self
    }

    /// Number of rigid bodies.
    pub fn body_count(&self) -> usize {
        self.bodies.element_count()
    }

    /// Number of point masses.
    pub fn particle_count(&self) -> usize {
        self.points.element_count()
    }

    /// Number of scalar unknowns.
    pub fn scalar_count(&self) -> usize {
        self.parts().iter().map(|p| p.len()).sum()
    }

    /// The flat parts of every block, in layout order (points: positions, velocities; bodies: x, q, P, L).
    pub fn parts(&self) -> [&[Real]; PARTS] {
        collect_parts(|f| {
            self.points.parts(f);
            self.bodies.parts(f);
        })
    }

    /// `self ← base + h·rate`, time `base.time + h`.
    pub fn advance_from(&mut self, base: &State, h: Real, rate: &StateDot) {
        self.stage(base, h, 1.0, &[1.0], std::slice::from_ref(rate));
    }

    /// `self ← base + h Σ wᵢ rateᵢ`, time `base.time + h Σ wᵢ` (for a Runge–Kutta stage the weights of a
    /// row of the tableau sum to its node cᵢ). `weights` and `rates` pair up; extra rates are ignored.
    pub fn advance_from_sum(&mut self, base: &State, h: Real, weights: &[Real], rates: &[StateDot]) {
        self.stage(base, h, weights.iter().sum::<Real>(), weights, rates);
    }

    /// A Runge–Kutta stage: `self ← base + h Σ wᵢ rateᵢ` at time `base.time + node·h`.
    pub fn stage(&mut self, base: &State, h: Real, node: Real, weights: &[Real], rates: &[StateDot]) {
        self.time = base.time + h * node;
        let terms = rates.len().min(combine::MAX_TERMS);
        let empty = PointRates::default();
        let mut points = [&empty; combine::MAX_TERMS];
        for (slot, rate) in points.iter_mut().zip(rates) {
            *slot = &rate.points;
        }
        self.points.combine(&base.points, h, weights, &points[..terms]);
        if base.body_count() > 0 || self.body_count() > 0 {
            let empty = BodyRates::default();
            let mut bodies = [&empty; combine::MAX_TERMS];
            for (slot, rate) in bodies.iter_mut().zip(rates) {
                *slot = &rate.bodies;
            }
            self.bodies.combine(&base.bodies, h, weights, &bodies[..terms]);
        }
    }

    /// `self ← self + h·rate`, time advanced by `h` (in place).
    pub fn advance(&mut self, h: Real, rate: &StateDot) {
        self.time += h;
        self.points.advance(h, &rate.points);
        self.bodies.advance(h, &rate.bodies);
    }

    /// The velocity-like unknowns only: `v ← v + h·v̇` (the clock does not move).
    pub fn kick(&mut self, h: Real, rate: &StateDot) {
        self.points.kick(h, &rate.points);
        self.bodies.kick(h, &rate.bodies);
    }

    /// The position-like unknowns only: `x ← x + h·ẋ` (the clock does not move).
    pub fn drift(&mut self, h: Real, rate: &StateDot) {
        self.points.drift(h, &rate.points);
        self.bodies.drift(h, &rate.bodies);
    }

    /// `‖a − b‖∞` over every unknown; infinite when a difference is not finite.
    pub fn max_abs_difference(a: &State, b: &State) -> Real {
        Points::max_abs_difference(&a.points, &b.points).max(Bodies::max_abs_difference(&a.bodies, &b.bodies))
    }

    /// Copies `other` into `self`, reusing `self`'s allocations.
    pub fn assign(&mut self, other: &State) {
        self.time = other.time;
        self.points.x.clone_from(&other.points.x);
        self.points.v.clone_from(&other.points.v);
        self.bodies.clone_from(&other.bodies);
    }

    /// First non-finite unknown, if any.
    pub fn find_non_finite(&self) -> Option<NonFiniteAt> {
        self.points.find_non_finite().or_else(|| self.bodies.find_non_finite())
    }

    /// First unknown of magnitude above `bound`, if any.
    pub fn find_beyond(&self, bound: Real) -> Option<NonFiniteAt> {
        self.points.find_beyond(bound).or_else(|| self.bodies.find_beyond(bound))
    }

    /// The scalar unknowns in the lecture's order `U = (x₀ … x_{n−1}, v₀ … v_{n−1})`, then the bodies'.
    pub fn to_flat(&self) -> Vec<Real> {
        self.parts().concat()
    }

    /// Sets the unknowns from `U = (x, v)` as produced by [`State::to_flat`] (a state of points only: the
    /// systems in linear form have no bodies).
    pub fn set_from_flat(&mut self, u: &[Real]) {
        debug_assert_eq!(u.len(), self.scalar_count());
        debug_assert_eq!(self.body_count(), 0);
        let (x, v) = u.split_at(u.len() / 2);
        flat_mut(&mut self.points.x).copy_from_slice(x);
        flat_mut(&mut self.points.v).copy_from_slice(v);
    }

    /// 64-bit FNV-1a hash of the exact bits of time and every unknown: two runs agree bit for bit exactly
    /// when their hashes agree (up to hash collisions).
    pub fn state_hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut feed = |x: f64| {
            for byte in x.to_bits().to_le_bytes() {
                h ^= u64::from(byte);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        feed(self.time);
        self.points.hash_into(&mut feed);
        self.bodies.hash_into(&mut feed);
        h
    }

    /// The state as checkpoint words: the time, then each block (lengths by their bits, values exactly).
    pub fn encode(&self) -> Vec<Real> {
        let mut words = vec![self.time];
        self.points.encode(&mut words);
        self.bodies.encode(&mut words);
        words
    }

    /// Reads what [`State::encode`] wrote; `None` when the words are truncated or inconsistent.
    pub fn decode(words: &mut std::slice::Iter<'_, Real>) -> Option<State> {
        let time = *words.next()?;
        let points = Points::decode(words)?;
        let bodies = Bodies::decode(words)?;
        Some(State { time, points, bodies })
    }

    // The unknowns of mechanical solvers (implicit Euler, projective dynamics): one position and one
    // velocity per degree of freedom, for the points that are not `fixed`.

    /// Velocity of each degree of freedom.
    pub fn dof_velocities(&self) -> &[DVec3] {
        &self.points.v
    }

    /// Position of each degree of freedom.
    pub fn dof_positions(&self) -> &[DVec3] {
        &self.points.x
    }

    /// Velocities to change in place (an implicit solve's increment, contact friction).
    pub fn dof_velocities_mut(&mut self) -> &mut [DVec3] {
        &mut self.points.v
    }

    /// Positions and velocities to solve in place, point by point.
    pub fn dofs_mut(&mut self) -> (&mut [DVec3], &mut [DVec3]) {
        (&mut self.points.x, &mut self.points.v)
    }

    /// `v ← v + Δv` for every degree of freedom that is not fixed.
    pub fn add_to_velocities(&mut self, dv: &[DVec3], fixed: &[bool]) {
        for ((v, dv), &fixed) in self.points.v.iter_mut().zip(dv).zip(fixed) {
            if !fixed {
                *v += *dv;
            }
        }
    }

    /// `x ← x + h v` for every degree of freedom that is not fixed (the clock does not move).
    pub fn drift_with_velocities(&mut self, h: Real, fixed: &[bool]) {
        let Points { x, v } = &mut self.points;
        for ((x, v), &fixed) in x.iter_mut().zip(v.iter()).zip(fixed) {
            if !fixed {
                *x += h * *v;
            }
        }
    }

    /// `v ← (x₁ − x)/h`, `x ← x₁` for every degree of freedom that is not fixed (the clock does not move).
    pub fn move_to(&mut self, x1: &[DVec3], h: Real, fixed: &[bool]) {
        let Points { x, v } = &mut self.points;
        for (((x, v), x1), &fixed) in x.iter_mut().zip(v.iter_mut()).zip(x1).zip(fixed) {
            if !fixed {
                *v = (*x1 - *x) / h;
                *x = *x1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advance_from_sum_is_the_weighted_combination() {
        let base = State::new(vec![DVec3::new(1.0, 2.0, 3.0)], vec![DVec3::ZERO]);
        let k1 = StateDot { points: PointRates { dx: vec![DVec3::X], dv: vec![DVec3::Y] }, ..Default::default() };
        let k2 = StateDot { points: PointRates { dx: vec![DVec3::Z], dv: vec![DVec3::X] }, ..Default::default() };
        let mut s = State::default();
        s.advance_from_sum(&base, 0.5, &[0.25, 0.75], &[k1, k2]);
        assert_eq!(s.time, 0.5);
        assert_eq!(s.points.x[0], DVec3::new(1.125, 2.0, 3.375));
        assert_eq!(s.points.v[0], DVec3::new(0.375, 0.125, 0.0));
    }

    #[test]
    fn flat_round_trip_and_hash_sees_every_bit() {
        let mut s = State::new(vec![DVec3::new(1.0, 2.0, 3.0), DVec3::ONE], vec![DVec3::X, DVec3::Y]);
        let u = s.to_flat();
        assert_eq!(u.len(), 12);
        assert_eq!(&u[6..9], &[1.0, 0.0, 0.0]);
        let h = s.state_hash();
        s.set_from_flat(&u);
        assert_eq!(s.state_hash(), h);
        s.points.v[1].y = f64::from_bits(1.0f64.to_bits() + 1);
        assert_ne!(s.state_hash(), h);
    }

    #[test]
    fn checkpoint_words_round_trip_exactly_and_refuse_truncation() {
        let mut s = State::new(vec![DVec3::new(1.0, -2.0, 3.5), DVec3::ONE], vec![DVec3::X, DVec3::splat(0.1)]);
        s.time = 0.3;
        let words = s.encode();
        assert_eq!(State::decode(&mut words.iter()), Some(s.clone()));
        assert_eq!(State::decode(&mut words[..words.len() - 1].iter()), None);
    }

    #[test]
    fn kick_and_drift_update_one_half_each() {
        let mut s = State::new(vec![DVec3::ZERO], vec![DVec3::ONE]);
        let rate = StateDot { points: PointRates { dx: vec![DVec3::X], dv: vec![DVec3::Y] }, ..Default::default() };
        s.kick(0.5, &rate);
        assert_eq!((s.points.x[0], s.points.v[0]), (DVec3::ZERO, DVec3::new(1.0, 1.5, 1.0)));
        s.drift(2.0, &rate);
        assert_eq!(s.points.x[0], DVec3::new(2.0, 0.0, 0.0));
        assert_eq!(s.time, 0.0);
    }
}
