//! Rosenbrock (linearly implicit Runge–Kutta) methods in Hairer's transformed form: no Newton iteration,
//! one LU of I − γhJ per step and one linear solve per stage.
//!
//! With stage variables uᵢ (Hairer and Wanner, *Solving ODEs II*, §IV.7, (7.17)–(7.18)):
//!
//! ```text
//! (I − γhJ) uᵢ = γh [ f(t + cᵢh, y + Σⱼ<ᵢ aᵢⱼuⱼ) + Σⱼ<ᵢ (cᵢⱼ/h) uⱼ + h dᵢ ∂f/∂t ],
//! y₁ = y + Σ mᵢuᵢ,   ŷ₁ = y + Σ m̂ᵢuᵢ (embedded),
//! ```
//!
//! where J = ∂f/∂y(t, y) is evaluated once per step and ∂f/∂t by a forward difference (one extra
//! evaluation of f per step, so non-autonomous problems keep the full order). On y′ = λy the step is
//! y₁ = R(hλ) y with R(z) = 1 + z mᵀ(Γ⁻¹ − z(I + A))⁻¹𝟙, Γ⁻¹ = diag(1/γ) − C, which equals the
//! untransformed 1 + z bᵀ(I − z(α + Γ))⁻¹𝟙 of the issue's notation ([`RosenbrockTableau::stability`]).

use super::implicit::{AttemptFailure, IterationMatrix, failure_error};
use super::{check_finite_state, check_start, check_step};
use crate::control::{Controller, ControllerParams, Tolerances};
use crate::dense::DenseOutput;
use crate::jacobian::JacobianMethod;
use crate::kernel::RmsNorm;
use crate::method::{Adaptive, Attempt, Method, Stepper};
use crate::problem::check_dim;
use crate::sparsity::{ColoredFd, Pattern};
use crate::{Error, Problem, Result, Stats};
use stepwise_linalg::SparseShiftedLu;

pub use crate::tableau_rosenbrock::RosenbrockTableau;

/// A fixed-step Rosenbrock solver over any [`RosenbrockTableau`]; after each step
/// [`error_estimate`](Rosenbrock::error_estimate) holds y₁ − ŷ₁ for a step-size controller.
///
/// Work per step: one Jacobian, one LU of I − γhJ, s linear solves, and s + 1 evaluations of f (s − 1
/// stages, f(t, y), and one for ∂f/∂t). A singular I − γhJ is `SingularIterationMatrix { t, h }`.
#[derive(Debug, Clone)]
pub struct Rosenbrock {
    tab: RosenbrockTableau,
    n: usize,
    t: f64,
    y: Vec<f64>,
    k: Vec<f64>,
    ytmp: Vec<f64>,
    f0: Vec<f64>,
    ft: Vec<f64>,
    err: Vec<f64>,
    /// The solution of the last attempt (becomes `y` on acceptance).
    ynew: Vec<f64>,
    /// Start of the last accepted step and f there, for the Hermite dense output.
    y_prev: Vec<f64>,
    f_prev: Vec<f64>,
    f_end: Vec<f64>,
    t_prev: f64,
    has_step: bool,
    dense: DenseOutput,
    controller: Controller,
    im: IterationMatrix,
    /// When set, J lives on a sparsity pattern (the problem's sparse Jacobian, or compressed finite
    /// differences) and I − γhJ is factored by the sparse LU; the dense `im` is then unused.
    sparse: Option<Box<SparseIteration>>,
    method: JacobianMethod,
    stats: Stats,
}

/// The sparse linear algebra of a Rosenbrock step: J on its pattern (values from the problem's
/// [`Problem::sparse_jacobian`] or [`ColoredFd`]) and the
/// LU of I − γhJ on the pattern with the diagonal, whose symbolic analysis is done once.
#[derive(Debug)]
struct SparseIteration {
    cfd: ColoredFd,
    jvals: Vec<f64>,
    im: SparseShiftedLu,
    jac_fresh: bool,
}

impl Clone for SparseIteration {
    fn clone(&self) -> Self {
        // The factorization is rebuilt from the pattern; values follow at the next step.
        let pattern = self.cfd.pattern().clone();
        let mut c = SparseIteration::new(pattern).expect("the pattern was valid once");
        c.jvals.copy_from_slice(&self.jvals);
        c
    }
}

impl SparseIteration {
    fn new(pattern: Pattern) -> Result<Self> {
        Ok(Self {
            jvals: vec![0.0; pattern.nnz()],
            im: SparseShiftedLu::new(&pattern)?,
            cfd: ColoredFd::new(pattern, 1.0)?,
            jac_fresh: false,
        })
    }

    fn factor(&mut self, gh: f64, stats: &mut Stats) -> Result<(), AttemptFailure> {
        stats.lu_factorizations += 1;
        self.im
            .factor(gh, &self.jvals)
            .map_err(|_| AttemptFailure::Singular)
    }
}

