//! A full 3×3 linear system with a closed-form exponential (`linear`).

use super::{Reference, ZooEntry, ZooInfo};
use crate::problem::{Problem, Scalar, ScalarRhs};
use crate::{Error, Result};

/// The `linear` row of the zoo registry.
pub(super) const INFO: ZooInfo = ZooInfo {
    name: "linear",
    summary: "y' = A y with a full 3x3 A = Q B Q (rotation-decay block and a decay, Householder Q): exact via exp(At)",
    build: entry,
};

fn entry() -> ZooEntry {
    ZooEntry {
        name: INFO.name,
        summary: INFO.summary,
        problem: Box::new(Linear::standard()),
        t0: 0.0,
        y0: vec![1.0, 0.0, 1.0],
        t_end: 3.0,
        reference: Reference::Exact,
        components: vec!["y1", "y2", "y3"],
        h_max: 0.1,
    }
}

/// y' = A y with A = Q B Q, B = [[α, β, 0], [−β, α, 0], [0, 0, γ]] and Q = I − 2vvᵀ a Householder
/// reflection (so A is full but exp(At) = Q exp(Bt) Q is known in closed form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    alpha: f64,
    beta: f64,
    gamma: f64,
    q: [[f64; 3]; 3],
    a: [[f64; 3]; 3],
}

impl Linear {
    /// The zoo's standard system: α = −0.5, β = 2, γ = −1, v = (1, 2, 2)/3.
    pub fn standard() -> Self {
        Self::new(-0.5, 2.0, -1.0, [1.0, 2.0, 2.0]).expect("valid")
    }

    /// A system with eigenvalues α ± iβ and γ, rotated by the reflection through the plane normal to `v`.
    pub fn new(alpha: f64, beta: f64, gamma: f64, v: [f64; 3]) -> Result<Self> {
        let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(nv.is_finite() && nv > 0.0 && [alpha, beta, gamma].iter().all(|x| x.is_finite())) {
            return Err(Error::invalid(
                "Linear::new needs finite coefficients and a non-zero vector v",
            ));
        }
        let u = [v[0] / nv, v[1] / nv, v[2] / nv];
        let mut q = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                q[i][j] = if i == j { 1.0 } else { 0.0 } - 2.0 * u[i] * u[j];
            }
        }
        let b = [[alpha, beta, 0.0], [-beta, alpha, 0.0], [0.0, 0.0, gamma]];
        let a = mat_mul(&mat_mul(&q, &b), &q);
        Ok(Self {
            alpha,
            beta,
            gamma,
            q,
            a,
        })
    }

    /// The matrix A.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        self.a
    }

    /// exp(A t) in closed form.
    pub fn exp(&self, t: f64) -> [[f64; 3]; 3] {
        let e = (self.alpha * t).exp();
        let (s, c) = (self.beta * t).sin_cos();
        let eb = [
            [e * c, e * s, 0.0],
            [-e * s, e * c, 0.0],
            [0.0, 0.0, (self.gamma * t).exp()],
        ];
        mat_mul(&mat_mul(&self.q, &eb), &self.q)
    }
}

fn mat_mul(x: &[[f64; 3]; 3], y: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| x[i][k] * y[k][j]).sum();
        }
    }
    r
}

impl ScalarRhs for Linear {
    fn rhs_generic<S: Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
        for i in 0..3 {
            d[i] = y[0] * self.a[i][0] + y[1] * self.a[i][1] + y[2] * self.a[i][2];
        }
    }
}

impl Problem for Linear {
    fn dim(&self) -> usize {
        3
    }
    scalar_rhs!();
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        for c in 0..3 {
            for r in 0..3 {
                j[r + 3 * c] = self.a[r][c];
            }
        }
        true
    }
    fn exact(&self, t0: f64, y0: &[f64], t: f64, out: &mut [f64]) -> bool {
        let m = self.exp(t - t0);
        for i in 0..3 {
            out[i] = (0..3).map(|k| m[i][k] * y0[k]).sum();
        }
        true
    }
}
