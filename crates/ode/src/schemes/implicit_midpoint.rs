//! The implicit midpoint rule, yₙ₊₁ = yₙ + h f(tₙ + h/2, (yₙ + yₙ₊₁)/2): one implicit stage, global order
//! 2, A-stable with |R(iy)| = 1 (R(z) = (1 + z/2)/(1 − z/2)), symplectic.

use crate::tableau::ButcherTableau;

/// The implicit midpoint rule as the one-stage Gauss method A = (1/2), b = (1), c = (1/2).
///
/// Source: Hairer, Lubich & Wanner, Geometric Numerical Integration (2006), §II.1.1 and Table II.1.1
/// (Gauss, s = 1); Hairer & Wanner, Solving ODEs II (1996), §IV.5.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static("implicit-midpoint", 2, 1, &[0.5], &[1.0], &[0.5]);
