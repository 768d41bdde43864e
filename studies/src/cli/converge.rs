//! `stepwise converge`: observed orders of convergence over halving steps, with a log-log chart.

use super::{names, print_study, run_study, write_svg};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use stepwise_studies::study::converge::{self, Converge, ConvergeConfig};

/// Arguments of `stepwise converge`.
#[derive(Args, Debug)]
pub struct ConvergeArgs {
    /// Zoo problem.
    #[arg(long, default_value = "riccati")]
    problem: String,
    /// Comma-separated scheme names.
    #[arg(long, default_value = "euler,midpoint,heun,ralston,rk3,rk4,rk38")]
    schemes: String,
    /// Largest step (default: the problem's h_max).
    #[arg(long, allow_hyphen_values = true)]
    h_max: Option<f64>,
    /// Number of halvings (default 10, 6 with --quick).
    #[arg(long)]
    levels: Option<usize>,
    /// Fewer levels.
    #[arg(long)]
    quick: bool,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the log-log chart to this SVG file.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// Runs `stepwise converge`.
pub fn run(a: ConvergeArgs, quiet: bool) -> Result<()> {
    let cfg = ConvergeConfig {
        problem: a.problem,
        schemes: names(&a.schemes),
        h_max: a.h_max,
        levels: a.levels.unwrap_or(if a.quick {
            converge::QUICK_LEVELS
        } else {
            converge::FULL_LEVELS
        }),
    };
    let d = run_study::<Converge>(&cfg, quiet)?;
    if let Some(p) = &a.svg {
        write_svg(p, &converge::chart(&d))?;
    }
    print_study::<Converge>(&d, a.json)
}
