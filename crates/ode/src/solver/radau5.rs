//! Radau IIA of order 5 as in Hairer's RADAU5 (Hairer and Wanner, *Solving ODEs II*, §IV.8): the
//! collocation system Z = h(A ⊗ I)F(Z) for the stage increments Zᵢ = Yᵢ − y is solved by simplified Newton
//! in the variables W = (T⁻¹ ⊗ I)Z, where it splits into one real system with E₁ = γ/h − J and one complex
//! system with E₂ = (α + iβ)/h − J.
//!
//! E₂ is factored as the real 2n×2n matrix [[α/h − J, −β/h], [β/h, α/h − J]] with [`DenseLu`] rather than
//! by a complex LU: the flop count is the same (8n³/3 for both), it needs no second faer entry point in
//! `linalg`, and the real factorization already never allocates; the price is twice the storage of E₂.

use super::implicit::IterationMatrix;
use super::{check_finite_state, check_start, check_step};
use crate::control::Tolerances;
use crate::dense::DenseOutput;
use crate::jacobian::JacobianMethod;
use crate::kernel::RmsNorm;
use crate::method::{Adaptive, Attempt, Method, Stepper};
use crate::problem::check_dim;
use crate::schemes::radau5 as coef;
use crate::{Error, Problem, Result, Stats};
use stepwise_linalg::DenseLu;

/// Maximum Newton iterations per attempt (RADAU5's NIT).
const NIT: u32 = 7;
/// Newton iterations allowed at fixed steps, where no smaller step can be tried.
const NIT_FIXED: u32 = 20;
/// Reuse the Jacobian in the next step when the Newton contraction θ was at most this (THET).
const THET: f64 = 0.001;
/// Safety factor of the step-size controller.
const SAFE: f64 = 0.9;
/// Step ratios h_new/h are kept in [1/FACL, 1/FACR] = [0.2, 8].
const FACL: f64 = 5.0;
const FACR: f64 = 0.125;
/// A proposal h_new/h in [QUOT1, QUOT2] keeps h, and with it the LU factorizations.
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;
/// More than this many consecutive singular iteration matrices end the integration (RADAU5's NSING
/// limit, IDID = −4) instead of halving h forever.
const NSING_MAX: u32 = 5;
/// After Newton diverges or runs out of iterations (θ ≥ 0.99, NIT, a non-finite iterate; not a slow but
/// converging iteration), the retry and the attempts until this many steps are accepted start Newton
/// from Zᵢ = 0 (radau5.f's STARTN, IWORK(4) ≠ 0) instead of extrapolating the last collocation
/// polynomial. A deviation from radau5.f, which uses one choice for the whole run: its documentation
/// recommends zero starting values "if Newton's method has difficulties with convergence", and a
/// failure is where they show. On Robertson at rtol = atol ≥ 1e-4 (above y₂ ≈ 3.6e-5) the polynomial
/// extrapolated over a grown step starts Newton far off in y₂, the loose Newton test (FNEWT·SCAL ≈ 3e-5
/// in y₂ at 1e-3) stops near there, and y₂ is driven below −3.65e-5, where the exact flow blows up
/// (docs/implicit.md). Runs in which Newton never diverges are unchanged.
const ZERO_START_STEPS: u32 = 5;

/// How the adaptive solver chooses its first step when the caller gives none.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Radau5InitialStep {
    /// RADAU5's default h₀ = 1e-6 (bounded by h_max): the step-size controller grows it in a few steps.
    #[default]
    Fixed,
    /// Hairer's HINIT estimate from f(t₀, y₀) and one more evaluation, with the order 4 of the embedded
    /// estimate and the caller's (untransformed) tolerances.
    Hairer,
}

/// How the Newton iteration of one attempt ended.
#[derive(Debug, Clone, Copy)]
enum Newton {
    Converged,
    /// Converging, but too slowly to finish in NIT iterations: retry with h scaled by this.
    Slow(f64),
    /// θ ≥ 0.99, NIT iterations used, a singular matrix or a non-finite iterate: retry with h/2.
    Failed,
}

