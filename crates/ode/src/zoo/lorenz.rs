//! The Lorenz system (`lorenz`).

use super::{Reference, ZooEntry, ZooInfo, ZooParam, ZooParams};
use crate::problem::{Problem, Scalar, ScalarRhs};

/// The `lorenz` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "lorenz",
    summary: "Lorenz system (10, 28, 8/3) from (1, 1, 1) to t = 2 (high-accuracy reference)",
    build: entry,
};

/// The `lorenz` constants σ, ρ, β, settable by name.
pub(super) const PARAMS: ZooParams = ZooParams {
    problem: INFO.name,
    params: &[
        ZooParam {
            name: "sigma",
            default: Lorenz::CLASSIC.sigma,
        },
        ZooParam {
            name: "rho",
            default: Lorenz::CLASSIC.rho,
        },
        ZooParam {
            name: "beta",
            default: Lorenz::CLASSIC.beta,
        },
    ],
    build: |v| {
        Box::new(Lorenz {
            sigma: v[0],
            rho: v[1],
            beta: v[2],
        })
    },
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Lorenz::CLASSIC),
        t0: 0.0,
        y0: vec![1.0, 1.0, 1.0],
        t_end: 2.0,
        reference: Reference::Values {
            y: vec![
                -8.173_499_932_242_25,
                -9.562_023_686_798_8,
                24.620_702_049_679_666,
            ],
            source: "Taylor-series integration at 40 digits (mpmath.odefun): -8.17349993224224961295, -9.56202368679879946236, 24.6207020496796656574",
        },
        components: vec!["x", "y", "z"],
        h_max: 0.01,
    }
}

/// The Lorenz system x' = σ(y − x), y' = x(ρ − z) − y, z' = xy − βz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz {
    /// σ.
    pub sigma: f64,
    /// ρ.
    pub rho: f64,
    /// β.
    pub beta: f64,
}

impl Lorenz {
    /// σ = 10, ρ = 28, β = 8/3.
    pub const CLASSIC: Lorenz = Lorenz {
        sigma: 10.0,
        rho: 28.0,
        beta: 8.0 / 3.0,
    };
}

impl ScalarRhs for Lorenz {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        d[0] = (y[1] - y[0]) * self.sigma;
        d[1] = y[0] * (-y[2] + self.rho) - y[1];
        d[2] = y[0] * y[1] - y[2] * self.beta;
    }
}

impl Problem for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let (s, r, b) = (self.sigma, self.rho, self.beta);
        // Column-major: column 0 = ∂f/∂x, 1 = ∂f/∂y, 2 = ∂f/∂z.
        j.copy_from_slice(&[-s, r - y[2], y[1], s, -1.0, y[0], 0.0, -y[0], -b]);
        true
    }
}
