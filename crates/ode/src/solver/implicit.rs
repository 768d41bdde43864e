// Long file: ImplicitRk plus the Newton machinery (options, dense and sparse I − γhJ, halving retries) that linear_implicit.rs and radau5.rs reuse from here.
//! The one generic loop for diagonally implicit Runge–Kutta tableaux (implicit Euler, implicit midpoint,
//! the trapezoidal rule), with simplified Newton iterations on each implicit stage.
//!
//! Stage i solves for Zᵢ = Yᵢ − ψᵢ, where ψᵢ = y + h Σⱼ<ᵢ aᵢⱼkⱼ and γ = aᵢᵢ:
//!
//! G(Z) = Z − γh f(t + cᵢh, ψᵢ + Z) = 0,  iterated as (I − γhJ) ΔZ = −G(Z), Z ← Z + ΔZ,
//!
//! with one J and one LU of I − γhJ for all iterations (simplified Newton). The slope is then recovered
//! algebraically, kᵢ = Zᵢ/(γh), rather than by evaluating f(Yᵢ): on stiff problems f amplifies the Newton
//! error in Yᵢ by ‖J‖, the algebraic form does not (Hairer & Wanner, Solving ODEs II, §IV.8).
//!
//! Reuse policy (counted in [`Stats`]): J is kept across steps until a Newton solve contracts slower than
//! [`ImplicitOptions::jacobian_refresh_rate`] or fails; the LU is kept while γh stays within
//! [`ImplicitOptions::lu_step_ratio`] of the γh it was made for and J is unchanged. The convergence test is
//! Hairer's: with the contraction rate θ = ‖ΔZₖ‖/‖ΔZₖ₋₁‖ and η = θ/(1 − θ), the iterate is accepted when
//! η‖ΔZₖ‖ ≤ 1 in the weighted norm max |x_l|/(atol + rtol·|y_l|); the first iteration uses the previous
//! solve's η^0.8, and from the third on θ is the geometric mean of the last two ratios (as RADAU5). A failed solve is retried with a fresh Jacobian, then with halved steps.
//!
//! Large systems with a few non-zeros per row (a cloth, a discretised PDE) use the sparse constructors
//! ([`ImplicitRk::new_sparse`], [`super::LinearImplicitEuler::new_sparse`]): J lives on a fixed
//! [`Pattern`], its values come from the problem's [`Problem::sparse_jacobian`] or, when it has none, from
//! coloured finite differences ([`ColoredFd`]), and I − γhJ is factored by [`SparseShiftedLu`], whose symbolic
//! analysis is done once in the constructor. Everything else (Newton, reuse, halving, counting) is the
//! same code as the dense path.

use super::{check_start, check_step};
use crate::jacobian::{JacobianEvaluator, JacobianMethod};
use crate::method::{Method, Stepper};
use crate::sparsity::{ColoredFd, Pattern};
use crate::{ButcherTableau, Error, Problem, Result, Stats};
use stepwise_linalg::{DenseLu, SparseShiftedLu};

/// Options of the implicit solvers. Build with `Default` and adjust fields, then
/// [`validate`](ImplicitOptions::validate) (the solvers call it too).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitOptions {
    /// How the Jacobian is obtained.
    pub jacobian: JacobianMethod,
    /// Typical magnitude s of the state, for finite-difference increments √ε·max(|yⱼ|, s).
    pub typical_scale: f64,
    /// Relative tolerance of the Newton iteration (≥ 1e-14: below it rounding stalls the iteration).
    pub newton_rtol: f64,
    /// Absolute tolerance of the Newton iteration (> 0).
    pub newton_atol: f64,
    /// Iterations allowed per stage solve (≥ 1).
    pub max_newton_iterations: u32,
    /// A contraction rate θ above this (in (0, 1)) makes the next step evaluate a fresh Jacobian.
    pub jacobian_refresh_rate: f64,
    /// The LU of I − γhJ is rebuilt when γh differs from the value it was made for by more than this
    /// relative amount (≥ 0).
    pub lu_step_ratio: f64,
    /// How many times a step may be halved when Newton fails with a fresh Jacobian (0: fail at once).
    pub max_halvings: u32,
}

