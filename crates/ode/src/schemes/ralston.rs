//! Ralston's second-order method: the two-stage pair with the smallest local truncation error bound.

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Ralston's second-order method: the two-stage pair with the smallest local truncation error bound.
///
/// Source: A. Ralston, Math. Comp. 16 (1962) 431–437, the two-stage method of minimal error bound.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 2, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "ralston",
    family: Family::ExplicitRungeKutta,
    order: 2,
    adaptive: false,
    symplectic: false,
    summary: "Ralston's two-stage method of minimal error bound",
    stiffness_bound: None,
    fast: Some(FastPath::Ralston),
    build: || Scheme::ExplicitRk(TABLEAU),
};

/// Stage matrix A (2×2, row-major).
#[rustfmt::skip]
static A: [f64; 4] = [
    0.0, 0.0,
    2.0 / 3.0, 0.0,
];
/// Weights b.
static B: [f64; 2] = [0.25, 0.75];
/// Nodes c.
static C: [f64; 2] = [0.0, 2.0 / 3.0];

crate::tableau::const_tableau!(2);
