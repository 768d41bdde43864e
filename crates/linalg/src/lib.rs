//! # stepwise-linalg
//!
//! Linear algebra for the implicit solvers: dense LU with partial pivoting, in place, with preallocated
//! scratch ([`DenseLu`]); sparse LU ([`SparseLu`]) and sparse Cholesky ([`SparseCholesky`]) with their
//! symbolic analysis done once, on a sparsity [`Pattern`]; a 3×3-block sparse matrix ([`BlockSparse3`], the
//! matrix of a spring system's implicit step) and block-Jacobi preconditioned conjugate gradients on it
//! ([`BlockJacobiCg`]).
//!
//! This crate is the only one in the workspace that names `faer`: its API moves between minor versions,
//! so everything else talks to [`DenseLu`] and its siblings. Matrices are plain column-major `f64` slices
//! (`a[i + j * n]` is row i, column j), the layout of `stepwise_ode::Problem::jacobian`. It depends on
//! nothing else in the workspace (`stepwise-ode` re-exports it as `stepwise_ode::linalg`).
//!
//! One file per type: `dense_lu.rs`, `sparse_lu.rs`, `shifted_lu.rs`, `cholesky.rs`, `block_sparse3.rs`,
//! `cg.rs`, `pattern.rs`, and the errors in `error.rs`.
//!
//! ```
//! use stepwise_linalg::DenseLu;
//!
//! // [[2, 1], [1, 3]] x = [3, 5]  →  x = [0.8, 1.4]
//! let mut lu = DenseLu::new(2);
//! lu.matrix_mut().copy_from_slice(&[2.0, 1.0, 1.0, 3.0]);
//! lu.factor_in_place()?;
//! let mut b = [3.0, 5.0];
//! lu.solve_in_place(&mut b);
//! assert!((b[0] - 0.8).abs() < 1e-15 && (b[1] - 1.4).abs() < 1e-15);
//! # Ok::<(), stepwise_linalg::Singular>(())
//! ```
#![deny(missing_docs)]

mod block_sparse3;
mod cg;
mod cholesky;
mod dense_lu;
mod error;
mod pattern;
mod shifted_lu;
mod sparse_lu;
#[cfg(test)]
mod tests;

pub use block_sparse3::BlockSparse3;
pub use cg::{BlockJacobiCg, CgError, CgReport};
pub use cholesky::SparseCholesky;
pub use dense_lu::{DenseLu, solve};
pub use error::{InvalidInput, NotPositiveDefinite, Singular};
pub use pattern::Pattern;
pub use shifted_lu::SparseShiftedLu;
pub use sparse_lu::SparseLu;

/// Result alias of the constructors that check their input ([`InvalidInput`]).
pub type Result<T, E = InvalidInput> = std::result::Result<T, E>;
