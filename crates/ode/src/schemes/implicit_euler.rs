//! Implicit (backward) Euler, yₙ₊₁ = yₙ + h f(tₙ₊₁, yₙ₊₁): one implicit stage, global order 1, L-stable
//! (R(z) = 1/(1 − z), so R(∞) = 0).

use crate::tableau::ButcherTableau;

/// Implicit (backward) Euler as the one-stage Runge–Kutta method A = (1), b = (1), c = (1).
///
/// Source: Hairer & Wanner, Solving ODEs II (1996), §IV.3 (R(z) = 1/(1 − z)) and Table IV.5.1 (the
/// one-stage Radau IIA method).
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static("implicit-euler", 1, 1, &[1.0], &[1.0], &[1.0]);
