//! `stepwise reproduce`: every study's SVG and JSON, the scene players, and an `index.html` gallery.

use super::{bar, out};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use stepwise_studies::output::to_json;
use stepwise_studies::study::{REGISTRY, Size};

/// Arguments of `stepwise reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Small sizes, for CI.
    #[arg(long)]
    quick: bool,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `stepwise reproduce`.
pub fn run(a: ReproduceArgs, quiet: bool) -> Result<()> {
    let size = if a.quick { Size::Quick } else { Size::Full };
    let b = bar(quiet, REGISTRY.len());
    b.set_prefix("reproduce");
    let r = stepwise_studies::reproduce::reproduce(&a.out, size, |i, _, name| {
        b.set_position(i as u64);
        b.set_message(name.to_string());
    })?;
    b.finish_and_clear();
    if a.json {
        return out(&to_json(&r));
    }
    let mut s = String::new();
    for (name, secs) in &r.seconds {
        s.push_str(&format!("{name:>20}  {secs:.3} s\n"));
    }
    s.push_str(&format!(
        "wrote {} figures, {} data files and index.html to {} in {:.3} s\n",
        r.figures.len(),
        r.data.len(),
        r.out,
        r.total_seconds
    ));
    // Which integration path each scene's systems took (as `scene run` reports it).
    for sc in &r.scenes {
        s.push_str(&format!("scene {}: path {}\n", sc.name, sc.paths_summary()));
    }
    out(&s)
}
