//! The one way to build a solver from a [`Scheme`] and [`SolverOptions`]: [`build_solver`]. Every other
//! constructor of a solver for a scheme ([`Scheme::solver`], [`Scheme::solver_with_options`],
//! [`crate::driver_adaptive::adaptive_solver`], [`crate::driver_adaptive::adaptive_stepper`]) is a one-line
//! wrapper over it, so every option means the same wherever a solver is built.

use super::{
    AdaptiveRk, AdaptiveStepper, ExplicitRk, ImplicitOptions, ImplicitRk, LinearImplicitEuler,
    Radau5, Rosenbrock, SplittingSolver, Stepper, StormerVerlet, VelocityVerlet,
};
use crate::controller::ControllerParams;
use crate::jacobian::JacobianMethod;
use crate::method::Method;
use crate::schemes::registry;
use crate::{Error, Param, Problem, Result, Scheme};

/// What a solver is built with besides its scheme.
///
/// The Jacobian method is `implicit.jacobian` (one setting, read by every scheme that uses a Jacobian:
/// the diagonally implicit Runge–Kutta schemes, the linearly implicit Euler method, Rosenbrock methods
/// and Radau5); [`JacobianMethod::Auto`] is accepted for every scheme, any other method only for those.
/// Rosenbrock methods and Radau5 take only the Jacobian method from `implicit` (their Newton-free or
/// Newton-specific constants are their own).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolverOptions {
    /// Options of the implicit solvers, the Jacobian method among them.
    pub implicit: ImplicitOptions,
    /// Controller constants for an adaptive solver (`None`: the scheme's own). Not for fixed steps, nor for
    /// Radau5 (its predictive controller is part of the method).
    pub controller: Option<ControllerParams>,
}

impl SolverOptions {
    /// The implicit options `implicit`, everything else default.
    pub fn implicit(implicit: ImplicitOptions) -> Self {
        Self {
            implicit,
            controller: None,
        }
    }

    /// The same options with the Jacobian method `method`.
    pub fn with_jacobian(mut self, method: JacobianMethod) -> Self {
        self.implicit.jacobian = method;
        self
    }

    /// The same options with the controller constants `params`.
    pub fn with_controller(mut self, params: ControllerParams) -> Self {
        self.controller = Some(params);
        self
    }

    /// The Jacobian method requested.
    pub fn jacobian(&self) -> JacobianMethod {
        self.implicit.jacobian
    }
}

/// How a solver will be driven: the one choice [`build_solver`] checks the scheme against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// Fixed steps ([`Stepper`]): every scheme; no controller.
    Fixed,
    /// Error-controlled steps ([`AdaptiveStepper`]): schemes with an error estimate only.
    Adaptive,
}

/// A solver built by [`build_solver`] and started at (t0, y0): the concrete solver of the scheme's family.
///
/// Match on it for a concrete type (the adaptive driver takes [`Solver::Pair`]'s specialised path), or turn
/// it into a trait object with [`into_stepper`](Solver::into_stepper) or
/// [`into_adaptive`](Solver::into_adaptive).
#[derive(Debug, Clone)]
pub enum Solver {
    /// An explicit Runge–Kutta tableau.
    ExplicitRk(ExplicitRk),
    /// Position Verlet.
    StormerVerlet(StormerVerlet),
    /// Velocity Verlet.
    VelocityVerlet(VelocityVerlet),
    /// A kick–drift splitting.
    Splitting(SplittingSolver),
    /// A diagonally implicit Runge–Kutta tableau.
    ImplicitRk(ImplicitRk),
    /// The linearly implicit Euler method.
    LinearImplicitEuler(LinearImplicitEuler),
    /// An embedded explicit pair.
    Pair(AdaptiveRk),
    /// A Rosenbrock method.
    Rosenbrock(Rosenbrock),
    /// Radau IIA of order 5.
    Radau5(Radau5),
}

