//! The implicit midpoint rule, yₙ₊₁ = yₙ + h f(tₙ + h/2, (yₙ + yₙ₊₁)/2): one implicit stage, global order
//! 2, A-stable with |R(iy)| = 1 (R(z) = (1 + z/2)/(1 − z/2)), symplectic.

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use crate::tableau::ButcherTableau;

/// The implicit midpoint rule as the one-stage Gauss method A = (1/2), b = (1), c = (1/2).
///
/// Source: Hairer, Lubich & Wanner, Geometric Numerical Integration (2006), §II.1.1 and Table II.1.1
/// (Gauss, s = 1); Hairer & Wanner, Solving ODEs II (1996), §IV.5.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 1, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "implicit-midpoint",
    family: Family::ImplicitRungeKutta,
    order: 2,
    adaptive: false,
    symplectic: true,
    summary: "implicit midpoint rule: A-stable and symplectic",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Implicit(TABLEAU),
};

/// Stage matrix A (row-major).
static A: [f64; 1] = [0.5];
/// Weights b.
static B: [f64; 1] = [1.0];
/// Nodes c.
static C: [f64; 1] = [0.5];