/// The three-stage Radau IIA method of order 5 (stiffly accurate, L-stable), adaptive like Hairer's
/// RADAU5 or at fixed steps.
///
/// Adaptive steps: Hairer's filtered error estimate (γ/h − J)⁻¹(f(t, y) + Σ ddᵢZᵢ/h), with one more
/// filtered evaluation after the first step or a rejection; Gustafsson's predictive controller with safety
/// min(0.9, 0.9(1 + 2·NIT)/(NEWT + 2·NIT)) and ratios in [0.2, 8]; the Jacobian is kept while Newton
/// contracts with θ ≤ 0.001, and h together with both LUs while the proposed ratio is in [1, 1.2]. Newton
/// starts from the previous step's collocation polynomial, which is also the dense output (from zero for
/// five accepted steps after Newton diverged: a deviation, see `ZERO_START_STEPS`). Tolerances
/// are transformed as in RADAU5: rtol′ = 0.1 rtol^(2/3), atol′ = rtol′·atol/rtol.
#[derive(Debug, Clone)]
pub struct Radau5 {
    n: usize,
    t: f64,
    y: Vec<f64>,
    /// f(t, y) at the current point.
    f0: Vec<f64>,
    /// Stage increments Zᵢ (stage i at `z[i*n..]`), the transformed W, and the Newton correction.
    z: Vec<f64>,
    w: Vec<f64>,
    dw: Vec<f64>,
    ytmp: Vec<f64>,
    cont: Vec<f64>,
    ferr: Vec<f64>,
    scal: Vec<f64>,
    /// The 2n-vector of the complex system.
    rhs2: Vec<f64>,
    im: IterationMatrix,
    e2: DenseLu,
    /// h and Jacobian version of E₂'s factorization.
    e2_key: Option<(f64, u64)>,
    /// The last accepted step: its Zᵢ, its start, its size.
    z_old: Vec<f64>,
    y_prev: Vec<f64>,
    t_prev: f64,
    h_old: f64,
    has_step: bool,
    /// Lagrange weights of the collocation polynomial: coefficient of θ^(m+1) for stage i.
    lag: [[f64; 3]; 3],
    terms: Vec<Vec<(usize, f64)>>,
    zh: Vec<f64>,
    dense: DenseOutput,
    /// Controller and Newton memory.
    first: bool,
    reject: bool,
    faccon: f64,
    theta: f64,
    h_acc: f64,
    err_acc: f64,
    accepted: u64,
    /// The Jacobian was evaluated at the current (t, y).
    caljac: bool,
    need_jac: bool,
    /// Consecutive attempts whose iteration matrix was singular.
    nsing: u32,
    /// Accepted steps left that start Newton from zero (set by a Newton failure).
    zero_start_left: u32,
    initial: Radau5InitialStep,
    method: JacobianMethod,
    stats: Stats,
}

/// Coefficients ℓ[i][m] of θ^(m+1) in the Lagrange polynomial of node cᵢ on {0, c₁, c₂, c₃}.
fn lagrange() -> [[f64; 3]; 3] {
    let c = coef::nodes();
    let mut l = [[0.0; 3]; 3];
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let den = c[i] * (c[i] - c[j]) * (c[i] - c[k]);
        l[i] = [c[j] * c[k] / den, -(c[j] + c[k]) / den, 1.0 / den];
    }
    l
}

impl Radau5 {
    /// A solver for problems of dimension `n` with Jacobians from `method` (allocates).
    pub fn new(n: usize, method: JacobianMethod) -> Result<Self> {
        let lag = lagrange();
        let terms = (0..3)
            .map(|m| (0..3).map(|i| (i, lag[i][m])).collect())
            .collect();
        Ok(Self {
            n,
            t: 0.0,
            y: vec![0.0; n],
            f0: vec![0.0; n],
            z: vec![0.0; 3 * n],
            w: vec![0.0; 3 * n],
            dw: vec![0.0; 3 * n],
            ytmp: vec![0.0; n],
            cont: vec![0.0; n],
            ferr: vec![0.0; n],
            scal: vec![0.0; n],
            rhs2: vec![0.0; 2 * n],
            im: IterationMatrix::new(n, method, 1.0)?,
            e2: DenseLu::new(2 * n),
            e2_key: None,
            z_old: vec![0.0; 3 * n],
            y_prev: vec![0.0; n],
            t_prev: 0.0,
            h_old: 0.0,
            has_step: false,
            lag,
            terms,
            zh: vec![0.0; 3 * n],
            dense: DenseOutput::new(n, 3),
            first: true,
            reject: false,
            faccon: 1.0,
            theta: THET,
            h_acc: 0.0,
            err_acc: 1e-2,
            accepted: 0,
            caljac: false,
            need_jac: true,
            nsing: 0,
            zero_start_left: 0,
            initial: Radau5InitialStep::Fixed,
            method,
            stats: Stats::default(),
        })
    }

