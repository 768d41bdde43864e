//! Logistic growth, the seed's worked example (`logistic`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `logistic` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "logistic",
    summary: "the seed's worked example dy/dt = 6y - 0.007y^2, y0 = 10 (exact)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Logistic::SEED),
        t0: 0.0,
        y0: vec![10.0],
        t_end: 2.0,
        reference: Reference::Exact,
        components: vec!["y"],
        h_max: 0.05,
    }
}

/// Logistic growth y' = r y − a y², the seed's worked example with r = 6, a = 0.007.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Logistic {
    /// Growth rate r.
    pub r: f64,
    /// Crowding coefficient a (carrying capacity K = r/a).
    pub a: f64,
}

impl Logistic {
    /// The seed's coefficients.
    pub const SEED: Logistic = Logistic { r: 6.0, a: 0.007 };
    /// Carrying capacity K = r/a (the stable steady state).
    pub fn capacity(&self) -> f64 {
        self.r / self.a
    }
    /// Exact solution y(t) = K y₀ e^{rτ} / (K + y₀(e^{rτ} − 1)), τ = t − t₀.
    pub fn solution(&self, t0: f64, y0: f64, t: f64) -> f64 {
        let k = self.capacity();
        let e = (self.r * (t - t0)).exp();
        if e.is_infinite() {
            return k;
        }
        k * y0 * e / (k + y0 * (e - 1.0))
    }
}

impl ScalarRhs for Logistic {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[0] * self.r - y[0] * y[0] * self.a;
    }
}

impl Problem for Logistic {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = self.r - 2.0 * self.a * y[0];
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        out[0] = self.solution(t0, y0[0], t);
        true
    }
}
