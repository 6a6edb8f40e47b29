//! The stability advisor against the measured threshold of symplectic Euler on random spring networks.

use ressort_core::math::{DVec3, Real};
use ressort_core::model::Springs;
use ressort_core::{
    ForceModel, IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation, StabilityAdvice, State,
};

use crate::support::Rng;

/// A random network: points in a box, each joined to its three nearest neighbours, random masses and
/// stiffnesses, point 0 pinned, springs at rest, no gravity.
fn random_network(rng: &mut Rng) -> (MechanicalSystem, State) {
    let n = 6 + (rng.next_u64() % 15) as usize;
    let x: Vec<DVec3> = (0..n).map(|_| rng.vec3(-0.5, 0.5)).collect();
    let mut ends = Vec::new();
    for i in 0..n {
        let mut others: Vec<usize> = (0..n).filter(|&j| j != i).collect();
        others.sort_by(|&a, &b| (x[a] - x[i]).length().total_cmp(&(x[b] - x[i]).length()));
        for &j in others.iter().take(3) {
            let pair = [i.min(j), i.max(j)];
            if !ends.contains(&pair) {
                ends.push(pair);
            }
        }
    }
    let rest: Vec<Real> = ends.iter().map(|&[i, j]| (x[j] - x[i]).length()).collect();
    let stiffness: Vec<Real> = ends.iter().map(|_| rng.uniform(10.0, 1000.0)).collect();
    let m = ends.len();
    let springs = Springs::new(n, ends, rest, stiffness, vec![0.0; m]).unwrap();
    let mass: Vec<Real> = (0..n).map(|_| rng.uniform(0.01, 0.1)).collect();
    let models: Vec<Box<dyn ForceModel>> = vec![Box::new(springs)];
    let system = MechanicalSystem::new(mass, &[0], models).unwrap();
    let mut v: Vec<DVec3> = (0..n).map(|_| rng.vec3(-0.01, 0.01)).collect();
    v[0] = DVec3::ZERO;
    (system, State::new(x, v))
}

/// Whether symplectic Euler at `dt` keeps the energy within 10× its start over 4000 steps.
fn stays_bounded(seed: u64, dt: Real) -> bool {
    let (system, state) = random_network(&mut Rng::new(seed));
    let mut sim =
        Simulation::new(Box::new(system), state, IntegratorKind::SymplecticEuler, &IntegratorOptions::default(), dt, 1)
            .unwrap();
    sim.set_check_energy(false);
    let e0 = sim.energy().unwrap().total();
    for _ in 0..4000 {
        if sim.step().is_err() {
            return false;
        }
        let e = sim.energy().unwrap().total();
        if !e.is_finite() || e > 10.0 * e0 {
            return false;
        }
    }
    true
}

#[test]
fn predicted_symplectic_step_lies_within_half_and_one_of_the_measured_threshold_on_20_networks() {
    for seed in 0..20u64 {
        let (system, state) = random_network(&mut Rng::new(seed));
        let advice = StabilityAdvice::of(&system, &state);
        let predicted = advice.max_stable_dt(IntegratorKind::SymplecticEuler).unwrap();
        assert!(advice.omega_estimate <= advice.omega_bound * (1.0 + 1e-12));
        // Bisection on the measured threshold between a stable and an unstable step.
        let (mut stable, mut unstable) = (predicted * 0.25, predicted * 4.0);
        assert!(stays_bounded(seed, stable), "seed {seed}: a quarter of the prediction is unstable");
        assert!(!stays_bounded(seed, unstable), "seed {seed}: four times the prediction is stable");
        for _ in 0..20 {
            let mid = 0.5 * (stable + unstable);
            if stays_bounded(seed, mid) {
                stable = mid;
            } else {
                unstable = mid;
            }
        }
        let ratio = predicted / stable;
        assert!((0.5..=1.0).contains(&ratio), "seed {seed}: predicted {predicted:e} s, measured {stable:e} s");
    }
}
