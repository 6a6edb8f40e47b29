//! The simulated state, as blocks of degrees of freedom, and its time derivative.
//!
//! Today one block: point masses ([`Points`]: a position and a velocity per point). Every operation an
//! integrator or a solver performs goes through the state, which hands it to each block ([`Block`]): stage
//! combinations (`u ← u₀ + h Σ bᵢ kᵢ`), the separate velocity and position updates of symplectic Euler, the
//! increments of implicit solves, error-norm differences, the hash, the non-finite check and the checkpoint
//! encoding. A new kind of degree of freedom (a rigid body's x, q, P, L, whose combination renormalises q)
//! is a new block: its file, and its field in [`State`] and [`StateDot`] with one line in each operation
//! below. No integrator reads a block's fields (`tests/it/state_layout.rs` checks the sources).

mod block;
mod combine;
mod points;

pub use block::Block;
pub use points::{PointRates, Points};

use crate::math::{DVec3, Real};

/// Every block's unknowns at one time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Simulated time [s].
    pub time: Real,
    /// Point masses.
    pub points: Points,
}

/// `du/dt` for a [`State`], block by block.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateDot {
    pub points: PointRates,
}

/// Where a non-finite value was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonFiniteAt {
    /// Index of the point.
    pub particle: usize,
    /// Which quantity: "position", "velocity", "position rate" or "acceleration".
    pub quantity: &'static str,
}

/// Number of flat parts of a state (and of its rate), in layout order.
pub const PARTS: usize = <Points as Block>::PARTS;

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
    /// A zero derivative for `n` points.
    pub fn zeros(n: usize) -> Self {
        let mut rate = Self::default();
        rate.reset(n);
        rate
    }

    /// Makes room for `n` points. Entries are left as they are: [`crate::System::eval`] overwrites all.
    pub fn reset(&mut self, n: usize) {
        Points::reserve_rate(&mut self.points, n);
    }

    /// Number of points the rate holds.
    pub fn particle_count(&self) -> usize {
        Points::rate_len(&self.points)
    }

    /// First non-finite entry, if any.
    pub fn find_non_finite(&self) -> Option<NonFiniteAt> {
        Points::rate_non_finite(&self.points)
    }

    /// The flat parts, pairing up with [`State::parts`].
    pub fn parts(&self) -> [&[Real]; PARTS] {
        collect_parts(|f| Points::rate_parts(&self.points, f))
    }

    /// Every rate component in layout order (`ẋ`, then `v̇`).
    pub fn to_flat(&self) -> Vec<Real> {
        self.parts().concat()
    }
}

impl State {
    /// A state at time 0.
    pub fn new(particle_x: Vec<DVec3>, particle_v: Vec<DVec3>) -> Self {
        debug_assert_eq!(particle_x.len(), particle_v.len());
        Self { time: 0.0, points: Points { x: particle_x, v: particle_v } }
    }

    /// Number of point masses.
    pub fn particle_count(&self) -> usize {
        self.points.element_count()
    }

    /// Number of scalar unknowns.
    pub fn scalar_count(&self) -> usize {
        self.parts().iter().map(|p| p.len()).sum()
    }

    /// The flat parts of every block, in layout order (points: positions, velocities).
    pub fn parts(&self) -> [&[Real]; PARTS] {
        collect_parts(|f| self.points.parts(f))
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
        let empty = PointRates::default();
        let mut points = [&empty; combine::MAX_TERMS];
        for (slot, rate) in points.iter_mut().zip(rates) {
            *slot = &rate.points;
        }
        self.points.combine(&base.points, h, weights, &points[..rates.len().min(combine::MAX_TERMS)]);
    }

    /// `self ← self + h·rate`, time advanced by `h` (in place).
    pub fn advance(&mut self, h: Real, rate: &StateDot) {
        self.time += h;
        self.points.advance(h, &rate.points);
    }

    /// The velocity-like unknowns only: `v ← v + h·v̇` (the clock does not move).
    pub fn kick(&mut self, h: Real, rate: &StateDot) {
        self.points.kick(h, &rate.points);
    }

    /// The position-like unknowns only: `x ← x + h·ẋ` (the clock does not move).
    pub fn drift(&mut self, h: Real, rate: &StateDot) {
        self.points.drift(h, &rate.points);
    }

    /// `‖a − b‖∞` over every unknown; infinite when a difference is not finite.
    pub fn max_abs_difference(a: &State, b: &State) -> Real {
        Points::max_abs_difference(&a.points, &b.points)
    }

    /// Copies `other` into `self`, reusing `self`'s allocations.
    pub fn assign(&mut self, other: &State) {
        self.time = other.time;
        self.points.x.clone_from(&other.points.x);
        self.points.v.clone_from(&other.points.v);
    }

    /// First non-finite unknown, if any.
    pub fn find_non_finite(&self) -> Option<NonFiniteAt> {
        self.points.find_non_finite()
    }

    /// First unknown of magnitude above `bound`, if any.
    pub fn find_beyond(&self, bound: Real) -> Option<NonFiniteAt> {
        self.points.find_beyond(bound)
    }

    /// The scalar unknowns in the lecture's order `U = (x₀ … x_{n−1}, v₀ … v_{n−1})`.
    pub fn to_flat(&self) -> Vec<Real> {
        self.parts().concat()
    }

    /// Sets the unknowns from `U = (x, v)` as produced by [`State::to_flat`].
    pub fn set_from_flat(&mut self, u: &[Real]) {
        debug_assert_eq!(u.len(), self.scalar_count());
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
        h
    }

    /// The state as checkpoint words: the time, then each block (lengths by their bits, values exactly).
    pub fn encode(&self) -> Vec<Real> {
        let mut words = vec![self.time];
        self.points.encode(&mut words);
        words
    }

    /// Reads what [`State::encode`] wrote; `None` when the words are truncated or inconsistent.
    pub fn decode(words: &mut std::slice::Iter<'_, Real>) -> Option<State> {
        let time = *words.next()?;
        let points = Points::decode(words)?;
        Some(State { time, points })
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
        let k1 = StateDot { points: PointRates { dx: vec![DVec3::X], dv: vec![DVec3::Y] } };
        let k2 = StateDot { points: PointRates { dx: vec![DVec3::Z], dv: vec![DVec3::X] } };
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
        let rate = StateDot { points: PointRates { dx: vec![DVec3::X], dv: vec![DVec3::Y] } };
        s.kick(0.5, &rate);
        assert_eq!((s.points.x[0], s.points.v[0]), (DVec3::ZERO, DVec3::new(1.0, 1.5, 1.0)));
        s.drift(2.0, &rate);
        assert_eq!(s.points.x[0], DVec3::new(2.0, 0.0, 0.0));
        assert_eq!(s.time, 0.0);
    }
}
