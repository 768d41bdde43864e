//! The one generic adaptive loop for embedded explicit Runge–Kutta pairs ([`EmbeddedTableau`]), with
//! Hairer's error norm, controller and initial step, FSAL reuse and lazy dense output.

use super::const_rk::{Terms, const_sum, stage};
use super::{check_start, check_step};
use crate::control::tolerance::scale;
use crate::control::{Controller, ControllerParams, Tolerances};
use crate::dense::DenseOutput;
use crate::kernel::initial_step::hairer_initial_step;
use crate::kernel::{RmsNorm, const_dispatch};
use crate::method::{Adaptive, Attempt, Method, Stepper};
use crate::tableau_embedded::{ConstPair, EmbeddedTableau, ErrorEstimate, MAX_CONST_STAGES};
use crate::{Error, Problem, Result, Stats};
use std::sync::{Arc, OnceLock};

/// Where f(t, y) at the current point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum K0 {
    /// In stage slot 0.
    Valid,
    /// In the end-stage slot (FSAL, or evaluated after acceptance): copy before the next step.
    AtEnd,
    /// Not evaluated yet (fixed-step use of a non-FSAL pair).
    Missing,
}

/// The generic embedded Runge–Kutta solver: one loop for BS3, DOPRI5, Tsit5, DOP853 and any user pair.
///
/// Each attempt evaluates the stages 2…s (stage 1 is reused: FSAL, or f(t + h, y₁) evaluated after the
/// previous acceptance as dop853.f does), forms y₁ and the error estimate in one pass, and asks the
/// [`Controller`]. Dense output is built only when [`prepare_dense`](Adaptive::prepare_dense) is
/// called. Also a fixed-step [`Stepper`] (no error control), which keeps FSAL reuse.
#[derive(Debug, Clone)]
pub struct AdaptiveRk {
    tableau: EmbeddedTableau,
    /// What the loop needs from the tableau, derived once per built-in pair (shared by every solver).
    data: Arc<PairData>,
    n: usize,
    t: f64,
    /// Every vector in one allocation: three state slots (y, y₁ and the previous step's start, which trade
    /// roles as steps are accepted: see `rot`), `ytmp`, `scratch` (the error estimate's stage sums), then
    /// the stages k (`total_stages` × n). One allocation instead of six: a solve of a short run on a small
    /// system spent a fifth of its instructions in the allocator.
    buf: Vec<f64>,
    /// Which state slot holds y: y is slot `rot`, y₁ slot `rot + 1` and y_old slot `rot + 2` (mod 3), so
    /// accepting a step is `rot += 1`.
    rot: u8,
    k0: K0,
    t_old: f64,
    h_old: f64,
    has_step: bool,
    dense: DenseOutput,
    controller: Controller,
    last_step: Option<f64>,
    stats: Stats,
    /// Take the specialised step when the pair and the dimension have one (off only in the tests that
    /// compare both paths).
    specialised: bool,
}

/// The coefficients of a checked pair in the form the loop uses: sparse rows, nodes, weights, error terms,
/// dense weights. Independent of the dimension and of the controller, so a built-in pair's is derived once
/// per process and shared ([`pair_data`]).
#[derive(Debug)]
struct PairData {
    /// Non-zero (j, aᵢⱼ) of every extended stage (step stages, end stage, dense stages).
    rows: Vec<Vec<(usize, f64)>>,
    c: Vec<f64>,
    weights: Vec<(usize, f64)>,
    err_terms: Vec<(usize, f64)>,
    /// Non-zero b̃ᵢ of DOP853's 3rd-order solution.
    tilde_terms: Vec<(usize, f64)>,
    /// Stiffness test: the stage m at t + h compared with the end slope, the non-zero (j, bⱼ − aₘⱼ) so
    /// that y₁ − Yₘ = h Σ (bⱼ − aₘⱼ) kⱼ, and the pair's boundary; `None` if the pair has no test.
    stiff: Option<StiffnessTest>,
    dense_terms: Vec<Vec<(usize, f64)>>,
    degree: usize,
    end: usize,
    /// The built-in pair whose specialised step applies (the pair is that built-in, unchanged).
    fast: Option<Fast>,
}

