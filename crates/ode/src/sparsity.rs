//! Sparsity patterns of Jacobians, column colouring, and compressed finite-difference Jacobians.
//!
//! A large stiff system (a discretised PDE, a cloth) has a Jacobian with a few non-zeros per row. Two columns
//! that share no row can be perturbed *together*: one evaluation of f at y + δⱼeⱼ + δₖeₖ gives both columns,
//! each read off its own rows (Curtis, Powell and Reid, "On the estimation of sparse Jacobian matrices",
//! IMA J. Appl. Math. 13, 1974). Grouping the columns into such structurally orthogonal groups is a colouring
//! of the column intersection graph; a greedy colouring in largest-degree-first order (Welsh and Powell)
//! needs, for a banded matrix of bandwidth b, at most 2b + 1 colours — so a tridiagonal Jacobian of any size
//! costs 3 evaluations of f instead of n.
//!
//! Patterns are compressed sparse columns (CSC) with sorted row indices; values of a sparse Jacobian are
//! stored in the same order.

pub use stepwise_linalg::Pattern;

use crate::scalar::Dual;
use crate::{Error, Problem, Result, Stats};

/// Sparsity detection on [`Pattern`], a trait because the pattern lives in `stepwise-linalg`, which knows
/// no problems: with it in scope, `Pattern::detect(&problem, t, &y, samples)` reads as before.
pub trait Detect: Sized {
    /// Detects the pattern of ∂f/∂y by evaluating the Jacobian at `samples` states near `y` (see the
    /// implementation on [`Pattern`]).
    fn detect<P: Problem + ?Sized>(problem: &P, t: f64, y: &[f64], samples: usize) -> Result<Self>;
}

impl Detect for Pattern {
    /// Detects the pattern of ∂f/∂y by evaluating the Jacobian at `samples` states near `y` (deterministic
    /// pseudo-random perturbations of relative size 1e-2), and taking the union of non-zero entries:
    /// exactly with dual numbers when the problem has a scalar-generic right-hand side (n dual evaluations
    /// per sample), otherwise by finite differences (an entry is kept when f changes at all). An entry
    /// that vanishes at every sampled state by coincidence is missed; declare the pattern when in doubt.
    fn detect<P: Problem + ?Sized>(problem: &P, t: f64, y: &[f64], samples: usize) -> Result<Self> {
        crate::problem::check_dim(problem, y, "the state given to sparsity detection")?;
        let n = y.len();
        let mut seen = vec![false; n * n];
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut rand = || {
            // xorshift64*: only needs to be deterministic and spread out.
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut yd: Vec<Dual> = y.iter().map(|&x| Dual::constant(x)).collect();
        let mut fd = vec![Dual::constant(0.0); n];
        let has_dual = problem.rhs_dual(Dual::constant(t), &yd, &mut fd);
        let (mut f0, mut f1, mut ys) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for _ in 0..samples.max(1) {
            for (s, &x) in ys.iter_mut().zip(y) {
                *s = x + 1e-2 * (2.0 * rand() - 1.0) * x.abs().max(1.0);
            }
            if has_dual {
                for j in 0..n {
                    for (k, d) in yd.iter_mut().enumerate() {
                        *d = Dual::new(ys[k], if k == j { 1.0 } else { 0.0 });
                    }
                    problem.rhs_dual(Dual::constant(t), &yd, &mut fd);
                    for (i, fi) in fd.iter().enumerate() {
                        if fi.eps != 0.0 {
                            seen[i + j * n] = true;
                        }
                    }
                }
            } else {
                problem.rhs(t, &ys, &mut f0);
                for j in 0..n {
                    let keep = ys[j];
                    ys[j] = keep + 1e-3 * keep.abs().max(1.0);
                    problem.rhs(t, &ys, &mut f1);
                    ys[j] = keep;
                    for i in 0..n {
                        if f1[i] != f0[i] {
                            seen[i + j * n] = true;
                        }
                    }
                }
            }
        }
        let entries: Vec<(usize, usize)> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .filter(|&(i, j)| seen[i + j * n])
            .collect();
        Ok(Self::from_entries(n, &entries)?)
    }
}

/// A partition of the columns into structurally orthogonal groups (no two columns of a group share a row).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Coloring {
    /// The colour of each column.
    pub color: Vec<usize>,
    /// Number of colours (= RHS evaluations per compressed Jacobian).
    pub count: usize,
}