impl Default for ImplicitOptions {
    fn default() -> Self {
        Self {
            jacobian: JacobianMethod::Auto,
            typical_scale: 1.0,
            newton_rtol: 1e-12,
            newton_atol: 1e-12,
            max_newton_iterations: 10,
            jacobian_refresh_rate: 0.05,
            lu_step_ratio: 0.2,
            max_halvings: 10,
        }
    }
}

impl ImplicitOptions {
    /// Checks every field; `InvalidInput` naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str, v: f64, need: &str| {
            Err(Error::invalid(format!(
                "implicit solver option {what} = {v} is invalid: it must be {need}"
            ))
            .with_param(crate::Param::Implicit))
        };
        if !(self.typical_scale.is_finite() && self.typical_scale > 0.0) {
            return bad("typical_scale", self.typical_scale, "positive and finite");
        }
        if !(self.newton_rtol.is_finite() && self.newton_rtol >= 1e-14) {
            return bad("newton_rtol", self.newton_rtol, "finite and at least 1e-14");
        }
        if !(self.newton_atol.is_finite() && self.newton_atol > 0.0) {
            return bad("newton_atol", self.newton_atol, "positive and finite");
        }
        if self.max_newton_iterations == 0 {
            return bad("max_newton_iterations", 0.0, "at least 1");
        }
        if !(self.jacobian_refresh_rate > 0.0 && self.jacobian_refresh_rate < 1.0) {
            return bad(
                "jacobian_refresh_rate",
                self.jacobian_refresh_rate,
                "strictly between 0 and 1",
            );
        }
        if !(self.lu_step_ratio.is_finite() && self.lu_step_ratio >= 0.0) {
            return bad(
                "lu_step_ratio",
                self.lu_step_ratio,
                "finite and non-negative",
            );
        }
        if self.max_halvings > 60 {
            return bad("max_halvings", f64::from(self.max_halvings), "at most 60");
        }
        Ok(())
    }
}

/// Why one attempt at a step failed (internal; becomes an [`Error`] when no halving is left).
#[derive(Debug, Clone, Copy)]
pub(crate) enum AttemptFailure {
    Newton { iterations: u32 },
    Singular,
    NonFiniteJacobian { component: usize },
}

/// The Jacobian and the LU of the iteration matrix I − γhJ, with the bookkeeping of their reuse. Shared by
/// the implicit solvers of this module and of [`super::LinearImplicitEuler`].
#[derive(Debug, Clone)]
pub(crate) struct IterationMatrix {
    pub(crate) n: usize,
    pub(crate) jac: Vec<f64>,
    pub(crate) eval: JacobianEvaluator,
    pub(crate) lu: DenseLu,
    /// J holds a usable Jacobian.
    pub(crate) jac_valid: bool,
    /// J was evaluated at the start of the current step.
    pub(crate) jac_fresh: bool,
    /// Incremented at every new J, so the LU knows which J it was built from.
    pub(crate) jac_version: u64,
    /// γh and J version of the current LU (`None` when there is no usable LU).
    pub(crate) lu_key: Option<(f64, u64)>,
    /// When set, J and the LU are sparse and `jac`, `eval` and `lu` above are empty (dimension 0).
    sparse: Option<Box<SparseIterationMatrix>>,
}

impl IterationMatrix {
    pub(crate) fn new(n: usize, method: JacobianMethod, typical_scale: f64) -> Result<Self> {
        Ok(Self {
            n,
            jac: vec![0.0; n * n],
            eval: JacobianEvaluator::new(n, method, typical_scale)?,
            lu: DenseLu::new(n),
            jac_valid: false,
            jac_fresh: false,
            jac_version: 0,
            lu_key: None,
            sparse: None,
        })
    }

    /// An iteration matrix on J's sparsity `pattern` (symbolic LU analysis of I + J's pattern here).
    pub(crate) fn new_sparse(
        pattern: Pattern,
        method: JacobianMethod,
        typical_scale: f64,
    ) -> Result<Self> {
        let n = pattern.n();
        let sp = SparseIterationMatrix::new(pattern, method, typical_scale)?;
        let mut im = Self::new(0, method, typical_scale)?;
        im.n = n;
        im.sparse = Some(Box::new(sp));
        Ok(im)
    }

