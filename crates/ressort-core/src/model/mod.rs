//! Force models. Each file is one model with its forces, exact Jacobians and potential energy.

mod bending;
mod dihedral_bending;
mod drag;
mod dual;
mod gravity;
mod springs;

pub use bending::QuadraticBending;
pub use dihedral_bending::DihedralBending;
pub use drag::{LinearDrag, Turbulence};
pub use gravity::Gravity;
pub use springs::{SpringError, Springs};
