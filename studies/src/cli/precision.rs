//! `stepwise precision`: work-precision, final-time error against time and RHS evaluations over a
//! tolerance sweep.

use super::{names, numbers, print_study, run_study, write_dir};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use stepwise_studies::study::Size;
use stepwise_studies::study::precision::{self, Precision, PrecisionConfig};

/// Arguments of `stepwise precision`.
#[derive(Args, Debug)]
pub struct PrecisionArgs {
    /// Zoo problem.
    #[arg(long, default_value = "arenstorf")]
    problem: String,
    /// Comma-separated scheme names: adaptive pairs sweep the tolerances, fixed-step schemes halve h
    /// [default: bs3,dopri5,tsit5,dop853,rk4; radau5,rodas4,implicit-euler,dopri5 on robertson,
    /// van-der-pol and hires].
    #[arg(long)]
    schemes: Option<String>,
    /// Comma-separated tolerances rtol = atol (default 1e-3 … 1e-12, 1e-3 … 1e-8 with --quick).
    #[arg(long)]
    tolerances: Option<String>,
    /// Timed runs per point (at least 5; default 7, 5 with --quick).
    #[arg(long)]
    runs: Option<usize>,
    /// Fewer tolerances and runs.
    #[arg(long)]
    quick: bool,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Write precision.json and the two SVG charts into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Runs `stepwise precision`.
pub fn run(a: PrecisionArgs, quiet: bool) -> Result<()> {
    let size = if a.quick { Size::Quick } else { Size::Full };
    let mut cfg = PrecisionConfig::for_size(&a.problem, size);
    if let Some(s) = &a.schemes {
        cfg.schemes = names(s);
    }
    if let Some(t) = &a.tolerances {
        cfg.tolerances = numbers("--tolerances", t)?;
    }
    if let Some(r) = a.runs {
        cfg.runs = r;
    }
    let d = run_study::<Precision>(&cfg, quiet)?;
    if let Some(dir) = &a.out {
        write_dir(dir, "precision", &d, &precision::figures(&d))?;
    }
    print_study::<Precision>(&d, a.json)
}
