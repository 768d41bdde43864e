//! The one generic explicit Runge–Kutta loop, over any [`ButcherTableau`].

use super::{Stepper, check_finite_state, check_step};
use crate::problem::check_dim;
use crate::{ButcherTableau, Error, Problem, Result, Stats};

/// Explicit Runge–Kutta solver for any strictly lower-triangular tableau.
///
/// Stage i evaluates kᵢ = f(t + cᵢh, y + h Σⱼ aᵢⱼ kⱼ); the step is y += h Σ bᵢ kᵢ. Zero coefficients are
/// skipped, and combinations of up to four terms run as one fused pass over memory, so a tableau costs what
/// a hand-written loop would.
#[derive(Debug, Clone)]
pub struct ExplicitRk {
    tableau: ButcherTableau,
    /// Non-zero (j, aᵢⱼ) of each row, precomputed so that `step` skips zeros without branching on them.
    rows: Vec<Vec<(usize, f64)>>,
    weights: Vec<(usize, f64)>,
    n: usize,
    t: f64,
    y: Vec<f64>,
    k: Vec<f64>,
    ytmp: Vec<f64>,
    stage_states: Option<Vec<f64>>,
    stats: Stats,
}

impl ExplicitRk {
    /// A solver for `tableau` on a problem of dimension `n`; fails if the tableau is implicit or inconsistent.
    pub fn new(tableau: ButcherTableau, n: usize) -> Result<Self> {
        tableau.check()?;
        if !tableau.is_explicit() {
            return Err(Error::invalid(format!(
                "tableau {} is implicit (A has entries on or above the diagonal); ExplicitRk needs a strictly lower-triangular A",
                tableau.name
            )));
        }
        let s = tableau.stages;
        let rows = (0..s)
            .map(|i| {
                (0..i)
                    .filter(|&j| tableau.a(i, j) != 0.0)
                    .map(|j| (j, tableau.a(i, j)))
                    .collect()
            })
            .collect();
        let weights = (0..s)
            .filter(|&j| tableau.b[j] != 0.0)
            .map(|j| (j, tableau.b[j]))
            .collect();
        Ok(Self {
            rows,
            weights,
            n,
            t: 0.0,
            y: vec![0.0; n],
            k: vec![0.0; s * n],
            ytmp: vec![0.0; n],
            stage_states: None,
            stats: Stats::default(),
            tableau,
        })
    }

    /// Keeps a copy of every stage's input state (for `stepwise solve --trace`); allocates once.
    pub fn with_trace(mut self) -> Self {
        self.stage_states = Some(vec![0.0; self.tableau.stages * self.n]);
        self
    }

    /// The tableau.
    pub fn tableau(&self) -> &ButcherTableau {
        &self.tableau
    }

    /// Stage derivative kᵢ of the last step (the slope, not multiplied by h).
    pub fn stage_slope(&self, i: usize) -> &[f64] {
        &self.k[i * self.n..(i + 1) * self.n]
    }

    /// Input state of stage i of the last step, y + h Σⱼ aᵢⱼ kⱼ, when tracing is on.
    pub fn stage_state(&self, i: usize) -> Option<&[f64]> {
        self.stage_states
            .as_ref()
            .map(|s| &s[i * self.n..(i + 1) * self.n])
    }
}

