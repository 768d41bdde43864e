//! Linear decay p' = λp, the seed's (`decay`).

use super::{Reference, ZooEntry, ZooInfo, ZooParam, ZooParams};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `decay` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "decay",
    summary: "the seed's p' = -10p, p0 = 1 (exact, linear)",
    build: entry,
};

/// The `decay` rate λ, settable by name.
pub(super) const PARAMS: ZooParams = ZooParams {
    problem: INFO.name,
    params: &[ZooParam {
        name: "lambda",
        default: -10.0,
    }],
    build: |v| Box::new(Decay { lambda: v[0] }),
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Decay { lambda: -10.0 }),
        t0: 0.0,
        y0: vec![1.0],
        t_end: 1.0,
        reference: Reference::Exact,
        components: vec!["p"],
        h_max: 0.05,
    }
}

/// Linear decay p' = λp (the seed's λ = −10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// The rate λ.
    pub lambda: f64,
}

impl ScalarRhs for Decay {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[0] * self.lambda;
    }
}

impl Problem for Decay {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j[0] = self.lambda;
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        out[0] = y0[0] * (self.lambda * (t - t0)).exp();
        true
    }
}
