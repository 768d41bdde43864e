//! Explicit Euler, yₙ₊₁ = yₙ + h f(tₙ, yₙ): one stage, global order 1 (local error O(h²)).

use super::Scheme;
use super::registry::{Family, FastPath, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Explicit Euler, yₙ₊₁ = yₙ + h f(tₙ, yₙ): one stage, global order 1 (local error O(h²)).
///
/// Source: L. Euler, Institutiones calculi integralis (1768); Hairer, Nørsett & Wanner, Solving ODEs I (1993), §II.1.
pub const TABLEAU: ButcherTableau =
    ButcherTableau::from_static(INFO.name, INFO.order, 1, &A, &B, &C).built_in(&INFO);

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "euler",
    family: Family::ExplicitRungeKutta,
    order: 1,
    adaptive: false,
    symplectic: false,
    summary: "explicit Euler: one slope per step",
    stiffness_bound: None,
    fast: Some(FastPath::Euler),
    build: || Scheme::ExplicitRk(TABLEAU),
};

/// Stage matrix A (1×1, row-major).
#[rustfmt::skip]
static A: [f64; 1] = [
    0.0,
];
/// Weights b.
static B: [f64; 1] = [1.0];
/// Nodes c.
static C: [f64; 1] = [0.0];

crate::tableau::const_tableau!(1);