/// When `$s` (an [`AdaptiveRk`]) has a specialised step, evaluates `$body` with the type `$pair` set to the
/// pair's [`ConstPair`] and the const `$n` to the dimension (1 … 8); otherwise does nothing.
macro_rules! with_fast {
    ($s:expr, |$pair:ident, $n:ident| $body:expr) => {
        if $s.specialised {
            macro_rules! dims {
                ($p:ty) => {{
                    type $pair = $p;
                    const_dispatch! { $s.n, dims, |$n| $body, _ => {} }
                }};
            }
            match $s.data.fast {
                Some(Fast::Dopri5) => dims!(crate::schemes::dopri5::Pair),
                Some(Fast::Dop853) => dims!(crate::schemes::dop853::Pair),
                None => {}
            }
        }
    };
}

mod specialised;
pub(crate) use specialised::RunOn;

/// The built-in pairs with a specialised, monomorphised step ([`ConstPair`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fast {
    Dopri5,
    Dop853,
}

/// The stage m at t + h, the terms (j, bⱼ − aₘⱼ) of y₁ − Yₘ, and the boundary.
type StiffnessTest = (usize, Vec<(usize, f64)>, f64);

fn nonzero(v: impl IntoIterator<Item = f64>) -> Vec<(usize, f64)> {
    v.into_iter()
        .enumerate()
        .filter(|&(_, x)| x != 0.0)
        .collect()
}

/// out[l] = Σⱼ aⱼ kⱼ[l] for every component l, the sum taken left to right over `terms` (as in Hairer's
/// codes, so every stage is bit-identical to a plain loop). The term count is dispatched to a const-generic
/// kernel: with T known the inner sum unrolls, the T stage slices are cut once with length n (no bounds
/// checks inside) and the coefficients sit in registers, which matters for systems of a few components.
/// Systems of up to 8 components take a kernel with the dimension as a constant instead: the running sums
/// live in registers as one array and each term is one (vectorised) multiply–add over it.
fn lincomb_into(out: &mut [f64], terms: &[(usize, f64)], k: &[f64], n: usize) {
    const_dispatch!(n, dims, |N| return lincomb_small::<N>(out, terms, k), _ => {});
    let out = &mut out[..n];
    if terms.is_empty() {
        return out.fill(0.0);
    }
    const_dispatch!(
        terms.len(),
        [1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16],
        |T| lincomb_const::<T>(out, terms, k, n),
        _ => {
            for (l, o) in out.iter_mut().enumerate() {
                let mut s = 0.0;
                for &(j, a) in terms {
                    s += a * k[j * n + l];
                }
                *o = s;
            }
        }
    )
}

/// [`lincomb_into`] for dimension N: acc = a₀k₀, then acc += aⱼkⱼ term by term (the same left-to-right sum).
#[inline(always)]
fn lincomb_small<const N: usize>(out: &mut [f64], terms: &[(usize, f64)], k: &[f64]) {
    let out: &mut [f64; N] = (&mut out[..N]).try_into().expect("length N");
    let Some((&(j0, a0), rest)) = terms.split_first() else {
        out.fill(0.0);
        return;
    };
    let stage = |j: usize| -> &[f64; N] { k[j * N..][..N].try_into().expect("length N") };
    let k0 = stage(j0);
    let mut acc: [f64; N] = std::array::from_fn(|l| a0 * k0[l]);
    for &(j, a) in rest {
        let kj = stage(j);
        for l in 0..N {
            acc[l] += a * kj[l];
        }
    }
    *out = acc;
}

#[inline(always)]
fn lincomb_const<const T: usize>(out: &mut [f64], terms: &[(usize, f64)], k: &[f64], n: usize) {
    let ks: [&[f64]; T] = std::array::from_fn(|i| &k[terms[i].0 * n..][..n]);
    let a: [f64; T] = std::array::from_fn(|i| terms[i].1);
    for (l, o) in out.iter_mut().enumerate() {
        let mut s = a[0] * ks[0][l];
        for i in 1..T {
            s += a[i] * ks[i][l];
        }
        *o = s;
    }
}

