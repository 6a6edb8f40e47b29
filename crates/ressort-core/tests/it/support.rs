//! Shared builders, a small deterministic random generator and error measures.

use std::sync::OnceLock;

use ressort_core::math::{DVec3, Real};
use ressort_core::model::{Gravity, Springs};
use ressort_core::{
    build_integrator, ForceModel, Integrator, IntegratorKind, IntegratorOptions, MechanicalSystem, State, System,
};

/// Standard gravity used by every test [m/s²].
pub const G: DVec3 = DVec3::new(0.0, -9.81, 0.0);

pub fn gravity() -> Box<dyn ForceModel> {
    Box::new(Gravity { acceleration: G })
}

/// SplitMix64: a reproducible generator, so every test sees the same "random" network.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: Real, hi: Real) -> Real {
        let unit = (self.next_u64() >> 11) as Real / (1u64 << 53) as Real;
        lo + (hi - lo) * unit
    }

    pub fn vec3(&mut self, lo: Real, hi: Real) -> DVec3 {
        DVec3::new(self.uniform(lo, hi), self.uniform(lo, hi), self.uniform(lo, hi))
    }

    /// Uniform index in `0..n`.
    pub fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

pub fn springs(n: usize, ends: Vec<[usize; 2]>, rest: Vec<Real>, stiffness: Vec<Real>, damping: Vec<Real>) -> Springs {
    Springs::new(n, ends, rest, stiffness, damping).expect("valid springs")
}

pub fn integrator(kind: IntegratorKind, options: &IntegratorOptions) -> Box<dyn Integrator> {
    build_integrator(kind, options).expect("valid options")
}

/// `steps` fixed steps of `dt`; panics on a step error.
pub fn run(integrator: &mut dyn Integrator, system: &dyn System, state: &mut State, dt: Real, steps: usize) {
    for _ in 0..steps {
        integrator.step(system, state, dt).expect("step succeeds");
    }
}

/// Elastic pendulum: point 0 pinned at the origin, point 1 (0.1 kg) on a spring k = 50 N/m, rest 1 m,
/// released at rest from (1.2, 0, 0) under gravity. Smooth and nonlinear; radial ω = √(k/m) ≈ 22.4 rad/s.
pub fn elastic_pendulum() -> (MechanicalSystem, State) {
    let springs = springs(2, vec![[0, 1]], vec![1.0], vec![50.0], vec![0.0]);
    let system = MechanicalSystem::new(vec![0.1, 0.1], &[0], vec![gravity(), Box::new(springs)]).expect("valid");
    let state = State::new(vec![DVec3::ZERO, DVec3::new(1.2, 0.0, 0.0)], vec![DVec3::ZERO; 2]);
    (system, state)
}

/// The elastic pendulum at T = 1 s by RK4 with Δt = 2⁻¹⁷ s: its truncation error, ~C Δt⁴, is far below
/// round-off (the convergence test also checks it against an independent tight rk45 run).
pub fn elastic_pendulum_reference() -> &'static State {
    static REFERENCE: OnceLock<State> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let (system, mut state) = elastic_pendulum();
        let n = 1usize << 17;
        let mut rk4 = integrator(IntegratorKind::Rk4, &IntegratorOptions::default());
        run(rk4.as_mut(), &system, &mut state, 1.0 / n as Real, n);
        state
    })
}

/// A 1D spring along x: point 0 pinned at the origin, point 1 of mass `m` at `x = rest + stretch`, at rest.
pub fn pinned_spring(k: Real, m: Real, damping: Real, stretch: Real) -> (MechanicalSystem, State) {
    let rest = 1.0;
    let springs = springs(2, vec![[0, 1]], vec![rest], vec![k], vec![damping]);
    let system = MechanicalSystem::new(vec![m, m], &[0], vec![Box::new(springs)]).expect("valid");
    let state = State::new(vec![DVec3::ZERO, DVec3::new(rest + stretch, 0.0, 0.0)], vec![DVec3::ZERO; 2]);
    (system, state)
}

/// Largest absolute difference over every position and velocity component.
pub fn max_abs_diff(a: &State, b: &State) -> Real {
    a.to_flat().iter().zip(b.to_flat()).map(|(p, q)| (p - q).abs()).fold(0.0, Real::max)
}

/// Least-squares slope of `log e` against `log h`: the measured order of convergence.
pub fn log_log_slope(h: &[Real], e: &[Real]) -> Real {
    let xs: Vec<Real> = h.iter().map(|v| v.ln()).collect();
    let ys: Vec<Real> = e.iter().map(|v| v.ln()).collect();
    let n = xs.len() as Real;
    let (mx, my) = (xs.iter().sum::<Real>() / n, ys.iter().sum::<Real>() / n);
    let sxy: Real = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: Real = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// `|a − b| ≤ rel · |b|` for vectors.
pub fn assert_vec_rel(a: DVec3, b: DVec3, rel: Real, what: &str) {
    let err = (a - b).length();
    assert!(err <= rel * b.length(), "{what}: got {a}, expected {b}, relative error {:e}", err / b.length());
}