/// The step-size controller of `rodas.f`: an I controller on the order-3 estimate (α = 1/4, β = 0),
/// safety 0.9, step ratio in [0.2, 6], no growth right after a rejection. (Hairer's optional predictive
/// Gustafsson variant is not used.)
pub const RODAS_CONTROLLER: ControllerParams = ControllerParams::hairer(4, 0.0, 0.2, 6.0);

impl Rosenbrock {
    /// A solver for `tableau` on problems of dimension `n`, with Jacobians from `method`.
    pub fn new(tableau: RosenbrockTableau, n: usize, method: JacobianMethod) -> Result<Self> {
        tableau.check()?;
        let s = tableau.stages;
        Ok(Self {
            tab: tableau,
            n,
            t: 0.0,
            y: vec![0.0; n],
            k: vec![0.0; s * n],
            ytmp: vec![0.0; n],
            f0: vec![0.0; n],
            ft: vec![0.0; n],
            err: vec![0.0; n],
            ynew: vec![0.0; n],
            y_prev: vec![0.0; n],
            f_prev: vec![0.0; n],
            f_end: vec![0.0; n],
            t_prev: 0.0,
            has_step: false,
            dense: DenseOutput::new(n, 3),
            controller: Controller::new(RODAS_CONTROLLER),
            im: IterationMatrix::new(n, method, 1.0)?,
            sparse: None,
            method,
            stats: Stats::default(),
        })
    }

    /// A solver whose Jacobian has the sparsity `pattern` (declared, or from
    /// [`Pattern::detect`](crate::sparsity::Detect::detect)): J is the problem's
    /// [`Problem::sparse_jacobian`] when it provides one, else estimated by compressed forward differences
    /// (as many RHS evaluations as the pattern's columns need colours), and I − γhJ is factored
    /// by the sparse LU, its symbolic analysis done once here. faer's
    /// numeric factorization keeps its storage and grows it to the largest fill partial pivoting has
    /// produced, so the first steps may allocate (measured: 32 allocations in the first 100 attempts on the
    /// Brusselator with N = 30, none afterwards; `tests/tests/alloc/adaptive.rs`).
    pub fn new_sparse(tableau: RosenbrockTableau, pattern: Pattern) -> Result<Self> {
        let n = pattern.n();
        let mut s = Self::new(tableau, n, JacobianMethod::FiniteDifference)?;
        // The dense iteration matrix is not used: keep it at dimension 0 rather than n².
        s.im = IterationMatrix::new(0, JacobianMethod::FiniteDifference, 1.0)?;
        s.sparse = Some(Box::new(SparseIteration::new(pattern)?));
        Ok(s)
    }

    /// The Jacobian method in use (resolved at `reset`; the coloured differences or the problem's sparse
    /// Jacobian on the sparse path are reported as finite differences).
    pub fn jacobian_method(&self) -> JacobianMethod {
        self.im.method()
    }

    /// Replaces the step-size controller's constants (default [`RODAS_CONTROLLER`]).
    pub fn with_controller(mut self, params: ControllerParams) -> Result<Self> {
        params.validate()?;
        self.controller = Controller::new(params);
        Ok(self)
    }

    /// y₁ − ŷ₁ of the last step (the local error estimate of the embedded pair).
    pub fn error_estimate(&self) -> &[f64] {
        &self.err
    }

    /// The tableau.
    pub fn tableau(&self) -> &RosenbrockTableau {
        &self.tab
    }

