//! The classical fourth-order Runge–Kutta method, the seed's "Runge Kutta 4".

use crate::tableau::ButcherTableau;

/// The classical fourth-order Runge–Kutta method, the seed's "Runge Kutta 4".
///
/// Source: W. Kutta, Z. Math. Phys. 46 (1901) 435–453; Hairer, Nørsett & Wanner (1993), Table II.1.2 (left).
pub const TABLEAU: ButcherTableau = ButcherTableau::from_static(
    "rk4",
    4,
    4,
    &[
        0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
    ],
    &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    &[0.0, 0.5, 0.5, 1.0],
);
