//! Rosenbrock tableaux in Hairer's transformed form (coefficients, order conditions' stability function,
//! the untransformed form): the coefficients layer, below the solver that runs them ([`crate::solver::Rosenbrock`]).

use crate::{Error, Result};
use num_complex::Complex64;

/// The coefficients of a Rosenbrock method in transformed form (row-major s×s strictly lower `a`, `c`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RosenbrockTableau {
    /// Kebab-case name.
    pub name: &'static str,
    /// Order of the solution y₁.
    pub order: u32,
    /// Order of the embedded ŷ₁.
    pub embedded_order: u32,
    /// Number of stages s.
    pub stages: usize,
    /// The diagonal γ (the same for every stage).
    pub gamma: f64,
    /// aᵢⱼ (state of stage i), row-major, strictly lower.
    pub a: &'static [f64],
    /// cᵢⱼ (coupling of earlier stage variables), row-major, strictly lower.
    pub c: &'static [f64],
    /// Nodes: stage i is evaluated at t + nodesᵢ h.
    pub nodes: &'static [f64],
    /// dᵢ: coefficients of h ∂f/∂t (γᵢ = Σⱼ γᵢⱼ in untransformed notation).
    pub d: &'static [f64],
    /// Weights of the solution.
    pub m: &'static [f64],
    /// Weights of the embedded solution.
    pub m_hat: &'static [f64],
    /// The method's own continuous output, when it has one: rows D₂ and D₃ (each `stages` long) with
    /// y(t₀ + θh) = (1 − θ) y₀ + θ (y₁ + (1 − θ)(c₂ + θ c₃)), c₂ = Σⱼ D₂ⱼ uⱼ, c₃ = Σⱼ D₃ⱼ uⱼ (Hairer's
    /// `rodas.f`, CONTRO). `None`: cubic Hermite.
    pub dense: Option<&'static [f64]>,
}

/// Solves the small dense complex system `a x = b` in place by Gaussian elimination with partial pivoting
/// (for stability functions; s ≤ 8). Returns `None` when singular.
fn complex_solve(a: &mut [Complex64], b: &mut [Complex64], s: usize) -> Option<()> {
    for k in 0..s {
        let p = (k..s).max_by(|&i, &j| a[i * s + k].norm().total_cmp(&a[j * s + k].norm()))?;
        if a[p * s + k].norm() == 0.0 {
            return None;
        }
        for j in 0..s {
            a.swap(k * s + j, p * s + j);
        }
        b.swap(k, p);
        for i in k + 1..s {
            let f = a[i * s + k] / a[k * s + k];
            for j in k..s {
                let v = a[k * s + j];
                a[i * s + j] -= f * v;
            }
            let v = b[k];
            b[i] -= f * v;
        }
    }
    for k in (0..s).rev() {
        let mut v = b[k];
        for j in k + 1..s {
            v -= a[k * s + j] * b[j];
        }
        b[k] = v / a[k * s + k];
    }
    Some(())
}

impl RosenbrockTableau {
    /// Checks the shapes and that `a` and `c` are strictly lower triangular.
    pub fn check(&self) -> Result<()> {
        let s = self.stages;
        let shapes = [
            ("a", self.a.len(), s * s),
            ("c", self.c.len(), s * s),
            ("nodes", self.nodes.len(), s),
            ("d", self.d.len(), s),
            ("m", self.m.len(), s),
            ("m_hat", self.m_hat.len(), s),
        ];
        let dense = self.dense.map(|d| ("dense", d.len(), 2 * s));
        for (what, got, want) in shapes.into_iter().chain(dense) {
            if got != want {
                return Err(Error::invalid(format!(
                    "Rosenbrock tableau {}: {what} has {got} entries, expected {want}",
                    self.name
                ))
                .with_param(crate::Param::Tableau));
            }
        }
        for i in 0..s {
            for j in i..s {
                if self.a[i * s + j] != 0.0 || self.c[i * s + j] != 0.0 {
                    return Err(Error::invalid(format!(
                        "Rosenbrock tableau {}: a and c must be strictly lower triangular (entry {i},{j})",
                        self.name
                    )).with_param(crate::Param::Tableau));
                }
            }
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return Err(Error::invalid(format!(
                "Rosenbrock tableau {}: γ must be positive, got {}",
                self.name, self.gamma
            ))
            .with_param(crate::Param::Tableau));
        }
        Ok(())
    }

    /// The stability function R(z) = 1 + z mᵀ(Γ⁻¹ − z(I + A))⁻¹𝟙 (`None` at a pole).
    pub fn stability(&self, z: Complex64) -> Option<Complex64> {
        self.stability_with(z, self.m)
    }

    /// The embedded method's stability function.
    pub fn embedded_stability(&self, z: Complex64) -> Option<Complex64> {
        self.stability_with(z, self.m_hat)
    }

    fn stability_with(&self, z: Complex64, w: &[f64]) -> Option<Complex64> {
        let s = self.stages;
        let mut mat = vec![Complex64::new(0.0, 0.0); s * s];
        for i in 0..s {
            for j in 0..s {
                let ginv = if i == j { 1.0 / self.gamma } else { 0.0 } - self.c[i * s + j];
                let ia = if i == j { 1.0 } else { 0.0 } + self.a[i * s + j];
                mat[i * s + j] = Complex64::new(ginv, 0.0) - z * ia;
            }
        }
        let mut u = vec![z; s];
        complex_solve(&mut mat, &mut u, s)?;
        Some(Complex64::new(1.0, 0.0) + w.iter().zip(&u).map(|(&m, &x)| m * x).sum::<Complex64>())
    }

    /// The Runge–Kutta tableau (A = α + Γ, b, c = row sums of A) with the same stability function:
    /// on y′ = λy a Rosenbrock step is R(hλ)y with R(z) = 1 + z bᵀ(I − z(α + Γ))⁻¹𝟙 (allocates).
    pub fn stability_tableau(&self) -> Result<crate::ButcherTableau> {
        let (g, alpha, b) = self.untransformed();
        let s = self.stages;
        let a: Vec<Vec<f64>> = (0..s)
            .map(|i| (0..s).map(|j| alpha[i * s + j] + g[i * s + j]).collect())
            .collect();
        let c: Vec<f64> = a.iter().map(|row| row.iter().sum()).collect();
        crate::ButcherTableau::new(self.name, self.order, a, b, c)
    }

    /// The untransformed coefficient matrices (Γ, α, b) with Γ = (diag(1/γ) − C)⁻¹, α = AΓ, bᵀ = mᵀΓ,
    /// row-major (for documentation, comparison with published tables, and the tests).
    pub fn untransformed(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let s = self.stages;
        // Γ⁻¹ is lower triangular: invert by forward substitution, column by column.
        let ginv =
            |i: usize, j: usize| if i == j { 1.0 / self.gamma } else { 0.0 } - self.c[i * s + j];
        let mut g = vec![0.0; s * s];
        for col in 0..s {
            for i in 0..s {
                let mut v = if i == col { 1.0 } else { 0.0 };
                for k in 0..i {
                    v -= ginv(i, k) * g[k * s + col];
                }
                g[i * s + col] = v / ginv(i, i);
            }
        }
        let mut alpha = vec![0.0; s * s];
        let mut b = vec![0.0; s];
        for i in 0..s {
            for j in 0..s {
                alpha[i * s + j] = (0..s).map(|k| self.a[i * s + k] * g[k * s + j]).sum();
            }
            b[i] = (0..s).map(|k| self.m[k] * g[k * s + i]).sum();
        }
        (g, alpha, b)
    }
}
