//! `stepwise stiffness`: the largest stable step of each scheme against spring stiffness (spring chain and
//! cloth), with the theoretical bounds.

use super::{names, numbers, print_study, run_study, write_dir};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use stepwise_studies::study::Size;
use stepwise_studies::study::stiffness::{self, Stiffness, StiffnessConfig};

/// Arguments of `stepwise stiffness`.
#[derive(Args, Debug)]
pub struct StiffnessArgs {
    /// Comma-separated scheme names (fixed-step schemes).
    #[arg(
        long,
        default_value = "symplectic-euler,velocity-verlet,rk4,euler,implicit-euler"
    )]
    schemes: String,
    /// Comma-separated spring stiffnesses in N/m (default 10, 100, … 1e5; 10 and 1e4 with
    /// --quick).
    #[arg(long)]
    stiffnesses: Option<String>,
    /// Smaller chain and cloth, fewer stiffnesses.
    #[arg(long)]
    quick: bool,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Write stiffness.json and one SVG chart per system into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Runs `stepwise stiffness`.
pub fn run(a: StiffnessArgs, quiet: bool) -> Result<()> {
    let size = if a.quick { Size::Quick } else { Size::Full };
    let mut cfg = StiffnessConfig::for_size(size);
    cfg.schemes = names(&a.schemes);
    if let Some(t) = &a.stiffnesses {
        cfg.stiffnesses = numbers("--stiffnesses", t)?;
    }
    let d = run_study::<Stiffness>(&cfg, quiet)?;
    if let Some(dir) = &a.out {
        write_dir(dir, "stiffness", &d, &stiffness::figures(&d))?;
    }
    print_study::<Stiffness>(&d, a.json)
}
