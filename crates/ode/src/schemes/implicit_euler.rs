//! Implicit (backward) Euler, yₙ₊₁ = yₙ + h f(tₙ₊₁, yₙ₊₁): one implicit stage, global order 1, L-stable
//! (R(z) = 1/(1 − z), so R(∞) = 0).

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Implicit (backward) Euler as the one-stage Runge–Kutta method A = (1), b = (1), c = (1).
///
/// Source: Hairer & Wanner, Solving ODEs II (1996), §IV.3 (R(z) = 1/(1 − z)) and Table IV.5.1 (the
/// one-stage Radau IIA method).
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 1, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "implicit-euler",
    family: Family::ImplicitRungeKutta,
    order: 1,
    adaptive: false,
    symplectic: false,
    summary: "implicit (backward) Euler: L-stable, Newton on one implicit stage",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Implicit(TABLEAU),
};

/// Stage matrix A (row-major).
static A: [f64; 1] = [1.0];
/// Weights b.
static B: [f64; 1] = [1.0];
/// Nodes c.
static C: [f64; 1] = [1.0];
