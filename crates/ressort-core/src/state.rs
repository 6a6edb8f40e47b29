//! The simulated state as flat structure-of-arrays, and its time derivative.
//!
//! Integrators only ever combine states linearly (`u ← u₀ + h Σ bᵢ kᵢ`), through
//! [`State::advance_from`] and [`State::advance_from_sum`]: that is the one place that knows the layout,
//! so a new kind of degree of freedom (rigid poses with quaternions, whose update is not a plain sum)
//! is added here once and every integrator works on it unchanged.

use crate::math::{DVec3, Real};

/// Positions and velocities of every point mass of a system, in one flat array each.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Simulated time [s].
    pub time: Real,
    /// Point positions [m].
    pub particle_x: Vec<DVec3>,
    /// Point velocities [m/s].
    pub particle_v: Vec<DVec3>,
}

/// `du/dt` for a [`State`]: `particle_dx = dx/dt` [m/s], `particle_dv = dv/dt` [m/s²].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateDot {
    pub particle_dx: Vec<DVec3>,
    pub particle_dv: Vec<DVec3>,
}

/// Where a non-finite value was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonFiniteAt {
    /// Index of the point.
    pub particle: usize,
    /// Which quantity: "position", "velocity", "position rate" or "acceleration".
    pub quantity: &'static str,
}

/// The coordinates of a slice of points as one flat slice (`x₀ y₀ z₀ x₁ …`).
pub fn flat(points: &[DVec3]) -> &[Real] {
    bytemuck::cast_slice(points)
}

/// Mutable flat view of a slice of points.
pub fn flat_mut(points: &mut [DVec3]) -> &mut [Real] {
    bytemuck::cast_slice_mut(points)
}

/// Most terms a combination takes (Dormand–Prince's seven stages).
const MAX_TERMS: usize = 8;

/// `out ← base + Σ h wₜ kₜ`, one fused pass over flat coordinates, unrolled over the number of non-zero
/// terms so it vectorises; no allocation.
fn combine(
    out: &mut [DVec3],
    base: &[DVec3],
    h: Real,
    weights: &[Real],
    rates: &[StateDot],
    field: impl Fn(&StateDot) -> &Vec<DVec3>,
) {
    fn fused<const N: usize>(out: &mut [Real], base: &[Real], c: &[Real; MAX_TERMS], k: &[&[Real]; MAX_TERMS]) {
        let len = out.len();
        let base = &base[..len];
        let c: [Real; N] = std::array::from_fn(|t| c[t]);
        let k: [&[Real]; N] = std::array::from_fn(|t| &k[t][..len]);
        for j in 0..len {
            let mut acc = base[j];
            for t in 0..N {
                acc += c[t] * k[t][j];
            }
            out[j] = acc;
        }
    }
    let mut c = [0.0; MAX_TERMS];
    let mut k: [&[Real]; MAX_TERMS] = [&[]; MAX_TERMS];
    let mut count = 0;
    // Zero weights (Dormand–Prince has some) contribute nothing: drop them before dispatching.
    for (w, rate) in weights.iter().zip(rates).filter(|(w, _)| **w != 0.0) {
        assert!(count < MAX_TERMS, "at most {MAX_TERMS} terms in a combination");
        c[count] = h * w;
        k[count] = flat(field(rate));
        count += 1;
    }
    let (out, base) = (flat_mut(out), flat(base));
    match count {
        0 => out.copy_from_slice(&base[..out.len()]),
        1 => fused::<1>(out, base, &c, &k),
        2 => fused::<2>(out, base, &c, &k),
        3 => fused::<3>(out, base, &c, &k),
        4 => fused::<4>(out, base, &c, &k),
        5 => fused::<5>(out, base, &c, &k),
        6 => fused::<6>(out, base, &c, &k),
        7 => fused::<7>(out, base, &c, &k),
        _ => fused::<8>(out, base, &c, &k),
    }
}

fn first_non_finite(values: &[DVec3]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite())
}

impl StateDot {
    /// A zero derivative for `n` points.
    pub fn zeros(n: usize) -> Self {
        Self { particle_dx: vec![DVec3::ZERO; n], particle_dv: vec![DVec3::ZERO; n] }
    }

    /// Makes room for `n` points. Entries are left as they are: [`crate::System::eval`] overwrites all.
    pub fn reset(&mut self, n: usize) {
        if self.particle_dx.len() != n || self.particle_dv.len() != n {
            self.particle_dx.resize(n, DVec3::ZERO);
            self.particle_dv.resize(n, DVec3::ZERO);
        }
    }

    /// First non-finite entry, if any.
    pub fn find_non_finite(&self) -> Option<NonFiniteAt> {
        first_non_finite(&self.particle_dx).map(|particle| NonFiniteAt { particle, quantity: "position rate" }).or_else(
            || first_non_finite(&self.particle_dv).map(|particle| NonFiniteAt { particle, quantity: "acceleration" }),
        )
    }
}

