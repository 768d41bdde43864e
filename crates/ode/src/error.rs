//! Typed errors. Outcomes of a step attempt (accepted, rejected) are data, not errors.

use thiserror::Error;

/// Everything that can stop a solve. Each variant carries the fields a user needs to find the cause.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// The caller passed something that cannot be integrated (negative step, NaN, wrong dimension, ...).
    #[error("invalid input: {what}")]
    InvalidInput {
        /// The caller's parameter that holds the invalid value, when it is one ([`Param`]); `None` when the
        /// input as a whole does not fit (a problem the scheme cannot integrate, dense output asked for too
        /// early, ...). Front ends name their own flag from it instead of parsing `what`.
        param: Option<Param>,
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

/// The caller parameters an [`Error::InvalidInput`] can name: the vocabulary of the option structs and
/// constructors of this crate, spelled as their fields are ([`name`](Param::name)).
///
/// | variant | field or argument |
/// |---|---|
/// | `H` | the fixed step `h` ([`crate::FixedOptions`], `Stepper::step`) |
/// | `T0`, `TEnd` | start and end time of a solve |
/// | `Y0` | the initial (or restarted) state: its dimension and finiteness |
/// | `Rtol`, `Atol` | the tolerances of an adaptive solve |
/// | `H0`, `HMax`, `MaxSteps`, `TEval`, `StiffnessCheck` | the other fields of the driver options |
/// | `Controller` | step-size controller constants ([`crate::controller::ControllerParams`]) |
/// | `Jacobian` | the Jacobian method, and what the problem must provide for it |
/// | `Implicit` | the other implicit-solver options (Newton tolerances, reuse thresholds, typical scale) |
/// | `Scheme` | the scheme: unknown name, or one that does not fit the problem or the mode (adaptive) |
/// | `Tableau` | a tableau's coefficients (Butcher, embedded pair, Rosenbrock, splitting) |
/// | `Pattern` | a sparsity pattern |
/// | `Problem` | the problem: an unknown zoo name, or constructor arguments of a zoo problem |
/// | `Levels` | the number of halvings of a convergence study |
/// | `Reference` | the reference solution of a convergence study |
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Param {
    /// The fixed step size `h`.
    H,
    /// The start time `t0`.
    T0,
    /// The end time `t_end`.
    TEnd,
    /// The initial state `y0`.
    Y0,
    /// The relative tolerance `rtol`.
    Rtol,
    /// The absolute tolerance `atol`.
    Atol,
    /// The initial step `h0` of an adaptive solve.
    H0,
    /// The largest step `h_max`.
    HMax,
    /// The step budget `max_steps`.
    MaxSteps,
    /// The output times `t_eval`.
    TEval,
    /// The interval of the stiffness test, `stiffness_check`.
    StiffnessCheck,
    /// The controller constants.
    Controller,
    /// The Jacobian method.
    Jacobian,
    /// The other implicit-solver options.
    Implicit,
    /// The scheme.
    Scheme,
    /// A tableau's coefficients.
    Tableau,
    /// A sparsity pattern.
    Pattern,
    /// The problem.
    Problem,
    /// The number of levels of a convergence study.
    Levels,
    /// The reference solution of a convergence study.
    Reference,
}

impl Param {
    /// The parameter as its field is spelled (`"h"`, `"t_end"`, `"rtol"`, `"jacobian"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Param::H => "h",
            Param::T0 => "t0",
            Param::TEnd => "t_end",
            Param::Y0 => "y0",
            Param::Rtol => "rtol",
            Param::Atol => "atol",
            Param::H0 => "h0",
            Param::HMax => "h_max",
            Param::MaxSteps => "max_steps",
            Param::TEval => "t_eval",
            Param::StiffnessCheck => "stiffness_check",
            Param::Controller => "controller",
            Param::Jacobian => "jacobian",
            Param::Implicit => "implicit",
            Param::Scheme => "scheme",
            Param::Tableau => "tableau",
            Param::Pattern => "pattern",
            Param::Problem => "problem",
            Param::Levels => "levels",
            Param::Reference => "reference",
        }
    }
}

impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Error {
    /// Shorthand for [`Error::InvalidInput`] that names no parameter.
    pub fn invalid(what: impl Into<String>) -> Self {
        Error::InvalidInput {
            param: None,
            what: what.into(),
        }
    }

    /// Shorthand for [`Error::InvalidInput`] naming the caller's parameter `param`.
    pub fn invalid_param(param: Param, what: impl Into<String>) -> Self {
        Error::InvalidInput {
            param: Some(param),
            what: what.into(),
        }
    }

    /// This error naming `param`, if it is an [`Error::InvalidInput`] (any other error is returned as it is):
    /// `Error::invalid(what).with_param(Param::H)` equals `Error::invalid_param(Param::H, what)`.
    pub fn with_param(self, param: Param) -> Self {
        match self {
            Error::InvalidInput { what, .. } => Error::InvalidInput {
                param: Some(param),
                what,
            },
            e => e,
        }
    }

    /// The parameter an [`Error::InvalidInput`] names, if any (`None` for every other variant).
    pub fn param(&self) -> Option<Param> {
        match self {
            Error::InvalidInput { param, .. } => *param,
            _ => None,
        }
    }
}

/// The linear algebra's invalid input, as [`Error::InvalidInput`] with the same message; a pattern's
/// invalid entries name [`Param::Pattern`].
impl From<stepwise_linalg::InvalidInput> for Error {
    fn from(e: stepwise_linalg::InvalidInput) -> Self {
        let param = e.in_pattern.then_some(Param::Pattern);
        Error::InvalidInput {
            param,
            what: e.what,
        }
    }
}

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
