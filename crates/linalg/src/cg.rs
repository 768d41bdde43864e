//! Block-Jacobi preconditioned conjugate gradients on a [`BlockSparse3`] ([`BlockJacobiCg`]).

use super::BlockSparse3;

/// Why [`BlockJacobiCg::solve`] stopped without an answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CgError {
    /// A search direction p had pᵀAp ≤ 0: A is not positive definite.
    NotPositiveDefinite {
        /// The iteration (from 0) where it happened.
        iteration: usize,
    },
    /// A diagonal block could not be inverted (singular or not finite).
    SingularPreconditioner {
        /// The block row.
        block: usize,
    },
    /// The residual did not fall below the tolerance within the iteration limit.
    DidNotConverge {
        /// Iterations done.
        iterations: usize,
        /// ‖r‖/‖b‖ reached.
        relative_residual: f64,
    },
}

impl std::fmt::Display for CgError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CgError::NotPositiveDefinite { iteration } => write!(
                f,
                "conjugate gradients: matrix not positive definite (pᵀAp ≤ 0 at iteration {iteration})"
            ),
            CgError::SingularPreconditioner { block } => {
                write!(f, "conjugate gradients: diagonal block {block} is singular")
            }
            CgError::DidNotConverge {
                iterations,
                relative_residual,
            } => write!(
                f,
                "conjugate gradients: relative residual {relative_residual:e} after {iterations} iterations"
            ),
        }
    }
}

impl std::error::Error for CgError {}

/// A converged conjugate-gradient solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgReport {
    /// Iterations done (matrix–vector products).
    pub iterations: usize,
    /// ‖b − Ax‖/‖b‖ of the recurrence residual at the end.
    pub relative_residual: f64,
}

/// Preconditioned conjugate gradients on a symmetric positive definite [`BlockSparse3`], with the
/// block-Jacobi preconditioner (the inverses of the 3×3 diagonal blocks, which capture each particle's
/// mass and its own springs' stiffness in all three directions). Owns its work vectors: `new` allocates,
/// [`solve`](BlockJacobiCg::solve) never does.
#[derive(Debug, Clone)]
pub struct BlockJacobiCg {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<[f64; 9]>,
}

/// The inverse of a row-major 3×3 matrix by cofactors, or `None` if it is singular or not finite.
fn inverse3(m: &[f64; 9]) -> Option<[f64; 9]> {
    let c = [
        m[4] * m[8] - m[5] * m[7],
        m[5] * m[6] - m[3] * m[8],
        m[3] * m[7] - m[4] * m[6],
    ];
    let det = m[0] * c[0] + m[1] * c[1] + m[2] * c[2];
    let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if !det.is_finite() || det.abs() <= 1e-14 * scale * scale * scale {
        return None;
    }
    let d = 1.0 / det;
    Some([
        c[0] * d,
        (m[2] * m[7] - m[1] * m[8]) * d,
        (m[1] * m[5] - m[2] * m[4]) * d,
        c[1] * d,
        (m[0] * m[8] - m[2] * m[6]) * d,
        (m[2] * m[3] - m[0] * m[5]) * d,
        c[2] * d,
        (m[1] * m[6] - m[0] * m[7]) * d,
        (m[0] * m[4] - m[1] * m[3]) * d,
    ])
}

impl BlockJacobiCg {
    /// Work vectors for systems of `nb` blocks (dimension 3·nb). Allocates.
    pub fn new(nb: usize) -> Self {
        let n = 3 * nb;
        Self {
            r: vec![0.0; n],
            z: vec![0.0; n],
            p: vec![0.0; n],
            q: vec![0.0; n],
            inv_diag: vec![[0.0; 9]; nb],
        }
    }

    fn precondition(inv: &[[f64; 9]], r: &[f64], z: &mut [f64]) {
        for (i, m) in inv.iter().enumerate() {
            let ri = &r[3 * i..3 * i + 3];
            for row in 0..3 {
                z[3 * i + row] =
                    m[3 * row] * ri[0] + m[3 * row + 1] * ri[1] + m[3 * row + 2] * ri[2];
            }
        }
    }

