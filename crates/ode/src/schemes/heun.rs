//! Heun's method (explicit trapezoid): the mean of the slopes at both ends of an Euler step; order 2.

use crate::tableau::ButcherTableau;

/// Heun's method (explicit trapezoid): the mean of the slopes at both ends of an Euler step; order 2.
///
/// Source: K. Heun, Z. Math. Phys. 45 (1900) 23–38; Hairer, Nørsett & Wanner (1993), Table II.1.1.
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static(
    "heun",
    2,
    2,
    &[0.0, 0.0, 1.0, 0.0],
    &[0.5, 0.5],
    &[0.0, 1.0],
);
