//! Jacobians ∂f/∂y behind one interface: analytic, forward finite differences, or forward-mode dual numbers.
//!
//! Every Jacobian is column-major, `jac[i + j * n] = ∂fᵢ/∂yⱼ`, like [`Problem::jacobian`].
//!
//! - [`JacobianMethod::Analytic`]: the problem's own [`Problem::jacobian`]; exact and cheapest.
//! - [`JacobianMethod::FiniteDifference`]: column j is (f(y + δⱼeⱼ) − f(y))/δⱼ with
//!   δⱼ = √ε·max(|yⱼ|, s), s a typical scale (default 1). The truncation error is O(δ) and the rounding error
//!   O(ε/δ); this δ balances them, so the result has about half the digits, ~√ε ≈ 1.5e-8 relative. Costs
//!   n + 1 right-hand-side evaluations.
//! - [`JacobianMethod::Dual`]: evaluates [`Problem::rhs_dual`] at y + ε eⱼ for each j; the ε-parts are
//!   column j, exact to rounding (no truncation error). Costs n dual evaluations.
//! - [`JacobianMethod::Auto`] (the default): analytic when the problem has one, else finite differences.
//!
//! ```
//! use stepwise_ode::jacobian::{JacobianMethod, jacobian};
//! use stepwise_ode::zoo::Lorenz;
//!
//! let p = Lorenz::CLASSIC;
//! let y = [1.0, 2.0, 3.0];
//! let exact = jacobian(&p, JacobianMethod::Analytic, 0.0, &y)?;
//! let ad = jacobian(&p, JacobianMethod::Dual, 0.0, &y)?;
//! let fd = jacobian(&p, JacobianMethod::FiniteDifference, 0.0, &y)?;
//! for k in 0..9 {
//!     assert!((ad[k] - exact[k]).abs() <= 1e-14 * (1.0 + exact[k].abs()));
//!     assert!((fd[k] - exact[k]).abs() <= 1e-6 * (1.0 + exact[k].abs()));
//! }
//! # Ok::<(), stepwise_ode::Error>(())
//! ```

use crate::scalar::Dual;
use crate::{Error, Problem, Result, Stats};

/// How a solver obtains the Jacobian ∂f/∂y.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum JacobianMethod {
    /// Analytic if the problem provides [`Problem::jacobian`], else finite differences.
    #[default]
    Auto,
    /// The problem's analytic Jacobian; `InvalidInput` if it has none.
    Analytic,
    /// Forward finite differences with scaled increments √ε·max(|yⱼ|, typical scale).
    FiniteDifference,
    /// Forward-mode dual numbers over [`Problem::rhs_dual`]; `InvalidInput` if the problem has none.
    Dual,
}

impl JacobianMethod {
    /// Every method's kebab-case name, as the CLI spells them.
    pub const NAMES: &'static [&'static str] = &["auto", "analytic", "finite-difference", "dual"];

    /// A method by name (`auto`, `analytic`, `finite-difference` or `fd`, `dual` or `ad`).
    pub fn by_name(name: &str) -> Result<Self> {
        Ok(match name {
            "auto" => Self::Auto,
            "analytic" => Self::Analytic,
            "finite-difference" | "fd" => Self::FiniteDifference,
            "dual" | "ad" => Self::Dual,
            _ => {
                return Err(Error::invalid(format!(
                    "unknown Jacobian method '{name}'; known methods: {}",
                    Self::NAMES.join(", ")
                ))
                .with_param(crate::Param::Jacobian));
            }
        })
    }

    /// Kebab-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Analytic => "analytic",
            Self::FiniteDifference => "finite-difference",
            Self::Dual => "dual",
        }
    }
}

/// A Jacobian entry that is NaN or infinite: row `component` (the equation fᵢ), column `column` (yⱼ).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NonFiniteEntry {
    /// Row i of ∂fᵢ/∂yⱼ.
    pub component: usize,
    /// Column j of ∂fᵢ/∂yⱼ.
    pub column: usize,
}

/// Evaluates Jacobians of one problem by one method, owning its scratch so that
/// [`evaluate_into`](JacobianEvaluator::evaluate_into) never allocates.
///
/// Build it with [`new`](JacobianEvaluator::new) (allocates), then call
/// [`prepare`](JacobianEvaluator::prepare) once per problem: it checks that the problem supports the
/// requested method (`InvalidInput` otherwise) and resolves [`JacobianMethod::Auto`].
#[derive(Debug, Clone)]
pub struct JacobianEvaluator {
    requested: JacobianMethod,
    method: JacobianMethod,
    n: usize,
    typical_scale: f64,
    f0: Vec<f64>,
    f1: Vec<f64>,
    yp: Vec<f64>,
    yd: Vec<Dual>,
    fd: Vec<Dual>,
}

