//! The linearly implicit (Rosenbrock–) Euler method: one linear solve per step, no Newton iteration.

use super::implicit::{
    AttemptFailure, ImplicitOptions, IterationMatrix, StepAttempt, failure_error, sparse_dim_error,
    with_halving,
};
use super::{check_start, check_step};
use crate::jacobian::JacobianMethod;
use crate::method::{Method, Stepper};
use crate::schemes::linear_implicit_euler::{NAME, ORDER};
use crate::sparsity::Pattern;
use crate::{Problem, Result, Stats};

/// yₙ₊₁ = yₙ + h (I − hJ)⁻¹ f(tₙ, yₙ) with J = ∂f/∂y(tₙ, yₙ): the seed's implicit Euler, which is one
/// Newton step of backward Euler started at yₙ (with f taken at tₙ instead of tₙ₊₁).
///
/// Every step evaluates f and J at (tₙ, yₙ), factors I − hJ and solves once: 1 RHS evaluation, 1 Jacobian,
/// 1 LU and 1 linear solve per step. The Newton options of [`ImplicitOptions`] do not apply; the Jacobian
/// method, its typical scale and `max_halvings` (used when I − hJ is singular) do.
///
/// On a spring system with J = [[0, I], [M⁻¹K, M⁻¹D]] this is Baraff and Witkin's implicit step; the
/// sparse constructor ([`new_sparse`](Self::new_sparse)) runs it on the problem's sparsity pattern.
#[derive(Debug, Clone)]
pub struct LinearImplicitEuler {
    opts: ImplicitOptions,
    n: usize,
    t: f64,
    y: Vec<f64>,
    f: Vec<f64>,
    y_save: Vec<f64>,
    im: IterationMatrix,
    stats: Stats,
}

impl LinearImplicitEuler {
    /// A solver for problems of dimension `n` with default options.
    pub fn new(n: usize) -> Result<Self> {
        Self::with_options(n, ImplicitOptions::default())
    }

    /// A solver with the given options (`InvalidInput` if one is out of range).
    pub fn with_options(n: usize, opts: ImplicitOptions) -> Result<Self> {
        opts.validate()?;
        let im = IterationMatrix::new(n, opts.jacobian, opts.typical_scale)?;
        Ok(Self::build(n, opts, im))
    }

    /// A solver on J's sparsity `pattern` with default options: see
    /// [`sparse_with_options`](Self::sparse_with_options).
    pub fn new_sparse(pattern: Pattern) -> Result<Self> {
        Self::sparse_with_options(pattern, ImplicitOptions::default())
    }

    /// A solver on J's sparsity `pattern` (n × n), as [`ImplicitRk::sparse_with_options`](super::ImplicitRk::sparse_with_options):
    /// J from the problem's [`Problem::sparse_jacobian`] or coloured finite differences, I − hJ by the
    /// sparse LU whose symbolic analysis is done here. Per step: 1 RHS evaluation, 1 Jacobian (plus
    /// 1 + colours RHS evaluations in `jac_rhs_evals` when by differences), 1 LU, 1 linear solve.
    pub fn sparse_with_options(pattern: Pattern, opts: ImplicitOptions) -> Result<Self> {
        opts.validate()?;
        let n = pattern.n();
        let im = IterationMatrix::new_sparse(pattern, opts.jacobian, opts.typical_scale)?;
        Ok(Self::build(n, opts, im))
    }

    fn build(n: usize, opts: ImplicitOptions, im: IterationMatrix) -> Self {
        Self {
            opts,
            n,
            t: 0.0,
            y: vec![0.0; n],
            f: vec![0.0; n],
            y_save: vec![0.0; n],
            im,
            stats: Stats::default(),
        }
    }

    /// The Jacobian method in use (resolved at `reset`).
    pub fn jacobian_method(&self) -> JacobianMethod {
        self.im.method()
    }

    /// `true` when built on a sparsity pattern ([`new_sparse`](Self::new_sparse)).
    pub fn is_sparse(&self) -> bool {
        self.im.is_sparse()
    }
}

impl<P: Problem + ?Sized> StepAttempt<P> for LinearImplicitEuler {
    fn attempt(&mut self, problem: &P, h: f64) -> Result<(), AttemptFailure> {
        // The probe at reset already evaluated J at (t0, y0); every later step needs its own.
        if !self.im.jac_fresh {
            self.im.refresh(problem, self.t, &self.y, &mut self.stats)?;
        }
        self.im.ensure_lu(h, 0.0, &mut self.stats)?;
        problem.rhs(self.t, &self.y, &mut self.f);
        self.stats.rhs_evals += 1;
        for v in self.f.iter_mut() {
            *v *= h;
        }
        self.stats.linear_solves += 1;
        self.im.solve_in_place(&mut self.f)?;
        for (y, d) in self.y.iter_mut().zip(&self.f) {
            *y += d;
        }
        self.t += h;
        self.im.jac_fresh = false;
        Ok(())
    }
    fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }
    fn time(&self) -> f64 {
        self.t
    }
}

impl<P: Problem + ?Sized> Method<P> for LinearImplicitEuler {
    fn name(&self) -> &str {
        NAME
    }

    fn order(&self) -> u32 {
        ORDER
    }

    fn reset(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        check_start(problem, t0, y0)?;
        if self.n != y0.len() {
            if self.im.is_sparse() {
                return Err(sparse_dim_error(self.n, y0.len()));
            }
            *self = LinearImplicitEuler::with_options(y0.len(), self.opts)?;
        }
        self.t = t0;
        self.y.copy_from_slice(y0);
        self.stats = Stats::default();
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

impl<P: Problem + ?Sized> Stepper<P> for LinearImplicitEuler {
    fn step(&mut self, problem: &P, h: f64) -> Result<()> {
        check_step(NAME, h)?;
        let t0 = self.t;
        // Sub-steps that succeeded before a failure are undone.
        self.y_save.copy_from_slice(&self.y);
        match with_halving(self, problem, h, self.opts.max_halvings) {
            Ok(()) => {
                self.t = t0 + h;
                self.stats.steps += 1;
                Ok(())
            }
            Err((f, t, hs)) => {
                self.t = t0;
                self.y.copy_from_slice(&self.y_save);
                self.im.jac_fresh = false;
                Err(failure_error(f, self.stats.steps + 1, t, hs))
            }
        }
    }
}
