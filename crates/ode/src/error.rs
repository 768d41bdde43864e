//! Typed errors. Outcomes of a step attempt (accepted, rejected) are data, not errors.

use thiserror::Error;

/// Everything that can stop a solve. Each variant carries the fields a user needs to find the cause.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// The caller passed something that cannot be integrated (negative step, NaN, wrong dimension, ...).
    #[error("invalid input: {what}")]
    InvalidInput {
        /// What is wrong, in words a student understands.
        what: String,
    },
    /// A NaN or an infinity appeared in the state.
    #[error("non-finite value in component {component} of the state after step {step} at t = {t}")]
    NonFinite {
        /// Number of the step (1-based) after which the value appeared.
        step: u64,
        /// Time reached by that step.
        t: f64,
        /// Index of the first non-finite component.
        component: usize,
    },
    /// An adaptive solver needed a step smaller than it can represent.
    #[error("step size too small: h = {h} at t = {t}")]
    StepSizeTooSmall {
        /// Time at which the step failed.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The iteration matrix I − γhJ of an implicit step is singular to working precision (h is close to
    /// 1/(γλ) for an eigenvalue λ of the Jacobian with positive real part, or J has huge entries).
    #[error("singular iteration matrix I - gamma*h*J in the step from t = {t} with h = {h}")]
    SingularIterationMatrix {
        /// Start time of the step.
        t: f64,
        /// Step size (of the last attempt, after any halving).
        h: f64,
    },
    /// The Newton iteration of an implicit step failed to converge even with a fresh Jacobian (and after
    /// the halvings the solver was allowed).
    #[error(
        "Newton iteration did not converge in {iterations} iterations in the step from t = {t} with h = {h}"
    )]
    NewtonDidNotConverge {
        /// Start time of the step.
        t: f64,
        /// Step size of the last attempt (after any halving).
        h: f64,
        /// Iterations of the last attempt.
        iterations: u32,
    },
    /// The step budget was exhausted before reaching the end time.
    #[error("maximum number of steps ({max_steps}) reached at t = {t}")]
    MaxStepsReached {
        /// Time reached.
        t: f64,
        /// The budget.
        max_steps: u64,
    },
    /// Hairer's stiffness test of an explicit solver fired: h·|λ| stayed above the stability boundary of
    /// the scheme in 15 tests (counted until 6 negative tests in a row reset them), so the step is limited by
    /// stability, not accuracy, and an implicit scheme will be far cheaper.
    #[error(
        "the problem appears to be stiff at t = {t}: {scheme}'s step h = {h:e} is limited by stability \
         (h*|lambda| = {h_lambda:.3} > {bound} in 15 tests, after {steps} accepted steps); use an \
         implicit scheme such as radau5 or rodas4"
    )]
    Stiff {
        /// Time reached (end of the step of the 15th positive test).
        t: f64,
        /// That step.
        h: f64,
        /// Its estimate h·|λ|.
        h_lambda: f64,
        /// The scheme's boundary.
        bound: f64,
        /// The explicit scheme.
        scheme: String,
        /// Accepted steps so far.
        steps: u64,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(what: impl Into<String>) -> Self {
        Error::InvalidInput { what: what.into() }
    }
}

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
