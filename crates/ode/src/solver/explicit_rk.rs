//! The one generic explicit Runge–Kutta loop, over any [`ButcherTableau`].

use super::const_rk::{Terms, const_sum, nonzero_count, stage as const_stage_of};
use super::{check_start, check_step};
use crate::kernel::const_dispatch;
use crate::method::{Method, Stepper};
use crate::schemes::registry::{FastPath, tableau_fast_path};
use crate::tableau::ConstTableau;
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
    /// The built-in tableau this one was taken from (unchanged), whose specialised step runs on systems of
    /// ≤ 8 components.
    fast: Option<FastPath>,
    /// Take the specialised step when there is one (off only in the test that compares both paths).
    specialised: bool,
}

/// The registry's fast-path tag of the built-in `t` was taken from, while its coefficients are still that
/// built-in's storage ([`crate::schemes::registry`]), if it is one of the explicit tableaux with a
/// specialised step (every coefficient a constant, [`ConstTableau`]); `None` for any other tableau, changed
/// clones included, and for the pairs' tags (their specialised code is the adaptive solver's).
fn fast_rk(t: &ButcherTableau) -> Option<FastPath> {
    use FastPath::*;
    tableau_fast_path(t)
        .filter(|f| matches!(f, Euler | Midpoint | Heun | Ralston | Rk3 | Rk4 | Rk38))
}

