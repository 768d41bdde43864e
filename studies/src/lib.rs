//! # stepwise-studies
//!
//! The studies behind the `stepwise` command line, as a library: each study is **data first**.
//!
//! - a config with a `quick()` size and a full size ([`studies`]),
//! - a `run` that calls the solvers of `stepwise-ode` and returns a serializable data struct,
//! - writers for JSON and CSV ([`output`]), and
//! - a plot layer that turns the data into a [`plot::Chart`] and then into SVG; it never calls a solver.
//!
//! [`reproduce`] runs every study and writes its SVG and JSON and an `index.html` gallery. [`solve`] turns
//! right-hand sides typed on the command line into a [`stepwise_ode::Problem`] (through [`expr`]).
//!
//! ```
//! use stepwise_studies::studies::logistic::{LogisticConfig, run};
//!
//! // The seed's worked example through the library's solvers: RK4's third slope, which the slides
//! // misprint as 263.0, is flagged.
//! let data = run(&LogisticConfig::seed())?;
//! assert!((data.rk4.k3 - 262.039).abs() < 1e-3);
//! assert!(data.flags().iter().any(|f| f.name == "k3"));
//! # Ok::<(), stepwise_studies::Error>(())
//! ```
#![deny(missing_docs)]

pub mod cloth_view;
pub mod expr;
pub mod fmt;
pub mod output;
pub mod plot;
pub mod reproduce;
pub mod solve;
pub mod studies;
pub mod view;
pub mod view_scene;

/// Errors of the studies: a solver error, bad input from the command line, or an output failure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A solver refused or failed.
    #[error(transparent)]
    Ode(#[from] stepwise_ode::Error),
    /// A command-line argument or input value is wrong.
    #[error("invalid argument {arg}: {what}")]
    InvalidArgument {
        /// The argument, as the user typed its flag (e.g. `--rhs`).
        arg: String,
        /// What is wrong with it.
        what: String,
    },
    /// A file or directory could not be written (the cause follows in the error chain, as `{:#}` prints it).
    #[error("cannot write {path}")]
    Write {
        /// The path that failed.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A particle scene is invalid or its run failed.
    #[error(transparent)]
    Scene(#[from] stepwise_particles::Error),
    /// A chart could not be drawn.
    #[error("cannot draw chart {name}: {what}")]
    Plot {
        /// The chart's file name.
        name: String,
        /// The backend's message.
        what: String,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn arg(arg: impl Into<String>, what: impl Into<String>) -> Self {
        Error::InvalidArgument {
            arg: arg.into(),
            what: what.into(),
        }
    }
}

/// The command-line flag of each library parameter ([`stepwise_ode::Param`]) the command line sets: the one
/// table from which an [`stepwise_ode::Error::InvalidInput`] is reported as "invalid argument --flag".
/// Parameters the command line does not expose (`max_steps`, `h_max`, the controller, ...) have none.
pub const FLAGS: &[(stepwise_ode::Param, &str)] = {
    use stepwise_ode::Param;
    &[
        (Param::H, "--h"),
        // An adaptive run's initial step is also given with --h.
        (Param::H0, "--h"),
        (Param::T0, "--t0"),
        (Param::TEnd, "--t-end"),
        (Param::Y0, "--y0"),
        (Param::Rtol, "--rtol"),
        (Param::Atol, "--atol"),
        (Param::TEval, "--t-eval"),
        (Param::Jacobian, "--jacobian"),
        (Param::Scheme, "--scheme"),
        (Param::Problem, "--problem"),
    ]
};

/// The flag of `param` in [`FLAGS`], if the command line has one.
pub fn flag_of(param: stepwise_ode::Param) -> Option<&'static str> {
    FLAGS.iter().find(|(p, _)| *p == param).map(|(_, f)| *f)
}

impl Error {
    /// A library error as the command line reports it: an `InvalidInput` becomes an
    /// [`InvalidArgument`](Error::InvalidArgument) of the flag its parameter maps to ([`FLAGS`]), or of
    /// `fallback` when the parameter has no flag (the flag whose value the caller was checking); any other
    /// error stays a solver error.
    pub fn from_ode(e: stepwise_ode::Error, fallback: Option<&str>) -> Self {
        let flag = e.param().and_then(flag_of).or(fallback);
        match (&e, flag) {
            (stepwise_ode::Error::InvalidInput { .. }, Some(flag)) => {
                Error::arg(flag, e.to_string())
            }
            _ => Error::Ode(e),
        }
    }
}

/// Result alias of the studies.
pub type Result<T, E = Error> = std::result::Result<T, E>;
