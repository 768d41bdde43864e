//! # stepwise-studies
//!
//! The studies behind the `stepwise` command line, as a library: each study is **data first**.
//!
//! - a config with a quick and a full size, a `run` that calls the solvers of `stepwise-ode` and returns a
//!   serializable data struct, and its figures and table, tied together by the [`study::Study`] trait
//!   ([`study`]),
//! - writers for JSON and CSV ([`output`]), and
//! - a drawing layer ([`render`]) that turns the data into a [`render::plot::Chart`] and then into SVG, and
//!   scene recordings ([`record`]) into movies; it never calls a solver.
//!
//! [`reproduce`] runs every study and writes its SVG and JSON and an `index.html` gallery. [`solve`] turns
//! right-hand sides typed on the command line into a [`stepwise_ode::Problem`] (through [`expr`]) and solves
//! it. The command line itself (clap's subcommands, progress bars, printing) is the binary's `cli` module.
//!
//! ```
//! use stepwise_studies::study::logistic::{LogisticConfig, run};
//!
//! // The seed's worked example through the library's solvers: RK4's third slope, which the slides
//! // misprint as 263.0, is flagged.
//! let data = run(&LogisticConfig::seed())?;
//! assert!((data.rk4.k3 - 262.039).abs() < 1e-3);
//! assert!(data.flags().iter().any(|f| f.name == "k3"));
//! # Ok::<(), stepwise_studies::Error>(())
//! ```
#![deny(missing_docs)]

pub mod expr;
pub mod fmt;
pub mod output;
pub mod record;
pub mod render;
pub mod reproduce;
pub mod solve;
pub mod study;

/// The studies under their first name (prefer [`study`]).
pub use study as studies;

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

/// The library's top-level modules import one another without a circle (checked from the sources, comment
/// lines skipped): the module graph is a layering, so each module can be read after the ones it uses.
#[cfg(test)]
mod layout {
    use std::collections::BTreeMap;
    use std::path::Path;

    /// Top-level module → the top-level modules its files name as `crate::<module>`.
    fn graph() -> BTreeMap<String, Vec<String>> {
        fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    files(&p, out);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    out.push(p);
                }
            }
        }
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut all = Vec::new();
        files(&src, &mut all);
        let module = |p: &Path| {
            let rel = p.strip_prefix(&src).unwrap();
            let first = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy();
            first.trim_end_matches(".rs").to_string()
        };
        let mut g: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for p in &all {
            let m = module(p);
            if m == "lib" || m == "main" {
                continue;
            }
            let text = std::fs::read_to_string(p).unwrap();
            for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
                let mut rest = line;
                while let Some(i) = rest.find("crate::") {
                    rest = &rest[i + "crate::".len()..];
                    // `crate::{a::x, b}` names every module in the braces.
                    let names: Vec<&str> = match rest.strip_prefix('{') {
                        Some(inner) => inner
                            .split(',')
                            .map(|s| s.trim().split("::").next().unwrap_or(""))
                            .collect(),
                        None => vec![
                            rest.split(|c: char| !c.is_alphanumeric() && c != '_')
                                .next()
                                .unwrap_or(""),
                        ],
                    };
                    for n in names {
                        let n = n.trim_matches(|c: char| !c.is_alphanumeric() && c != '_');
                        let is_module =
                            src.join(format!("{n}.rs")).exists() || src.join(n).is_dir();
                        if is_module && n != m {
                            let e = g.entry(m.clone()).or_default();
                            if !e.iter().any(|x| x == n) {
                                e.push(n.to_string());
                            }
                        }
                    }
                }
            }
        }
        g
    }

    #[test]
    fn no_import_circle_between_top_level_modules() {
        let g = graph();
        assert!(
            g.contains_key("reproduce"),
            "the scan found no imports: {g:?}"
        );
        // Depth-first search; a module met again while on the stack closes a circle.
        fn visit(
            m: &str,
            g: &BTreeMap<String, Vec<String>>,
            stack: &mut Vec<String>,
            done: &mut Vec<String>,
        ) -> Option<Vec<String>> {
            if let Some(i) = stack.iter().position(|s| s == m) {
                let mut circle = stack[i..].to_vec();
                circle.push(m.to_string());
                return Some(circle);
            }
            if done.iter().any(|d| d == m) {
                return None;
            }
            stack.push(m.to_string());
            for n in g.get(m).into_iter().flatten() {
                if let Some(c) = visit(n, g, stack, done) {
                    return Some(c);
                }
            }
            stack.pop();
            done.push(m.to_string());
            None
        }
        let (mut stack, mut done) = (Vec::new(), Vec::new());
        for m in g.keys() {
            if let Some(c) = visit(m, &g, &mut stack, &mut done) {
                panic!("import circle: {}", c.join(" → "));
            }
        }
    }

    /// `render/` draws data and never computes it: no file of it names a solver, a scene run, a study, the
    /// recorder or the typed-equation engine (comment lines skipped; test modules included, as they too
    /// draw only data).
    #[test]
    fn render_runs_no_solver() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/render");
        let forbidden = [
            "stepwise_ode",
            "run_systems",
            "run_springs",
            "SpringBodies",
            "Recorder",
            "crate::record",
            "crate::study",
            "crate::solve",
            "crate::reproduce",
            "crate::expr",
        ];
        let mut scanned = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            let text = std::fs::read_to_string(&p).unwrap();
            scanned += 1;
            for (n, line) in text.lines().enumerate() {
                if line.trim_start().starts_with("//") {
                    continue;
                }
                // `use crate::record::SpringRecording` names the recording's type, not the recorder.
                if line.contains("crate::record::SpringRecording")
                    || line.contains("crate::record::SceneRecording")
                {
                    continue;
                }
                for f in forbidden {
                    assert!(
                        !line.contains(f),
                        "{}:{}: render/ names `{f}`: {line}",
                        p.display(),
                        n + 1
                    );
                }
            }
        }
        assert!(scanned >= 4, "render/ has {scanned} files");
    }
}