    /// Computes `ynew` and `err` for a step of size h from (t, y); the state itself is not changed.
    fn trial<P: Problem + ?Sized>(&mut self, problem: &P, h: f64) -> Result<(), AttemptFailure> {
        let (n, s, t) = (self.n, self.tab.stages, self.t);
        let gh = self.tab.gamma * h;
        problem.rhs(t, &self.y, &mut self.f0);
        // ∂f/∂t by a forward difference with Hairer's increment √(ε·max(1e-5, |t|)).
        let delta = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
        problem.rhs(t + delta, &self.y, &mut self.ft);
        self.stats.rhs_evals += 2;
        if let Some(sp) = self.sparse.as_mut() {
            // The problem's analytic sparse Jacobian when it has one, else coloured differences.
            if !sp.jac_fresh && problem.sparse_jacobian(t, &self.y, sp.cfd.pattern(), &mut sp.jvals)
            {
                self.stats.jac_evals += 1;
                if let Some(k) = sp.jvals.iter().position(|v| !v.is_finite()) {
                    let component = sp.cfd.pattern().row_idx()[k];
                    return Err(AttemptFailure::NonFiniteJacobian { component });
                }
            } else if !sp.jac_fresh {
                sp.cfd
                    .jacobian_into(
                        problem,
                        t,
                        &self.y,
                        &self.f0,
                        &mut sp.jvals,
                        &mut self.stats,
                    )
                    .map_err(|_| AttemptFailure::Singular)?;
                if let Some(k) = sp.jvals.iter().position(|v| !v.is_finite()) {
                    let component = sp.cfd.pattern().row_idx()[k];
                    return Err(AttemptFailure::NonFiniteJacobian { component });
                }
            }
            sp.jac_fresh = false;
            sp.factor(gh, &mut self.stats)?;
        } else {
            // The Jacobian of `reset`'s probe serves the first step; every later step needs its own.
            if !self.im.jac_fresh {
                self.im.refresh(problem, t, &self.y, &mut self.stats)?;
            }
            self.im.jac_fresh = false;
            self.im.ensure_lu(gh, 0.0, &mut self.stats)?;
        }
        for (d, f) in self.ft.iter_mut().zip(&self.f0) {
            *d = (*d - f) / delta;
        }
        for i in 0..s {
            let (done, rest) = self.k.split_at_mut(i * n);
            let ki = &mut rest[..n];
            let row = &self.tab.a[i * s..i * s + i];
            if i == 0 {
                ki.copy_from_slice(&self.f0);
            } else {
                self.ytmp.copy_from_slice(&self.y);
                for (j, &a) in row.iter().enumerate() {
                    if a != 0.0 {
                        for (y, &u) in self.ytmp.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                            *y += a * u;
                        }
                    }
                }
                problem.rhs(t + self.tab.nodes[i] * h, &self.ytmp, ki);
                self.stats.rhs_evals += 1;
            }
            // rhs = f(Yᵢ) + h dᵢ ∂f/∂t + Σⱼ (cᵢⱼ/h) uⱼ, then scaled by γh for the solve with I − γhJ.
            let hd = h * self.tab.d[i];
            if hd != 0.0 {
                for (kl, &ftl) in ki.iter_mut().zip(&self.ft) {
                    *kl += hd * ftl;
                }
            }
            for j in 0..i {
                let cj = self.tab.c[i * s + j] / h;
                if cj != 0.0 {
                    for (kl, &u) in ki.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                        *kl += cj * u;
                    }
                }
            }
            for kl in ki.iter_mut() {
                *kl *= gh;
            }
            match self.sparse.as_mut() {
                Some(sp) => sp
                    .im
                    .solve_in_place(ki)
                    .map_err(|_| AttemptFailure::Singular)?,
                None => self.im.lu.solve_in_place(ki),
            }
            self.stats.linear_solves += 1;
        }
        self.err.fill(0.0);
        self.ynew.copy_from_slice(&self.y);
        for j in 0..s {
            let (m, e) = (self.tab.m[j], self.tab.m[j] - self.tab.m_hat[j]);
            let kj = &self.k[j * n..(j + 1) * n];
            for l in 0..n {
                self.ynew[l] += m * kj[l];
                self.err[l] += e * kj[l];
            }
        }
        Ok(())
    }
}

impl<P: Problem + ?Sized> Method<P> for Rosenbrock {
    fn name(&self) -> &str {
        self.tab.name
    }

