//! The 100-mass chain under Dormand–Prince, once: `cargo run --release --example rk45_chain`.
//! Prints the function evaluations and the final position of the last point.

use ressort_core::math::DVec3;
use ressort_core::model::{Gravity, Springs};
use ressort_core::{ForceModel, IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation, State};

fn main() {
    let n = 100;
    let x: Vec<DVec3> = (0..n).map(|i| DVec3::new(0.05 * i as f64, 0.0, 0.0)).collect();
    let ends: Vec<[usize; 2]> = (0..n - 1).map(|i| [i, i + 1]).collect();
    let m = ends.len();
    let springs = Springs::new(n, ends, vec![0.05; m], vec![100.0; m], vec![0.0; m]).expect("valid springs");
    let models: Vec<Box<dyn ForceModel>> =
        vec![Box::new(Gravity { acceleration: DVec3::new(0.0, -9.81, 0.0) }), Box::new(springs)];
    let system = MechanicalSystem::new(vec![0.01; n], &[0], models).expect("valid system");
    let options = IntegratorOptions { rtol: 1e-6, atol: 1e-9, ..Default::default() };
    let state = State::new(x, vec![DVec3::ZERO; n]);
    let mut sim = Simulation::new(Box::new(system), state, IntegratorKind::Rk45, &options, 2.0, 1).expect("valid");
    sim.advance_to(2.0).expect("stable");
    println!("nfev {} last point {:?}", sim.stats().function_evaluations, sim.state().points.x[n - 1]);
}
