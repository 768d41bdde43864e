//! Symplectic Euler (semi-implicit Euler, kick then drift): v' = v + h a(p); p' = p + h v'.
//!
//! First order, but symplectic: its energy error stays bounded, unlike explicit Euler's.
//! Source: Hairer, Lubich & Wanner, Geometric Numerical Integration (2006), §I.1.2, eq. (1.9).

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use super::splitting::Splitting;

/// Kick 1, drift 1.
pub const SYMPLECTIC_EULER: Splitting = Splitting {
    name: "symplectic-euler",
    order: 1,
    kicks: &KICKS,
    drifts: &DRIFTS,
};

static KICKS: [f64; 1] = [1.0];
static DRIFTS: [f64; 1] = [1.0];

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: SYMPLECTIC_EULER.name,
    family: Family::Verlet,
    order: SYMPLECTIC_EULER.order,
    adaptive: false,
    symplectic: true,
    summary: "symplectic Euler: kick, then drift",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Splitting(SYMPLECTIC_EULER),
};
