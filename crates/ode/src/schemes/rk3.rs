//! Kutta's third-order method (1901), c = (0, 1/2, 1), b = (1/6, 2/3, 1/6).

use crate::tableau::ButcherTableau;

/// Kutta's third-order method (1901), c = (0, 1/2, 1), b = (1/6, 2/3, 1/6).
///
/// Source: W. Kutta, Z. Math. Phys. 46 (1901) 435–453; Hairer, Nørsett & Wanner (1993), Table II.1.1 (left).
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static("rk3", 3, 3, &A, &B, &C);

/// Stage matrix A (3×3, row-major).
#[rustfmt::skip]
const A: [f64; 9] = [
    0.0, 0.0, 0.0,
    0.5, 0.0, 0.0,
    -1.0, 2.0, 0.0,
];
/// Weights b.
const B: [f64; 3] = [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0];
/// Nodes c.
const C: [f64; 3] = [0.0, 0.5, 1.0];

crate::tableau::const_tableau!(3);
