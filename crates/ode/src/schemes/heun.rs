//! Heun's method (explicit trapezoid): the mean of the slopes at both ends of an Euler step; order 2.

use crate::tableau::ButcherTableau;

/// Heun's method (explicit trapezoid): the mean of the slopes at both ends of an Euler step; order 2.
///
/// Source: K. Heun, Z. Math. Phys. 45 (1900) 23–38; Hairer, Nørsett & Wanner (1993), Table II.1.1.
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static("heun", 2, 2, &A, &B, &C);

/// Stage matrix A (2×2, row-major).
#[rustfmt::skip]
const A: [f64; 4] = [
    0.0, 0.0,
    1.0, 0.0,
];
/// Weights b.
const B: [f64; 2] = [0.5, 0.5];
/// Nodes c.
const C: [f64; 2] = [0.0, 1.0];

crate::tableau::const_tableau!(2);