impl JacobianEvaluator {
    /// An evaluator for problems of dimension `n` by `method`. `typical_scale` is the s of the
    /// finite-difference increment √ε·max(|yⱼ|, s) and must be positive and finite. Allocates.
    pub fn new(n: usize, method: JacobianMethod, typical_scale: f64) -> Result<Self> {
        if !(typical_scale.is_finite() && typical_scale > 0.0) {
            return Err(Error::invalid(format!(
                "the typical scale of the finite-difference increments must be positive and finite, got {typical_scale}"
            )).with_param(crate::Param::Implicit));
        }
        Ok(Self {
            requested: method,
            method,
            n,
            typical_scale,
            f0: vec![0.0; n],
            f1: vec![0.0; n],
            yp: vec![0.0; n],
            yd: vec![Dual::default(); n],
            fd: vec![Dual::default(); n],
        })
    }

    /// Checks that `problem` supports the requested method and resolves `Auto`, probing at `(t, y)`. The
    /// probe is a real evaluation: when it is one (analytic or dual numbers), the Jacobian at `(t, y)` is
    /// left in `jac`, counted in `stats`, and `Ok(true)` is returned; `Ok(false)` means `jac` holds nothing
    /// (finite differences need no probe). Never allocates.
    pub fn prepare<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        t: f64,
        y: &[f64],
        jac: &mut [f64],
        stats: &mut Stats,
    ) -> Result<bool> {
        if problem.dim() != self.n || y.len() != self.n || jac.len() != self.n * self.n {
            return Err(Error::invalid(format!(
                "the Jacobian evaluator was built for dimension {} but the problem has dimension {} and the \
                 state {} components",
                self.n,
                problem.dim(),
                y.len()
            )).with_param(crate::Param::Y0));
        }
        match self.requested {
            JacobianMethod::Auto | JacobianMethod::Analytic => {
                if problem.jacobian(t, y, jac) {
                    stats.jac_evals += 1;
                    self.method = JacobianMethod::Analytic;
                    Ok(true)
                } else if self.requested == JacobianMethod::Auto {
                    self.method = JacobianMethod::FiniteDifference;
                    Ok(false)
                } else {
                    Err(Error::invalid(
                        "the analytic Jacobian was requested but the problem provides none \
                         (choose finite-difference, or dual if it has a scalar-generic right-hand side)",
                    ).with_param(crate::Param::Jacobian))
                }
            }
            JacobianMethod::FiniteDifference => {
                self.method = JacobianMethod::FiniteDifference;
                Ok(false)
            }
            JacobianMethod::Dual => {
                self.method = JacobianMethod::Dual;
                if self.n == 0 {
                    return Ok(true);
                }
                for (d, &v) in self.yd.iter_mut().zip(y) {
                    *d = Dual::constant(v);
                }
                if !problem.rhs_dual(Dual::constant(t), &self.yd, &mut self.fd) {
                    return Err(Error::invalid(
                        "dual-number (forward-mode) differentiation was requested but the problem has no \
                         scalar-generic right-hand side (rhs_dual); choose analytic or finite-difference",
                    ).with_param(crate::Param::Jacobian));
                }
                // The probe only showed that rhs_dual exists; now compute the full Jacobian with it.
                let _ = self.evaluate_into(problem, t, y, jac, stats);
                Ok(true)
            }
        }
    }

    /// The method in use (never `Auto`).
    pub fn method(&self) -> JacobianMethod {
        self.method
    }

    /// Writes ∂f/∂y at `(t, y)` into `jac` (n², column-major) and counts the work in `stats`. Never
    /// allocates. Returns the first non-finite entry, if any, so that the caller can report where it was.
    pub fn evaluate_into<P: Problem + ?Sized>(
        &mut self,
        problem: &P,
        t: f64,
        y: &[f64],
        jac: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), NonFiniteEntry> {
        let n = self.n;
        debug_assert_eq!(jac.len(), n * n);
        stats.jac_evals += 1;
        let analytic = matches!(self.method, JacobianMethod::Analytic | JacobianMethod::Auto);
        // Without `prepare`, Auto is still unresolved: fall back to differences if there is no analytic one.
        if analytic && !problem.jacobian(t, y, jac) {
            self.method = JacobianMethod::FiniteDifference;
        }
        match self.method {
            JacobianMethod::Analytic | JacobianMethod::Auto => {}
            JacobianMethod::FiniteDifference => {
                let sq = f64::EPSILON.sqrt();
                problem.rhs(t, y, &mut self.f0);
                self.yp.copy_from_slice(y);
                for j in 0..n {
                    let yj = y[j];
                    let trial = yj + sq * yj.abs().max(self.typical_scale);
                    // The increment actually represented in floating point, so that the quotient divides
                    // by the true step (removes one rounding error of size ε|yⱼ|/δ).
                    let delta = trial - yj;
                    self.yp[j] = trial;
                    problem.rhs(t, &self.yp, &mut self.f1);
                    self.yp[j] = yj;
                    let col = &mut jac[j * n..(j + 1) * n];
                    for i in 0..n {
                        col[i] = (self.f1[i] - self.f0[i]) / delta;
                    }
                }
                stats.jac_rhs_evals += n as u64 + 1;
            }
            JacobianMethod::Dual => {
                let td = Dual::constant(t);
                for (d, &v) in self.yd.iter_mut().zip(y) {
                    *d = Dual::constant(v);
                }
                for j in 0..n {
                    self.yd[j].eps = 1.0;
                    problem.rhs_dual(td, &self.yd, &mut self.fd);
                    self.yd[j].eps = 0.0;
                    let col = &mut jac[j * n..(j + 1) * n];
                    for i in 0..n {
                        col[i] = self.fd[i].eps;
                    }
                }
                stats.jac_rhs_evals += n as u64;
            }
        }
        match jac.iter().position(|x| !x.is_finite()) {
            Some(k) => Err(NonFiniteEntry {
                component: k % n,
                column: k / n,
            }),
            None => Ok(()),
        }
    }
}

