//! `stepwise example logistic`: the lecture's worked example, one Euler and one RK4 step against the
//! slides' numbers.

use super::{out, write_svg};
use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use stepwise_studies::output::to_json;
use stepwise_studies::study::logistic;

/// `stepwise example ...`.
#[derive(Subcommand, Debug)]
pub enum Example {
    /// dy/dt = 6y - 0.007y^2, y0 = 10: one Euler step and one RK4 step against the slides' numbers.
    Logistic(LogisticArgs),
}

/// Arguments of `stepwise example logistic`.
#[derive(Args, Debug)]
pub struct LogisticArgs {
    /// Step size Δt.
    #[arg(long, default_value_t = 0.5)]
    h: f64,
    /// Initial value y0.
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    y0: f64,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the chart (Euler, RK4 and analytic over [0, 2] at h = 0.5 and 0.1) to this SVG file.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// Runs `stepwise example ...`.
pub fn run(e: Example) -> Result<()> {
    let Example::Logistic(a) = e;
    let cfg = logistic::LogisticConfig {
        h: a.h,
        y0: a.y0,
        ..logistic::LogisticConfig::seed()
    };
    let d = logistic::run(&cfg)?;
    if let Some(p) = &a.svg {
        write_svg(p, &logistic::chart(&d))?;
    }
    if a.json {
        out(&to_json(&d))
    } else {
        out(&logistic::table(&d))?;
        out(&format!("\n{}\n", logistic::caption(&d)))
    }
}
