//! Embedded Runge–Kutta pairs: a main method, an embedded lower-order solution for the error estimate, the
//! controller constants the pair's authors recommend, and an optional continuous extension (dense output).
//!
//! Stage numbering used by every field below (0-based): stages `0..s` are the step's stages; stage
//! [`EmbeddedTableau::end_stage`] is f(t + h, y₁) (the last step stage for FSAL pairs, stage `s` otherwise,
//! evaluated after an accepted step — the next step's first stage); extra dense-output stages follow it.

use crate::controller::ControllerParams;
use crate::{ButcherTableau, Error, Result};
use std::borrow::Cow;

/// How the local error estimate is formed from the stage slopes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ErrorEstimate {
    /// err = h Σ eᵢ kᵢ with eᵢ = bᵢ − b̂ᵢ, measured in the weighted RMS norm.
    Difference,
    /// Hairer's DOP853 blend: with E₅ = h Σ (bᵢ − b̂ᵢ) kᵢ (5th-order difference) and E₃ = h Σ (bᵢ − b̃ᵢ) kᵢ
    /// (3rd-order difference, weights `b_tilde`), err = ‖E₅‖² / √(‖E₅‖² + 0.01 ‖E₃‖²) in the RMS norm
    /// (dop853.f, "ERROR ESTIMATION"): it behaves like an 8th-order estimate for small h.
    Blended {
        /// The lower (3rd-order) embedded weights b̃, length s.
        b_tilde: &'static [f64],
        /// Order of b̃.
        order: u32,
    },
}

/// The basis a continuous extension is written in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DenseForm {
    /// Hairer's nested form y(t₀ + θh) = y₀ + θ(V₀ + θ'(V₁ + θ(V₂ + θ'(D₀ + θ(D₁ + θ'(D₂ + θD₃)))))), θ' = 1 − θ,
    /// with V₀ = y₁ − y₀, V₁ = h f₀ − V₀, V₂ = V₀ − h f₁ − V₁ and D_m = h Σᵢ d_{m,i} kᵢ. Without rows d
    /// this is the cubic Hermite interpolant through (y₀, f₀) and (y₁, f₁).
    Hairer {
        /// Rows d_m of length [`EmbeddedTableau::total_stages`], row-major.
        d: &'static [f64],
    },
    /// Weights bᵢ(θ) = Σ_{m=1..degree} r_{i,m} θ^m, rows i of length `degree`, one per stage.
    Monomial {
        /// Coefficients r, row-major (stage i, power m − 1).
        r: &'static [f64],
        /// Polynomial degree.
        degree: usize,
    },
}

/// A continuous extension: extra stages (if any) and the interpolant's form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousExtension {
    /// Order of the interpolant (its error is O(h^(order+1)) over a step).
    pub order: u32,
    /// Nodes of the extra stages.
    pub extra_c: &'static [f64],
    /// Their coefficients over all earlier stages (step stages, the end stage, earlier extras), row-major with
    /// rows of length [`EmbeddedTableau::total_stages`].
    pub extra_a: &'static [f64],
    /// The basis.
    pub form: DenseForm,
    /// Where the coefficients come from.
    pub source: &'static str,
}

/// The cubic Hermite interpolant, for pairs without a continuous extension of their own.
pub const HERMITE: ContinuousExtension = ContinuousExtension {
    order: 3,
    extra_c: &[],
    extra_a: &[],
    form: DenseForm::Hairer { d: &[] },
    source: "cubic Hermite interpolation of y and f at both ends of the step",
};

/// An embedded Runge–Kutta pair with its controller constants and dense output.
#[derive(Debug, Clone, PartialEq)]
pub struct EmbeddedTableau {
    /// The main method (propagates the solution): A, b, c, order p.
    pub method: ButcherTableau,
    /// Embedded weights b̂ (length s).
    pub b_hat: Cow<'static, [f64]>,
    /// Order of the embedded solution.
    pub embedded_order: u32,
    /// First same as last: the last stage is evaluated at (t + h, y₁), so it is the next step's first one.
    pub fsal: bool,
    /// How the error estimate is formed.
    pub error: ErrorEstimate,
    /// The controller constants recommended for this pair.
    pub controller: ControllerParams,
    /// Dense output.
    pub dense: ContinuousExtension,
}

/// Relative tolerance of the consistency checks (the built-in coefficients are exact to rounding).
const TOL: f64 = 1e-13;

impl EmbeddedTableau {
    /// Kebab-case name.
    pub fn name(&self) -> &str {
        &self.method.name
    }

    /// Number of step stages s.
    pub fn stages(&self) -> usize {
        self.method.stages
    }

    /// Index of the stage f(t + h, y₁).
    pub fn end_stage(&self) -> usize {
        if self.fsal {
            self.stages() - 1
        } else {
            self.stages()
        }
    }

