//! The underdamped oscillator (`damped`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs, SecondOrder};

/// The `damped` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "damped",
    summary: "damped oscillator q'' = -q - 0.2 q' (zeta = 0.1), (1, 0) (exact, linear)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Damped {
            omega: 1.0,
            zeta: 0.1,
        }),
        t0: 0.0,
        y0: vec![1.0, 0.0],
        t_end: 10.0,
        reference: Reference::Exact,
        components: vec!["q", "v"],
        h_max: 0.1,
    }
}

/// Underdamped oscillator q'' = −ω²q − 2ζω q' (0 < ζ < 1), state (q, v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damped {
    /// Natural frequency ω.
    pub omega: f64,
    /// Damping ratio ζ ∈ (0, 1).
    pub zeta: f64,
}

impl ScalarRhs for Damped {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[1];
        d[1] = -(y[0] * (self.omega * self.omega)) - y[1] * (2.0 * self.zeta * self.omega);
    }
}

impl SecondOrder for Damped {
    fn positions(&self) -> usize {
        1
    }
    fn acceleration(&self, _t: f64, p: &[f64], v: &[f64], a: &mut [f64]) {
        a[0] = -self.omega * self.omega * p[0] - 2.0 * self.zeta * self.omega * v[0];
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
}

impl Problem for Damped {
    fn dim(&self) -> usize {
        2
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let w = self.omega;
        j.copy_from_slice(&[0.0, -w * w, 1.0, -2.0 * self.zeta * w]);
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        if !(self.zeta > 0.0 && self.zeta < 1.0) {
            return false;
        }
        let (w, z) = (self.omega, self.zeta);
        let wd = w * (1.0 - z * z).sqrt();
        let tau = t - t0;
        let a = y0[0];
        let b = (y0[1] + z * w * a) / wd;
        let e = (-z * w * tau).exp();
        let (s, c) = (wd * tau).sin_cos();
        out[0] = e * (a * c + b * s);
        out[1] = e * ((-z * w * a + wd * b) * c + (-z * w * b - wd * a) * s);
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}
