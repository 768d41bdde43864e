//! `stepwise stability`: stability regions and intervals, with a chart of the complex plane.

use super::{names, print_study, run_study, write_svg};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use stepwise_studies::study::Size;
use stepwise_studies::study::stability::{self, Stability, StabilityConfig};

/// Arguments of `stepwise stability`.
#[derive(Args, Debug)]
pub struct StabilityArgs {
    /// Comma-separated scheme names.
    #[arg(long, default_value = "euler,midpoint,rk3,rk4,verlet,yoshida4")]
    schemes: String,
    /// Coarser region scan.
    #[arg(long)]
    quick: bool,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the chart to this SVG file.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// Runs `stepwise stability`.
pub fn run(a: StabilityArgs, quiet: bool) -> Result<()> {
    let size = if a.quick { Size::Quick } else { Size::Full };
    let cfg = StabilityConfig::for_size(size, Some(names(&a.schemes)))?;
    let d = run_study::<Stability>(&cfg, quiet)?;
    if let Some(p) = &a.svg {
        write_svg(p, &stability::chart(&d))?;
    }
    print_study::<Stability>(&d, a.json)
}
