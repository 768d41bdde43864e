//! HIRES, the Test Set's plant-physiology problem (`hires`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `hires` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "hires",
    summary: "HIRES, plant physiology (Schäfer 1975): 8 species, stiff, from the Test Set's y0 to t = 321.8122 (Test Set reference)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Hires),
        t0: 0.0,
        y0: vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057],
        t_end: 321.8122,
        reference: Reference::Values {
            y: HIRES_REFERENCE.to_vec(),
            source: HIRES_SOURCE,
        },
        components: vec!["y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8"],
        h_max: 10.0,
    }
}

/// HIRES ("High Irradiance RESponse"), a plant-physiology model of Schäfer (1975) in the Test Set for IVP
/// Solvers (Mazzia and Magherini, release 2.4, problem HIRES): eight linear-plus-one-bilinear reactions,
/// stiff (Jacobian eigenvalues down to about −2e2 plus the fast bilinear term 280·y₆y₈).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hires;

/// The Test Set's reference at t = 321.8122 (computed there with RADAU5 in quadruple precision,
/// rtol = atol = 1.1e-18).
pub const HIRES_REFERENCE: [f64; 8] = [
    0.737_131_257_332_566_8e-3,
    0.144_248_572_631_618_5e-3,
    0.588_872_974_096_757_5e-4,
    0.117_565_134_328_314_9e-2,
    0.238_635_619_883_133_1e-2,
    0.623_896_825_274_279_6e-2,
    0.284_999_839_518_576_9e-2,
    0.285_000_160_481_423_1e-2,
];

/// Where [`HIRES_REFERENCE`] comes from.
pub const HIRES_SOURCE: &str = "Test Set for IVP Solvers (Mazzia, Magherini; Bari), problem HIRES, \
    reference solution at t = 321.8122 (RADAU5 in extended precision, rtol = atol = 1.1e-18)";

impl ScalarRhs for Hires {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let r = y[5] * y[7] * 280.0;
        d[0] = y[0] * -1.71 + y[1] * 0.43 + y[2] * 8.32 + 0.0007;
        d[1] = y[0] * 1.71 - y[1] * 8.75;
        d[2] = y[2] * -10.03 + y[3] * 0.43 + y[4] * 0.035;
        d[3] = y[1] * 8.32 + y[2] * 1.71 - y[3] * 1.12;
        d[4] = y[4] * -1.745 + (y[5] + y[6]) * 0.43;
        d[5] = -r + y[3] * 0.69 + y[4] * 1.71 - y[5] * 0.43 + y[6] * 0.69;
        d[6] = r - y[6] * 1.81;
        d[7] = -d[6];
    }
}

impl Problem for Hires {
    fn dim(&self) -> usize {
        8
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j.fill(0.0);
        // Column-major: j[i + 8 * k] = ∂fᵢ/∂yₖ.
        let mut set = |i: usize, k: usize, v: f64| j[i + 8 * k] = v;
        set(0, 0, -1.71);
        set(0, 1, 0.43);
        set(0, 2, 8.32);
        set(1, 0, 1.71);
        set(1, 1, -8.75);
        set(2, 2, -10.03);
        set(2, 3, 0.43);
        set(2, 4, 0.035);
        set(3, 1, 8.32);
        set(3, 2, 1.71);
        set(3, 3, -1.12);
        set(4, 4, -1.745);
        set(4, 5, 0.43);
        set(4, 6, 0.43);
        set(5, 3, 0.69);
        set(5, 4, 1.71);
        set(5, 5, -0.43 - 280.0 * y[7]);
        set(5, 6, 0.69);
        set(5, 7, -280.0 * y[5]);
        set(6, 5, 280.0 * y[7]);
        set(6, 6, -1.81);
        set(6, 7, 280.0 * y[5]);
        set(7, 5, -280.0 * y[7]);
        set(7, 6, 1.81);
        set(7, 7, -280.0 * y[5]);
        true
    }
}
