//! Yoshida's fourth-order composition of three leapfrog steps of lengths w₁h, w₀h, w₁h with
//! w₁ = 1/(2 − 2^{1/3}), w₀ = −2^{1/3}/(2 − 2^{1/3}) (so 2w₁ + w₀ = 1 and 2w₁³ + w₀³ = 0).
//!
//! Source: H. Yoshida, Phys. Lett. A 150 (1990) 262–268, eq. (4.4); also Forest & Ruth (1990).
//! The negative middle step makes it stable only for hω below about 1.57.

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use super::splitting::Splitting;

/// w₁ = 1/(2 − 2^{1/3}).
pub const W1: f64 = 1.351_207_191_959_657_8;
/// w₀ = −2^{1/3}/(2 − 2^{1/3}).
pub const W0: f64 = -1.702_414_383_919_315_3;

/// Kicks w₁/2, (w₁+w₀)/2, (w₀+w₁)/2, w₁/2 around drifts w₁, w₀, w₁ (adjacent half-kicks merged).
pub const YOSHIDA4: Splitting = Splitting {
    name: "yoshida4",
    order: 4,
    kicks: &KICKS,
    drifts: &DRIFTS,
};

static KICKS: [f64; 4] = [W1 / 2.0, (W1 + W0) / 2.0, (W0 + W1) / 2.0, W1 / 2.0];
static DRIFTS: [f64; 3] = [W1, W0, W1];

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: YOSHIDA4.name,
    family: Family::Verlet,
    order: YOSHIDA4.order,
    adaptive: false,
    symplectic: true,
    summary: "Yoshida's fourth-order composition of three leapfrog steps",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Splitting(YOSHIDA4),
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_match_their_definition() {
        let cbrt2 = 2f64.powf(1.0 / 3.0);
        assert!((W1 - 1.0 / (2.0 - cbrt2)).abs() < 1e-15);
        assert!((W0 + cbrt2 / (2.0 - cbrt2)).abs() < 1e-15);
        assert!((2.0 * W1 + W0 - 1.0).abs() < 1e-15);
        assert!((2.0 * W1.powi(3) + W0.powi(3)).abs() < 1e-14);
    }
}
