//! The one generic explicit Runge–Kutta loop, over any [`ButcherTableau`].

use super::{Stepper, check_start, check_step};
use crate::{ButcherTableau, Error, Problem, Result, Stats};

/// Explicit Runge–Kutta solver for any strictly lower-triangular tableau.
///
/// Stage i evaluates kᵢ = f(t + cᵢh, y + h Σⱼ aᵢⱼ kⱼ); the step is y += h Σ bᵢ kᵢ. Zero coefficients are
/// skipped, and combinations of up to four terms run as one fused pass over memory, so a tableau costs what
/// a hand-written loop would.
#[derive(Debug, Clone)]
pub struct ExplicitRk {
    tableau: ButcherTableau,
    /// Non-zero (j, aᵢⱼ) of all rows, concatenated (row i is `coefs[row_start[i]..row_start[i + 1]]`),
    /// precomputed so that `step` skips zeros without branching on them; one flat array rather than a
    /// `Vec` per row saves a pointer load per stage, which is measurable on small systems.
    coefs: Vec<(usize, f64)>,
    row_start: Vec<usize>,
    /// The nodes cᵢ, copied out of the tableau for the same reason.
    c: Vec<f64>,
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
        let mut coefs = Vec::new();
        let mut row_start = vec![0];
        for i in 0..s {
            coefs.extend(
                (0..i)
                    .filter(|&j| tableau.a(i, j) != 0.0)
                    .map(|j| (j, tableau.a(i, j))),
            );
            row_start.push(coefs.len());
        }
        let weights = (0..s)
            .filter(|&j| tableau.b[j] != 0.0)
            .map(|j| (j, tableau.b[j]))
            .collect();
        Ok(Self {
            coefs,
            row_start,
            c: tableau.c.to_vec(),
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

/// The n-long slice of stage j (re-sliced so the loops below compile without bounds checks).
#[inline(always)]
fn stage(k: &[f64], j: usize, n: usize) -> &[f64] {
    &k[j * n..(j + 1) * n]
}

/// out = y + h Σ coef·k_j, fused for up to four terms.
///
/// Written with zipped iterators over equal-length slices: indexing `out[l]` with an `n` the compiler
/// cannot tie to the slices' lengths kept a bounds check per element and made RK4 on a 3-dimensional
/// problem twice as slow as the hand-written loop (docs/performance.md).
///
/// Systems of up to 8 components get a copy of the body with n a literal (`small_n!`), so the loops unroll
/// completely; the arithmetic is the same in every copy.
#[inline(always)]
fn combine(out: &mut [f64], y: &[f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    small_n!(n, |m| combine_body(out, y, h, terms, k, m))
}

/// Calls `$body` with the dimension as a literal for n = 1 … 8, and with `n` itself otherwise.
macro_rules! small_n {
    ($n:expr, |$m:ident| $body:expr) => {
        match $n {
            1 => {
                let $m = 1;
                $body
            }
            2 => {
                let $m = 2;
                $body
            }
            3 => {
                let $m = 3;
                $body
            }
            4 => {
                let $m = 4;
                $body
            }
            5 => {
                let $m = 5;
                $body
            }
            6 => {
                let $m = 6;
                $body
            }
            7 => {
                let $m = 7;
                $body
            }
            8 => {
                let $m = 8;
                $body
            }
            $m => $body,
        }
    };
}
use small_n;

#[inline(always)]
fn combine_body(out: &mut [f64], y: &[f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    let (out, y) = (&mut out[..n], &y[..n]);
    match *terms {
        [] => out.copy_from_slice(y),
        [(j0, a0)] => {
            let (k0, a0) = (stage(k, j0, n), h * a0);
            for ((o, &yl), &x0) in out.iter_mut().zip(y).zip(k0) {
                *o = yl + a0 * x0;
            }
        }
        [(j0, a0), (j1, a1)] => {
            let (k0, k1) = (stage(k, j0, n), stage(k, j1, n));
            for (((o, &yl), &x0), &x1) in out.iter_mut().zip(y).zip(k0).zip(k1) {
                *o = yl + h * (a0 * x0 + a1 * x1);
            }
        }
        [(j0, a0), (j1, a1), (j2, a2)] => {
            let (k0, k1, k2) = (stage(k, j0, n), stage(k, j1, n), stage(k, j2, n));
            for ((((o, &yl), &x0), &x1), &x2) in out.iter_mut().zip(y).zip(k0).zip(k1).zip(k2) {
                *o = yl + h * (a0 * x0 + a1 * x1 + a2 * x2);
            }
        }
        [(j0, a0), (j1, a1), (j2, a2), (j3, a3)] => {
            let (k0, k1) = (stage(k, j0, n), stage(k, j1, n));
            let (k2, k3) = (stage(k, j2, n), stage(k, j3, n));
            for (((((o, &yl), &x0), &x1), &x2), &x3) in
                out.iter_mut().zip(y).zip(k0).zip(k1).zip(k2).zip(k3)
            {
                *o = yl + h * (a0 * x0 + a1 * x1 + a2 * x2 + a3 * x3);
            }
        }
        _ => {
            out.copy_from_slice(y);
            for &(j, a) in terms {
                let ha = h * a;
                for (o, &x) in out.iter_mut().zip(stage(k, j, n)) {
                    *o += ha * x;
                }
            }
        }
    }
}

/// y += h Σ coef·k_j in place, fused for up to four terms.
#[inline(always)]
fn accumulate(y: &mut [f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    small_n!(n, |m| accumulate_body(y, h, terms, k, m))
}

#[inline(always)]
fn accumulate_body(y: &mut [f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    let y = &mut y[..n];
    match *terms {
        [(j0, a0), (j1, a1), (j2, a2), (j3, a3)] => {
            let (k0, k1) = (stage(k, j0, n), stage(k, j1, n));
            let (k2, k3) = (stage(k, j2, n), stage(k, j3, n));
            for ((((yl, &x0), &x1), &x2), &x3) in y.iter_mut().zip(k0).zip(k1).zip(k2).zip(k3) {
                *yl += h * (a0 * x0 + a1 * x1 + a2 * x2 + a3 * x3);
            }
        }
        [(j0, a0), (j1, a1), (j2, a2)] => {
            let (k0, k1, k2) = (stage(k, j0, n), stage(k, j1, n), stage(k, j2, n));
            for (((yl, &x0), &x1), &x2) in y.iter_mut().zip(k0).zip(k1).zip(k2) {
                *yl += h * (a0 * x0 + a1 * x1 + a2 * x2);
            }
        }
        [(j0, a0), (j1, a1)] => {
            let (k0, k1) = (stage(k, j0, n), stage(k, j1, n));
            for ((yl, &x0), &x1) in y.iter_mut().zip(k0).zip(k1) {
                *yl += h * (a0 * x0 + a1 * x1);
            }
        }
        _ => {
            for &(j, a) in terms {
                let ha = h * a;
                for (yl, &x) in y.iter_mut().zip(stage(k, j, n)) {
                    *yl += ha * x;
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
        check_start(problem, t0, y0)?;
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
            let ti = self.t + self.c[i] * h;
            let row = &self.coefs[self.row_start[i]..self.row_start[i + 1]];
            if row.is_empty() {
                problem.rhs(ti, &self.y, ki);
                if let Some(st) = self.stage_states.as_mut() {
                    st[i * n..(i + 1) * n].copy_from_slice(&self.y);
                }
            } else {
                combine(&mut self.ytmp, &self.y, h, row, done, n);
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
