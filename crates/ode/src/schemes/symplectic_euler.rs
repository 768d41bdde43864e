//! Symplectic Euler (semi-implicit Euler, kick then drift): v' = v + h a(p); p' = p + h v'.
//!
//! First order, but symplectic: its energy error stays bounded, unlike explicit Euler's.
//! Source: Hairer, Lubich & Wanner, Geometric Numerical Integration (2006), §I.1.2, eq. (1.9).

use super::splitting::Splitting;

/// Kick 1, drift 1.
pub const SYMPLECTIC_EULER: Splitting = Splitting {
    name: "symplectic-euler",
    order: 1,
    kicks: &[1.0],
    drifts: &[1.0],
};
