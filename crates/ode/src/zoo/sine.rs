//! u' = sin u, nonlinear with a closed form (`sine`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `sine` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "sine",
    summary: "u' = sin u, u0 = 1, u = 2 acot(e^-t cot(u0/2)) (exact, nonlinear)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Sine),
        t0: 0.0,
        y0: vec![1.0],
        t_end: 2.0,
        reference: Reference::Exact,
        components: vec!["u"],
        h_max: 0.2,
    }
}

/// u' = sin u, with u(t) = 2·atan(e^{t−t₀} tan(u₀/2)) = 2·acot(e^{−(t−t₀)} cot(u₀/2)) for |u₀| < π.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine;

impl ScalarRhs for Sine {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = y[0].sin();
    }
}

impl Problem for Sine {
    fn dim(&self) -> usize {
        1
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = y[0].cos();
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        if y0[0].abs() >= std::f64::consts::PI {
            return false;
        }
        out[0] = 2.0 * ((t - t0).exp() * (0.5 * y0[0]).tan()).atan();
        true
    }
}
