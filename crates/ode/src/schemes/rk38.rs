//! Kutta's 3/8 rule: fourth order, weights (1, 3, 3, 1)/8.

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Kutta's 3/8 rule: fourth order, weights (1, 3, 3, 1)/8.
///
/// Source: W. Kutta, Z. Math. Phys. 46 (1901) 435–453; Hairer, Nørsett & Wanner (1993), Table II.1.2 (right).
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 4, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "rk38",
    family: Family::ExplicitRungeKutta,
    order: 4,
    adaptive: false,
    symplectic: false,
    summary: "Kutta's 3/8 rule, four stages",
    stiffness_bound: None,
    fast: Some(FastPath::Rk38),
    build: || Scheme::ExplicitRk(TABLEAU),
};

/// Stage matrix A (4×4, row-major).
#[rustfmt::skip]
static A: [f64; 16] = [
    0.0, 0.0, 0.0, 0.0,
    1.0 / 3.0, 0.0, 0.0, 0.0,
    -1.0 / 3.0, 1.0, 0.0, 0.0,
    1.0, -1.0, 1.0, 0.0,
];
/// Weights b.
static B: [f64; 4] = [0.125, 0.375, 0.375, 0.125];
/// Nodes c.
static C: [f64; 4] = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];

crate::tableau::const_tableau!(4);
