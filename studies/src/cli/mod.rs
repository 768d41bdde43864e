//! The subcommands of `stepwise`, one module each: its clap arguments and its run. What they share is here:
//! driving a [`Study`] with a progress bar, printing to stdout, writing charts, and list flags.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::Path;
use stepwise_studies::output::{to_json, write_atomic};
use stepwise_studies::render::plot::{Chart, render_svg};
use stepwise_studies::study::{Figure, Study};

pub mod converge;
pub mod example;
pub mod list;
pub mod precision;
pub mod reproduce;
pub mod scene;
pub mod solve;
pub mod stability;
pub mod stiffness;

/// A progress bar on stderr (hidden with `--quiet` or when stderr is not a terminal).
pub fn bar(quiet: bool, len: usize) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    if let Ok(s) = ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg}") {
        b.set_style(s.progress_chars("=> "));
    }
    b
}

/// Writes `text` to stdout.
pub fn out(text: &str) -> Result<()> {
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|_| o.flush()) {
        // A closed pipe (`stepwise ... | head`) is not an error of the run.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to stdout"),
    }
}

/// Draws `chart` into the SVG file `path`.
pub fn write_svg(path: &Path, chart: &Chart) -> Result<()> {
    let name = path.display().to_string();
    let svg = render_svg(chart, &name)?;
    write_atomic(path, svg.as_bytes())?;
    Ok(())
}

/// Writes `<name>.json` and every figure's `<stem>.svg` into `dir` (created if needed).
pub fn write_dir<T: serde::Serialize>(
    dir: &Path,
    name: &str,
    data: &T,
    figures: &[Figure],
) -> Result<()> {
    stepwise_studies::output::prepare_dir(dir)?;
    write_atomic(&dir.join(format!("{name}.json")), to_json(data).as_bytes())?;
    for f in figures {
        write_svg(&dir.join(format!("{}.svg", f.stem)), &f.chart)?;
    }
    Ok(())
}

/// Runs study `S` with `cfg` behind a progress bar.
pub fn run_study<S: Study>(cfg: &S::Config, quiet: bool) -> Result<S::Data> {
    let b = bar(quiet, S::work(cfg));
    b.set_prefix(S::NAME);
    let d = S::run(cfg, &mut |n| {
        b.set_message(n.to_string());
        b.inc(1)
    })?;
    b.finish_and_clear();
    Ok(d)
}

/// Prints the study's data as JSON, or its table.
pub fn print_study<S: Study>(d: &S::Data, json: bool) -> Result<()> {
    out(&if json { to_json(d) } else { S::table(d) })
}

/// The names of a comma-separated list (blanks trimmed, empty entries dropped).
pub fn names(s: &str) -> Vec<String> {
    s.split(',')
        .map(|x| x.trim().to_string())
        .filter(|x| !x.is_empty())
        .collect()
}

/// The numbers of a comma-separated list given to `flag`.
pub fn numbers(flag: &str, s: &str) -> Result<Vec<f64>> {
    Ok(names(s)
        .iter()
        .map(|x| {
            x.parse::<f64>()
                .map_err(|_| stepwise_studies::Error::arg(flag, format!("'{x}' is not a number")))
        })
        .collect::<std::result::Result<_, _>>()?)
}