/// out = y + h Σ coef·k_j, fused for up to four terms.
#[inline]
fn combine(out: &mut [f64], y: &[f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    let kk = |j: usize| &k[j * n..(j + 1) * n];
    match *terms {
        [] => out.copy_from_slice(y),
        [(j0, a0)] => {
            let (k0, a0) = (kk(j0), h * a0);
            for l in 0..n {
                out[l] = y[l] + a0 * k0[l];
            }
        }
        [(j0, a0), (j1, a1)] => {
            let (k0, k1) = (kk(j0), kk(j1));
            for l in 0..n {
                out[l] = y[l] + h * (a0 * k0[l] + a1 * k1[l]);
            }
        }
        [(j0, a0), (j1, a1), (j2, a2)] => {
            let (k0, k1, k2) = (kk(j0), kk(j1), kk(j2));
            for l in 0..n {
                out[l] = y[l] + h * (a0 * k0[l] + a1 * k1[l] + a2 * k2[l]);
            }
        }
        [(j0, a0), (j1, a1), (j2, a2), (j3, a3)] => {
            let (k0, k1, k2, k3) = (kk(j0), kk(j1), kk(j2), kk(j3));
            for l in 0..n {
                out[l] = y[l] + h * (a0 * k0[l] + a1 * k1[l] + a2 * k2[l] + a3 * k3[l]);
            }
        }
        _ => {
            out.copy_from_slice(y);
            for &(j, a) in terms {
                let (kj, ha) = (kk(j), h * a);
                for l in 0..n {
                    out[l] += ha * kj[l];
                }
            }
        }
    }
}

/// y += h Σ coef·k_j in place, fused for up to four terms.
#[inline]
fn accumulate(y: &mut [f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    let kk = |j: usize| &k[j * n..(j + 1) * n];
    match *terms {
        [(j0, a0), (j1, a1), (j2, a2), (j3, a3)] => {
            let (k0, k1, k2, k3) = (kk(j0), kk(j1), kk(j2), kk(j3));
            for l in 0..n {
                y[l] += h * (a0 * k0[l] + a1 * k1[l] + a2 * k2[l] + a3 * k3[l]);
            }
        }
        [(j0, a0), (j1, a1), (j2, a2)] => {
            let (k0, k1, k2) = (kk(j0), kk(j1), kk(j2));
            for l in 0..n {
                y[l] += h * (a0 * k0[l] + a1 * k1[l] + a2 * k2[l]);
            }
        }
        [(j0, a0), (j1, a1)] => {
            let (k0, k1) = (kk(j0), kk(j1));
            for l in 0..n {
                y[l] += h * (a0 * k0[l] + a1 * k1[l]);
            }
        }
        _ => {
            for &(j, a) in terms {
                let (kj, ha) = (kk(j), h * a);
                for l in 0..n {
                    y[l] += ha * kj[l];
                }
            }
        }
    }
}

impl<P: Problem + ?Sized> Stepper<P> for ExplicitRk {
    fn name(&self) -> &str {
        &self.tableau.name
    }

    fn order(&self) -> u32 {
        self.tableau.order
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_dim(problem, y0, "the initial state")?;
        check_finite_state(y0)?;
        if !t0.is_finite() {
            return Err(Error::invalid(format!(
                "the start time must be finite, got t0 = {t0}"
            )));
        }
        if self.n != y0.len() {
            let fresh = ExplicitRk::new(self.tableau.clone(), y0.len())?;
            let trace = self.stage_states.is_some();
            *self = if trace { fresh.with_trace() } else { fresh };
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.stats = Stats::default();
        Ok(())
    }

    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(&self.tableau.name, h)?;
        let n = self.n;
        let s = self.tableau.stages;
        for i in 0..s {
            let (done, rest) = self.k.split_at_mut(i * n);
            let ki = &mut rest[..n];
            let ti = self.t + self.tableau.c[i] * h;
            if self.rows[i].is_empty() {
                problem.rhs(ti, &self.y, ki);
                if let Some(st) = self.stage_states.as_mut() {
                    st[i * n..(i + 1) * n].copy_from_slice(&self.y);
                }
            } else {
                combine(&mut self.ytmp, &self.y, h, &self.rows[i], done, n);
                problem.rhs(ti, &self.ytmp, ki);
                if let Some(st) = self.stage_states.as_mut() {
                    st[i * n..(i + 1) * n].copy_from_slice(&self.ytmp);
                }
            }
        }
        accumulate(&mut self.y, h, &self.weights, &self.k, n);
        self.t += h;
        self.stats.steps += 1;
        self.stats.rhs_evals += s as u64;
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }
}
