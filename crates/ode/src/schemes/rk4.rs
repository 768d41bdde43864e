//! The classical fourth-order Runge–Kutta method, the seed's "Runge Kutta 4".

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::tableau::ButcherTableau;

/// The classical fourth-order Runge–Kutta method, the seed's "Runge Kutta 4".
///
/// Source: W. Kutta, Z. Math. Phys. 46 (1901) 435–453; Hairer, Nørsett & Wanner (1993), Table II.1.2 (left).
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 4, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "rk4",
    family: Family::ExplicitRungeKutta,
    order: 4,
    adaptive: false,
    symplectic: false,
    summary: "the classical fourth-order Runge-Kutta method",
    stiffness_bound: None,
    fast: Some(FastPath::Rk4),
    build: || Scheme::ExplicitRk(TABLEAU),
};

/// Stage matrix A (4×4, row-major).
#[rustfmt::skip]
static A: [f64; 16] = [
    0.0, 0.0, 0.0, 0.0,
    0.5, 0.0, 0.0, 0.0,
    0.0, 0.5, 0.0, 0.0,
    0.0, 0.0, 1.0, 0.0,
];
/// Weights b.
static B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
/// Nodes c.
static C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

crate::tableau::const_tableau!(4);
