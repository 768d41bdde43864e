//! Leapfrog in kick–drift–kick form: v½ = v + (h/2) a(p); p' = p + h v½; v' = v½ + (h/2) a(p').
//!
//! Algebraically the same map as velocity Verlet (it is that method written as a splitting); it differs only
//! in rounding. With the last kick's acceleration reused by the next step's first kick, it costs one
//! acceleration evaluation per step. Source: Hairer, Lubich & Wanner, Geometric Numerical Integration
//! (2006), §I.1.4, eq. (1.17).

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use super::splitting::Splitting;

/// Kick ½, drift 1, kick ½.
pub const LEAPFROG: Splitting = Splitting {
    name: "leapfrog",
    order: 2,
    kicks: &KICKS,
    drifts: &DRIFTS,
};

static KICKS: [f64; 2] = [0.5, 0.5];
static DRIFTS: [f64; 1] = [1.0];

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: LEAPFROG.name,
    family: Family::Verlet,
    order: LEAPFROG.order,
    adaptive: false,
    symplectic: true,
    summary: "leapfrog (kick-drift-kick): velocity Verlet as a splitting",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Splitting(LEAPFROG),
};