    /// The Jacobian method in use (resolved at `reset`).
    pub fn jacobian_method(&self) -> JacobianMethod {
        self.im.method()
    }

    /// Chooses how the first step is picked when the driver is not given one (default
    /// [`Radau5InitialStep::Fixed`], RADAU5's 1e-6).
    pub fn with_initial_step(mut self, initial: Radau5InitialStep) -> Self {
        self.initial = initial;
        self
    }

    /// Evaluates J if needed and makes E₁ = γ/h − J and E₂ = (α + iβ)/h − J current for `h`.
    fn matrices<P: Problem + ?Sized>(&mut self, problem: &P, h: f64) -> Result<bool> {
        if self.need_jac || !self.im.jac_valid {
            if let Err(super::implicit::AttemptFailure::NonFiniteJacobian { component }) =
                self.im.refresh(problem, self.t, &self.y, &mut self.stats)
            {
                return Err(Error::NonFinite {
                    step: self.stats.steps + 1,
                    t: self.t,
                    component,
                });
            }
            self.need_jac = false;
            self.caljac = true;
        } else if !self.caljac {
            self.stats.jac_reuses += 1;
        }
        let (g, al, be) = coef::eigenvalues();
        // E₁ = (γ/h)(I − (h/γ)J): the LU of I − (h/γ)J, solves scaled by h/γ.
        if self.im.ensure_lu(h / g, 0.0, &mut self.stats).is_err() {
            return Ok(false);
        }
        let key = (h, self.im.jac_version);
        if self.e2_key != Some(key) {
            let (n, m) = (self.n, 2 * self.n);
            let (a, b) = (al / h, be / h);
            let e = self.e2.matrix_mut();
            e.fill(0.0);
            for c in 0..n {
                for r in 0..n {
                    let v = -self.im.jac[r + c * n];
                    e[r + c * m] = v;
                    e[r + n + (c + n) * m] = v;
                }
                e[c + c * m] += a;
                e[c + n + (c + n) * m] += a;
                e[c + (c + n) * m] = -b;
                e[c + n + c * m] = b;
            }
            self.stats.lu_factorizations += 1;
            if self.e2.factor_in_place().is_err() {
                self.e2_key = None;
                return Ok(false);
            }
            self.e2_key = Some(key);
        } else {
            self.stats.lu_reuses += 1;
        }
        Ok(true)
    }

    /// Starting values Zᵢ from the last step's collocation polynomial u: Zᵢ = u(1 + cᵢh/h_old) − u(1).
    fn start_values(&mut self, h: f64) {
        let n = self.n;
        if self.first || self.h_old == 0.0 || self.zero_start_left > 0 {
            self.z.fill(0.0);
        } else {
            let c = coef::nodes();
            let r = h / self.h_old;
            for (i, &ci) in c.iter().enumerate() {
                let th = 1.0 + ci * r;
                let wts: [f64; 3] = std::array::from_fn(|j| {
                    let l = self.lag[j];
                    th * (l[0] + th * (l[1] + th * l[2])) - if j == 2 { 1.0 } else { 0.0 }
                });
                let zi = &mut self.z[i * n..(i + 1) * n];
                for l in 0..n {
                    zi[l] = wts[0] * self.z_old[l]
                        + wts[1] * self.z_old[n + l]
                        + wts[2] * self.z_old[2 * n + l];
                }
            }
        }
        for l in 0..n {
            let zs = [self.z[l], self.z[n + l], self.z[2 * n + l]];
            for k in 0..3 {
                self.w[k * n + l] = (0..3).map(|j| coef::TI[k][j] * zs[j]).sum();
            }
        }
    }

