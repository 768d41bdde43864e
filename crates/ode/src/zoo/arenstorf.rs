//! Arenstorf's periodic orbit of the restricted three-body problem (`arenstorf`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs, SecondOrder};

/// The `arenstorf` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "arenstorf",
    summary: "Arenstorf's periodic orbit of the restricted three-body problem, one period",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Arenstorf::HAIRER),
        t0: 0.0,
        y0: Arenstorf::Y0.to_vec(),
        t_end: Arenstorf::PERIOD,
        reference: Reference::Values {
            y: Arenstorf::Y0.to_vec(),
            source: "periodic: y(T) = y(0), T = 17.0652165601579625588917206249 (Hairer, Nørsett & Wanner, Solving ODEs I, §II.0)",
        },
        components: vec!["y1", "y2", "y1'", "y2'"],
        h_max: 1e-3,
    }
}

/// Arenstorf orbit of the restricted three-body problem (Hairer, Nørsett & Wanner, Solving ODEs I, eq.
/// (0.1)), state (y₁, y₂, y₁′, y₂′) in the rotating frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arenstorf {
    /// Mass ratio μ.
    pub mu: f64,
}

impl Arenstorf {
    /// Hairer's μ = 0.012277471.
    pub const HAIRER: Arenstorf = Arenstorf { mu: 0.012_277_471 };
    /// Initial state of the periodic orbit.
    pub const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];
    /// Period T = 17.0652165601579625588917206249.
    pub const PERIOD: f64 = 17.065_216_560_157_963;
}

impl ScalarRhs for Arenstorf {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let mu = self.mu;
        let mup = 1.0 - mu;
        let a = y[0] + mu;
        let b = y[0] - mup;
        let r1 = a * a + y[1] * y[1];
        let r2 = b * b + y[1] * y[1];
        let d1 = r1 * r1.sqrt();
        let d2 = r2 * r2.sqrt();
        d[0] = y[2];
        d[1] = y[3];
        d[2] = y[0] + y[3] * 2.0 - a * mup / d1 - b * mu / d2;
        d[3] = y[1] - y[2] * 2.0 - y[1] * mup / d1 - y[1] * mu / d2;
    }
}

impl SecondOrder for Arenstorf {
    fn positions(&self) -> usize {
        2
    }
    fn acceleration(&self, t: f64, p: &[f64], v: &[f64], acc: &mut [f64]) {
        let y = [p[0], p[1], v[0], v[1]];
        let mut d = [0.0; 4];
        self.rhs_generic(t, &y, &mut d);
        acc.copy_from_slice(&d[2..]);
    }
    fn velocity_dependent(&self) -> bool {
        true
    }
}

impl Problem for Arenstorf {
    fn dim(&self) -> usize {
        4
    }
    scalar_rhs!();
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        Some(self)
    }
}
