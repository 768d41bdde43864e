//! The trapezoidal rule (Crank–Nicolson), yₙ₊₁ = yₙ + h/2 (f(tₙ, yₙ) + f(tₙ₊₁, yₙ₊₁)): an explicit first
//! stage and one implicit stage, global order 2, A-stable with |R(iy)| = 1 (R(z) = (1 + z/2)/(1 − z/2)),
//! not L-stable (R(∞) = −1: stiff components flip sign every step instead of decaying).

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use crate::tableau::ButcherTableau;

/// The trapezoidal rule as the two-stage Lobatto IIIA method A = ((0, 0), (1/2, 1/2)), b = (1/2, 1/2),
/// c = (0, 1). Its last row of A equals b, so the last stage is the new state and its slope is the next
/// step's first stage (first same as last).
///
/// Source: Hairer & Wanner, Solving ODEs II (1996), Table IV.5.7 (Lobatto IIIA, s = 2); J. Crank & P.
/// Nicolson, Proc. Camb. Phil. Soc. 43 (1947) 50–67.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 2, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "trapezoid",
    family: Family::ImplicitRungeKutta,
    order: 2,
    adaptive: false,
    symplectic: false,
    summary: "trapezoidal rule (Crank-Nicolson): A-stable, not L-stable",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Implicit(TABLEAU),
};

/// Stage matrix A (row-major).
static A: [f64; 4] = [0.0, 0.0, 0.5, 0.5];
/// Weights b.
static B: [f64; 2] = [0.5, 0.5];
/// Nodes c.
static C: [f64; 2] = [0.0, 1.0];