/// Greedy colouring of the column intersection graph, columns visited by decreasing number of neighbours
/// (Welsh–Powell), each given the smallest colour none of its neighbours has.
pub fn color_columns(p: &Pattern) -> Coloring {
    let n = p.n();
    // Rows → columns (the transpose), to find the columns that share a row with column j.
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); n];
    for j in 0..n {
        for &i in p.col(j) {
            rows[i].push(j);
        }
    }
    let neighbours = |j: usize| p.col(j).iter().flat_map(|&i| rows[i].iter().copied());
    let degree: Vec<usize> = (0..n).map(|j| neighbours(j).count()).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| degree[b].cmp(&degree[a]).then(a.cmp(&b)));
    const NONE: usize = usize::MAX;
    let mut color = vec![NONE; n];
    let mut forbidden_by = vec![NONE; n + 1]; // forbidden_by[c] == j: colour c is taken by a neighbour of j
    let mut count = 0;
    for &j in &order {
        for k in neighbours(j) {
            if k != j && color[k] != NONE {
                forbidden_by[color[k]] = j;
            }
        }
        let c = (0..)
            .find(|&c| forbidden_by[c] != j)
            .expect("n + 1 colours suffice");
        color[j] = c;
        count = count.max(c + 1);
    }
    Coloring { color, count }
}

/// Compressed forward-difference Jacobians on a fixed pattern: one evaluation of f per colour. Owns its
/// buffers; [`jacobian_into`](ColoredFd::jacobian_into) does not allocate.
#[derive(Debug, Clone)]
pub struct ColoredFd {
    pattern: Pattern,
    coloring: Coloring,
    /// Columns of each colour, concatenated; colour c is `groups[group_ptr[c]..group_ptr[c + 1]]`.
    groups: Vec<usize>,
    group_ptr: Vec<usize>,
    typical: f64,
    y_pert: Vec<f64>,
    f1: Vec<f64>,
    delta: Vec<f64>,
}

impl ColoredFd {
    /// A compressed Jacobian for `pattern`; `typical` is the scale s in δⱼ = √ε·max(|yⱼ|, s).
    pub fn new(pattern: Pattern, typical: f64) -> Result<Self> {
        if !(typical.is_finite() && typical > 0.0) {
            return Err(Error::invalid(format!(
                "the typical scale of finite differences must be positive and finite, got {typical}"
            ))
            .with_param(crate::Param::Implicit));
        }
        let coloring = color_columns(&pattern);
        let n = pattern.n();
        let mut group_ptr = vec![0; coloring.count + 1];
        for &c in &coloring.color {
            group_ptr[c + 1] += 1;
        }
        for c in 0..coloring.count {
            group_ptr[c + 1] += group_ptr[c];
        }
        let mut fill = group_ptr.clone();
        let mut groups = vec![0; n];
        for (j, &c) in coloring.color.iter().enumerate() {
            groups[fill[c]] = j;
            fill[c] += 1;
        }
        Ok(Self {
            pattern,
            coloring,
            groups,
            group_ptr,
            typical,
            y_pert: vec![0.0; n],
            f1: vec![0.0; n],
            delta: vec![0.0; n],
        })
    }

    /// The pattern.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// The colouring (its `count` is the cost in RHS evaluations).
    pub fn coloring(&self) -> &Coloring {
        &self.coloring
    }