impl ExplicitRk {
    /// A solver for `tableau` on a problem of dimension `n`; fails if the tableau is implicit or inconsistent.
    pub fn new(tableau: ButcherTableau, n: usize) -> Result<Self> {
        tableau.check()?;
        if !tableau.is_explicit() {
            return Err(Error::invalid(format!(
                "tableau {} is implicit (A has entries on or above the diagonal); ExplicitRk needs a strictly lower-triangular A",
                tableau.name
            )).with_param(crate::Param::Tableau));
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
            fast: fast_rk(&tableau),
            specialised: true,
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
/// Systems of up to 8 components get a copy of the body with n a constant (`const_dispatch!`), so the
/// loops unroll completely; the arithmetic is the same in every copy.
#[inline(always)]
fn combine(out: &mut [f64], y: &[f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    const_dispatch!(
        n,
        dims,
        |N| combine_body(out, y, h, terms, k, N),
        _ => combine_body(out, y, h, terms, k, n)
    )
}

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
    const_dispatch!(
        n,
        dims,
        |N| accumulate_body(y, h, terms, k, N),
        _ => accumulate_body(y, h, terms, k, n)
    )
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

impl ExplicitRk {
    /// [`Stepper::step`] for built-in tableau T on dimension N: the same arithmetic in the same order as
    /// the generic loop (`combine` and `accumulate`: one term as y + (h·a)·k, two to four as
    /// y + h·(Σ a·k) summed left to right, more term by term), with every coefficient a constant and the
    /// state and stage arguments in registers.
    #[inline(always)]
    fn const_step<P: Problem + ?Sized, T: ConstTableau, const N: usize>(
        &mut self,
        problem: &P,
        h: f64,
    ) {
        debug_assert!(T::S <= 12 && self.n == N);
        let t = self.t;
        let y: [f64; N] = self.y[..N].try_into().expect("dimension N");
        let k = &mut self.k[..T::S * N];
        macro_rules! stages {
            ($($i:literal)*) => {
                $(if $i < T::S {
                    Self::const_stage::<P, T, N, $i>(problem, t, h, &y, k);
                })*
            };
        }
        stages!(0 1 2 3 4 5 6 7 8 9 10 11);
        let mut y1 = y;
        if (2..=4).contains(&nonzero_count(T::B, T::S)) {
            let (sum, _) = const_sum::<N>(T::B, T::S, k);
            for l in 0..N {
                y1[l] += h * sum[l];
            }
        } else {
            macro_rules! weights {
                ($($j:literal)*) => {
                    $(if $j < T::S && T::B[$j] != 0.0 {
                        let (hb, kj) = (h * T::B[$j], const_stage_of::<N>(k, $j));
                        for l in 0..N {
                            y1[l] += hb * kj[l];
                        }
                    })*
                };
            }
            weights!(0 1 2 3 4 5 6 7 8 9 10 11);
        }
        self.y[..N].copy_from_slice(&y1);
        self.t += h;
        self.stats.steps += 1;
        self.stats.rhs_evals += T::S as u64;
    }

    /// Stage I of T on dimension N: kᵢ = f(t + cᵢh, y + h Σⱼ aᵢⱼkⱼ) into `k`.
    #[inline(always)]
    fn const_stage<P: Problem + ?Sized, T: ConstTableau, const N: usize, const I: usize>(
        problem: &P,
        t: f64,
        h: f64,
        y: &[f64; N],
        k: &mut [f64],
    ) {
        let (done, rest) = k.split_at_mut(I * N);
        let row = &T::A[I * T::S..I * T::S + I];
        let ti = t + T::C[I] * h;
        let mut z = *y;
        match nonzero_count(row, I) {
            0 => {}
            1..=4 => match const_sum::<N>(row, I, done) {
                (_, Terms::One(j, a)) => {
                    let (kj, ha) = (const_stage_of::<N>(done, j), h * a);
                    for l in 0..N {
                        z[l] += ha * kj[l];
                    }
                }
                (sum, _) => {
                    for l in 0..N {
                        z[l] += h * sum[l];
                    }
                }
            },
            _ => {
                macro_rules! terms {
                    ($($j:literal)*) => {
                        $(if $j < I && row[$j] != 0.0 {
                            let (ha, kj) = (h * row[$j], const_stage_of::<N>(done, $j));
                            for l in 0..N {
                                z[l] += ha * kj[l];
                            }
                        })*
                    };
                }
                terms!(0 1 2 3 4 5 6 7 8 9 10 11);
            }
        }
        problem.rhs(ti, &z, &mut rest[..N]);
    }
}

impl<P: Problem + ?Sized> Method<P> for ExplicitRk {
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
            let (trace, specialised) = (self.stage_states.is_some(), self.specialised);
            *self = if trace { fresh.with_trace() } else { fresh };
            self.specialised = specialised;
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.stats = Stats::default();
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

impl<P: Problem + ?Sized> Stepper<P> for ExplicitRk {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(&self.tableau.name, h)?;
        if let (Some(fast), true, None) = (self.fast, self.specialised, &self.stage_states) {
            macro_rules! go {
                ($c:ty) => {
                    const_dispatch!(
                        self.n,
                        dims,
                        |N| return Ok(self.const_step::<P, $c, N>(problem, h)),
                        _ => {}
                    )
                };
            }
            use crate::schemes::{euler, heun, midpoint, ralston, rk3, rk4, rk38};
            match fast {
                FastPath::Euler => go!(euler::Coefficients),
                FastPath::Midpoint => go!(midpoint::Coefficients),
                FastPath::Heun => go!(heun::Coefficients),
                FastPath::Ralston => go!(ralston::Coefficients),
                FastPath::Rk3 => go!(rk3::Coefficients),
                FastPath::Rk4 => go!(rk4::Coefficients),
                FastPath::Rk38 => go!(rk38::Coefficients),
                // `fast_rk` keeps only the tags above.
                _ => {}
            }
        }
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schemes::{euler, heun, midpoint, ralston, rk3, rk4, rk38};
    use crate::zoo;

    /// Every state and stage slope of 200 fixed steps, as bits.
    fn run<P: Problem>(
        p: &P,
        t: &ButcherTableau,
        y0: &[f64],
        h: f64,
        specialised: bool,
    ) -> Vec<u64> {
        let mut s = ExplicitRk::new(t.clone(), y0.len()).unwrap();
        assert!(s.fast.is_some(), "{} has a specialised step", t.name);
        s.specialised = specialised;
        Method::<P>::reset(&mut s, p, 0.0, y0).unwrap();
        let mut bits = Vec::new();
        for _ in 0..200 {
            s.step(p, h).unwrap();
            // The stage slopes too: a changed rounding in a stage's argument is often rounded away in y.
            bits.extend(s.y.iter().chain(&s.k).map(|x| x.to_bits()));
        }
        assert_eq!(s.stats.rhs_evals, 200 * t.stages as u64);
        bits
    }

    #[test]
    fn specialised_step_is_bit_identical_to_the_generic_loop() {
        let lorenz = zoo::Lorenz::CLASSIC;
        let kepler = zoo::Kepler { e: 0.5 };
        let k0 = zoo::get("kepler").unwrap().y0;
        let logistic = zoo::Logistic::SEED;
        for t in [
            euler::TABLEAU,
            midpoint::TABLEAU,
            heun::TABLEAU,
            ralston::TABLEAU,
            rk3::TABLEAU,
            rk4::TABLEAU,
            rk38::TABLEAU,
        ] {
            let l0 = [1.0, 1.0, 1.0];
            assert_eq!(
                run(&lorenz, &t, &l0, 0.005, true),
                run(&lorenz, &t, &l0, 0.005, false),
                "{} lorenz",
                t.name
            );
            assert_eq!(
                run(&kepler, &t, &k0, 0.01, true),
                run(&kepler, &t, &k0, 0.01, false),
                "{} kepler",
                t.name
            );
            assert_eq!(
                run(&logistic, &t, &[10.0], 0.001, true),
                run(&logistic, &t, &[10.0], 0.001, false),
                "{} logistic",
                t.name
            );
            // From q ≈ 0 the stage increments are not small against the state, so a reordered product
            // (h·(a·k) for (h·a)·k) is not rounded away when it is added to y.
            let osc = zoo::Harmonic { omega: 1.0 };
            assert_eq!(
                run(&osc, &t, &[1e-3, 0.7312], 0.0137, true),
                run(&osc, &t, &[1e-3, 0.7312], 0.0137, false),
                "{} harmonic",
                t.name
            );
        }
        // A copy of RK4 takes the specialised step; one whose coefficients were changed does not.
        let mut other = rk4::TABLEAU;
        assert_eq!(fast_rk(&other), Some(FastPath::Rk4));
        other.b = vec![0.25, 0.25, 0.25, 0.25].into();
        assert_eq!(fast_rk(&other), None);
    }
}
