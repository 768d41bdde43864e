//! Heun's method (explicit trapezoid): the mean of the slopes at both ends of an Euler step; order 2.

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Heun's method (explicit trapezoid): the mean of the slopes at both ends of an Euler step; order 2.
///
/// Source: K. Heun, Z. Math. Phys. 45 (1900) 23–38; Hairer, Nørsett & Wanner (1993), Table II.1.1.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 2, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "heun",
    family: Family::ExplicitRungeKutta,
    order: 2,
    adaptive: false,
    symplectic: false,
    summary: "Heun's method (explicit trapezoid): the mean of two slopes",
    stiffness_bound: None,
    fast: Some(FastPath::Heun),
    build: || Scheme::ExplicitRk(TABLEAU),
};

/// Stage matrix A (2×2, row-major).
#[rustfmt::skip]
static A: [f64; 4] = [
    0.0, 0.0,
    1.0, 0.0,
];
/// Weights b.
static B: [f64; 2] = [0.5, 0.5];
/// Nodes c.
static C: [f64; 2] = [0.0, 1.0];

crate::tableau::const_tableau!(2);