    /// `true` on the sparse path.
    pub(crate) fn is_sparse(&self) -> bool {
        self.sparse.is_some()
    }

    /// The Jacobian method in use (the requested one before the first `prepare`).
    pub(crate) fn method(&self) -> JacobianMethod {
        match &self.sparse {
            Some(sp) => sp.method,
            None => self.eval.method(),
        }
    }

    /// Overwrites `b` with (I − γhJ)⁻¹b using the current LU. A non-finite result of the sparse solve is
    /// `Singular` (the dense solve leaves it to the caller's checks, as before).
    pub(crate) fn solve_in_place(&mut self, b: &mut [f64]) -> Result<(), AttemptFailure> {
        match self.sparse.as_mut() {
            Some(sp) => sp
                .lu
                .solve_in_place(b)
                .map_err(|_| AttemptFailure::Singular),
            None => {
                self.lu.solve_in_place(b);
                Ok(())
            }
        }
    }

    /// Resolves the Jacobian method on a problem; keeps the probe's Jacobian as the one at (t0, y0).
    pub(crate) fn prepare<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        t0: f64,
        y0: &[f64],
        stats: &mut Stats,
    ) -> Result<()> {
        self.jac_valid = match self.sparse.as_mut() {
            Some(sp) => {
                sp.prepare(problem, t0, y0, stats)? && sp.jvals.iter().all(|x| x.is_finite())
            }
            None => {
                let got = self.eval.prepare(problem, t0, y0, &mut self.jac, stats)?;
                got && self.jac.iter().all(|x| x.is_finite())
            }
        };
        self.jac_fresh = self.jac_valid;
        self.jac_version += 1;
        self.lu_key = None;
        Ok(())
    }

    /// Evaluates J at (t, y).
    pub(crate) fn refresh<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<(), AttemptFailure> {
        self.jac_version += 1;
        self.lu_key = None;
        let r = match self.sparse.as_mut() {
            Some(sp) => sp.evaluate(problem, t, y, stats),
            None => self
                .eval
                .evaluate_into(problem, t, y, &mut self.jac, stats)
                .map_err(|e| AttemptFailure::NonFiniteJacobian {
                    component: e.component,
                }),
        };
        self.jac_valid = r.is_ok();
        self.jac_fresh = r.is_ok();
        r
    }

    /// Makes the LU of I − γhJ current, refactoring only when γh moved by more than `ratio` or J changed.
    pub(crate) fn ensure_lu(
        &mut self,
        gh: f64,
        ratio: f64,
        stats: &mut Stats,
    ) -> Result<(), AttemptFailure> {
        // A cloned sparse matrix has its values but no factorization (see its `Clone`).
        let factored = self.sparse.as_ref().is_none_or(|sp| sp.factored);
        if let (Some((g0, v)), true) = (self.lu_key, factored) {
            if v == self.jac_version && (gh / g0 - 1.0).abs() <= ratio {
                stats.lu_reuses += 1;
                return Ok(());
            }
        }
        stats.lu_factorizations += 1;
        let factored = match self.sparse.as_mut() {
            Some(sp) => sp.factor(gh),
            None => {
                let n = self.n;
                let m = self.lu.matrix_mut();
                for (k, (mk, jk)) in m.iter_mut().zip(&self.jac).enumerate() {
                    let diag = if k % (n + 1) == 0 { 1.0 } else { 0.0 };
                    *mk = diag - gh * jk;
                }
                self.lu.factor_in_place().map_err(|_| ())
            }
        };
        match factored {
            Ok(()) => {
                self.lu_key = Some((gh, self.jac_version));
                Ok(())
            }
            Err(_) => {
                self.lu_key = None;
                Err(AttemptFailure::Singular)
            }
        }
    }

    /// The γh the current LU was built for.
    pub(crate) fn lu_gh(&self) -> f64 {
        self.lu_key.map_or(f64::NAN, |k| k.0)
    }
}

