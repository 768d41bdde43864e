//! Kutta's 3/8 rule: fourth order, weights (1, 3, 3, 1)/8.

use crate::tableau::ButcherTableau;

/// Kutta's 3/8 rule: fourth order, weights (1, 3, 3, 1)/8.
///
/// Source: W. Kutta, Z. Math. Phys. 46 (1901) 435–453; Hairer, Nørsett & Wanner (1993), Table II.1.2 (right).
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static(
    "rk38",
    4,
    4,
    &[
        0.0,
        0.0,
        0.0,
        0.0,
        1.0 / 3.0,
        0.0,
        0.0,
        0.0,
        -1.0 / 3.0,
        1.0,
        0.0,
        0.0,
        1.0,
        -1.0,
        1.0,
        0.0,
    ],
    &[0.125, 0.375, 0.375, 0.125],
    &[0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
);