    /// Simplified Newton on the transformed system; `scal` must hold the weights. Returns the outcome and
    /// the number of iterations.
    fn newton<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        h: f64,
        fnewt: f64,
        nit: u32,
    ) -> (Newton, u32) {
        let n = self.n;
        let (g, al, be) = coef::eigenvalues();
        let (fac1, alphn, betan) = (g / h, al / h, be / h);
        let c = coef::nodes();
        self.faccon = self.faccon.max(f64::EPSILON).powf(0.8);
        self.theta = THET;
        let (mut dynold, mut thqold) = (0.0, 0.0);
        let mut newt = 0;
        loop {
            if newt >= nit {
                return (Newton::Failed, newt);
            }
            for i in 0..3 {
                for l in 0..n {
                    self.ytmp[l] = self.y[l] + self.z[i * n + l];
                }
                problem.rhs(
                    self.t + c[i] * h,
                    &self.ytmp,
                    &mut self.dw[i * n..(i + 1) * n],
                );
            }
            self.stats.rhs_evals += 3;
            newt += 1;
            self.stats.newton_iterations += 1;
            // dw ← T⁻¹F − Λ W / h, then the two solves.
            for l in 0..n {
                let f = [self.dw[l], self.dw[n + l], self.dw[2 * n + l]];
                let tf: [f64; 3] =
                    std::array::from_fn(|k| (0..3).map(|j| coef::TI[k][j] * f[j]).sum());
                let (w1, w2, w3) = (self.w[l], self.w[n + l], self.w[2 * n + l]);
                self.dw[l] = tf[0] - fac1 * w1;
                self.rhs2[l] = tf[1] - (alphn * w2 - betan * w3);
                self.rhs2[n + l] = tf[2] - (betan * w2 + alphn * w3);
            }
            self.im.lu.solve_in_place(&mut self.dw[..n]);
            let gh = self.im.lu_gh();
            for v in &mut self.dw[..n] {
                *v *= gh;
            }
            self.e2.solve_in_place(&mut self.rhs2);
            self.dw[n..].copy_from_slice(&self.rhs2);
            self.stats.linear_solves += 2;
            let mut sum = 0.0;
            for k in 0..3 {
                for l in 0..n {
                    let q = self.dw[k * n + l] / self.scal[l];
                    sum += q * q;
                }
            }
            let dyno = (sum / (3 * n).max(1) as f64).sqrt();
            if !dyno.is_finite() {
                return (Newton::Failed, newt);
            }
            if newt > 1 && newt < nit {
                let thq = dyno / dynold;
                self.theta = if newt == 2 {
                    thq
                } else {
                    (thq * thqold).sqrt()
                };
                thqold = thq;
                if self.theta < 0.99 {
                    self.faccon = self.theta / (1.0 - self.theta);
                    let left = (nit - 1 - newt) as i32;
                    let dyth = self.faccon * dyno * self.theta.powi(left) / fnewt;
                    if dyth >= 1.0 {
                        let q = dyth.clamp(1e-4, 20.0);
                        return (
                            Newton::Slow(0.8 * q.powf(-1.0 / (4.0 + f64::from(left)))),
                            newt,
                        );
                    }
                } else {
                    return (Newton::Failed, newt);
                }
            }
            dynold = dyno.max(f64::EPSILON);
            for (w, d) in self.w.iter_mut().zip(&self.dw) {
                *w += d;
            }
            for l in 0..n {
                let w = [self.w[l], self.w[n + l], self.w[2 * n + l]];
                for k in 0..3 {
                    self.z[k * n + l] = (0..3).map(|j| coef::T[k][j] * w[j]).sum();
                }
            }
            if self.faccon * dyno <= fnewt {
                return (Newton::Converged, newt);
            }
        }
    }

    /// Hairer's error estimate, filtered by E₁⁻¹, in the norm of `scal`.
    fn estimate<P: Problem + ?Sized>(&mut self, problem: &P, h: f64) -> f64 {
        let n = self.n;
        let dd = coef::error_weights();
        let gh = self.im.lu_gh();
        for l in 0..n {
            self.ferr[l] =
                (dd[0] * self.z[l] + dd[1] * self.z[n + l] + dd[2] * self.z[2 * n + l]) / h;
            self.cont[l] = self.ferr[l] + self.f0[l];
        }
        self.solve_e1_cont(gh);
        let mut err = self.scaled_norm().max(1e-10);
        if err >= 1.0 && (self.first || self.reject) {
            // A stiff component can make the first estimate far too large: one more filtered evaluation.
            for l in 0..n {
                self.ytmp[l] = self.y[l] + self.cont[l];
            }
            problem.rhs(self.t, &self.ytmp, &mut self.cont);
            self.stats.rhs_evals += 1;
            for l in 0..n {
                self.cont[l] += self.ferr[l];
            }
            self.solve_e1_cont(gh);
            err = self.scaled_norm().max(1e-10);
        }
        err
    }

    fn solve_e1_cont(&mut self, gh: f64) {
        self.im.lu.solve_in_place(&mut self.cont);
        for v in &mut self.cont {
            *v *= gh;
        }
        self.stats.linear_solves += 1;
    }

    fn scaled_norm(&self) -> f64 {
        let mut sum = RmsNorm::new();
        for (&c, &s) in self.cont.iter().zip(&self.scal) {
            sum.add(c, s);
        }
        sum.rms(self.n.max(1))
    }

    /// Moves the state to the end of an accepted step of size h.
    fn accept<P: Problem + ?Sized>(&mut self, problem: &P, h: f64) {
        let n = self.n;
        self.y_prev.copy_from_slice(&self.y);
        self.t_prev = self.t;
        self.z_old.copy_from_slice(&self.z);
        self.h_old = h;
        for l in 0..n {
            self.y[l] += self.z[2 * n + l];
        }
        self.t += h;
        problem.rhs(self.t, &self.y, &mut self.f0);
        self.stats.rhs_evals += 1;
        self.stats.steps += 1;
        self.has_step = true;
        self.zero_start_left = self.zero_start_left.saturating_sub(1);
        self.caljac = false;
        self.first = false;
    }

    fn reset_memory(&mut self) {
        self.has_step = false;
        self.dense.invalidate();
        self.first = true;
        self.reject = false;
        self.faccon = 1.0;
        self.theta = THET;
        self.h_acc = 0.0;
        self.err_acc = 1e-2;
        self.accepted = 0;
        self.e2_key = None;
        self.nsing = 0;
        self.zero_start_left = 0;
    }
}

