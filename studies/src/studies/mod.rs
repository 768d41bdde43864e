//! The studies. Each module has a config (with a quick size), a `run` returning serializable data, and a
//! chart function that draws that data without calling a solver.
//!
//! To add a study: write its module, then add one line to [`REGISTRY`]; `stepwise reproduce` and its
//! gallery pick it up.

pub mod constructions;
pub mod converge;
pub mod inaccuracy;
pub mod instability;
pub mod logistic;
pub mod precision;
pub mod stability;
pub mod stiffness;

use crate::plot::Chart;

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

/// A study runner: computes the data at a size and draws its figures.
pub type Runner = fn(Size) -> crate::Result<StudyOutput>;

fn json<T: serde::Serialize>(v: &T) -> serde_json::Value {
    serde_json::to_value(v).expect("study data serializes")
}

/// Every study `stepwise reproduce` runs, in gallery order.
pub const REGISTRY: &[(&str, Runner)] = &[
    ("inaccuracy", |s| {
        let d = inaccuracy::run(&inaccuracy::InaccuracyConfig::for_size(s))?;
        Ok(StudyOutput {
            name: "inaccuracy",
            json: json(&d),
            figures: inaccuracy::figures(&d),
        })
    }),
    ("instability", |s| {
        let d = instability::run(&instability::InstabilityConfig::for_size(s))?;
        Ok(StudyOutput {
            name: "instability",
            json: json(&d),
            figures: instability::figures(&d),
        })
    }),
    ("constructions", |_| {
        let d = constructions::run(&constructions::ConstructionConfig::seed())?;
        Ok(StudyOutput {
            name: "constructions",
            json: json(&d),
            figures: constructions::figures(&d),
        })
    }),
    ("logistic", |s| {
        let d = logistic::run(&logistic::LogisticConfig::for_size(s))?;
        Ok(StudyOutput {
            name: "logistic",
            json: json(&d),
            figures: logistic::figures(&d),
        })
    }),
    ("converge-rk", |s| {
        let d = converge::run(&converge::ConvergeConfig::runge_kutta(s))?;
        Ok(StudyOutput {
            name: "converge-rk",
            json: json(&d),
            figures: converge::figures(&d, "converge-rk"),
        })
    }),
    ("converge-verlet", |s| {
        let d = converge::run(&converge::ConvergeConfig::verlet(s))?;
        Ok(StudyOutput {
            name: "converge-verlet",
            json: json(&d),
            figures: converge::figures(&d, "converge-verlet"),
        })
    }),
    ("converge-implicit", |s| {
        let d = converge::run(&converge::ConvergeConfig::implicit(s))?;
        Ok(StudyOutput {
            name: "converge-implicit",
            json: json(&d),
            figures: converge::figures(&d, "converge-implicit"),
        })
    }),
    ("precision-logistic", |s| {
        let d = precision::run(&precision::PrecisionConfig::for_size("logistic", s))?;
        Ok(StudyOutput {
            name: "precision-logistic",
            json: json(&d),
            figures: precision::figures(&d),
        })
    }),
    ("precision-arenstorf", |s| {
        let d = precision::run(&precision::PrecisionConfig::for_size("arenstorf", s))?;
        Ok(StudyOutput {
            name: "precision-arenstorf",
            json: json(&d),
            figures: precision::figures(&d),
        })
    }),
    ("precision-kepler", |s| {
        let d = precision::run(&precision::PrecisionConfig::for_size("kepler", s))?;
        Ok(StudyOutput {
            name: "precision-kepler",
            json: json(&d),
            figures: precision::figures(&d),
        })
    }),
    ("precision-stiff", |s| {
        let d = precision::run_stiff(s)?;
        Ok(StudyOutput {
            name: "precision-stiff",
            json: json(&d),
            figures: d.problems.iter().flat_map(precision::figures).collect(),
        })
    }),
    ("stiffness", |s| {
        let d = stiffness::run(&stiffness::StiffnessConfig::for_size(s))?;
        Ok(StudyOutput {
            name: "stiffness",
            json: json(&d),
            figures: stiffness::figures(&d),
        })
    }),
    ("stability", |s| {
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
        let d = stability::run(&stability::StabilityConfig::for_size(s, Some(names))?)?;
        Ok(StudyOutput {
            name: "stability",
            json: json(&d),
            figures: stability::figures(&d),
        })
    }),
];