/// out = y + h Σ aⱼkⱼ, the sum taken left to right before the multiplication by h (as in Hairer's codes);
/// a single term is y + (h a) k.
#[inline]
fn combine(out: &mut [f64], y: &[f64], h: f64, terms: &[(usize, f64)], k: &[f64], n: usize) {
    let (out, y) = (&mut out[..n], &y[..n]);
    match *terms {
        [] => out.copy_from_slice(y),
        [(j0, a0)] => {
            let (k0, ha) = (&k[j0 * n..][..n], h * a0);
            for ((o, &yl), &kl) in out.iter_mut().zip(y).zip(k0) {
                *o = yl + ha * kl;
            }
        }
        _ => {
            lincomb_into(out, terms, k, n);
            for (o, &yl) in out.iter_mut().zip(y) {
                *o = yl + h * *o;
            }
        }
    }
}

impl PairData {
    /// Checks the pair and derives the loop's data (allocates); `stiffness_bound` is the boundary of
    /// Hairer's stiffness test for a built-in pair that has one ([`crate::schemes::SchemeInfo`]), `None`
    /// for any other pair (their constants are not Hairer's, and we have not calibrated any).
    fn derive(tableau: &EmbeddedTableau, stiffness_bound: Option<f64>) -> Result<Self> {
        let parts = tableau.checked_parts()?;
        let s = tableau.stages();
        let m = tableau.total_stages();
        let a = &parts.a;
        let rows = (0..m)
            .map(|i| nonzero((0..i).map(|j| a[i * m + j])))
            .collect();
        let b = &tableau.method.b;
        let weights = nonzero(b.iter().copied());
        let err_terms = nonzero((0..s).map(|i| b[i] - tableau.b_hat[i]));
        let tilde_terms = match tableau.error {
            ErrorEstimate::Blended { b_tilde, .. } => nonzero(b_tilde.iter().copied()),
            ErrorEstimate::Difference => Vec::new(),
        };
        let stiff = stiffness_bound.and_then(|bound| {
            // dopri5.f compares f(Y₆) with f(y₁) (FSAL stage 7), dop853.f f(Y₁₂) with f(t + h, y₁).
            let st = if tableau.fsal {
                s.checked_sub(2)?
            } else {
                s.checked_sub(1)?
            };
            ((parts.c[st] - 1.0).abs() < 1e-14)
                .then(|| (st, nonzero((0..s).map(|j| b[j] - a[st * m + j])), bound))
        });
        let (degree, r) = (parts.degree, &parts.r);
        let dense_terms = (0..degree)
            .map(|p| nonzero((0..m).map(|i| r[i * degree + p])))
            .collect();
        Ok(Self {
            rows,
            c: parts.c,
            weights,
            err_terms,
            tilde_terms,
            stiff,
            dense_terms,
            degree,
            end: tableau.end_stage(),
            fast: None,
        })
    }
}

/// The loop's data for `tableau`: for a built-in pair (the registry's mark, trusted while everything the
/// data depends on is still the pair's own storage: [`crate::schemes::registry`]) checked and derived once
/// per process and shared, so a solver's construction then allocates only its state-sized buffers; for any
/// other pair, changed clones of built-ins included, checked and derived now.
fn pair_data(tableau: &EmbeddedTableau) -> Result<Arc<PairData>> {
    use crate::schemes::registry::{FastPath, pair_origin};
    static SHARED: [OnceLock<Arc<PairData>>; 5] = [const { OnceLock::new() }; 5];
    let built_in = pair_origin(tableau).and_then(|info| {
        let (slot, fast) = match info.fast? {
            FastPath::Dopri5 => (0, Some(Fast::Dopri5)),
            FastPath::Dop853 => (1, Some(Fast::Dop853)),
            FastPath::Tsit5 => (2, None),
            FastPath::Bs3 => (3, None),
            FastPath::Vern7 => (4, None),
            _ => return None,
        };
        Some((&SHARED[slot], fast, info.stiffness_bound))
    });
    let Some((cell, fast, bound)) = built_in else {
        return Ok(Arc::new(PairData::derive(tableau, None)?));
    };
    if let Some(d) = cell.get() {
        return Ok(Arc::clone(d));
    }
    let mut d = PairData::derive(tableau, bound)?;
    d.fast = fast;
    let d = Arc::new(d);
    Ok(Arc::clone(cell.get_or_init(|| d)))
}

