//! Bogacki–Shampine 3(2): a third-order FSAL pair with a second-order embedded solution (MATLAB's `ode23`).

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::controller::ControllerParams;
use crate::tableau::ButcherTableau;
use crate::tableau_embedded::{EmbeddedTableau, ErrorEstimate, HERMITE};
use std::borrow::Cow;

/// Bogacki–Shampine 3(2), FSAL, 4 stages (3 new evaluations per step); dense output by cubic Hermite
/// interpolation (order 3, free: f at both ends is known).
///
/// Source: P. Bogacki & L. F. Shampine, "A 3(2) pair of Runge–Kutta formulas", Appl. Math. Lett. 2 (1989)
/// 321–325, eq. (2.1). Controller: Hairer's PI recipe with q = 3 (α = 1/3 − 0.75β, β = 0.04).
pub const TABLEAU: EmbeddedTableau = EmbeddedTableau {
    method: ButcherTableau::from_static(INFO.name, INFO.order, 4, &A, &B, &C).built_in(&INFO),
    b_hat: Cow::Borrowed(&B_HAT),
    embedded_order: 2,
    fsal: true,
    error: ErrorEstimate::Difference,
    controller: ControllerParams::hairer(3, 0.04, 0.2, 10.0),
    dense: HERMITE,
};

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "bs3",
    family: Family::ExplicitRungeKutta,
    order: 3,
    adaptive: true,
    symplectic: false,
    summary: "Bogacki-Shampine 3(2) pair, FSAL: MATLAB's ode23",
    stiffness_bound: None,
    fast: Some(FastPath::Bs3),
    build: || Scheme::Embedded(TABLEAU),
};

/// Step matrix A (4×4, row-major; row 4 is b: FSAL).
#[rustfmt::skip]
static A: [f64; 16] = [
    0.0, 0.0, 0.0, 0.0,
    0.5, 0.0, 0.0, 0.0,
    0.0, 0.75, 0.0, 0.0,
    2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0,
];
/// Weights b.
static B: [f64; 4] = [2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0];
/// Nodes c.
static C: [f64; 4] = [0.0, 0.5, 0.75, 1.0];
/// Embedded 2nd-order weights b̂.
static B_HAT: [f64; 4] = [7.0 / 24.0, 0.25, 1.0 / 3.0, 0.125];
