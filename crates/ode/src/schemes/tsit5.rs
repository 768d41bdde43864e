//! Tsitouras 5(4), "Tsit5": a FSAL 5(4) pair optimised without the row-simplifying assumptions, with a free
//! 4th-order interpolant; the default non-stiff method of DifferentialEquations.jl.
// The published digits are kept as printed; the compiler rounds them to the nearest double.
#![allow(clippy::excessive_precision)]

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::controller::ControllerParams;
use crate::tableau::ButcherTableau;
use crate::tableau_embedded::{ContinuousExtension, DenseForm, EmbeddedTableau, ErrorEstimate};
use std::borrow::Cow;

/// Weights b.
static B: [f64; 7] = [
    0.09646076681806523,
    0.01,
    0.4798896504144996,
    1.379008574103742,
    -3.290069515436081,
    2.324710524099774,
    0.0,
];

/// b − b̂ as published (OrdinaryDiffEq.jl's `btilde`).
const BTILDE: [f64; 7] = [
    -0.00178001105222577714,
    -0.0008164344596567469,
    0.007880878010261995,
    -0.1447110071732629,
    0.5823571654525552,
    -0.45808210592918697,
    1.0 / 66.0,
];

/// Tsitouras 5(4): 7 stages, FSAL, 5th-order solution, 4th-order embedded solution, 4th-order interpolant
/// without extra stages.
///
/// Source: Ch. Tsitouras, "Runge–Kutta pairs of order 5(4) satisfying only the first column simplifying
/// assumption", Comput. Math. Appl. 62 (2011) 770–775, Table 1; the digits and the interpolant (r coefficients)
/// as in OrdinaryDiffEq.jl's `Tsit5ConstantCache`. Controller: Hairer's PI recipe with q = 5, β = 0.04.
pub const TABLEAU: EmbeddedTableau = EmbeddedTableau {
    method: ButcherTableau::from_static(INFO.name, INFO.order, 7, &A, &B, &C).built_in(&INFO),
    b_hat: Cow::Borrowed(&B_HAT),
    embedded_order: 4,
    fsal: true,
    error: ErrorEstimate::Difference,
    controller: ControllerParams::hairer(5, 0.04, 0.2, 10.0),
    dense: ContinuousExtension {
        order: 4,
        extra_c: &[],
        extra_a: &[],
        form: DenseForm::Monomial { r: &R, degree: 4 },
        source: "Tsitouras (2011) interpolant, r coefficients of OrdinaryDiffEq.jl",
    },
};

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "tsit5",
    family: Family::ExplicitRungeKutta,
    order: 5,
    adaptive: true,
    symplectic: false,
    summary: "Tsitouras 5(4) pair, FSAL, free dense output: DifferentialEquations.jl's default",
    stiffness_bound: None,
    fast: Some(FastPath::Tsit5),
    build: || Scheme::Embedded(TABLEAU),
};

/// Step matrix A (7×7, row-major; row 7 is b: FSAL).
#[rustfmt::skip]
static A: [f64; 49] = [
    0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    0.161, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    -0.008480655492356989, 0.335480655492357, 0.0, 0.0, 0.0, 0.0, 0.0,
    2.897153057105493, -6.359448489975075, 4.3622954328695815, 0.0, 0.0, 0.0, 0.0,
    5.325864828439257, -11.748883564062828, 7.4955393428898365, -0.09249506636175525, 0.0, 0.0, 0.0,
    5.86145544294642, -12.92096931784711, 8.159367898576159, -0.071584973281401, -0.028269050394068383, 0.0, 0.0,
    B[0], B[1], B[2], B[3], B[4], B[5], 0.0,
];

/// Nodes c.
static C: [f64; 7] = [0.0, 0.161, 0.327, 0.9, 0.9800255409045097, 1.0, 1.0];

/// Embedded 4th-order weights b̂ = b − (b − b̂ as published).
static B_HAT: [f64; 7] = [
    B[0] - BTILDE[0],
    B[1] - BTILDE[1],
    B[2] - BTILDE[2],
    B[3] - BTILDE[3],
    B[4] - BTILDE[4],
    B[5] - BTILDE[5],
    B[6] - BTILDE[6],
];

/// bᵢ(θ) = r_{i,1} θ + r_{i,2} θ² + r_{i,3} θ³ + r_{i,4} θ⁴.
static R: [f64; 28] = [
    1.0,
    -2.763706197274826,
    2.9132554618219126,
    -1.0530884977290216, //
    0.0,
    0.13169999999999998,
    -0.2234,
    0.1017, //
    0.0,
    3.9302962368947516,
    -5.941033872131505,
    2.490627285651253, //
    0.0,
    -12.411077166933676,
    30.33818863028232,
    -16.548102889244902, //
    0.0,
    37.50931341651104,
    -88.1789048947664,
    47.37952196281928, //
    0.0,
    -27.896526289197286,
    65.09189467479366,
    -34.87065786149661, //
    0.0,
    1.5,
    -4.0,
    2.5,
];