    /// Step stages, end stage and extra dense-output stages together.
    pub fn total_stages(&self) -> usize {
        self.end_stage() + 1 + self.dense.extra_c.len()
    }

    /// The embedded solution as a tableau of its own (allocates), for fixed-step order tests.
    pub fn embedded_method(&self) -> ButcherTableau {
        let mut t = self.method.clone();
        t.name = Cow::Owned(format!("{}-embedded", self.method.name));
        t.order = self.embedded_order;
        t.b = self.b_hat.clone();
        t
    }

    /// The extended matrix over all [`total_stages`](Self::total_stages) stages (row-major, allocates):
    /// the step's A, the row b for the end stage, the extra stages' rows. Its strictly lower triangle is the
    /// full recipe for every stage the solver may evaluate.
    pub fn extended_a(&self) -> Vec<f64> {
        let s = self.stages();
        let m = self.total_stages();
        let mut a = vec![0.0; m * m];
        for i in 0..s {
            for j in 0..s {
                a[i * m + j] = self.method.a(i, j);
            }
        }
        let e = self.end_stage();
        if !self.fsal {
            for j in 0..s {
                a[e * m + j] = self.method.b[j];
            }
        }
        for (x, row) in self.dense.extra_a.chunks(m).enumerate() {
            a[(e + 1 + x) * m..(e + 2 + x) * m].copy_from_slice(row);
        }
        a
    }

    /// Nodes of all stages (allocates).
    pub fn extended_c(&self) -> Vec<f64> {
        let mut c = self.method.c.to_vec();
        if !self.fsal {
            c.push(1.0);
        }
        c.extend_from_slice(self.dense.extra_c);
        c
    }

    /// The dense output's weights bᵢ(θ) = Σ_{m=1..degree} r[i·degree + m − 1] θ^m over all stages, as
    /// `(degree, r)` (allocates; the solver converts once at construction).
    pub fn dense_weights(&self) -> (usize, Vec<f64>) {
        let m = self.total_stages();
        match self.dense.form {
            DenseForm::Monomial { r, degree } => (degree, r.to_vec()),
            DenseForm::Hairer { d } => {
                let rows = d.len() / m;
                // Basis of the nested form: θ, θθ', θ²θ', θ²θ'², θ³θ'², … as monomial coefficients.
                let nb = 3 + rows;
                let degree = nb;
                let mut basis = Vec::with_capacity(nb);
                let mut p = vec![0.0, 1.0]; // θ
                basis.push(p.clone());
                for j in 1..nb {
                    // Alternate multiplying by θ' = 1 − θ and by θ.
                    p = if j % 2 == 1 {
                        poly_mul(&p, &[1.0, -1.0])
                    } else {
                        poly_mul(&p, &[0.0, 1.0])
                    };
                    basis.push(p.clone());
                }
                let b = |i: usize| {
                    if i < self.stages() {
                        self.method.b[i]
                    } else {
                        0.0
                    }
                };
                let first = |i: usize| if i == 0 { 1.0 } else { 0.0 };
                let end = |i: usize| if i == self.end_stage() { 1.0 } else { 0.0 };
                let mut r = vec![0.0; m * degree];
                for i in 0..m {
                    // Stage weights of V₀ = Δ, V₁ = h k₀ − Δ, V₂ = 2Δ − h k₀ − h k_end, D_m.
                    let mut w = vec![b(i), first(i) - b(i), 2.0 * b(i) - first(i) - end(i)];
                    w.extend((0..rows).map(|row| d[row * m + i]));
                    for (wj, phi) in w.iter().zip(&basis) {
                        for (pow, coef) in phi.iter().enumerate().skip(1) {
                            r[i * degree + pow - 1] += wj * coef;
                        }
                    }
                }
                (degree, r)
            }
        }
    }

    /// Checks sizes, finiteness, the row sums of every stage (including the extended ones), Σ b = Σ b̂ = 1,
    /// and that the dense output reproduces the step at θ = 1.
    pub fn check(&self) -> Result<()> {
        self.checked_parts().map(|_| ())
    }

