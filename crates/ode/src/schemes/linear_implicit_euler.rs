//! The linearly implicit Euler method (Rosenbrock–Euler), the seed's implicit Euler: one Newton step of
//! backward Euler from yₙ, yₙ₊₁ = yₙ + h (I − hJ)⁻¹ f(tₙ, yₙ) with J = ∂f/∂y(tₙ, yₙ). Global order 1 for
//! any J (it is a W-method of order 1); on y' = λy it is backward Euler exactly, R(z) = 1/(1 − z).
//!
//! Time of evaluation: both J and f are taken at the start of the step, (tₙ, yₙ), as on the seed's slide.
//! For non-autonomous problems the ∂f/∂t term of the Rosenbrock form, h²(I − hJ)⁻¹∂f/∂t, is omitted: it
//! is O(h²) per step and so does not change the order 1 (it matters for Rosenbrock methods of order ≥ 2).

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use crate::tableau::ButcherTableau;

/// Kebab-case name.
pub const NAME: &str = "linear-implicit-euler";

/// Global order of convergence.
pub const ORDER: u32 = 1;

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: NAME,
    family: Family::Rosenbrock,
    order: ORDER,
    adaptive: false,
    symplectic: false,
    summary: "linearly implicit (Rosenbrock-) Euler: one linear solve per step, the seed's implicit Euler",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::LinearImplicitEuler,
};

/// The tableau whose stability function the scheme shares: on linear constant-coefficient problems the
/// single linear solve is exact, so the step equals backward Euler's, R(z) = 1/(1 − z).
///
/// Source: Hairer & Wanner, Solving ODEs II (1996), §IV.7, eq. (7.4) with s = 1, γ = 1 (the linearly
/// implicit Euler method).
pub static STABILITY_TABLEAU: ButcherTableau =
    ButcherTableau::from_static("linear-implicit-euler", 1, 1, &[1.0], &[1.0], &[1.0]);