impl AdaptiveRk {
    /// A solver for `tableau` on a problem of dimension `n` with the pair's own controller constants
    /// (allocates every buffer); fails if the tableau is inconsistent.
    pub fn new(tableau: EmbeddedTableau, n: usize) -> Result<Self> {
        let params = tableau.controller;
        Self::with_controller(tableau, n, params)
    }

    /// Like [`new`](Self::new) with other controller constants.
    pub fn with_controller(
        tableau: EmbeddedTableau,
        n: usize,
        params: ControllerParams,
    ) -> Result<Self> {
        params.validate()?;
        let data = pair_data(&tableau)?;
        let m = tableau.total_stages();
        Ok(Self {
            n,
            t: 0.0,
            buf: vec![0.0; (5 + m) * n],
            rot: 0,
            k0: K0::Missing,
            t_old: 0.0,
            h_old: 0.0,
            has_step: false,
            dense: DenseOutput::new(n, data.degree),
            controller: Controller::new(params),
            last_step: None,
            stats: Stats::default(),
            specialised: data.fast.is_some(),
            data,
            tableau,
        })
    }

    /// The pair.
    pub fn tableau(&self) -> &EmbeddedTableau {
        &self.tableau
    }

    /// See [`Adaptive::stiffness_bound`].
    pub fn stiffness_bound(&self) -> Option<f64> {
        self.data.stiff.as_ref().map(|s| s.2)
    }

    /// See [`Adaptive::h_lambda`].
    pub fn h_lambda(&self) -> Option<f64> {
        let (m, terms, _) = self.data.stiff.as_ref()?;
        if !self.has_step || self.k0 != K0::AtEnd {
            return None;
        }
        let (n, h, k) = (self.n, self.h_old, self.k());
        let end = self.data.end;
        let (ke, km) = (&k[end * n..][..n], &k[m * n..][..n]);
        let (mut num, mut den) = (0.0, 0.0);
        for l in 0..n {
            num += (ke[l] - km[l]) * (ke[l] - km[l]);
            let mut s = 0.0;
            for &(j, a) in terms {
                s += a * k[j * n + l];
            }
            let d = h * s;
            den += d * d;
        }
        // As in dopri5.f: no information when the two points coincide.
        Some(if den > 0.0 {
            h.abs() * (num / den).sqrt()
        } else {
            0.0
        })
    }

    /// The controller (constants and memory).
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Offset of the state slot that currently plays `role` (0: y, 1: y₁, 2: y_old).
    #[inline(always)]
    fn slot(&self, role: u8) -> usize {
        let r = self.rot + role;
        (if r >= 3 { r - 3 } else { r }) as usize * self.n
    }

    /// Offset of the stages in `buf`.
    #[inline(always)]
    fn k_at(&self) -> usize {
        5 * self.n
    }

    /// The current state.
    #[inline(always)]
    fn y_now(&self) -> &[f64] {
        &self.buf[self.slot(0)..][..self.n]
    }

    /// The stages.
    #[inline(always)]
    fn k(&self) -> &[f64] {
        &self.buf[self.k_at()..]
    }

    /// All vectors at once, as disjoint slices of `buf`.
    #[inline(always)]
    fn parts(&mut self) -> Parts<'_> {
        Parts::of(&mut self.buf, self.n, self.rot)
    }
}

/// The solver's vectors, borrowed at once from its buffer.
struct Parts<'a> {
    y: &'a mut [f64],
    y_new: &'a mut [f64],
    y_old: &'a mut [f64],
    ytmp: &'a mut [f64],
    scratch: &'a mut [f64],
    k: &'a mut [f64],
}

