//! Bogacki–Shampine 3(2): a third-order FSAL pair with a second-order embedded solution (MATLAB's `ode23`).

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
    method: ButcherTableau::from_static(
        "bs3",
        3,
        4,
        &[
            0.0,
            0.0,
            0.0,
            0.0, //
            0.5,
            0.0,
            0.0,
            0.0, //
            0.0,
            0.75,
            0.0,
            0.0, //
            2.0 / 9.0,
            1.0 / 3.0,
            4.0 / 9.0,
            0.0,
        ],
        &[2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0],
        &[0.0, 0.5, 0.75, 1.0],
    ),
    b_hat: Cow::Borrowed(&[7.0 / 24.0, 0.25, 1.0 / 3.0, 0.125]),
    embedded_order: 2,
    fsal: true,
    error: ErrorEstimate::Difference,
    controller: ControllerParams::hairer(3, 0.04, 0.2, 10.0),
    dense: HERMITE,
};
