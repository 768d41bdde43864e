//! Explicit Euler, yₙ₊₁ = yₙ + h f(tₙ, yₙ): one stage, global order 1 (local error O(h²)).

use crate::tableau::ButcherTableau;

/// Explicit Euler, yₙ₊₁ = yₙ + h f(tₙ, yₙ): one stage, global order 1 (local error O(h²)).
///
/// Source: L. Euler, Institutiones calculi integralis (1768); Hairer, Nørsett & Wanner, Solving ODEs I (1993), §II.1.
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static("euler", 1, 1, &A, &B, &C);

/// Stage matrix A (1×1, row-major).
#[rustfmt::skip]
const A: [f64; 1] = [
    0.0,
];
/// Weights b.
const B: [f64; 1] = [1.0];
/// Nodes c.
const C: [f64; 1] = [0.0];

crate::tableau::const_tableau!(1);
