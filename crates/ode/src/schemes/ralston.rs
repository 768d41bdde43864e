//! Ralston's second-order method: the two-stage pair with the smallest local truncation error bound.

use crate::tableau::ButcherTableau;

/// Ralston's second-order method: the two-stage pair with the smallest local truncation error bound.
///
/// Source: A. Ralston, Math. Comp. 16 (1962) 431–437, the two-stage method of minimal error bound.
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static("ralston", 2, 2, &A, &B, &C);

/// Stage matrix A (2×2, row-major).
#[rustfmt::skip]
const A: [f64; 4] = [
    0.0, 0.0,
    2.0 / 3.0, 0.0,
];
/// Weights b.
const B: [f64; 2] = [0.25, 0.75];
/// Nodes c.
const C: [f64; 2] = [0.0, 2.0 / 3.0];

crate::tableau::const_tableau!(2);
