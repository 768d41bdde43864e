//! Explicit midpoint: the slope at t + h/2, reached by a half Euler step; global order 2 (local O(h³)).

use crate::tableau::ButcherTableau;

/// Explicit midpoint: the slope at t + h/2, reached by a half Euler step; global order 2 (local O(h³)).
///
/// Source: C. Runge, Math. Ann. 46 (1895) 167–178; Hairer, Nørsett & Wanner (1993), Table II.1.1.
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static("midpoint", 2, 2, &A, &B, &C);

/// Stage matrix A (2×2, row-major).
#[rustfmt::skip]
const A: [f64; 4] = [
    0.0, 0.0,
    0.5, 0.0,
];
/// Weights b.
const B: [f64; 2] = [0.0, 1.0];
/// Nodes c.
const C: [f64; 2] = [0.0, 0.5];

crate::tableau::const_tableau!(2);
