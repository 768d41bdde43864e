//! Dormand–Prince 5(4), "DOPRI5": Hairer's default non-stiff code, FSAL, with a free 4th-order dense output.

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::controller::ControllerParams;
use crate::tableau::ButcherTableau;
use crate::tableau_embedded::{ContinuousExtension, DenseForm, EmbeddedTableau, ErrorEstimate};
use std::borrow::Cow;

/// Dormand–Prince 5(4): 7 stages, FSAL (6 new evaluations per step), 5th-order solution, 4th-order embedded
/// solution for the error estimate, 4th-order continuous extension without extra stages.
///
/// Source: J. R. Dormand & P. J. Prince, "A family of embedded Runge–Kutta formulae", J. Comput. Appl. Math.
/// 6 (1980) 19–26; coefficients, dense output (d₁…d₇) and controller constants as in Hairer's dopri5.f
/// (Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., Table II.5.2 and §II.6).
pub const TABLEAU: EmbeddedTableau = EmbeddedTableau {
    method: ButcherTableau::from_static(INFO.name, INFO.order, 7, &A, &B, &C).built_in(&INFO),
    b_hat: Cow::Borrowed(&B_HAT),
    embedded_order: 4,
    fsal: true,
    error: ErrorEstimate::Difference,
    controller: ControllerParams::DOPRI5,
    dense: ContinuousExtension {
        order: 4,
        extra_c: &[],
        extra_a: &[],
        form: DenseForm::Hairer { d: &D },
        source: "Hairer's dopri5.f, coefficients D1..D7 (Shampine's 4th-order extension)",
    },
};

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "dopri5",
    family: Family::ExplicitRungeKutta,
    order: 5,
    adaptive: true,
    symplectic: false,
    summary: "Dormand-Prince 5(4) pair, FSAL, free dense output: Hairer's DOPRI5",
    // Hairer's boundary for the stiffness test, a little inside the real stability interval [−3.31, 0].
    stiffness_bound: Some(3.25),
    fast: Some(FastPath::Dopri5),
    build: || Scheme::Embedded(TABLEAU),
};

/// Step matrix A (7×7, row-major; row 7 is b: FSAL), dopri5.f A21 … A76.
#[rustfmt::skip]
static A: [f64; 49] = [
    0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0,
    19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0, 0.0,
    9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0, 0.0,
    35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0,
];

/// Weights b (dopri5.f A71 … A76; b₂ = b₇ = 0).
static B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];

/// Nodes c₁ … c₇ (dopri5.f C2 … C6, c₇ = 1).
static C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];

/// Embedded 4th-order weights b̂ (b − b̂ is dopri5.f E1 … E7).
static B_HAT: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Hairer's dense-output row d (dopri5.f: D1, D3, D4, D5, D6, D7; D2 = 0).
static D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// b − b̂, as the generic loop forms it.
static E: [f64; 7] = crate::tableau_embedded::difference(&B, &B_HAT);

/// DOPRI5's coefficients for the solver's specialised step (the constants above).
pub(crate) struct Pair;

impl crate::tableau_embedded::ConstPair for Pair {
    const S: usize = 7;
    const A: &'static [f64] = &{ A };
    const C: &'static [f64] = &{ C };
    const B: &'static [f64] = &{ B };
    const E: &'static [f64] = &{ E };
    const FSAL: bool = true;
    const B_TILDE: &'static [f64] = &[];
}