/// The sparse half of an [`IterationMatrix`]: J's values on a fixed pattern, from the problem's
/// [`Problem::sparse_jacobian`] or from coloured forward differences, and the sparse LU of I − γhJ on the
/// pattern with the diagonal. Owns every buffer: evaluating, factoring and solving do not allocate (but
/// see [`ImplicitRk::new_sparse`] on faer's first factorizations).
#[derive(Debug)]
struct SparseIterationMatrix {
    cfd: ColoredFd,
    /// J's values in the pattern's CSC order.
    jvals: Vec<f64>,
    /// I − γhJ and its LU.
    lu: SparseShiftedLu,
    /// f(t, y) for the finite differences.
    f0: Vec<f64>,
    typical_scale: f64,
    requested: JacobianMethod,
    /// Resolved by `prepare` (never `Auto` afterwards).
    method: JacobianMethod,
    /// `lu` holds the factorization of the current values.
    factored: bool,
}

impl Clone for SparseIterationMatrix {
    fn clone(&self) -> Self {
        // faer's factorization is not `Clone`: rebuild from the pattern (valid once, so valid again);
        // the values follow, the factorization is redone at the next step.
        let pattern = self.cfd.pattern().clone();
        let mut c = Self::new(pattern, self.requested, self.typical_scale)
            .expect("the pattern and options were valid once");
        c.jvals.copy_from_slice(&self.jvals);
        c.method = self.method;
        c
    }
}

impl SparseIterationMatrix {
    fn new(pattern: Pattern, method: JacobianMethod, typical_scale: f64) -> Result<Self> {
        if method == JacobianMethod::Dual {
            return Err(Error::invalid(
                "dual-number Jacobians are not available on the sparse path; choose auto, analytic \
                 (the problem's sparse_jacobian) or finite-difference (coloured differences)",
            )
            .with_param(crate::Param::Jacobian));
        }
        let n = pattern.n();
        Ok(Self {
            jvals: vec![0.0; pattern.nnz()],
            lu: SparseShiftedLu::new(&pattern)?,
            cfd: ColoredFd::new(pattern, typical_scale)?,
            f0: vec![0.0; n],
            typical_scale,
            requested: method,
            method,
            factored: false,
        })
    }

    /// Checks the dimension and resolves `Auto` by probing the problem's sparse Jacobian at (t, y); an
    /// analytic probe leaves J there in `jvals` and returns `true` (as [`JacobianEvaluator::prepare`]).
    fn prepare<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<bool> {
        let n = self.f0.len();
        if problem.dim() != n {
            return Err(Error::invalid(format!(
                "the sparsity pattern is {n}×{n} but the problem has dimension {}",
                problem.dim()
            ))
            .with_param(crate::Param::Pattern));
        }
        match self.requested {
            JacobianMethod::Auto | JacobianMethod::Analytic => {
                if problem.sparse_jacobian(t, y, self.cfd.pattern(), &mut self.jvals) {
                    stats.jac_evals += 1;
                    self.method = JacobianMethod::Analytic;
                    Ok(true)
                } else if self.requested == JacobianMethod::Auto {
                    self.method = JacobianMethod::FiniteDifference;
                    Ok(false)
                } else {
                    Err(Error::invalid(
                        "the analytic sparse Jacobian was requested but the problem provides none on this \
                         pattern (Problem::sparse_jacobian returned false); choose finite-difference or auto",
                    ).with_param(crate::Param::Jacobian))
                }
            }
            _ => {
                self.method = JacobianMethod::FiniteDifference;
                Ok(false)
            }
        }
    }

    /// J at (t, y): one call of the analytic sparse Jacobian, or f(t, y) plus one evaluation of f per
    /// colour (all counted in `jac_rhs_evals`, as the dense finite differences count their n + 1).
    fn evaluate<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<(), AttemptFailure> {
        let analytic = self.method == JacobianMethod::Analytic
            && problem.sparse_jacobian(t, y, self.cfd.pattern(), &mut self.jvals);
        if analytic {
            stats.jac_evals += 1;
        } else {
            // Without `prepare` (or if the problem stopped providing it) fall back to differences.
            self.method = JacobianMethod::FiniteDifference;
            problem.rhs(t, y, &mut self.f0);
            stats.jac_rhs_evals += 1;
            self.cfd
                .jacobian_into(problem, t, y, &self.f0, &mut self.jvals, stats)
                .map_err(|_| AttemptFailure::Singular)?;
        }
        match self.jvals.iter().position(|v| !v.is_finite()) {
            Some(k) => Err(AttemptFailure::NonFiniteJacobian {
                component: self.cfd.pattern().row_idx()[k],
            }),
            None => Ok(()),
        }
    }

