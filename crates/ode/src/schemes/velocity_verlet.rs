//! Velocity Verlet in its Taylor form: p' = p + h v + (h²/2) a(p); v' = v + (h/2)(a(p) + a(p')).
//!
//! The acceleration at the end of a step is reused at the start of the next: one evaluation per step.
//! Source: W. C. Swope, H. C. Andersen, P. H. Berens, K. R. Wilson, J. Chem. Phys. 76 (1982) 637–649.

use super::Scheme;
use super::registry::{Family, SchemeInfo};

/// Kebab-case name.
pub const NAME: &str = "velocity-verlet";
/// Global order.
pub const ORDER: u32 = 2;

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: NAME,
    family: Family::Verlet,
    order: ORDER,
    adaptive: false,
    symplectic: true,
    summary: "velocity Verlet: one acceleration per step",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::VelocityVerlet,
};