impl<'a> Parts<'a> {
    /// Splits `buf` (dimension n, rotation `rot`; see [`AdaptiveRk`]'s fields).
    #[inline(always)]
    fn of(buf: &'a mut [f64], n: usize, rot: u8) -> Self {
        let (states, rest) = buf.split_at_mut(3 * n);
        let (ytmp, rest) = rest.split_at_mut(n);
        let (scratch, k) = rest.split_at_mut(n);
        let (s0, s12) = states.split_at_mut(n);
        let (s1, s2) = s12.split_at_mut(n);
        let (y, y_new, y_old) = match rot {
            0 => (s0, s1, s2),
            1 => (s1, s2, s0),
            _ => (s2, s0, s1),
        };
        Parts {
            y,
            y_new,
            y_old,
            ytmp,
            scratch,
            k,
        }
    }
}

impl AdaptiveRk {
    fn start<P: Problem + ?Sized>(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        if self.n != y0.len() {
            let (params, sp) = (*self.controller.params(), self.specialised);
            *self = AdaptiveRk::with_controller(self.tableau.clone(), y0.len(), params)?;
            self.specialised &= sp;
        }
        self.t = t0;
        let n = self.n;
        let p = self.parts();
        p.y.copy_from_slice(y0);
        problem.rhs(t0, p.y, &mut p.k[..n]);
        self.stats.rhs_evals += 1;
        let k = self.k();
        if let Some(i) = k[..n].iter().position(|x| !x.is_finite()) {
            return Err(Error::invalid(format!(
                "the right-hand side is {} in component {i} at the initial point t = {t0}",
                k[i]
            )));
        }
        self.k0 = K0::Valid;
        self.has_step = false;
        self.dense.invalidate();
        Ok(())
    }

    /// Puts f(t, y) into slot 0.
    fn ensure_k0<P: Problem + ?Sized>(&mut self, problem: &P) {
        let n = self.n;
        match self.k0 {
            K0::Valid => {}
            K0::AtEnd => {
                let end = self.data.end * n;
                let (first, rest) = self.parts().k.split_at_mut(end);
                first[..n].copy_from_slice(&rest[..n]);
            }
            K0::Missing => {
                let t = self.t;
                let p = self.parts();
                problem.rhs(t, p.y, &mut p.k[..n]);
                self.stats.rhs_evals += 1;
            }
        }
        self.k0 = K0::Valid;
    }

    /// Stages 2…s and y₁ (into `y_new`); for non-FSAL pairs `ytmp` is left holding Σ bᵢkᵢ.
    fn stages<P: Problem + ?Sized>(&mut self, problem: &P, h: f64) {
        let n = self.n;
        let s = self.tableau.stages();
        let fsal = self.tableau.fsal;
        let (d, t) = (&*self.data, self.t);
        let p = Parts::of(&mut self.buf, n, self.rot);
        for i in 1..s {
            let (done, rest) = p.k.split_at_mut(i * n);
            let ki = &mut rest[..n];
            let ti = t + d.c[i] * h;
            if fsal && i == s - 1 {
                combine(p.y_new, p.y, h, &d.rows[i], done, n);
                problem.rhs(ti, p.y_new, ki);
            } else {
                combine(p.ytmp, p.y, h, &d.rows[i], done, n);
                problem.rhs(ti, p.ytmp, ki);
            }
        }
        if !fsal {
            // As dop853.f: the weighted slope sum first, then y₁ = y + h·sum.
            lincomb_into(p.ytmp, &d.weights, p.k, n);
            for ((yn, &yl), &bk) in p.y_new[..n].iter_mut().zip(&p.y[..n]).zip(&p.ytmp[..n]) {
                *yn = yl + h * bk;
            }
        }
        self.stats.rhs_evals += (s - 1) as u64;
    }