    /// Writes I − γhJ into the LU's values and factors it (numeric phase only).
    fn factor(&mut self, gh: f64) -> Result<(), ()> {
        let r = self.lu.factor(gh, &self.jvals).map_err(|_| ());
        self.factored = r.is_ok();
        r
    }
}

/// A sparse solver's pattern fixes its dimension: it cannot be rebuilt for another one.
pub(crate) fn sparse_dim_error(n: usize, got: usize) -> Error {
    Error::invalid(format!(
        "the solver was built on a {n}×{n} sparsity pattern but the initial state has {got} components"
    )).with_param(crate::Param::Y0)
}

/// Turns the failure of the last allowed attempt into the user-facing error.
pub(crate) fn failure_error(f: AttemptFailure, step: u64, t: f64, h: f64) -> Error {
    match f {
        AttemptFailure::Newton { iterations } => Error::NewtonDidNotConverge { t, h, iterations },
        AttemptFailure::Singular => Error::SingularIterationMatrix { t, h },
        AttemptFailure::NonFiniteJacobian { component } => Error::NonFinite { step, t, component },
    }
}

/// One attempt at a step of a given size, advancing the state only on success.
pub(crate) trait StepAttempt<P: ?Sized> {
    fn attempt(&mut self, problem: &P, h: f64) -> Result<(), AttemptFailure>;
    fn stats_mut(&mut self) -> &mut Stats;
    fn time(&self) -> f64;
}

/// Covers [t, t + h] with attempts, halving the sub-step after each failure up to `max_halvings` times;
/// successful sub-steps keep the reduced size. On final failure returns the failure with the time and
/// size of the last attempt (the caller restores its state).
pub(crate) fn with_halving<P: ?Sized, S: StepAttempt<P>>(
    solver: &mut S,
    problem: &P,
    h: f64,
    max_halvings: u32,
) -> Result<(), (AttemptFailure, f64, f64)> {
    let mut done = 0.0;
    let mut sub = h;
    let mut halvings = 0;
    while done < h {
        // The last sub-step lands exactly on h (no drift from repeated halving).
        let this = if done + sub >= h * (1.0 - 1e-12) {
            h - done
        } else {
            sub
        };
        let t = solver.time();
        match solver.attempt(problem, this) {
            Ok(()) => done += this,
            Err(f) => {
                if halvings >= max_halvings || matches!(f, AttemptFailure::NonFiniteJacobian { .. })
                {
                    return Err((f, t, this));
                }
                halvings += 1;
                solver.stats_mut().step_halvings += 1;
                solver.stats_mut().rejected_newton += 1;
                sub = 0.5 * this;
            }
        }
    }
    Ok(())
}

/// Diagonally implicit Runge–Kutta solver (A lower triangular; zero diagonal entries are explicit stages).
#[derive(Debug, Clone)]
pub struct ImplicitRk {
    tableau: ButcherTableau,
    opts: ImplicitOptions,
    n: usize,
    t: f64,
    y: Vec<f64>,
    /// Stage slopes kᵢ (s × n).
    k: Vec<f64>,
    /// Zᵢ of the current step (s × n).
    z: Vec<f64>,
    /// Converged Zᵢ of the last successful step, the predictor of the next one (s × n).
    z_prev: Vec<f64>,
    psi: Vec<f64>,
    ystage: Vec<f64>,
    f: Vec<f64>,
    delta: Vec<f64>,
    weight: Vec<f64>,
    y_save: Vec<f64>,
    /// First stage explicit at c = 0 and last row of A = b with c = 1: kₛ of one step is k₁ of the next.
    fsal: bool,
    fsal_valid: bool,
    /// Step size of the last successful step (scales the predictor), 0 before the first.
    h_prev: f64,
    /// η of the last converged solve (Hairer's `faccon`), starts at 1.
    eta_old: f64,
    /// Largest contraction rate seen in the current step.
    theta_step: f64,
    im: IterationMatrix,
    stats: Stats,
}