/// Builds the solver of `scheme` for `problem`, started at `(t0, y0)` (allocates its buffers once), to be
/// driven as `stepping` says.
///
/// `InvalidInput` naming the parameter: [`Param::Scheme`] for `Drive::Adaptive` on a scheme without an
/// error estimate, or a scheme that does not fit the problem; [`Param::Jacobian`] for a Jacobian method
/// other than `auto` on a scheme that uses none, or one the problem cannot provide; [`Param::Controller`]
/// for controller constants with fixed steps or Radau5, or invalid ones; the start's own checks otherwise.
pub fn build_solver<P: Problem + ?Sized>(
    scheme: &Scheme,
    problem: &P,
    t0: f64,
    y0: &[f64],
    stepping: Drive,
    options: &SolverOptions,
) -> Result<Solver> {
    let name = scheme.name();
    if stepping == Drive::Adaptive && !scheme.is_adaptive() {
        return Err(Error::invalid_param(
            Param::Scheme,
            format!(
                "scheme {name} has no error estimator, so it cannot adapt its step; use fixed steps or an \
                 adaptive scheme ({})",
                crate::schemes::ADAPTIVE_NAMES.join(", ")
            ),
        ));
    }
    let jacobian = options.jacobian();
    if jacobian != JacobianMethod::Auto && !scheme.uses_jacobian() {
        let users: Vec<&str> = registry::using_jacobian().map(|i| i.name).collect();
        return Err(Error::invalid_param(
            Param::Jacobian,
            format!(
                "scheme {name} is explicit and uses no Jacobian, so the Jacobian method {} does not apply; \
                 it applies to the implicit schemes ({})",
                jacobian.name(),
                users.join(", ")
            ),
        ));
    }
    let controller = match (stepping, options.controller, scheme) {
        (Drive::Fixed, Some(_), _) => {
            return Err(Error::invalid_param(
                Param::Controller,
                format!(
                    "scheme {name} takes fixed steps here: a step-size controller does not apply"
                ),
            ));
        }
        (_, Some(_), Scheme::Radau5) => {
            return Err(Error::invalid_param(
                Param::Controller,
                "scheme radau5 uses its own predictive (Gustafsson) step-size controller; \
                 a custom controller is not supported",
            ));
        }
        (_, c, _) => c,
    };
    let n = problem.dim();
    let implicit = options.implicit;
    let mut solver = match scheme {
        Scheme::ExplicitRk(t) => Solver::ExplicitRk(ExplicitRk::new(t.clone(), n)?),
        Scheme::Verlet => Solver::StormerVerlet(StormerVerlet::new(n / 2)),
        Scheme::VelocityVerlet => Solver::VelocityVerlet(VelocityVerlet::new(n / 2)),
        Scheme::Splitting(m) => Solver::Splitting(SplittingSolver::new(*m, n / 2)?),
        Scheme::Implicit(t) => {
            Solver::ImplicitRk(ImplicitRk::with_options(t.clone(), n, implicit)?)
        }
        Scheme::LinearImplicitEuler => {
            Solver::LinearImplicitEuler(LinearImplicitEuler::with_options(n, implicit)?)
        }
        Scheme::Embedded(t) => {
            let params = controller.unwrap_or(t.controller);
            Solver::Pair(AdaptiveRk::with_controller(t.clone(), n, params)?)
        }
        Scheme::Rosenbrock(t) => {
            let s = Rosenbrock::new(*t, n, implicit.jacobian)?;
            Solver::Rosenbrock(match controller {
                Some(params) => s.with_controller(params)?,
                None => s,
            })
        }
        Scheme::Radau5 => Solver::Radau5(Radau5::new(n, implicit.jacobian)?),
    };
    solver.reset(problem, t0, y0)?;
    Ok(solver)
}

impl Solver {
    /// Restarts from `(t0, y0)` ([`Stepper::reset`]; for the solvers with an error estimate it is also
    /// their [`AdaptiveStepper::reset`]).
    fn reset<P: Problem + ?Sized>(&mut self, problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
        match self {
            Solver::ExplicitRk(s) => Method::reset(s, problem, t0, y0),
            Solver::StormerVerlet(s) => Method::reset(s, problem, t0, y0),
            Solver::VelocityVerlet(s) => Method::reset(s, problem, t0, y0),
            Solver::Splitting(s) => Method::reset(s, problem, t0, y0),
            Solver::ImplicitRk(s) => Method::reset(s, problem, t0, y0),
            Solver::LinearImplicitEuler(s) => Method::reset(s, problem, t0, y0),
            Solver::Pair(s) => Method::reset(s, problem, t0, y0),
            Solver::Rosenbrock(s) => Method::reset(s, problem, t0, y0),
            Solver::Radau5(s) => Method::reset(s, problem, t0, y0),
        }
    }

