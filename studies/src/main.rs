//! The `stepwise` command line: the seed's worked example, ODEs typed on the command line, convergence and
//! stability studies, and `reproduce`, which writes every figure with its data. See `docs/cli.md`.
//!
//! Exit codes: 0 success, 2 malformed command line (clap), 1 a failure during the run or in an input.
//! stdout carries data (tables, CSV, JSON); progress bars and errors go to stderr.
//!
//! This file is the clap tree and the dispatch; each subcommand is a module of [`cli`].

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cli;

#[derive(Parser, Debug)]
#[command(
    name = "stepwise",
    version,
    about = "Numerics of ODEs for lectures: the seed's worked example, convergence and stability studies, as tables, JSON and SVG."
)]
struct Cli {
    /// No progress bars.
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

// Parsed once per process: the size of the largest variant (solve's many flags) costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// The seed's worked examples.
    #[command(subcommand)]
    Example(cli::example::Example),
    /// Solve an ODE typed on the command line, or a zoo problem.
    Solve(cli::solve::SolveArgs),
    /// Observed orders of convergence over halving steps, with a log-log chart.
    Converge(cli::converge::ConvergeArgs),
    /// Work-precision: final-time error against time and RHS evaluations over a tolerance sweep.
    Precision(cli::precision::PrecisionArgs),
    /// Stability regions and intervals, with a chart of the complex plane.
    Stability(cli::stability::StabilityArgs),
    /// Largest stable step of each scheme against spring stiffness (spring chain and cloth), with bounds.
    Stiffness(cli::stiffness::StiffnessArgs),
    /// Write every study's SVG and JSON and an index.html gallery.
    Reproduce(cli::reproduce::ReproduceArgs),
    /// The schemes and problems this build knows.
    List(cli::list::ListArgs),
    /// Particle scenes (JSON): run one to its duration.
    #[command(subcommand)]
    Scene(cli::scene::SceneCommand),
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Example(e) => cli::example::run(e),
        Command::Solve(a) => cli::solve::run(a),
        Command::Converge(a) => cli::converge::run(a, quiet),
        Command::Precision(a) => cli::precision::run(a, quiet),
        Command::Stability(a) => cli::stability::run(a, quiet),
        Command::Stiffness(a) => cli::stiffness::run(a, quiet),
        Command::Reproduce(a) => cli::reproduce::run(a, quiet),
        Command::List(a) => cli::list::run(a),
        Command::Scene(c) => cli::scene::run(c),
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
