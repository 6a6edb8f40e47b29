//! Python bindings (`ressort._ressort`): thin glue over ressort-core. Conversions live in `convert`,
//! the one error mapping in `errors`; steps run with the interpreter detached.
#![forbid(unsafe_code)]

mod convert;
mod errors;
mod linear_system;
mod simulation;
mod spring_network;
mod world;

use pyo3::prelude::*;

#[pymodule]
fn _ressort(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("INTEGRATORS", ressort_core::IntegratorKind::ALL.map(|k| k.name()).to_vec())?;
    m.add_class::<spring_network::SpringNetwork>()?;
    m.add_class::<linear_system::LinearSystem>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<world::World>()?;
    m.add_class::<world::BakeWriter>()?;
    m.add_function(pyo3::wrap_pyfunction!(world::check_scene, m)?)?;
    m.add_function(pyo3::wrap_pyfunction!(world::scene_stability, m)?)?;
    m.add_function(pyo3::wrap_pyfunction!(world::scene_expect, m)?)?;
    Ok(())
}
