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
use crate::linalg::SparseShiftedLu;
use crate::method::{Adaptive, Attempt, Method, Stepper};
use crate::problem::check_dim;
use crate::sparsity::{ColoredFd, Pattern};
use crate::{Error, Problem, Result, Stats};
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
                )));
            }
        }
        for i in 0..s {
            for j in i..s {
                if self.a[i * s + j] != 0.0 || self.c[i * s + j] != 0.0 {
                    return Err(Error::invalid(format!(
                        "Rosenbrock tableau {}: a and c must be strictly lower triangular (entry {i},{j})",
                        self.name
                    )));
                }
            }
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return Err(Error::invalid(format!(
                "Rosenbrock tableau {}: γ must be positive, got {}",
                self.name, self.gamma
            )));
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

    /// A solver whose Jacobian has the sparsity `pattern` (declared, or from [`Pattern::detect`]): J is the
    /// problem's [`Problem::sparse_jacobian`] when it provides one, else estimated by compressed forward
    /// differences (as many RHS evaluations as the pattern's columns need colours), and I − γhJ is factored
    /// by the sparse LU, its symbolic analysis done once here. faer's
    /// numeric factorization keeps its storage and grows it to the largest fill partial pivoting has
    /// produced, so the first steps may allocate (measured: 32 allocations in the first 100 attempts on the
    /// Brusselator with N = 30, none afterwards; `tests/tests/adaptive_alloc.rs`).
    pub fn new_sparse(tableau: RosenbrockTableau, pattern: Pattern) -> Result<Self> {
        let n = pattern.n();
        let mut s = Self::new(tableau, n, JacobianMethod::FiniteDifference)?;
        // The dense iteration matrix is not used: keep it at dimension 0 rather than n².
        s.im = IterationMatrix::new(0, JacobianMethod::FiniteDifference, 1.0)?;
        s.sparse = Some(Box::new(SparseIteration::new(pattern)?));
        Ok(s)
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
                )));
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
