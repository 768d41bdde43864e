//! Kutta's third-order method (1901), c = (0, 1/2, 1), b = (1/6, 2/3, 1/6).

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Kutta's third-order method (1901), c = (0, 1/2, 1), b = (1/6, 2/3, 1/6).
///
/// Source: W. Kutta, Z. Math. Phys. 46 (1901) 435–453; Hairer, Nørsett & Wanner (1993), Table II.1.1 (left).
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 3, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "rk3",
    family: Family::ExplicitRungeKutta,
    order: 3,
    adaptive: false,
    symplectic: false,
    summary: "Kutta's third-order method, three stages",
    stiffness_bound: None,
    fast: Some(FastPath::Rk3),
    build: || Scheme::ExplicitRk(TABLEAU),
};

/// Stage matrix A (3×3, row-major).
#[rustfmt::skip]
static A: [f64; 9] = [
    0.0, 0.0, 0.0,
    0.5, 0.0, 0.0,
    -1.0, 2.0, 0.0,
];
/// Weights b.
static B: [f64; 3] = [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0];
/// Nodes c.
static C: [f64; 3] = [0.0, 0.5, 1.0];

crate::tableau::const_tableau!(3);