    /// Writes the Jacobian's values, in the pattern's CSC order, into `values` (length `nnz`), given
    /// `f0` = f(t, y). Costs `coloring().count` evaluations of f, counted in `stats.jac_rhs_evals`.
    pub fn jacobian_into<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        t: f64,
        y: &[f64],
        f0: &[f64],
        values: &mut [f64],
        stats: &mut Stats,
    ) -> Result<()> {
        let n = self.pattern.n();
        if y.len() != n || f0.len() != n || values.len() != self.pattern.nnz() {
            return Err(Error::invalid(format!(
                "compressed Jacobian: expected y and f0 of length {n} and values of length {}, got {}, {}, {}",
                self.pattern.nnz(),
                y.len(),
                f0.len(),
                values.len()
            )));
        }
        let eps_sqrt = f64::EPSILON.sqrt();
        // The pattern's arrays, read once: the loop indexes them exactly as it indexed the fields.
        let (col_ptr, row_idx) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for c in 0..self.coloring.count {
            let cols = &self.groups[self.group_ptr[c]..self.group_ptr[c + 1]];
            self.y_pert.copy_from_slice(y);
            for &j in cols {
                // Representable increment: (y + δ) − y, so the quotient divides by what was really added.
                let d = eps_sqrt * y[j].abs().max(self.typical);
                self.y_pert[j] = y[j] + d;
                self.delta[j] = self.y_pert[j] - y[j];
            }
            problem.rhs(t, &self.y_pert, &mut self.f1);
            // Evaluations for Jacobians are counted apart from the solver's own (as `jacobian.rs` does).
            stats.jac_rhs_evals += 1;
            for &j in cols {
                let (lo, hi) = (col_ptr[j], col_ptr[j + 1]);
                for k in lo..hi {
                    let i = row_idx[k];
                    values[k] = (self.f1[i] - f0[i]) / self.delta[j];
                }
            }
        }
        stats.jac_evals += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zoo::Lorenz96;

    /// A 1-D reaction–diffusion chain: fᵢ = yᵢ₋₁ − 2yᵢ + yᵢ₊₁ − yᵢ³ (tridiagonal Jacobian).
    struct Chain(usize);
    impl Problem for Chain {
        fn dim(&self) -> usize {
            self.0
        }
        fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
            let n = self.0;
            for i in 0..n {
                let l = if i > 0 { y[i - 1] } else { 0.0 };
                let r = if i + 1 < n { y[i + 1] } else { 0.0 };
                f[i] = l - 2.0 * y[i] + r - y[i] * y[i] * y[i];
            }
        }
    }

    fn check_coloring(p: &Pattern, c: &Coloring) {
        for i in 0..p.n() {
            let cols: Vec<usize> = (0..p.n()).filter(|&j| p.col(j).contains(&i)).collect();
            for a in &cols {
                for b in &cols {
                    assert!(
                        a == b || c.color[*a] != c.color[*b],
                        "row {i}: columns {a}, {b} share a colour"
                    );
                }
            }
        }
    }

    #[test]
    fn tridiagonal_needs_three_colours_and_matches_dense_differences() {
        let n = 50;
        let p = Chain(n);
        let y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let pat = Pattern::detect(&p, 0.0, &y, 2).unwrap();
        assert_eq!(pat.nnz(), 3 * n - 2);
        let mut cfd = ColoredFd::new(pat.clone(), 1.0).unwrap();
        assert_eq!(cfd.coloring().count, 3);
        check_coloring(&pat, cfd.coloring());
        let mut f0 = vec![0.0; n];
        p.rhs(0.0, &y, &mut f0);
        let mut vals = vec![0.0; pat.nnz()];
        let mut stats = Stats::default();
        cfd.jacobian_into(&p, 0.0, &y, &f0, &mut vals, &mut stats)
            .unwrap();
        assert_eq!((stats.rhs_evals, stats.jac_rhs_evals), (0, 3));
        // Against the analytic derivative: −2 − 3yᵢ² on the diagonal, 1 off it.
        for j in 0..n {
            for (k, &i) in pat.col(j).iter().enumerate() {
                let want = if i == j {
                    -2.0 - 3.0 * y[i] * y[i]
                } else {
                    1.0
                };
                let got = vals[pat.col_ptr()[j] + k];
                assert!((got - want).abs() < 1e-6, "({i}, {j}): {got} vs {want}");
            }
        }
    }

    #[test]
    fn lorenz96_pattern_is_detected_with_dual_numbers_and_coloured_validly() {
        let p = Lorenz96 {
            n: 40,
            forcing: 8.0,
        };
        let y: Vec<f64> = (0..40).map(|i| 8.0 + 0.1 * i as f64).collect();
        let pat = Pattern::detect(&p, 0.0, &y, 1).unwrap();
        // Row i depends on i−2, i−1, i, i+1 (cyclically).
        assert_eq!(pat.nnz(), 4 * 40);
        for j in 0..40 {
            let mut want: Vec<usize> = [(j + 1) % 40, (j + 2) % 40, j, (j + 39) % 40].to_vec();
            want.sort_unstable();
            assert_eq!(pat.col(j), &want[..], "column {j}");
        }
        let c = color_columns(&pat);
        check_coloring(&pat, &c);
        assert!(c.count <= 7, "{} colours", c.count);
    }

    #[test]
    fn bad_patterns_and_lengths_are_errors() {
        assert!(Pattern::from_entries(3, &[(0, 3)]).is_err());
        let mut cfd = ColoredFd::new(Pattern::dense(2), 1.0).unwrap();
        let mut stats = Stats::default();
        let err = cfd
            .jacobian_into(
                &Chain(2),
                0.0,
                &[0.0; 2],
                &[0.0; 2],
                &mut [0.0; 3],
                &mut stats,
            )
            .unwrap_err();
        assert!(err.to_string().contains("values of length 4"), "{err}");
        assert!(ColoredFd::new(Pattern::dense(2), 0.0).is_err());
    }
}
