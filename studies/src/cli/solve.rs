//! `stepwise solve`: an ODE typed on the command line, or a zoo problem, by any scheme; a table, CSV,
//! JSON, or a chart of the trajectory.

use super::{out, write_svg};
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use stepwise_studies::output::{to_json, write_atomic};
use stepwise_studies::solve::{self, SolveSpec};

/// Arguments of `stepwise solve`: the problem and scheme ([`SolveSpec`]), then what to print or write.
#[derive(Args, Debug)]
pub struct SolveArgs {
    #[command(flatten)]
    spec: SolveSpec,
    /// Print every work counter (steps, rejections, evaluations, Jacobians, LU, Newton) after the table.
    #[arg(long)]
    stats: bool,
    /// Print CSV, or write it to FILE (no value or `-`: stdout).
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "-")]
    csv: Option<PathBuf>,
    /// Also write a chart of the trajectory to this SVG file: every component against t, or the phase
    /// portrait of --plot.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// The two components of a phase portrait for --svg, e.g. x,x_v.
    #[arg(long, value_name = "A,B", requires = "svg")]
    plot: Option<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `stepwise solve`.
pub fn run(a: SolveArgs) -> Result<()> {
    let csv_stdout = a.csv.as_deref().is_some_and(|p| p == Path::new("-"));
    if csv_stdout && a.json {
        return Err(stepwise_studies::Error::arg(
            "--csv",
            "--csv without a file prints CSV, --json prints JSON: give --csv a FILE to have both",
        )
        .into());
    }
    let plot = a.plot.as_deref().map(solve::parse_vars);
    // The chart's request is checked before the run, and the data computed before anything is drawn.
    let o = solve::solve(&a.spec)?;
    let chart = a
        .svg
        .as_ref()
        .map(|_| solve::chart(&o, plot.as_deref()))
        .transpose()?;
    if let (Some(p), Some(c)) = (&a.svg, &chart) {
        write_svg(p, c)?;
    }
    match &a.csv {
        Some(p) if !csv_stdout => write_atomic(p, solve::csv(&o).as_bytes())?,
        _ => {}
    }
    if a.json {
        out(&to_json(&o))
    } else if csv_stdout {
        out(&solve::csv(&o))
    } else {
        out(&solve::table(&o, a.stats))
    }
}