impl ImplicitRk {
    /// A solver for a diagonally implicit `tableau` on problems of dimension `n`, with default options.
    pub fn new(tableau: ButcherTableau, n: usize) -> Result<Self> {
        Self::with_options(tableau, n, ImplicitOptions::default())
    }

    /// A solver with the given options; `InvalidInput` if the tableau is not lower triangular, has no
    /// implicit stage, or an option is out of range.
    pub fn with_options(tableau: ButcherTableau, n: usize, opts: ImplicitOptions) -> Result<Self> {
        tableau.check()?;
        opts.validate()?;
        let im = IterationMatrix::new(n, opts.jacobian, opts.typical_scale)?;
        Self::build(tableau, n, opts, im)
    }

    /// A solver whose Jacobian has the sparsity `pattern` (declared, e.g. a spring system's, or from
    /// [`Pattern::detect`](crate::sparsity::Detect::detect)), with default options: see
    /// [`sparse_with_options`](Self::sparse_with_options).
    pub fn new_sparse(tableau: ButcherTableau, pattern: Pattern) -> Result<Self> {
        Self::sparse_with_options(tableau, pattern, ImplicitOptions::default())
    }

    /// A solver on J's sparsity `pattern` (n × n; the problem must have dimension n). J's values come from
    /// the problem's [`Problem::sparse_jacobian`] (`Auto` or `Analytic`) or, when it provides none (or for
    /// `FiniteDifference`), from coloured forward differences: f(t, y) plus one evaluation of f per colour
    /// of the pattern's columns, counted in `jac_rhs_evals`. I − γhJ is factored by the sparse LU on the
    /// pattern with the diagonal, its symbolic analysis done here. `Dual` is `InvalidInput`.
    ///
    /// faer's numeric factorization keeps its storage and grows it to the largest fill partial pivoting
    /// has produced, so the first factorizations may allocate; after them `step` allocates nothing.
    pub fn sparse_with_options(
        tableau: ButcherTableau,
        pattern: Pattern,
        opts: ImplicitOptions,
    ) -> Result<Self> {
        opts.validate()?;
        let n = pattern.n();
        let im = IterationMatrix::new_sparse(pattern, opts.jacobian, opts.typical_scale)?;
        Self::build(tableau, n, opts, im)
    }

    fn build(
        tableau: ButcherTableau,
        n: usize,
        opts: ImplicitOptions,
        im: IterationMatrix,
    ) -> Result<Self> {
        tableau.check()?;
        let s = tableau.stages;
        if (0..s).any(|i| (i + 1..s).any(|j| tableau.a(i, j) != 0.0)) {
            return Err(Error::invalid(format!(
                "tableau {} has entries above the diagonal; ImplicitRk handles diagonally implicit \
                 (lower-triangular) tableaux only",
                tableau.name
            ))
            .with_param(crate::Param::Tableau));
        }
        if tableau.is_explicit() {
            return Err(Error::invalid(format!(
                "tableau {} is explicit; use ExplicitRk",
                tableau.name
            ))
            .with_param(crate::Param::Tableau));
        }
        let last = s - 1;
        let fsal = s > 1
            && tableau.a(0, 0) == 0.0
            && tableau.c[0] == 0.0
            && tableau.c[last] == 1.0
            && (0..s).all(|j| tableau.a(last, j) == tableau.b[j]);
        Ok(Self {
            opts,
            n,
            t: 0.0,
            y: vec![0.0; n],
            k: vec![0.0; s * n],
            z: vec![0.0; s * n],
            z_prev: vec![0.0; s * n],
            psi: vec![0.0; n],
            ystage: vec![0.0; n],
            f: vec![0.0; n],
            delta: vec![0.0; n],
            weight: vec![0.0; n],
            y_save: vec![0.0; n],
            fsal,
            fsal_valid: false,
            h_prev: 0.0,
            eta_old: 1.0,
            theta_step: 0.0,
            im,
            stats: Stats::default(),
            tableau,
        })
    }

    /// The tableau.
    pub fn tableau(&self) -> &ButcherTableau {
        &self.tableau
    }

    /// The options.
    pub fn options(&self) -> &ImplicitOptions {
        &self.opts
    }

    /// The Jacobian method in use (resolved at `reset`; `Auto` before the first reset).
    pub fn jacobian_method(&self) -> JacobianMethod {
        self.im.method()
    }

