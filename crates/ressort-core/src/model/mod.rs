//! Force models. Each file is one model with its forces, exact Jacobians and potential energy.

mod bending;
mod drag;
mod gravity;
mod springs;

pub use bending::QuadraticBending;
pub use drag::{LinearDrag, Turbulence};
pub use gravity::Gravity;
pub use springs::{SpringError, Springs};
