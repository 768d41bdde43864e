//! Position (Störmer) Verlet, the seed's form: p(t+h) = 2p(t) − p(t−h) + h² a(t, p(t)).
//!
//! Start-up: p(t₀+h) = p₀ + h v₀ + (h²/2) a₀ (Taylor), since p(t₀−h) is unknown. With a step h after a
//! step h′ the recurrence is p₊ = p + (h/h′)(p − p₋) + h(h + h′)/2 · a, which lets the driver shorten the
//! last step. The velocity is the seed's central difference v(t) = (p(t+h) − p(t−h))/2h; substituting the
//! recurrence shows it equals (p(t) − p(t−h))/h + (h/2) a(t), so it is available at t without looking ahead.
//! Source: Hairer, Lubich & Wanner, Geometric Numerical Integration (2006), §I.1.4, eq. (1.15)–(1.16).

use super::Scheme;
use super::registry::{Family, SchemeInfo};

/// Kebab-case name.
pub const NAME: &str = "verlet";
/// Global order.
pub const ORDER: u32 = 2;

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: NAME,
    family: Family::Verlet,
    order: ORDER,
    adaptive: false,
    symplectic: true,
    summary: "position (Stormer) Verlet for p'' = a(t, p), the seed's form",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Verlet,
};
