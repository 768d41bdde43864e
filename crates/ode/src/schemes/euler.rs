//! Explicit Euler, yₙ₊₁ = yₙ + h f(tₙ, yₙ): one stage, global order 1 (local error O(h²)).

use crate::tableau::ButcherTableau;

/// Explicit Euler, yₙ₊₁ = yₙ + h f(tₙ, yₙ): one stage, global order 1 (local error O(h²)).
///
/// Source: L. Euler, Institutiones calculi integralis (1768); Hairer, Nørsett & Wanner, Solving ODEs I (1993), §II.1.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static("euler", 1, 1, &[0.0], &[1.0], &[0.0]);