    /// Solves A x = b starting from the `x` given (a warm start: the previous step's answer), until
    /// ‖b − Ax‖ ≤ `rel_tol`·‖b‖ or `max_iter` iterations. Never allocates.
    ///
    /// # Panics
    /// If the dimensions do not match the `nb` of `new` (a programming error).
    pub fn solve(
        &mut self,
        a: &BlockSparse3,
        b: &[f64],
        x: &mut [f64],
        rel_tol: f64,
        max_iter: usize,
    ) -> Result<CgReport, CgError> {
        let nb = a.block_dim();
        assert!(
            self.inv_diag.len() == nb,
            "BlockJacobiCg::solve: dimensions do not match"
        );
        for i in 0..nb {
            self.inv_diag[i] = inverse3(&a.blocks[a.diag[i]])
                .ok_or(CgError::SingularPreconditioner { block: i })?;
        }
        let inv = std::mem::take(&mut self.inv_diag);
        let result = self.solve_preconditioned(a, b, x, rel_tol, max_iter, &mut |r, z| {
            Self::precondition(&inv, r, z)
        });
        self.inv_diag = inv;
        result
    }

    /// As [`solve`](BlockJacobiCg::solve), with the caller's preconditioner: `precond(r, z)` writes
    /// z ≈ A⁻¹r, and must be symmetric positive definite (e.g. [`SparseCholesky::solve_in_place`](super::SparseCholesky::solve_in_place) with
    /// the factor of a nearby matrix: a few iterations then correct the factor's staleness). Never
    /// allocates (if `precond` does not).
    ///
    /// # Panics
    /// If the dimensions do not match the `nb` of `new` (a programming error).
    pub fn solve_preconditioned(
        &mut self,
        a: &BlockSparse3,
        b: &[f64],
        x: &mut [f64],
        rel_tol: f64,
        max_iter: usize,
        precond: &mut dyn FnMut(&[f64], &mut [f64]),
    ) -> Result<CgReport, CgError> {
        let nb = a.block_dim();
        assert!(
            self.r.len() == 3 * nb && b.len() == 3 * nb && x.len() == 3 * nb,
            "BlockJacobiCg::solve: dimensions do not match"
        );
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let bnorm = dot(b, b).sqrt();
        if bnorm == 0.0 {
            x.fill(0.0);
            return Ok(CgReport {
                iterations: 0,
                relative_residual: 0.0,
            });
        }
        a.mul_vec_into(x, &mut self.q);
        for k in 0..b.len() {
            self.r[k] = b[k] - self.q[k];
        }
        let mut rel = dot(&self.r, &self.r).sqrt() / bnorm;
        if rel <= rel_tol {
            return Ok(CgReport {
                iterations: 0,
                relative_residual: rel,
            });
        }
        precond(&self.r, &mut self.z);
        self.p.copy_from_slice(&self.z);
        let mut rz = dot(&self.r, &self.z);
        for it in 0..max_iter {
            if rel <= rel_tol {
                return Ok(CgReport {
                    iterations: it,
                    relative_residual: rel,
                });
            }
            a.mul_vec_into(&self.p, &mut self.q);
            let pq = dot(&self.p, &self.q);
            if pq.is_nan() || pq <= 0.0 {
                return Err(CgError::NotPositiveDefinite { iteration: it });
            }
            let alpha = rz / pq;
            for k in 0..b.len() {
                x[k] += alpha * self.p[k];
                self.r[k] -= alpha * self.q[k];
            }
            rel = dot(&self.r, &self.r).sqrt() / bnorm;
            if rel <= rel_tol {
                return Ok(CgReport {
                    iterations: it + 1,
                    relative_residual: rel,
                });
            }
            precond(&self.r, &mut self.z);
            let rz_new = dot(&self.r, &self.z);
            let beta = rz_new / rz;
            rz = rz_new;
            for k in 0..b.len() {
                self.p[k] = self.z[k] + beta * self.p[k];
            }
        }
        Err(CgError::DidNotConverge {
            iterations: max_iter,
            relative_residual: rel,
        })
    }
}
