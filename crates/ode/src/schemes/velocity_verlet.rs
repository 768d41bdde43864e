//! Velocity Verlet in its Taylor form: p' = p + h v + (h²/2) a(p); v' = v + (h/2)(a(p) + a(p')).
//!
//! The acceleration at the end of a step is reused at the start of the next: one evaluation per step.
//! Source: W. C. Swope, H. C. Andersen, P. H. Berens, K. R. Wilson, J. Chem. Phys. 76 (1982) 637–649.

/// Kebab-case name.
pub const NAME: &str = "velocity-verlet";
/// Global order.
pub const ORDER: u32 = 2;