    /// [`check`](Self::check), returning what it computed on the way — the extended matrix and nodes and
    /// the dense weights — so a solver's constructor does not compute them twice.
    pub(crate) fn checked_parts(&self) -> Result<CheckedParts> {
        self.method.check()?;
        let s = self.stages();
        let name = self.name();
        if self.b_hat.len() != s {
            return Err(Error::invalid(format!(
                "pair {name}: b_hat has {} entries, the method {s} stages",
                self.b_hat.len()
            ))
            .with_param(crate::Param::Tableau));
        }
        if let ErrorEstimate::Blended { b_tilde, .. } = self.error {
            if b_tilde.len() != s {
                return Err(Error::invalid(format!(
                    "pair {name}: b_tilde has {} entries, the method {s} stages",
                    b_tilde.len()
                ))
                .with_param(crate::Param::Tableau));
            }
        }
        if self.fsal {
            let last = s - 1;
            let ok = self.method.c[last] == 1.0
                && (0..s).all(|j| (self.method.a(last, j) - self.method.b[j]).abs() <= TOL);
            if !ok {
                return Err(Error::invalid(format!(
                    "pair {name} claims FSAL but its last row of A is not b (or c_s ≠ 1)"
                ))
                .with_param(crate::Param::Tableau));
            }
        }
        let m = self.total_stages();
        let nx = self.dense.extra_c.len();
        if self.dense.extra_a.len() != nx * m {
            return Err(Error::invalid(format!(
                "pair {name}: the dense output's extra stages need {} coefficients, got {}",
                nx * m,
                self.dense.extra_a.len()
            ))
            .with_param(crate::Param::Tableau));
        }
        let a = self.extended_a();
        let c = self.extended_c();
        for i in 0..m {
            if (i..m).any(|j| a[i * m + j] != 0.0) {
                return Err(Error::invalid(format!(
                    "pair {name}: extended stage {i} uses itself or a later stage"
                ))
                .with_param(crate::Param::Tableau));
            }
            let row: f64 = a[i * m..(i + 1) * m].iter().sum();
            if (row - c[i]).abs() > TOL * (1.0 + c[i].abs()) {
                return Err(Error::invalid(format!(
                    "pair {name}: extended row {i} sums to {row} but c[{i}] = {}",
                    c[i]
                ))
                .with_param(crate::Param::Tableau));
            }
        }
        let sh: f64 = self.b_hat.iter().sum();
        if (sh - 1.0).abs() > TOL {
            return Err(Error::invalid(format!(
                "pair {name}: the embedded weights sum to {sh}, not 1"
            ))
            .with_param(crate::Param::Tableau));
        }
        match self.dense.form {
            DenseForm::Hairer { d } if d.len() % m != 0 => {
                return Err(Error::invalid(format!(
                    "pair {name}: dense rows d must have {m} entries each"
                ))
                .with_param(crate::Param::Tableau));
            }
            DenseForm::Monomial { r, degree } if r.len() != m * degree => {
                return Err(Error::invalid(format!(
                    "pair {name}: monomial dense weights need {} entries",
                    m * degree
                ))
                .with_param(crate::Param::Tableau));
            }
            _ => {}
        }
        let (deg, r) = self.dense_weights();
        for i in 0..m {
            let at1: f64 = r[i * deg..(i + 1) * deg].iter().sum();
            let b = if i < s { self.method.b[i] } else { 0.0 };
            if (at1 - b).abs() > 1e-12 * (1.0 + b.abs()) {
                return Err(Error::invalid(format!(
                    "pair {name}: the dense weight of stage {i} at θ = 1 is {at1}, not b = {b}"
                ))
                .with_param(crate::Param::Tableau));
            }
        }
        Ok(CheckedParts {
            a,
            c,
            degree: deg,
            r,
        })
    }
}

/// The extended matrix (row-major, [`EmbeddedTableau::total_stages`] square), nodes and dense weights of a
/// checked pair.
pub(crate) struct CheckedParts {
    pub(crate) a: Vec<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) degree: usize,
    pub(crate) r: Vec<f64>,
}

fn poly_mul(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            r[i + j] += a * b;
        }
    }
    r
}

/// A built-in pair's step coefficients as compile-time constants, for the solver's specialised step
/// (monomorphised per pair: the stage sums unroll with every coefficient known and every zero term dropped
/// at compile time). Each impl points at the same cited constants its scheme's `TABLEAU` is built from, so
/// the specialised and the generic step are bit-identical (tested).
pub(crate) trait ConstPair {
    /// Number of step stages s (at most [`MAX_CONST_STAGES`]).
    const S: usize;
    /// The step matrix A, s × s, row-major.
    const A: &'static [f64];
    /// The nodes c.
    const C: &'static [f64];
    /// The weights b.
    const B: &'static [f64];
    /// bᵢ − b̂ᵢ, formed as the generic loop forms it ([`difference`]).
    const E: &'static [f64];
    /// First same as last.
    const FSAL: bool;
    /// DOP853's 3rd-order weights b̃ for the blended estimate; empty for the difference estimate.
    const B_TILDE: &'static [f64];
}

/// The largest stage count the specialised step unrolls.
pub(crate) const MAX_CONST_STAGES: usize = 12;

/// bᵢ − b̂ᵢ at compile time (the same IEEE subtraction the generic loop makes at construction).
pub(crate) const fn difference<const S: usize>(b: &[f64; S], b_hat: &[f64; S]) -> [f64; S] {
    let mut e = [0.0; S];
    let mut i = 0;
    while i < S {
        e[i] = b[i] - b_hat[i];
        i += 1;
    }
    e
}
