//! Arithmetic that several solvers or drivers need, written once: dimension dispatch (a const-generic
//! kernel for systems of 1 … 8 components), the weighted RMS error norm, Hairer's initial step guess and the
//! fixed time grid. Each is the exact arithmetic of the code it replaced; a solver whose summation order
//! differs passes its own terms in its own order rather than sharing a different one.
//!
//! This module knows no scheme, no solver and no driver.

pub(crate) mod dispatch;
pub mod grid;
pub(crate) mod initial_step;
pub mod norm;

pub(crate) use dispatch::const_dispatch;
pub use grid::Grid;
pub use norm::RmsNorm;