    /// The weighted RMS norm of the error estimate of the stages just computed (the stage sums go through
    /// `scratch`).
    fn error_norm(&mut self, h: f64, tol: &Tolerances) -> f64 {
        let n = self.n;
        let d = &*self.data;
        let p = Parts::of(&mut self.buf, n, self.rot);
        let k = &*p.k;
        lincomb_into(p.scratch, &d.err_terms, k, n);
        let (y, y_new, sum) = (&p.y[..n], &p.y_new[..n], &p.scratch[..n]);
        let scalars = tol.scalars();
        match self.tableau.error {
            ErrorEstimate::Difference => {
                let mut acc = RmsNorm::new();
                if let Some((rtol, atol)) = scalars {
                    for ((&s, &y0), &y1) in sum.iter().zip(y).zip(y_new) {
                        acc.add(s * h, scale(rtol, atol, y0, y1));
                    }
                } else {
                    for (l, ((&s, &y0), &y1)) in sum.iter().zip(y).zip(y_new).enumerate() {
                        acc.add(s * h, tol.scale(l, y0, y1));
                    }
                }
                acc.rms(n)
            }
            ErrorEstimate::Blended { .. } => {
                let (mut err5, mut err3) = (RmsNorm::new(), RmsNorm::new());
                let ytmp = &p.ytmp[..n];
                let tilde = &d.tilde_terms;
                for l in 0..n {
                    let sk = match scalars {
                        Some((rtol, atol)) => scale(rtol, atol, y[l], y_new[l]),
                        None => tol.scale(l, y[l], y_new[l]),
                    };
                    // E₃ = Σ bᵢkᵢ − Σ b̃ᵢkᵢ, subtracted term by term as dop853.f does.
                    let mut e3 = ytmp[l];
                    for &(j, a) in tilde {
                        e3 -= a * k[j * n + l];
                    }
                    err3.add(e3, sk);
                    err5.add(sum[l], sk);
                }
                RmsNorm::blended(err5, err3, h, n)
            }
        }
    }

    /// Moves the state to the end of the step just computed.
    fn accept<P: Problem + ?Sized>(&mut self, problem: &P, h: f64, eager_end: bool) {
        let n = self.n;
        if !self.tableau.fsal {
            if eager_end {
                let (e, t) = (self.data.end * n, self.t);
                let p = self.parts();
                problem.rhs(t + h, p.y_new, &mut p.k[e..e + n]);
                self.stats.rhs_evals += 1;
                self.k0 = K0::AtEnd;
            } else {
                self.k0 = K0::Missing;
            }
        } else {
            self.k0 = K0::AtEnd;
        }
        // y_old ← y, y ← y₁, and y₁'s slot takes the old y_old: a rotation of the three slots.
        self.rot = if self.rot == 2 { 0 } else { self.rot + 1 };
        self.t_old = self.t;
        self.h_old = h;
        self.t += h;
        self.has_step = true;
        self.last_step = Some(h);
        self.stats.steps += 1;
    }

    /// Stages, y₁ and the error norm: the pair's specialised step for a built-in pair on a system of up
    /// to 8 components, else the generic loop (the same arithmetic in the same order either way).
    fn stages_and_error<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        h: f64,
        tol: &Tolerances,
    ) -> f64 {
        with_fast!(self, |Pair, N| return self
            .const_step::<P, Pair, N>(problem, h, tol));
        self.ensure_k0(problem);
        self.stages(problem, h);
        self.error_norm(h, tol)
    }

    /// One attempt: `stages` forms the stages, y₁ and the error norm; the controller decides; an accepted
    /// step moves the state. Shared by [`Adaptive::attempt`] and [`Specialised`].
    #[inline(always)]
    fn attempt_with<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        h: f64,
        tol: &Tolerances,
        h_max: f64,
        stages: impl FnOnce(&mut Self, &P, f64, &Tolerances) -> f64,
    ) -> Result<Attempt> {
        check_step(self.tableau.name(), h)?;
        self.has_step = false;
        self.dense.invalidate();
        let err = stages(self, problem, h, tol);
        let (ok, h_next) = self.controller.decide(h, err, h_max);
        if ok {
            self.accept(problem, h, true);
            self.check_state()?;
            Ok(Attempt::Accepted { h, err, h_next })
        } else {
            self.stats.rejected += 1;
            Ok(Attempt::Rejected { h, err, h_next })
        }
    }

    #[inline]
    fn check_state(&self) -> Result<()> {
        // One branch-free pass in the common case; the search for the component only on failure.
        let y = self.y_now();
        if y.iter().all(|x| x.is_finite()) {
            return Ok(());
        }
        if let Some(component) = y.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                step: self.stats.steps,
                t: self.t,
                component,
            });
        }
        Ok(())
    }
}

