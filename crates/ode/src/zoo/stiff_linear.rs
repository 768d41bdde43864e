//! A 7×7 stiff linear system with a closed-form exponential (`stiff-linear`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};
use crate::{Error, Result};

/// The `stiff-linear` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "stiff-linear",
    summary: "y' = A y, A = Q diag(-1, -10, ..., -1e6) Q with a Householder Q (7x7, full, exact via exp(At))",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(StiffLinear::standard()),
        t0: 0.0,
        y0: vec![1.0; StiffLinear::STANDARD_DIM],
        t_end: 1.0,
        reference: Reference::Exact,
        components: vec!["y1", "y2", "y3", "y4", "y5", "y6", "y7"],
        h_max: 1e-6,
    }
}

/// A stiff linear system y′ = A y with A = Q D Q, D = diag(λ₁, …, λₙ) and Q = I − 2vvᵀ a Householder
/// reflection (symmetric and orthogonal, so A is full and symmetric and exp(At) = Q exp(Dt) Q exactly).
/// The standard system has n = 7 and λₖ = −10^k, k = 0, …, 6: a stiffness ratio of 1e6.
#[derive(Debug, Clone, PartialEq)]
pub struct StiffLinear {
    lambda: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
}

impl StiffLinear {
    /// Dimension of [`StiffLinear::standard`].
    pub const STANDARD_DIM: usize = 7;

    /// Eigenvalues −1, −10, …, −1e6 and v ∝ (1, 2, …, 7).
    pub fn standard() -> Self {
        let lambda = (0..Self::STANDARD_DIM)
            .map(|k| -(10f64.powi(k as i32)))
            .collect();
        let v = (1..=Self::STANDARD_DIM).map(|k| k as f64).collect();
        Self::new(lambda, v).expect("valid")
    }

    /// A system with eigenvalues `lambda` and the reflection through the plane normal to `v` (same length,
    /// finite, v ≠ 0; the eigenvalues may be any finite reals).
    pub fn new(lambda: Vec<f64>, v: Vec<f64>) -> Result<Self> {
        let n = lambda.len();
        let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n == 0
            || v.len() != n
            || !(nv.is_finite() && nv > 0.0)
            || lambda.iter().any(|l| !l.is_finite())
        {
            return Err(Error::invalid(format!(
                "StiffLinear::new needs n >= 1 finite eigenvalues and a non-zero finite vector v of the same \
                 length (got {} eigenvalues, {} entries of v)",
                n,
                v.len()
            )));
        }
        let u: Vec<f64> = v.iter().map(|x| x / nv).collect();
        // Row-major n×n.
        let mut q = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                q[i * n + j] = if i == j { 1.0 } else { 0.0 } - 2.0 * u[i] * u[j];
            }
        }
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n)
                    .map(|k| q[i * n + k] * lambda[k] * q[k * n + j])
                    .sum();
            }
        }
        Ok(Self { lambda, q, a })
    }

    /// The eigenvalues λₖ.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.lambda
    }

    /// Coordinates of y in the eigenbasis, Q y (Q is its own inverse); each evolves as e^{λₖt}.
    pub fn modal_into(&self, y: &[f64], out: &mut [f64]) {
        let n = self.lambda.len();
        for i in 0..n {
            out[i] = (0..n).map(|k| self.q[i * n + k] * y[k]).sum();
        }
    }

    /// Entry (i, j) of A.
    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.lambda.len() + j]
    }
}

impl ScalarRhs for StiffLinear {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        let n = self.lambda.len();
        for i in 0..n {
            let row = &self.a[i * n..(i + 1) * n];
            let mut acc = y[0] * row[0];
            for j in 1..n {
                acc += y[j] * row[j];
            }
            d[i] = acc;
        }
    }
}

impl Problem for StiffLinear {
    fn dim(&self) -> usize {
        self.lambda.len()
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let n = self.lambda.len();
        for c in 0..n {
            for r in 0..n {
                j[r + n * c] = self.a[r * n + c];
            }
        }
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        let n = self.lambda.len();
        let tau = t - t0;
        // out = Q exp(D τ) Q y0, summed in the eigenbasis so that the fast modes underflow cleanly to 0.
        for i in 0..n {
            out[i] = 0.0;
        }
        for k in 0..n {
            let mk: f64 = (0..n).map(|j| self.q[k * n + j] * y0[j]).sum();
            let c = mk * (self.lambda[k] * tau).exp();
            for i in 0..n {
                out[i] += self.q[i * n + k] * c;
            }
        }
        true
    }
}