    /// `true` when built on a sparsity pattern ([`new_sparse`](Self::new_sparse)).
    pub fn is_sparse(&self) -> bool {
        self.im.is_sparse()
    }

    /// One attempt at a step of size h from the current state; on success the state advances.
    fn attempt_step<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        h: f64,
    ) -> Result<(), AttemptFailure> {
        let (n, s) = (self.n, self.tableau.stages);
        let (t, opts) = (self.t, self.opts);
        if !self.im.jac_valid {
            self.im.refresh(problem, t, &self.y, &mut self.stats)?;
        } else if !self.im.jac_fresh {
            self.stats.jac_reuses += 1;
        }
        for l in 0..n {
            self.weight[l] = 1.0 / (opts.newton_atol + opts.newton_rtol * self.y[l].abs());
        }
        self.theta_step = 0.0;
        let ratio = if self.h_prev > 0.0 {
            h / self.h_prev
        } else {
            0.0
        };
        let reuse_first = self.fsal && self.fsal_valid;
        if reuse_first {
            self.k.copy_within((s - 1) * n..s * n, 0);
        }
        for i in 0..s {
            if i == 0 && reuse_first {
                continue;
            }
            let (done, rest) = self.k.split_at_mut(i * n);
            // ψᵢ = y + h Σⱼ<ᵢ aᵢⱼ kⱼ
            self.psi.copy_from_slice(&self.y);
            for j in 0..i {
                let a = h * self.tableau.a(i, j);
                if a != 0.0 {
                    for (p, kj) in self.psi.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                        *p += a * kj;
                    }
                }
            }
            let ti = t + self.tableau.c[i] * h;
            let ki = &mut rest[..n];
            let gamma = self.tableau.a(i, i);
            if gamma == 0.0 {
                problem.rhs(ti, &self.psi, ki);
                self.stats.rhs_evals += 1;
                continue;
            }
            let gh = gamma * h;
            // Retry once with a fresh Jacobian if the stale one fails (to factor or to converge).
            loop {
                let r = self.im.ensure_lu(gh, opts.lu_step_ratio, &mut self.stats);
                let r = r.and_then(|()| self.newton(problem, i, ti, gh, ratio));
                match r {
                    Ok(()) => break,
                    Err(f) => {
                        if matches!(f, AttemptFailure::Newton { .. }) {
                            self.stats.newton_failures += 1;
                        }
                        if self.im.jac_fresh {
                            return Err(f);
                        }
                        self.im.refresh(problem, t, &self.y, &mut self.stats)?;
                    }
                }
            }
            let zi = &self.z[i * n..(i + 1) * n];
            let ki = &mut self.k[i * n..(i + 1) * n];
            let inv = 1.0 / gh;
            for (kk, zz) in ki.iter_mut().zip(zi) {
                *kk = zz * inv;
            }
        }
        for j in 0..s {
            let b = h * self.tableau.b[j];
            if b != 0.0 {
                for (y, kj) in self.y.iter_mut().zip(&self.k[j * n..(j + 1) * n]) {
                    *y += b * kj;
                }
            }
        }
        self.z_prev.copy_from_slice(&self.z);
        self.t += h;
        self.h_prev = h;
        self.fsal_valid = self.fsal;
        // A slow contraction means J no longer describes the problem here: refresh it next step.
        self.im.jac_valid = self.theta_step <= opts.jacobian_refresh_rate;
        self.im.jac_fresh = false;
        Ok(())
    }

    /// Simplified Newton on stage i: Z ← Z + (I − γhJ)⁻¹(γh f(tᵢ, ψ + Z) − Z). Leaves Zᵢ in `self.z`.
    fn newton<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        i: usize,
        ti: f64,
        gh: f64,
        ratio: f64,
    ) -> Result<(), AttemptFailure> {
        let n = self.n;
        let kmax = self.opts.max_newton_iterations;
        let z = &mut self.z[i * n..(i + 1) * n];
        // Predictor: the previous step's Zᵢ scaled to this h (Zᵢ ≈ γh y'), or zero on the first step.
        for (v, p) in z.iter_mut().zip(&self.z_prev[i * n..(i + 1) * n]) {
            *v = ratio * p;
        }
        // The LU may be for a slightly different γh: the iteration still converges to the right Z.
        debug_assert!(self.im.lu_gh().is_finite());
        let mut eta = self.eta_old.max(f64::EPSILON).powf(0.8);
        let mut prev = f64::NAN;
        let mut q_prev = f64::NAN;
        for k in 0..kmax {
            for l in 0..n {
                self.ystage[l] = self.psi[l] + z[l];
            }
            problem.rhs(ti, &self.ystage, &mut self.f);
            self.stats.rhs_evals += 1;
            self.stats.newton_iterations += 1;
            for l in 0..n {
                self.delta[l] = gh * self.f[l] - z[l];
            }
            self.stats.linear_solves += 1;
            if self.im.solve_in_place(&mut self.delta).is_err() {
                return Err(AttemptFailure::Newton { iterations: k + 1 });
            }
            let mut norm = 0.0f64;
            for l in 0..n {
                norm = norm.max((self.delta[l] * self.weight[l]).abs());
            }
            if !norm.is_finite() {
                return Err(AttemptFailure::Newton { iterations: k + 1 });
            }
            let mut theta = 0.0;
            if k > 0 {
                // Hairer's RADAU5: from the second ratio on, θ is the geometric mean of the last two. On a
                // cloth the single ratio alternates (0.05, 0.4, 0.06, …) while the iteration contracts
                // steadily, and one high ratio alone failed solves that would have converged.
                let q = norm / prev;
                theta = if k > 1 { (q * q_prev).sqrt() } else { q };
                q_prev = q;
                self.theta_step = self.theta_step.max(theta);
                if theta >= 0.99 {
                    return Err(AttemptFailure::Newton { iterations: k + 1 });
                }
                eta = theta / (1.0 - theta);
            }
            for l in 0..n {
                z[l] += self.delta[l];
            }
            if eta * norm <= 1.0 || norm == 0.0 {
                self.eta_old = eta;
                return Ok(());
            }
            // Too slow to reach the tolerance in the iterations left: stop early (Hairer's test).
            let left = i32::try_from(kmax - 1 - k).unwrap_or(i32::MAX);
            if k > 0 && theta.powi(left) * eta * norm > 1.0 {
                return Err(AttemptFailure::Newton { iterations: k + 1 });
            }
            prev = norm;
        }
        Err(AttemptFailure::Newton { iterations: kmax })
    }
}

