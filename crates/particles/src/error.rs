//! Errors of the particle crate: they name the field or the time where something went wrong.

use thiserror::Error;

/// A particle-simulation failure.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A scene or option value is invalid; `field` is its JSON path (e.g. `colliders[0].normal`).
    #[error("{field}: {what}")]
    InvalidInput {
        /// JSON path or option name.
        field: String,
        /// What is wrong.
        what: String,
    },
    /// The scene file could not be parsed.
    #[error("{file}: line {line}, column {column}: {path}: {what}")]
    Parse {
        /// The file name (or `<input>`).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// JSON path of the offending value.
        path: String,
        /// What is wrong.
        what: String,
    },
    /// More impacts in one step than the configured bound.
    #[error("more than {count} impacts within one step at t = {t}; is a particle trapped?")]
    TooManyImpacts {
        /// Time of the step.
        t: f64,
        /// The bound.
        count: usize,
    },
    /// The linear system of an implicit spring-system step could not be solved (matrix not positive
    /// definite for Cholesky or conjugate gradients, singular for LU, or CG did not converge).
    #[error("implicit step from t = {t} with h = {h}: {solver} failed: {reason}")]
    LinearSolve {
        /// Start of the step.
        t: f64,
        /// Step size.
        h: f64,
        /// `cholesky`, `cg`, `lu` or `dense-lu`.
        solver: &'static str,
        /// What the solver reported.
        reason: String,
    },
    /// The ODE solver failed.
    #[error(transparent)]
    Ode(#[from] stepwise_ode::Error),
}

/// The linear algebra's invalid input (a block pattern outside its matrix, …), as the ODE crate reports
/// it ([`Error::Ode`]), so its message is the one it was when the linear algebra was part of that crate.
impl From<stepwise_linalg::InvalidInput> for Error {
    fn from(e: stepwise_linalg::InvalidInput) -> Self {
        Error::Ode(e.into())
    }
}

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(field: impl Into<String>, what: impl Into<String>) -> Self {
        Error::InvalidInput {
            field: field.into(),
            what: what.into(),
        }
    }
}
