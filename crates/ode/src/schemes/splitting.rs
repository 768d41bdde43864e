//! Kick–drift splitting coefficients for p'' = a(t, p): the family of leapfrog, symplectic Euler and
//! Yoshida's composition. One generic loop ([`crate::solver::SplittingSolver`]) runs them all.

/// A splitting method K(b₀) D(a₀) K(b₁) D(a₁) … D(aₘ₋₁) [K(bₘ)]: a kick K(b) is v += b·h·a(t, p), a drift
/// D(a) is p += a·h·v. `kicks` has m or m + 1 entries, `drifts` has m; Σ drifts = Σ kicks = 1 for
/// consistency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Splitting {
    /// Kebab-case name.
    pub name: &'static str,
    /// Global order.
    pub order: u32,
    /// Kick coefficients bᵢ.
    pub kicks: &'static [f64],
    /// Drift coefficients aᵢ.
    pub drifts: &'static [f64],
}