    /// The Jacobian method the solver uses, resolved at the start (`Auto` has become analytic or finite
    /// differences); `None` for solvers that use no Jacobian.
    pub fn jacobian_method(&self) -> Option<JacobianMethod> {
        match self {
            Solver::ImplicitRk(s) => Some(s.jacobian_method()),
            Solver::LinearImplicitEuler(s) => Some(s.jacobian_method()),
            Solver::Rosenbrock(s) => Some(s.jacobian_method()),
            Solver::Radau5(s) => Some(s.jacobian_method()),
            _ => None,
        }
    }

    /// The solver as a fixed-step [`Stepper`] (every solver is one).
    pub fn into_stepper<P: Problem + ?Sized>(self) -> Box<dyn Stepper<P>> {
        match self {
            Solver::ExplicitRk(s) => Box::new(s),
            Solver::StormerVerlet(s) => Box::new(s),
            Solver::VelocityVerlet(s) => Box::new(s),
            Solver::Splitting(s) => Box::new(s),
            Solver::ImplicitRk(s) => Box::new(s),
            Solver::LinearImplicitEuler(s) => Box::new(s),
            Solver::Pair(s) => Box::new(s),
            Solver::Rosenbrock(s) => Box::new(s),
            Solver::Radau5(s) => Box::new(s),
        }
    }

    /// The solver as an [`AdaptiveStepper`]; `InvalidInput` ([`Param::Scheme`]) for solvers without an
    /// error estimate.
    pub fn into_adaptive<P: Problem + ?Sized>(self) -> Result<Box<dyn AdaptiveStepper<P>>> {
        match self {
            Solver::Pair(s) => Ok(Box::new(s)),
            Solver::Rosenbrock(s) => Ok(Box::new(s)),
            Solver::Radau5(s) => Ok(Box::new(s)),
            s => Err(s.not_adaptive()),
        }
    }

    /// The embedded pair's concrete solver (for the driver's specialised path); `InvalidInput`
    /// ([`Param::Scheme`]) for any other solver.
    pub fn into_pair(self) -> Result<AdaptiveRk> {
        match self {
            Solver::Pair(s) => Ok(s),
            Solver::Rosenbrock(_) | Solver::Radau5(_) => Err(Error::invalid_param(
                Param::Scheme,
                format!(
                    "scheme {} is an implicit method, not an embedded pair: build it with adaptive_stepper",
                    self.name()
                ),
            )),
            s => Err(s.not_adaptive()),
        }
    }

    fn name(&self) -> &str {
        match self {
            Solver::ExplicitRk(s) => &s.tableau().name,
            Solver::StormerVerlet(_) => crate::schemes::verlet::NAME,
            Solver::VelocityVerlet(_) => crate::schemes::velocity_verlet::NAME,
            Solver::Splitting(s) => s.method().name,
            Solver::ImplicitRk(s) => &s.tableau().name,
            Solver::LinearImplicitEuler(_) => crate::schemes::linear_implicit_euler::NAME,
            Solver::Pair(s) => s.tableau().name(),
            Solver::Rosenbrock(s) => s.tableau().name,
            Solver::Radau5(_) => crate::schemes::radau5::INFO.name,
        }
    }

    fn not_adaptive(&self) -> Error {
        Error::invalid_param(
            Param::Scheme,
            format!(
                "scheme {} has no error estimator, so it cannot adapt its step; use fixed steps or an \
                 adaptive scheme ({})",
                self.name(),
                crate::schemes::ADAPTIVE_NAMES.join(", ")
            ),
        )
    }
}

impl Scheme {
    /// Builds a fixed-step solver started at `(t0, y0)` on `problem` (allocates its buffers once), with
    /// default options. Prefer [`build_solver`], of which this is a wrapper.
    pub fn solver<P: Problem + ?Sized>(
        &self,
        problem: &P,
        t0: f64,
        y0: &[f64],
    ) -> Result<Box<dyn Stepper<P>>> {
        self.solver_with_options(problem, t0, y0, &ImplicitOptions::default())
    }