impl<P: Problem + ?Sized> Method<P> for Radau5 {
    fn name(&self) -> &str {
        "radau5"
    }

    fn order(&self) -> u32 {
        5
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        if self.n != y0.len() {
            *self = Radau5::new(y0.len(), self.method)?;
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.stats = Stats::default();
        self.reset_memory();
        self.im.prepare(problem, t0, y0, &mut self.stats)?;
        self.caljac = self.im.jac_valid;
        self.need_jac = !self.im.jac_valid;
        problem.rhs(t0, y0, &mut self.f0);
        self.stats.rhs_evals += 1;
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

impl<P: Problem + ?Sized> Stepper<P> for Radau5 {
    /// One step of size h with a Jacobian at the step's start and Newton iterated to 1e-12 relative
    /// (up to 20 iterations); no error estimate.
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step("radau5", h)?;
        self.need_jac = !self.caljac;
        if !self.matrices(problem, h)? {
            return Err(Error::SingularIterationMatrix { t: self.t, h });
        }
        for (s, y) in self.scal.iter_mut().zip(&self.y) {
            *s = 1e-12 * (1.0 + y.abs());
        }
        self.start_values(h);
        self.faccon = 1.0;
        match self.newton(problem, h, 0.03, NIT_FIXED) {
            (Newton::Converged, _) => {
                self.accept(problem, h);
                Ok(())
            }
            (_, iterations) => {
                self.stats.newton_failures += 1;
                Err(Error::NewtonDidNotConverge {
                    t: self.t,
                    h,
                    iterations,
                })
            }
        }
    }
}

impl<P: Problem + ?Sized> Adaptive<P> for Radau5 {
    fn restart(&mut self, problem: &P, t: f64, y: &[f64]) -> Result<()> {
        check_dim(problem, y, "the restarted state")?;
        check_finite_state(y)?;
        self.t = t;
        self.y.copy_from_slice(y);
        self.has_step = false;
        self.dense.invalidate();
        // The old collocation polynomial does not pass through the new state.
        self.first = true;
        self.reject = false;
        self.caljac = false;
        self.need_jac = true;
        problem.rhs(t, y, &mut self.f0);
        self.stats.rhs_evals += 1;
        Ok(())
    }

    fn initial_step(&mut self, problem: &P, tol: &Tolerances, h_max: f64) -> f64 {
        match self.initial {
            // RADAU5's default first step.
            Radau5InitialStep::Fixed => 1e-6f64.min(h_max),
            Radau5InitialStep::Hairer => {
                // f(t, y) is current since reset/restart/accept; HINIT costs one more evaluation.
                self.stats.rhs_evals += 1;
                crate::kernel::initial_step::hairer_initial_step(
                    problem,
                    tol,
                    h_max,
                    4.0,
                    (self.t, &self.y, &self.f0),
                    &mut self.ytmp,
                    &mut self.cont,
                )
            }
        }
    }

    fn attempt(&mut self, problem: &P, h: f64, tol: &Tolerances, h_max: f64) -> Result<Attempt> {
        check_step("radau5", h)?;
        self.has_step = false;
        self.dense.invalidate();
        let n = self.n;
        let mut rmin = f64::INFINITY;
        for l in 0..n {
            let (rt, at) = (tol.rtol.get(l), tol.atol.get(l));
            let r = 0.1 * rt.powf(2.0 / 3.0);
            self.scal[l] = r * at / rt + r * self.y[l].abs();
            rmin = rmin.min(r);
        }
        let fnewt = (10.0 * f64::EPSILON / rmin).max(0.03f64.min(rmin.sqrt()));
        let newton_failed = |s: &mut Self, factor: f64| {
            s.stats.newton_failures += 1;
            s.stats.rejected_newton += 1;
            s.reject = true;
            s.need_jac = !s.caljac;
            Ok(Attempt::Rejected {
                h,
                err: f64::INFINITY,
                h_next: h * factor,
            })
        };
        if !self.matrices(problem, h)? {
            self.nsing += 1;
            if self.nsing > NSING_MAX {
                return Err(Error::SingularIterationMatrix { t: self.t, h });
            }
            return newton_failed(self, 0.5);
        }
        self.nsing = 0;
        self.start_values(h);
        let (outcome, newt) = self.newton(problem, h, fnewt, NIT);
        match outcome {
            Newton::Converged => {}
            Newton::Slow(f) => return newton_failed(self, f),
            Newton::Failed => {
                self.zero_start_left = ZERO_START_STEPS;
                return newton_failed(self, 0.5);
            }
        }
        let err = self.estimate(problem, h);
        let fac = SAFE.min(SAFE * f64::from(1 + 2 * NIT) / f64::from(newt + 2 * NIT));
        let mut quot = FACR.max(FACL.min(err.powf(0.25) / fac));
        if err < 1.0 {
            self.accepted += 1;
            if self.accepted > 1 {
                // Gustafsson's predictive controller.
                let gus = (self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / SAFE;
                quot = quot.max(FACR.max(FACL.min(gus)));
            }
            self.h_acc = h;
            self.err_acc = err.max(1e-2);
            self.accept(problem, h);
            let mut h_new = (h / quot).min(h_max);
            if self.reject {
                h_new = h_new.min(h);
            }
            self.reject = false;
            let qt = h_new / h;
            let h_next = if self.theta <= THET && (QUOT1..=QUOT2).contains(&qt) {
                // Keep h: both LUs and the Jacobian serve the next step unchanged.
                h
            } else {
                h_new
            };
            self.need_jac = self.theta > THET;
            Ok(Attempt::Accepted { h, err, h_next })
        } else {
            self.stats.rejected += 1;
            let h_next = if self.first { 0.1 * h } else { h / quot };
            self.reject = true;
            self.need_jac = !self.caljac;
            Ok(Attempt::Rejected { h, err, h_next })
        }
    }

    fn prepare_dense(&mut self, _problem: &P) -> Result<()> {
        if !self.has_step {
            return Err(Error::invalid(
                "dense output requested before an accepted step".to_string(),
            ));
        }
        if !self.dense.is_valid() {
            let h = self.h_old;
            for (d, z) in self.zh.iter_mut().zip(&self.z_old) {
                *d = z / h;
            }
            self.dense
                .set_from_stages(self.t_prev, h, &self.y_prev, &self.zh, &self.terms);
        }
        Ok(())
    }

    fn dense(&self) -> &DenseOutput {
        &self.dense
    }

    fn last_step(&self) -> Option<f64> {
        self.has_step.then_some(self.h_old)
    }
}
