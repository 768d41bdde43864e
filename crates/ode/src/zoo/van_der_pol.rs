//! The van der Pol oscillator, unscaled μ = 1000 (`van-der-pol`).

use super::{Reference, ZooEntry, ZooInfo, ZooParam, ZooParams};
use crate::problem::{Problem, Scalar, ScalarRhs, SecondOrder};

/// The `van-der-pol` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "van-der-pol",
    summary: "van der Pol oscillator, unscaled mu = 1000, from (2, 0) to t = 500 along the slow manifold (stiff; high-accuracy reference)",
    build: entry,
};

/// The `van-der-pol` constant μ, settable by name.
pub(super) const PARAMS: ZooParams = ZooParams {
    problem: INFO.name,
    params: &[ZooParam {
        name: "mu",
        default: VanDerPol::STIFF.mu,
    }],
    build: |v| Box::new(VanDerPol { mu: v[0] }),
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(VanDerPol::STIFF),
        t0: 0.0,
        y0: vec![2.0, 0.0],
        t_end: 500.0,
        reference: Reference::Values {
            y: vec![1.596_768_951_052_660_4, -1.030_391_187_839_358_7e-3],
            source: VAN_DER_POL_SOURCE,
        },
        components: vec!["y1", "y2"],
        h_max: 10.0,
    }
}

/// Source of the `van-der-pol` reference values.
pub const VAN_DER_POL_SOURCE: &str = "SciPy 1.17.1 solve_ivp, Radau IIA (order 5), rtol = 1e-13 and 1e-12 \
    (agreeing to 2e-15), atol = 1e-16, analytic Jacobian. The Test Set's VDPOL is the scaled form \
    (epsilon = 1e-6, t in [0, 2]), so its values do not apply to the unscaled mu = 1000 used here";

/// The van der Pol oscillator in its unscaled form q″ = μ(1 − q²)q′ − q, state (q, q′). For large μ it is a
/// relaxation oscillation: slow drifts along q′ ≈ q/(μ(1 − q²)) with Jacobian eigenvalue ≈ −μ(q² − 1),
/// separated by jumps lasting O(1/μ); from (2, 0) the first jump comes at t ≈ μ(3/2 − ln 2) ≈ 807 for μ = 1000.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VanDerPol {
    /// The damping parameter μ (> 0 stiff for large values).
    pub mu: f64,
}

impl VanDerPol {
    /// μ = 1000.
    pub const STIFF: VanDerPol = VanDerPol { mu: 1e3 };
}

impl ScalarRhs for VanDerPol {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[1];
        d[1] = (-(y[0] * y[0]) + 1.0) * y[1] * self.mu - y[0];
    }
}

impl SecondOrder for VanDerPol {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], v: &[f64], a: &mut [f64]) {
        a[0] = self.mu * (1.0 - p[0] * p[0]) * v[0] - p[0];
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
}

impl Problem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let mu = self.mu;
        j.copy_from_slice(&[
            0.0,
            -2.0 * mu * y[0] * y[1] - 1.0,
            1.0,
            mu * (1.0 - y[0] * y[0]),
        ]);
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}
