//! Force models. Each file is one model with its forces, exact Jacobians and potential energy.

mod drag;
mod gravity;
mod springs;

pub use drag::{LinearDrag, Turbulence};
pub use gravity::Gravity;
pub use springs::{SpringError, Springs};
