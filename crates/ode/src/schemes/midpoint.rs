//! Explicit midpoint: the slope at t + h/2, reached by a half Euler step; global order 2 (local O(h³)).

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Explicit midpoint: the slope at t + h/2, reached by a half Euler step; global order 2 (local O(h³)).
///
/// Source: C. Runge, Math. Ann. 46 (1895) 167–178; Hairer, Nørsett & Wanner (1993), Table II.1.1.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 2, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "midpoint",
    family: Family::ExplicitRungeKutta,
    order: 2,
    adaptive: false,
    symplectic: false,
    summary: "explicit midpoint rule: the slope half a step ahead",
    stiffness_bound: None,
    fast: Some(FastPath::Midpoint),
    build: || Scheme::ExplicitRk(TABLEAU),
};

/// Stage matrix A (2×2, row-major).
#[rustfmt::skip]
static A: [f64; 4] = [
    0.0, 0.0,
    0.5, 0.0,
];
/// Weights b.
static B: [f64; 2] = [0.0, 1.0];
/// Nodes c.
static C: [f64; 2] = [0.0, 0.5];

crate::tableau::const_tableau!(2);
