//! The classical fourth-order Runge–Kutta method, the seed's "Runge Kutta 4".

use crate::tableau::ButcherTableau;

/// The classical fourth-order Runge–Kutta method, the seed's "Runge Kutta 4".
///
/// Source: W. Kutta, Z. Math. Phys. 46 (1901) 435–453; Hairer, Nørsett & Wanner (1993), Table II.1.2 (left).
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static("rk4", 4, 4, &A, &B, &C);

/// Stage matrix A (4×4, row-major).
#[rustfmt::skip]
const A: [f64; 16] = [
    0.0, 0.0, 0.0, 0.0,
    0.5, 0.0, 0.0, 0.0,
    0.0, 0.5, 0.0, 0.0,
    0.0, 0.0, 1.0, 0.0,
];
/// Weights b.
const B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
/// Nodes c.
const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

crate::tableau::const_tableau!(4);