impl State {
    /// A state at time 0.
    pub fn new(particle_x: Vec<DVec3>, particle_v: Vec<DVec3>) -> Self {
        debug_assert_eq!(particle_x.len(), particle_v.len());
        Self { time: 0.0, particle_x, particle_v }
    }

    /// Number of point masses.
    pub fn particle_count(&self) -> usize {
        self.particle_x.len()
    }

    /// Number of scalar unknowns (3 positions + 3 velocities per point).
    pub fn scalar_count(&self) -> usize {
        6 * self.particle_count()
    }

    /// `self ← base + h·rate`, time `base.time + h`.
    pub fn advance_from(&mut self, base: &State, h: Real, rate: &StateDot) {
        self.advance_from_sum(base, h, &[1.0], std::slice::from_ref(rate));
    }

    /// `self ← base + h Σ wᵢ rateᵢ`, time `base.time + h Σ wᵢ` (for a Runge–Kutta stage the weights of a
    /// row of the tableau sum to its node cᵢ, so the stage time comes out right). `weights` and `rates`
    /// pair up; extra rates are ignored.
    pub fn advance_from_sum(&mut self, base: &State, h: Real, weights: &[Real], rates: &[StateDot]) {
        let n = base.particle_count();
        self.particle_x.resize(n, DVec3::ZERO);
        self.particle_v.resize(n, DVec3::ZERO);
        self.time = base.time + h * weights.iter().sum::<Real>();
        combine(&mut self.particle_x, &base.particle_x, h, weights, rates, |r| &r.particle_dx);
        combine(&mut self.particle_v, &base.particle_v, h, weights, rates, |r| &r.particle_dv);
    }

    /// `self ← self + h·rate`, time advanced by `h` (in place).
    pub fn advance(&mut self, h: Real, rate: &StateDot) {
        self.time += h;
        for (x, dx) in self.particle_x.iter_mut().zip(&rate.particle_dx) {
            *x += h * *dx;
        }
        for (v, dv) in self.particle_v.iter_mut().zip(&rate.particle_dv) {
            *v += h * *dv;
        }
    }

    /// Copies `other` into `self`, reusing `self`'s allocations.
    pub fn assign(&mut self, other: &State) {
        self.time = other.time;
        self.particle_x.clone_from(&other.particle_x);
        self.particle_v.clone_from(&other.particle_v);
    }

    /// First non-finite position or velocity, if any.
    pub fn find_non_finite(&self) -> Option<NonFiniteAt> {
        first_non_finite(&self.particle_x).map(|particle| NonFiniteAt { particle, quantity: "position" }).or_else(
            || first_non_finite(&self.particle_v).map(|particle| NonFiniteAt { particle, quantity: "velocity" }),
        )
    }

    /// The scalar unknowns in the lecture's order `U = (x₀ … x_{n−1}, v₀ … v_{n−1})`.
    pub fn to_flat(&self) -> Vec<Real> {
        self.particle_x.iter().chain(&self.particle_v).flat_map(|v| v.to_array()).collect()
    }

    /// Sets the unknowns from `U = (x, v)` as produced by [`State::to_flat`].
    pub fn set_from_flat(&mut self, u: &[Real]) {
        let n = self.particle_count();
        debug_assert_eq!(u.len(), 6 * n);
        for i in 0..n {
            self.particle_x[i] = DVec3::from_slice(&u[3 * i..3 * i + 3]);
            self.particle_v[i] = DVec3::from_slice(&u[3 * (n + i)..3 * (n + i) + 3]);
        }
    }

    /// 64-bit FNV-1a hash of the exact bits of time, positions and velocities: two runs agree bit for
    /// bit exactly when their hashes agree (up to hash collisions).
    pub fn state_hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut feed = |x: f64| {
            for byte in x.to_bits().to_le_bytes() {
                h ^= u64::from(byte);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        feed(self.time);
        for v in self.particle_x.iter().chain(&self.particle_v) {
            feed(v.x);
            feed(v.y);
            feed(v.z);
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advance_from_sum_is_the_weighted_combination() {
        let base = State::new(vec![DVec3::new(1.0, 2.0, 3.0)], vec![DVec3::ZERO]);
        let k1 = StateDot { particle_dx: vec![DVec3::X], particle_dv: vec![DVec3::Y] };
        let k2 = StateDot { particle_dx: vec![DVec3::Z], particle_dv: vec![DVec3::X] };
        let mut s = State::default();
        s.advance_from_sum(&base, 0.5, &[0.25, 0.75], &[k1, k2]);
        assert_eq!(s.time, 0.5);
        assert_eq!(s.particle_x[0], DVec3::new(1.125, 2.0, 3.375));
        assert_eq!(s.particle_v[0], DVec3::new(0.375, 0.125, 0.0));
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
        s.particle_v[1].y = f64::from_bits(1.0f64.to_bits() + 1);
        assert_ne!(s.state_hash(), h);
    }
}
