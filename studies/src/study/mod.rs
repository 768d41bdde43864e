//! The studies. Each module has a config (with a quick and a full size), a `run` returning serializable
//! data, and chart and table functions that draw that data without calling a solver; its [`Study`]
//! implementation ties them together for the command line and for `stepwise reproduce`.
//!
//! To add a study: write its module and its [`Study`] implementation, then add one [`Entry`] to
//! [`REGISTRY`]; `stepwise reproduce` and its gallery pick it up.

pub mod constructions;
pub mod converge;
pub mod inaccuracy;
pub mod instability;
pub mod logistic;
pub mod precision;
pub mod stability;
pub mod stiffness;

use crate::render::plot::Chart;
use serde::Serialize;
use std::marker::PhantomData;

/// A scheme's family in kebab-case, as `stepwise list` and the JSON outputs spell it.
pub fn family_name(s: &stepwise_ode::Scheme) -> &'static str {
    use stepwise_ode::schemes::Family;
    match (s.family(), s.is_adaptive()) {
        (Family::ExplicitRungeKutta, true) => "embedded-runge-kutta",
        (Family::ExplicitRungeKutta, false) => "explicit-runge-kutta",
        (Family::Verlet, _) => "verlet",
        (Family::ImplicitRungeKutta, _) => "implicit-runge-kutta",
        (Family::Rosenbrock, _) => "rosenbrock",
    }
}

/// Which size to run a study at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    /// Small enough for smoke tests and CI.
    Quick,
    /// The size of the published figures.
    Full,
}

/// One figure of a study: the file stem (`<stem>.svg`), a title and a caption for the gallery, and the chart.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem, kebab-case.
    pub stem: String,
    /// Gallery title.
    pub title: String,
    /// Gallery caption.
    pub caption: String,
    /// The chart.
    pub chart: Chart,
}

/// A study's results: its data as JSON and its figures.
#[derive(Debug, Clone)]
pub struct StudyOutput {
    /// Study name (also the JSON file stem).
    pub name: &'static str,
    /// The data.
    pub json: serde_json::Value,
    /// The figures drawn from the data.
    pub figures: Vec<Figure>,
}

/// A study: its config at a size, a run that returns serializable data, and the figures and table drawn from
/// that data (never calling a solver). The command line's subcommands and `stepwise reproduce` both drive
/// studies through it.
pub trait Study {
    /// The study's name: its subcommand, or the family of gallery entries it makes.
    const NAME: &'static str;
    /// What a run is asked.
    type Config;
    /// What a run computes.
    type Data: Serialize;
    /// The config at `size` (the published figures at [`Size::Full`]).
    fn config(size: Size) -> crate::Result<Self::Config>;
    /// The units of work [`Study::run`] reports to its `progress` callback, for a progress bar.
    fn work(_cfg: &Self::Config) -> usize {
        1
    }
    /// Computes the data; `progress` is called with a label after each unit of work.
    fn run(cfg: &Self::Config, progress: &mut dyn FnMut(&str)) -> crate::Result<Self::Data>;
    /// The figures of the data; `stem` names them when one study has several gallery entries.
    fn figures(d: &Self::Data, stem: &str) -> Vec<Figure>;
    /// The data as the text table the command line prints.
    fn table(d: &Self::Data) -> String;
}

/// A study as `stepwise reproduce` runs it: a gallery name and its config at a size, for any [`Study`].
pub trait Reproduce: Sync {
    /// The gallery name (also the JSON file stem).
    fn name(&self) -> &'static str;
    /// Runs the study at `size` and draws its figures.
    fn output(&self, size: Size) -> crate::Result<StudyOutput>;
}

/// One gallery entry: study `S` under `name` with the config `config` makes at a size.
pub struct Entry<S: Study> {
    name: &'static str,
    config: fn(Size) -> crate::Result<S::Config>,
    study: PhantomData<fn() -> S>,
}

impl<S: Study> Entry<S> {
    /// The entry `name` running `S` with `config(size)`.
    pub const fn new(name: &'static str, config: fn(Size) -> crate::Result<S::Config>) -> Self {
        Entry {
            name,
            config,
            study: PhantomData,
        }
    }

    /// The entry `name` running `S` with [`Study::config`].
    pub const fn standard(name: &'static str) -> Self {
        Entry::new(name, S::config)
    }
}

impl<S: Study> Reproduce for Entry<S> {
    fn name(&self) -> &'static str {
        self.name
    }

    fn output(&self, size: Size) -> crate::Result<StudyOutput> {
        let d = S::run(&(self.config)(size)?, &mut |_| {})?;
        Ok(StudyOutput {
            name: self.name,
            json: json(&d),
            figures: S::figures(&d, self.name),
        })
    }
}

fn json<T: serde::Serialize>(v: &T) -> serde_json::Value {
    serde_json::to_value(v).expect("study data serializes")
}

/// Every study `stepwise reproduce` runs, in gallery order.
pub static REGISTRY: &[&dyn Reproduce] = &[
    &Entry::<inaccuracy::Inaccuracy>::standard("inaccuracy"),
    &Entry::<instability::Instability>::standard("instability"),
    &Entry::<constructions::Constructions>::standard("constructions"),
    &Entry::<logistic::Logistic>::standard("logistic"),
    &Entry::<converge::Converge>::new("converge-rk", |s| {
        Ok(converge::ConvergeConfig::runge_kutta(s))
    }),
    &Entry::<converge::Converge>::new("converge-verlet", |s| {
        Ok(converge::ConvergeConfig::verlet(s))
    }),
    &Entry::<converge::Converge>::new("converge-implicit", |s| {
        Ok(converge::ConvergeConfig::implicit(s))
    }),
    &Entry::<precision::Precision>::new("precision-logistic", |s| {
        Ok(precision::PrecisionConfig::for_size("logistic", s))
    }),
    &Entry::<precision::Precision>::new("precision-arenstorf", |s| {
        Ok(precision::PrecisionConfig::for_size("arenstorf", s))
    }),
    &Entry::<precision::Precision>::new("precision-kepler", |s| {
        Ok(precision::PrecisionConfig::for_size("kepler", s))
    }),
    &Entry::<precision::StiffPrecision>::standard("precision-stiff"),
    &Entry::<stiffness::Stiffness>::standard("stiffness"),
    &Entry::<stability::Stability>::new("stability", |s| {
        // The explicit figure's schemes, then the implicit figure's that are not among them yet.
        let mut names: Vec<String> = Vec::new();
        for n in stability::DEFAULT_SCHEMES
            .iter()
            .chain(stability::IMPLICIT_SCHEMES)
        {
            if !names.iter().any(|m| m == n) {
                names.push(n.to_string());
            }
        }
        stability::StabilityConfig::for_size(s, Some(names))
    }),
];