/// The Jacobian at `(t, y)` by `method` (allocating convenience wrapper over [`JacobianEvaluator`]).
/// A non-finite entry is reported as [`Error::NonFinite`] with `step` 0 and `component` its row.
pub fn jacobian<P: Problem + ?Sized>(
    problem: &P,
    method: JacobianMethod,
    t: f64,
    y: &[f64],
) -> Result<Vec<f64>> {
    crate::problem::check_dim(problem, y, "the state given to the Jacobian")?;
    let n = problem.dim();
    let mut e = JacobianEvaluator::new(n, method, 1.0)?;
    let mut jac = vec![0.0; n * n];
    let mut stats = Stats::default();
    let done = e.prepare(problem, t, y, &mut jac, &mut stats)?;
    let check = if done {
        match jac.iter().position(|x| !x.is_finite()) {
            Some(k) => Err(NonFiniteEntry {
                component: k % n,
                column: k / n,
            }),
            None => Ok(()),
        }
    } else {
        e.evaluate_into(problem, t, y, &mut jac, &mut stats)
    };
    check.map_err(|bad| Error::NonFinite {
        step: 0,
        t,
        component: bad.component,
    })?;
    Ok(jac)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FnProblem;

    #[test]
    fn methods_that_the_problem_cannot_serve_are_invalid_input() {
        let p = FnProblem::new(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
        for m in [JacobianMethod::Analytic, JacobianMethod::Dual] {
            let e = jacobian(&p, m, 0.0, &[1.0]).unwrap_err();
            assert!(matches!(e, Error::InvalidInput { .. }), "{e}");
        }
        let fd = jacobian(&p, JacobianMethod::Auto, 0.0, &[1.0]).unwrap();
        assert!((fd[0] + 1.0).abs() < 1e-7);
    }

    #[test]
    fn non_finite_entries_name_their_row() {
        // f = (y0, sqrt(y1)): ∂f₁/∂y₁ = 1/(2√y₁) is infinite at y₁ = 0 under dual numbers.
        struct P;
        impl crate::ScalarRhs for P {
            fn rhs_generic<S: crate::Scalar>(&self, _t: S, y: &[S], d: &mut [S]) {
                d[0] = y[0];
                d[1] = y[1].sqrt();
            }
        }
        impl Problem for P {
            fn dim(&self) -> usize {
                2
            }
            fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
                crate::ScalarRhs::rhs_generic(self, t, y, d)
            }
            fn rhs_dual(&self, t: Dual, y: &[Dual], d: &mut [Dual]) -> bool {
                crate::ScalarRhs::rhs_generic(self, t, y, d);
                true
            }
        }
        let e = jacobian(&P, JacobianMethod::Dual, 0.5, &[1.0, 0.0]).unwrap_err();
        assert_eq!(
            e,
            Error::NonFinite {
                step: 0,
                t: 0.5,
                component: 1
            }
        );
    }

    #[test]
    fn bad_typical_scale_is_rejected() {
        for s in [0.0, -1.0, f64::NAN] {
            assert!(JacobianEvaluator::new(1, JacobianMethod::FiniteDifference, s).is_err());
        }
    }
}
