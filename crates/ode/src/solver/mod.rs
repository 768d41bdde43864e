//! Solvers own the state, the stage buffers and the statistics. `new` allocates; `step` never does.

mod adaptive;
mod build;
mod const_rk;
mod explicit_rk;
mod implicit;
mod linear_implicit;
mod radau5;
mod rosenbrock;
mod second_order;

/// The solver traits (defined in [`crate::method`]), re-exported where they were first defined.
pub use crate::method::{Adaptive, AdaptiveStepper, Attempt, Method, Stepper};
pub use adaptive::AdaptiveRk;
pub(crate) use adaptive::RunOn;
pub use build::{Drive, Solver, SolverOptions, build_solver};
pub use explicit_rk::ExplicitRk;
pub use implicit::{ImplicitOptions, ImplicitRk};
pub use linear_implicit::LinearImplicitEuler;
pub use radau5::{Radau5, Radau5InitialStep};
pub use rosenbrock::{RODAS_CONTROLLER, Rosenbrock, RosenbrockTableau};
pub use second_order::{SplittingSolver, StormerVerlet, VelocityVerlet};

use crate::{Error, Problem, Result};

/// Rejects steps a student might pass by mistake, with the scheme's name in the message.
#[inline(always)]
pub(crate) fn check_step(scheme: &str, h: f64) -> Result<()> {
    if !h.is_finite() || h <= 0.0 {
        return Err(bad_step(scheme, h));
    }
    Ok(())
}

/// The error of [`check_step`], out of line so the check costs a compare in every `step`.
#[cold]
#[inline(never)]
fn bad_step(scheme: &str, h: f64) -> Error {
    Error::invalid(format!(
        "scheme {scheme}: the step size must be a positive finite number, got h = {h} \
         (to integrate backward in time, negate the velocities and run forward)"
    ))
    .with_param(crate::Param::H)
}

/// The checks every solver's `reset` makes: `y0` has the problem's dimension and is finite, `t0` is finite.
pub(crate) fn check_start<P: Problem + ?Sized>(problem: &P, t0: f64, y0: &[f64]) -> Result<()> {
    crate::problem::check_dim(problem, y0, "the initial state")?;
    check_finite_state(y0)?;
    if !t0.is_finite() {
        return Err(
            Error::invalid(format!("the start time must be finite, got t0 = {t0}"))
                .with_param(crate::Param::T0),
        );
    }
    Ok(())
}

/// Checks that a state vector is finite before a solve starts.
pub(crate) fn check_finite_state(y0: &[f64]) -> Result<()> {
    if let Some(i) = y0.iter().position(|x| !x.is_finite()) {
        return Err(Error::invalid(format!(
            "component {i} of the initial state is {}, not a finite number",
            y0[i]
        ))
        .with_param(crate::Param::Y0));
    }
    Ok(())
}
