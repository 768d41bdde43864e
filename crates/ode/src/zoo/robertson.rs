//! Robertson's stiff chemical kinetics (`robertson`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `robertson` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "robertson",
    summary: "Robertson's stiff chemical kinetics (k = 0.04, 3e7, 1e4) from (1, 0, 0) to t = 40 (high-accuracy reference)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Robertson::STANDARD),
        t0: 0.0,
        y0: vec![1.0, 0.0, 0.0],
        t_end: 40.0,
        reference: Reference::Values {
            y: vec![
                0.715_827_068_719_406_9,
                9.185_534_764_557_768e-6,
                0.284_163_745_745_831,
            ],
            source: ROBERTSON_SOURCE,
        },
        components: vec!["y1", "y2", "y3"],
        h_max: 0.1,
    }
}

/// Source of the `robertson` reference values.
pub const ROBERTSON_SOURCE: &str = "SciPy 1.17.1 solve_ivp, Radau IIA (order 5), rtol = 1e-13, atol = 1e-22, \
    analytic Jacobian; BDF at the same tolerances agrees to 7e-13. The same computation to t = 1e11 gives \
    (2.08334014970049e-8, 8.33336077033149e-14, 0.999999979166526), the Test Set for IVP Solvers' reference \
    (Mazzia & Magherini, problem ROBER: 0.2083340149701255e-7, 0.8333360770334713e-13, 0.9999999791665050) \
    to 12 digits";

/// Robertson's chemical kinetics (H. H. Robertson, 1966), the classic stiff test (Hairer & Wanner, Solving
/// ODEs II, §IV.1, eq. (1.4); Test Set for IVP Solvers, problem ROBER):
///
/// y₁′ = −k₁y₁ + k₃y₂y₃, y₂′ = k₁y₁ − k₃y₂y₃ − k₂y₂², y₃′ = k₂y₂².
///
/// The sum y₁ + y₂ + y₃ is conserved (every linear one-step method conserves it too). The fast reaction
/// k₂ = 3e7 makes the Jacobian's eigenvalues reach about −1e4 while the solution varies on scales of 1 to 1e11.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robertson {
    /// Rate k₁ of y₁ → y₂.
    pub k1: f64,
    /// Rate k₂ of 2y₂ → y₂ + y₃.
    pub k2: f64,
    /// Rate k₃ of y₂ + y₃ → y₁ + y₃.
    pub k3: f64,
}

impl Robertson {
    /// k₁ = 0.04, k₂ = 3e7, k₃ = 1e4.
    pub const STANDARD: Robertson = Robertson {
        k1: 0.04,
        k2: 3e7,
        k3: 1e4,
    };
}

impl ScalarRhs for Robertson {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let fast = y[1] * y[1] * self.k2;
        let back = y[1] * y[2] * self.k3;
        d[0] = back - y[0] * self.k1;
        d[1] = y[0] * self.k1 - back - fast;
        d[2] = fast;
    }
}

impl Problem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let (k1, k2, k3) = (self.k1, self.k2, self.k3);
        // Column-major: column 0 = ∂f/∂y₁, 1 = ∂f/∂y₂, 2 = ∂f/∂y₃.
        j.copy_from_slice(&[
            -k1,
            k1,
            0.0,
            k3 * y[2],
            -k3 * y[2] - 2.0 * k2 * y[1],
            2.0 * k2 * y[1],
            k3 * y[1],
            -k3 * y[1],
            0.0,
        ]);
        true
    }
}