impl<P: Problem + ?Sized> StepAttempt<P> for ImplicitRk {
    fn attempt(&mut self, problem: &P, h: f64) -> Result<(), AttemptFailure> {
        self.attempt_step(problem, h)
    }
    fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }
    fn time(&self) -> f64 {
        self.t
    }
}

impl<P: Problem + ?Sized> Method<P> for ImplicitRk {
    fn name(&self) -> &str {
        &self.tableau.name
    }

    fn order(&self) -> u32 {
        self.tableau.order
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        if self.n != y0.len() {
            if self.im.is_sparse() {
                return Err(sparse_dim_error(self.n, y0.len()));
            }
            *self = ImplicitRk::with_options(self.tableau.clone(), y0.len(), self.opts)?;
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.stats = Stats::default();
        self.fsal_valid = false;
        self.h_prev = 0.0;
        self.eta_old = 1.0;
        self.z_prev.fill(0.0);
        self.im.prepare(problem, t0, y0, &mut self.stats)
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

impl<P: Problem + ?Sized> Stepper<P> for ImplicitRk {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(&self.tableau.name, h)?;
        let (t0, max_halvings) = (self.t, self.opts.max_halvings);
        self.y_save.copy_from_slice(&self.y);
        match with_halving(self, problem, h, max_halvings) {
            Ok(()) => {
                // Land exactly on t0 + h whatever the sub-steps summed to.
                self.t = t0 + h;
                self.stats.steps += 1;
                Ok(())
            }
            Err((f, t, hs)) => {
                self.t = t0;
                self.y.copy_from_slice(&self.y_save);
                self.fsal_valid = false;
                self.h_prev = 0.0;
                self.im.jac_valid = false;
                Err(failure_error(f, self.stats.steps + 1, t, hs))
            }
        }
    }
}
