//! The seed's Riccati equation (`riccati`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `riccati` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "riccati",
    summary: "the seed's p' = t^2 p - 3p^2 + 7, p(0) = 1, to t = 2 (high-accuracy reference)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Riccati),
        t0: 0.0,
        y0: vec![1.0],
        t_end: 2.0,
        reference: Reference::Values {
            y: vec![2.243_430_042_927_730_7],
            source: "Taylor-series integration at 40 digits (mpmath.odefun), 2.24343004292773065882872797339",
        },
        components: vec!["p"],
        h_max: 0.1,
    }
}

/// The seed's Riccati equation p' = t²p − 3p² + 7 (no closed form; see the zoo reference).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Riccati;

impl ScalarRhs for Riccati {
    fn rhs_generic<S: Scalar>(&self, t: S, y: &[S], d: &mut [S]) {
        d[0] = t * t * y[0] - y[0] * y[0] * 3.0 + 7.0;
    }
}

impl Problem for Riccati {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = t * t - 6.0 * y[0];
        true
    }
}