    /// Like [`solver`](Scheme::solver), with the options of the implicit schemes (Jacobian method, Newton
    /// tolerances, reuse thresholds, halvings); schemes without a Jacobian ignore them, except a Jacobian
    /// method other than `auto`, which is `InvalidInput` for them. Prefer [`build_solver`], of which this
    /// is a wrapper.
    pub fn solver_with_options<P: Problem + ?Sized>(
        &self,
        problem: &P,
        t0: f64,
        y0: &[f64],
        options: &ImplicitOptions,
    ) -> Result<Box<dyn Stepper<P>>> {
        let options = SolverOptions::implicit(*options);
        build_solver(self, problem, t0, y0, Drive::Fixed, &options).map(Solver::into_stepper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schemes::REGISTRY;

    #[test]
    fn every_registry_entry_builds_what_it_claims() {
        // Kepler is second order (Verlet runs it) and has a dual-number right-hand side, no analytic Jacobian.
        let e = crate::zoo::get("kepler").unwrap();
        let p: &dyn Problem = e.problem.as_ref();
        let build =
            |s: &Scheme, stepping, o: &SolverOptions| build_solver(s, p, e.t0, &e.y0, stepping, o);
        let auto = SolverOptions::default();
        for info in REGISTRY {
            let s = info.scheme();
            let fixed = build(&s, Drive::Fixed, &auto)
                .unwrap()
                .into_stepper::<dyn Problem>();
            assert_eq!((fixed.name(), fixed.order()), (info.name, info.order));
            match build(&s, Drive::Adaptive, &auto) {
                Ok(a) => {
                    assert!(info.adaptive, "{} built adaptively", info.name);
                    let a = a.into_adaptive::<dyn Problem>().unwrap();
                    assert_eq!((a.name(), a.order()), (info.name, info.order));
                    assert_eq!(a.stiffness_bound(), info.stiffness_bound, "{}", info.name);
                }
                Err(err) => {
                    assert!(!info.adaptive, "{}: {err}", info.name);
                    assert_eq!(err.param(), Some(Param::Scheme));
                    assert!(err.to_string().contains("no error estimator"), "{err}");
                }
            }
            for m in [JacobianMethod::FiniteDifference, JacobianMethod::Dual] {
                let o = auto.with_jacobian(m);
                match build(&s, Drive::Fixed, &o) {
                    Ok(b) => {
                        assert!(info.uses_jacobian(), "{} accepted {m:?}", info.name);
                        assert_eq!(b.jacobian_method(), Some(m), "{}", info.name);
                    }
                    Err(err) => {
                        assert!(!info.uses_jacobian(), "{}: {err}", info.name);
                        assert_eq!(err.param(), Some(Param::Jacobian), "{err}");
                    }
                }
                if info.adaptive {
                    let b = build(&s, Drive::Adaptive, &o);
                    assert_eq!(
                        b.ok().and_then(|b| b.jacobian_method()),
                        info.uses_jacobian().then_some(m)
                    );
                }
            }
            let resolved = build(&s, Drive::Fixed, &auto).unwrap().jacobian_method();
            let want = JacobianMethod::FiniteDifference; // Kepler has no analytic Jacobian.
            assert_eq!(
                resolved,
                info.uses_jacobian().then_some(want),
                "{}",
                info.name
            );
            let c = auto.with_controller(ControllerParams::DOPRI5);
            assert_eq!(
                build(&s, Drive::Fixed, &c).unwrap_err().param(),
                Some(Param::Controller)
            );
        }
        let radau5 = Scheme::Radau5;
        let c = auto.with_controller(ControllerParams::DOPRI5);
        let err = build(&radau5, Drive::Adaptive, &c).unwrap_err();
        assert_eq!(err.param(), Some(Param::Controller));
        let rk4 = build(&Scheme::by_name("rk4").unwrap(), Drive::Fixed, &auto).unwrap();
        assert_eq!(rk4.into_pair().unwrap_err().param(), Some(Param::Scheme));
    }
}