/// One `reset` for both uses, fixed steps and adaptive: f(t0, y0) is evaluated (stage 1 of the first step).
impl<P: Problem + ?Sized> Method<P> for AdaptiveRk {
    fn name(&self) -> &str {
        self.tableau.name()
    }

    fn order(&self) -> u32 {
        self.tableau.method.order
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        self.stats = Stats::default();
        self.controller.reset();
        self.last_step = None;
        self.start(problem, t0, y0)
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn y(&self) -> &[f64] {
        self.y_now()
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }
}

impl<P: Problem + ?Sized> Adaptive<P> for AdaptiveRk {
    fn restart(&mut self, problem: &P, t: f64, y: &[f64]) -> Result<()> {
        self.controller.clear_rejection();
        self.start(problem, t, y)
    }

    fn initial_step(&mut self, problem: &P, tol: &Tolerances, h_max: f64) -> f64 {
        let n = self.n;
        self.ensure_k0(problem);
        let (iord, t) = (self.tableau.method.order as f64, self.t);
        self.stats.rhs_evals += 1;
        let p = self.parts();
        let (f0, rest) = p.k.split_at_mut(n);
        hairer_initial_step(
            problem,
            tol,
            h_max,
            iord,
            (t, p.y, f0),
            p.ytmp,
            &mut rest[..n],
        )
    }

    fn attempt(&mut self, problem: &P, h: f64, tol: &Tolerances, h_max: f64) -> Result<Attempt> {
        self.attempt_with(problem, h, tol, h_max, Self::stages_and_error)
    }

    fn prepare_dense(&mut self, problem: &P) -> Result<()> {
        if self.dense.is_valid() {
            return Ok(());
        }
        if !self.has_step {
            return Err(Error::invalid(
                "dense output asked for before any step was accepted since the last (re)start",
            ));
        }
        let n = self.n;
        if self.k0 == K0::Missing {
            // The end slope is f at the current point.
            let (e, t) = (self.data.end * n, self.t);
            let p = self.parts();
            problem.rhs(t, p.y, &mut p.k[e..e + n]);
            self.stats.rhs_evals += 1;
            self.k0 = K0::AtEnd;
        }
        let (t0, h) = (self.t_old, self.h_old);
        let d = &*self.data;
        let p = Parts::of(&mut self.buf, n, self.rot);
        for x in d.end + 1..d.rows.len() {
            let (done, rest) = p.k.split_at_mut(x * n);
            combine(p.ytmp, p.y_old, h, &d.rows[x], done, n);
            problem.rhs(t0 + d.c[x] * h, p.ytmp, &mut rest[..n]);
            self.stats.rhs_evals += 1;
        }
        self.dense
            .set_from_stages(t0, h, p.y_old, p.k, &d.dense_terms);
        Ok(())
    }

    fn dense(&self) -> &DenseOutput {
        &self.dense
    }

    fn last_step(&self) -> Option<f64> {
        self.last_step
    }

    fn stiffness_bound(&self) -> Option<f64> {
        AdaptiveRk::stiffness_bound(self)
    }

    fn h_lambda(&self) -> Option<f64> {
        AdaptiveRk::h_lambda(self)
    }
}

/// Fixed steps without error control (for order studies and fixed-step runs of a pair); FSAL is reused.
impl<P: Problem + ?Sized> Stepper<P> for AdaptiveRk {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(self.tableau.name(), h)?;
        self.ensure_k0(problem);
        self.dense.invalidate();
        self.stages(problem, h);
        self.accept(problem, h, false);
        Ok(())
    }
}