    fn order(&self) -> u32 {
        self.tab.order
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        if self.n != y0.len() {
            if self.sparse.is_some() {
                return Err(Error::invalid(format!(
                    "{}: the sparsity pattern is {}×{}, the initial state has {} components",
                    self.tab.name,
                    self.n,
                    self.n,
                    y0.len()
                ))
                .with_param(crate::Param::Y0));
            }
            *self = Rosenbrock::new(self.tab, y0.len(), self.method)?;
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.stats = Stats::default();
        self.has_step = false;
        self.dense.invalidate();
        self.controller.reset();
        match self.sparse.as_mut() {
            Some(sp) => {
                sp.jac_fresh = false;
                Ok(())
            }
            None => self.im.prepare(problem, t0, y0, &mut self.stats),
        }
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

impl<P: Problem + ?Sized> Stepper<P> for Rosenbrock {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(self.tab.name, h)?;
        match self.trial(problem, h) {
            Ok(()) => {
                self.y.copy_from_slice(&self.ynew);
                self.t += h;
                self.stats.steps += 1;
                Ok(())
            }
            Err(f) => Err(failure_error(f, self.stats.steps + 1, self.t, h)),
        }
    }
}

/// The weighted RMS norm √(Σ (eᵢ/skᵢ)²/n) with skᵢ = atolᵢ + rtolᵢ max(|yᵢ|, |y₁ᵢ|).
fn error_norm(tol: &Tolerances, y: &[f64], y1: &[f64], e: &[f64]) -> f64 {
    let n = y.len();
    let mut sum = RmsNorm::new();
    for i in 0..n {
        sum.add(e[i], tol.scale(i, y[i], y1[i]));
    }
    sum.rms(n.max(1))
}

/// Adaptive use: the embedded estimate y₁ − ŷ₁ with [`RODAS_CONTROLLER`]. After a rejection the Jacobian at
/// (t, y) is kept and only I − γhJ is refactored for the smaller step, as `rodas.f` does. Dense output is
/// the method's own continuous extension when the tableau has one (RODAS4: order 3, no extra evaluation),
/// otherwise the cubic Hermite interpolant (one extra evaluation of f when asked for).
impl<P: Problem + ?Sized> Adaptive<P> for Rosenbrock {
    fn restart(&mut self, problem: &P, t: f64, y: &[f64]) -> Result<()> {
        check_dim(problem, y, "the restarted state")?;
        check_finite_state(y)?;
        self.t = t;
        self.y.copy_from_slice(y);
        self.has_step = false;
        self.dense.invalidate();
        self.controller.clear_rejection();
        // The state changed: the old Jacobian is stale.
        self.im.jac_fresh = false;
        if let Some(sp) = self.sparse.as_mut() {
            sp.jac_fresh = false;
        }
        Ok(())
    }

    fn initial_step(&mut self, problem: &P, tol: &Tolerances, h_max: f64) -> f64 {
        // Hairer's HINIT, with the order of the embedded estimate: f(t, y) and one more evaluation.
        problem.rhs(self.t, &self.y, &mut self.f0);
        self.stats.rhs_evals += 2;
        crate::kernel::initial_step::hairer_initial_step(
            problem,
            tol,
            h_max,
            f64::from(self.tab.embedded_order + 1),
            (self.t, &self.y, &self.f0),
            &mut self.ytmp,
            &mut self.ft,
        )
    }

    fn attempt(&mut self, problem: &P, h: f64, tol: &Tolerances, h_max: f64) -> Result<Attempt> {
        check_step(self.tab.name, h)?;
        self.has_step = false;
        self.dense.invalidate();
        let err = match self.trial(problem, h) {
            Ok(()) => error_norm(tol, &self.y, &self.ynew, &self.err),
            // A singular iteration matrix at this h: try a smaller step, like an error-test failure.
            Err(AttemptFailure::Singular) => {
                self.stats.rejected_newton += 1;
                f64::INFINITY
            }
            Err(f) => return Err(failure_error(f, self.stats.steps + 1, self.t, h)),
        };
        let (accepted, h_next) = self.controller.decide(h, err, h_max);
        if accepted {
            self.y_prev.copy_from_slice(&self.y);
            self.f_prev.copy_from_slice(&self.f0);
            self.t_prev = self.t;
            self.y.copy_from_slice(&self.ynew);
            self.t += h;
            self.stats.steps += 1;
            self.has_step = true;
            Ok(Attempt::Accepted { h, err, h_next })
        } else {
            self.stats.rejected += 1;
            // Same (t, y): the Jacobian just evaluated there stays valid for the retry.
            self.im.jac_fresh = self.im.jac_valid;
            if let Some(sp) = self.sparse.as_mut() {
                sp.jac_fresh = true;
            }
            Ok(Attempt::Rejected { h, err, h_next })
        }
    }

    fn prepare_dense(&mut self, problem: &P) -> Result<()> {
        if !self.has_step {
            return Err(Error::invalid(
                "dense output requested before an accepted step".to_string(),
            ));
        }
        if !self.dense.is_valid() {
            let h = self.t - self.t_prev;
            match self.tab.dense {
                // The stage variables uⱼ of the accepted step are still in `k` (the next attempt overwrites
                // them only after invalidating the interpolant): no evaluation of f.
                Some(d) => {
                    let (n, s) = (self.n, self.tab.stages);
                    let (c2, c3) = (&mut self.f_end, &mut self.ytmp);
                    c2.fill(0.0);
                    c3.fill(0.0);
                    for j in 0..s {
                        let (d2, d3) = (d[j], d[s + j]);
                        let uj = &self.k[j * n..(j + 1) * n];
                        for l in 0..n {
                            c2[l] += d2 * uj[l];
                            c3[l] += d3 * uj[l];
                        }
                    }
                    self.dense
                        .set_rosenbrock(self.t_prev, h, &self.y_prev, &self.y, c2, c3);
                }
                None => {
                    problem.rhs(self.t, &self.y, &mut self.f_end);
                    self.stats.rhs_evals += 1;
                    self.dense.set_hermite(
                        self.t_prev,
                        h,
                        &self.y_prev,
                        &self.y,
                        &self.f_prev,
                        &self.f_end,
                    );
                }
            }
        }
        Ok(())
    }

    fn dense(&self) -> &DenseOutput {
        &self.dense
    }

    fn last_step(&self) -> Option<f64> {
        self.has_step.then_some(self.t - self.t_prev)
    }
}
