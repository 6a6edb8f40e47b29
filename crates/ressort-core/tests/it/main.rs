//! Integration tests of the engine core, one module per topic.

mod cg_report;
mod convergence;
mod determinism;
mod fem;
mod free_fall;
mod jacobians;
mod newton;
mod particles;
mod projective;
mod rigid_contact;
mod rigid_coupling;
mod rigid_free;
mod rigid_joints;
mod rk45;
mod soundness;
mod spring_energy;
mod stability_advisor;
mod state_layout;
mod step_doubling;
mod stiff_chain;
mod support;
