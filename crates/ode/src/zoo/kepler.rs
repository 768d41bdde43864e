//! Kepler's two-body orbit (`kepler`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs, SecondOrder};

/// The `kepler` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "kepler",
    summary: "Kepler two-body orbit, eccentricity 0.5, from pericentre (exact via Kepler's equation)",
    build: entry,
};

fn entry() -> ZooEntry {
    let k = Kepler { e: 0.5 };
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        y0: k.state_at(0.0).to_vec(),
        problem: Box::new(k),
        t0: 0.0,
        t_end: 5.0,
        reference: Reference::Exact,
        components: vec!["x", "y", "vx", "vy"],
        h_max: 0.05,
    }
}

/// Kepler's two-body problem q'' = −q/|q|³ (GM = 1, semi-major axis 1, period 2π), started at pericentre
/// q = (1 − e, 0), v = (0, √((1+e)/(1−e))).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kepler {
    /// Eccentricity e ∈ [0, 1).
    pub e: f64,
}

impl Kepler {
    /// The exact state at time t from pericentre at t = 0: solve E − e sin E = t by Newton's method, then
    /// q = (cos E − e, √(1−e²) sin E), v = (−sin E, √(1−e²) cos E)/(1 − e cos E).
    pub fn state_at(&self, t: f64) -> [f64; 4] {
        let e = self.e;
        let m = t.rem_euclid(2.0 * std::f64::consts::PI);
        let mut big_e = if e < 0.8 { m } else { std::f64::consts::PI };
        for _ in 0..100 {
            let f = big_e - e * big_e.sin() - m;
            let d = f / (1.0 - e * big_e.cos());
            big_e -= d;
            if d.abs() < 1e-16 {
                break;
            }
        }
        let (s, c) = big_e.sin_cos();
        let r = (1.0 - e * e).sqrt();
        let den = 1.0 - e * c;
        [c - e, r * s, -s / den, r * c / den]
    }

    /// Energy −1/(2a) = −1/2 for every orbit of this family; the Hamiltonian |v|²/2 − 1/|q|.
    pub fn energy(y: &[f64]) -> f64 {
        0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0] * y[0] + y[1] * y[1]).sqrt()
    }
}

impl ScalarRhs for Kepler {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        d[0] = y[2];
        d[1] = y[3];
        d[2] = -(y[0] / r3);
        d[3] = -(y[1] / r3);
    }
}

impl SecondOrder for Kepler {
    fn positions(&self) -> usize {
        2
    }
    fn acceleration(&self, _t: f64, p: &[f64], _v: &[f64], a: &mut [f64]) {
        let r2 = p[0] * p[0] + p[1] * p[1];
        let r3 = r2 * r2.sqrt();
        a[0] = -p[0] / r3;
        a[1] = -p[1] / r3;
    }
}

impl Problem for Kepler {
    fn dim(&self) -> usize {
        4
    }
    scalar_rhs!();
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        // Known in closed form only along this orbit: check that (t0, y0) lies on it.
        let s0 = self.state_at(t0);
        if s0.iter().zip(y0).any(|(a, b)| (a - b).abs() > 1e-12) {
            return false;
        }
        out.copy_from_slice(&self.state_at(t));
        true
    }
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}
