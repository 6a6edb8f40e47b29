//! Block-3×3 sparse linear algebra for ressort: no physics here.
//!
//! * [`BlockPattern`] — the sparsity pattern, built once from connectivity (block rows in CSR form,
//!   sorted columns, diagonal always present).
//! * [`BlockMatrix`] — values over a shared pattern; re-assembled each step by slot index, without
//!   search or allocation ([`BlockPattern::slot`] is looked up once, when a model binds to the pattern).
//! * [`LinearOperator`] — anything that applies `y = A x` on block vectors; [`BlockMatrix`] is one.
//! * [`solve_cg`] — preconditioned conjugate gradient with constraint filtering (Baraff & Witkin 1998,
//!   §5.3), block-Jacobi preconditioner, and errors that say why it stopped.
//! * [`BlockCholesky`] — sparse direct solve (faer), symbolic factorisation reused, same constraint filter.
#![forbid(unsafe_code)]

mod cg;
mod cholesky;
mod matrix;
mod pattern;
mod preconditioner;
mod scalar_cholesky;

pub use cg::{solve_cg, CgError, CgParams, CgReport, CgWorkspace};
pub use cholesky::{BlockCholesky, CholeskyError};
pub use matrix::{BlockMatrix, LinearOperator};
pub use pattern::BlockPattern;
pub use preconditioner::{BlockJacobi, Filter};
pub use scalar_cholesky::ScalarCholesky;

/// Block vectors: one 3-vector per block row.
pub type BlockVec = Vec<glam::DVec3>;

/// Rows below this count are processed serially: thread start-up costs more than it saves.
pub const PARALLEL_MIN_ROWS: usize = 2048;
