//! The mathematics: first-order problems y' = f(t, y) and their second-order form p'' = a(t, p). The
//! scalar abstraction that lets a right-hand side run on dual numbers is in [`crate::scalar`].

use crate::scalar::Dual;
pub use crate::scalar::{Scalar, ScalarRhs};

/// A first-order initial value problem's right-hand side, y' = f(t, y).
///
/// Only [`dim`](Problem::dim) and [`rhs`](Problem::rhs) are required. The optional methods let solvers use
/// more of the mathematics when the problem knows it.
pub trait Problem {
    /// Number of components of y.
    fn dim(&self) -> usize;

    /// Writes f(t, y) into `dydt` (both of length [`dim`](Problem::dim)). Must not allocate if the solver
    /// calling it is to stay allocation-free.
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]);

    /// Writes the analytic Jacobian ∂f/∂y into `jac`, column-major (`jac[i + j * n] = ∂fᵢ/∂yⱼ`), and returns
    /// `true`; returns `false` (the default) when the problem provides none.
    fn jacobian(&self, _t: f64, _y: &[f64], _jac: &mut [f64]) -> bool {
        false
    }

    /// Writes the analytic Jacobian's values on `pattern` into `values` (length `pattern.nnz()`, in the
    /// pattern's CSC order, entries of the pattern where ∂fᵢ/∂yⱼ = 0 set to 0) and returns `true`; returns
    /// `false` (the default) when the problem provides none, or when `pattern` lacks an entry its Jacobian
    /// needs (then `values` is unspecified). The sparse solvers then fall back to coloured finite
    /// differences ([`crate::sparsity::ColoredFd`]). Must not allocate if the solver calling it is to stay
    /// allocation-free.
    fn sparse_jacobian(
        &self,
        _t: f64,
        _y: &[f64],
        _pattern: &stepwise_linalg::Pattern,
        _values: &mut [f64],
    ) -> bool {
        false
    }

    /// The right-hand side over dual numbers, for forward-mode differentiation. Returns `false` (the
    /// default) when the problem has no scalar-generic right-hand side.
    fn rhs_dual(&self, _t: Dual, _y: &[Dual], _dydt: &mut [Dual]) -> bool {
        false
    }

    /// Writes the exact solution through (t0, y0) at time t into `out` and returns `true`; `false` (the
    /// default) when it is unknown for this initial value.
    fn exact(&self, _t0: f64, _y0: &[f64], _t: f64, _out: &mut [f64]) -> bool {
        false
    }

    /// The problem's second-order form, if it is one: the state is laid out as `[p; v]` with
    /// `p, v` of length `dim() / 2`, and `f(t, [p; v]) = [v; a(t, p, v)]`.
    fn second_order(&self) -> Option<&dyn SecondOrder> {
        None
    }
}

/// A second-order problem p'' = a(t, p) (the seed's "pure 2-order ODEs"), the input of the Verlet family.
///
/// As a [`Problem`], the state is `[p; v]`. Forces that depend on velocity are allowed in the trait (so
/// that the same problem runs under Runge–Kutta schemes) but must say so through
/// [`velocity_dependent`](SecondOrder::velocity_dependent): the Verlet-family schemes refuse them.
pub trait SecondOrder {
    /// Number of position components (half the first-order dimension).
    fn positions(&self) -> usize;
    /// Writes a(t, p, v) into `acc`.
    fn acceleration(&self, t: f64, p: &[f64], v: &[f64], acc: &mut [f64]);
    /// `true` when the acceleration depends on the velocity (drag, damping, Coriolis forces).
    fn velocity_dependent(&self) -> bool {
        false
    }
}

/// Evaluates a second-order problem's first-order right-hand side `[v; a(t, p, v)]`.
pub fn second_order_rhs(so: &dyn SecondOrder, t: f64, y: &[f64], dydt: &mut [f64]) {
    let n = so.positions();
    let (p, v) = y.split_at(n);
    let (dp, dv) = dydt.split_at_mut(n);
    dp.copy_from_slice(v);
    so.acceleration(t, p, v, dv);
}

/// Checks the dimension of a state against a problem, with a message that names both.
pub fn check_dim(problem: &(impl Problem + ?Sized), y: &[f64], what: &str) -> crate::Result<()> {
    if y.len() != problem.dim() {
        return Err(crate::Error::invalid(format!(
            "{what} has {} components but the problem has dimension {}",
            y.len(),
            problem.dim()
        ))
        .with_param(crate::Param::Y0));
    }
    Ok(())
}

/// A problem given by a closure, for quick use and doctests.
pub struct FnProblem<F> {
    dim: usize,
    f: F,
}

impl<F: Fn(f64, &[f64], &mut [f64])> FnProblem<F> {
    /// Wraps `f(t, y, dydt)` as a problem of dimension `dim`.
    pub fn new(dim: usize, f: F) -> Self {
        Self { dim, f }
    }
}

impl<F: Fn(f64, &[f64], &mut [f64])> Problem for FnProblem<F> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        (self.f)(t, y, dydt)
    }
}
