//! The harmonic oscillator (`harmonic`).

use super::{Reference, ZooEntry, ZooInfo, ZooParam, ZooParams};
use crate::problem::{Problem, Scalar, ScalarRhs, SecondOrder};

/// The `harmonic` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "harmonic",
    summary: "harmonic oscillator q'' = -q, (q, v) = (1, 0) (exact, linear)",
    build: entry,
};

/// The `harmonic` constant ω, settable by name.
pub(super) const PARAMS: ZooParams = ZooParams {
    problem: INFO.name,
    params: &[ZooParam {
        name: "omega",
        default: 1.0,
    }],
    build: |v| Box::new(Harmonic { omega: v[0] }),
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Harmonic { omega: 1.0 }),
        t0: 0.0,
        y0: vec![1.0, 0.0],
        t_end: 10.0,
        reference: Reference::Exact,
        components: vec!["q", "v"],
        h_max: 0.1,
    }
}

/// Harmonic oscillator q'' = −ω²q, state (q, v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Angular frequency ω.
    pub omega: f64,
}

impl ScalarRhs for Harmonic {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[1];
        d[1] = -(y[0] * (self.omega * self.omega));
    }
}

impl SecondOrder for Harmonic {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        a[0] = -self.omega * self.omega * p[0];
    }
}

impl Problem for Harmonic {
    fn dim(&self) -> usize {
        2
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        // Column-major [[0, 1], [−ω², 0]].
        j.copy_from_slice(&[0.0, -self.omega * self.omega, 1.0, 0.0]);
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        let w = self.omega;
        let (s, c) = (w * (t - t0)).sin_cos();
        out[0] = y0[0] * c + y0[1] / w * s;
        out[1] = -y0[0] * w * s + y0[1] * c;
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}
