//! The `stepwise` command line: the seed's worked example, ODEs typed on the command line, convergence and
//! stability studies, and `reproduce`, which writes every figure with its data. See `docs/cli.md`.
//!
//! Exit codes: 0 success, 2 malformed command line (clap), 1 a failure during the run or in an input.
//! stdout carries data (tables, CSV, JSON); progress bars and errors go to stderr.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use stepwise_ode::{schemes, zoo};
use stepwise_studies::output::{to_json, write_atomic};
use stepwise_studies::plot::render_svg;
use stepwise_studies::solve::{self, SolveSpec};
use stepwise_studies::studies::{Size, converge, logistic, stability};

mod scene;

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
    Example(Example),
    /// Solve an ODE typed on the command line, or a zoo problem.
    Solve(SolveArgs),
    /// Observed orders of convergence over halving steps, with a log-log chart.
    Converge(ConvergeArgs),
    /// Work-precision: final-time error against time and RHS evaluations over a tolerance sweep.
    Precision(PrecisionArgs),
    /// Stability regions and intervals, with a chart of the complex plane.
    Stability(StabilityArgs),
    /// Largest stable step of each scheme against spring stiffness (spring chain and cloth), with bounds.
    Stiffness(StiffnessArgs),
    /// Write every study's SVG and JSON and an index.html gallery.
    Reproduce(ReproduceArgs),
    /// The schemes and problems this build knows.
    List(ListArgs),
    /// Particle scenes (JSON): run one to its duration.
    #[command(subcommand)]
    Scene(scene::SceneCommand),
}

#[derive(Subcommand, Debug)]
enum Example {
    /// dy/dt = 6y - 0.007y^2, y0 = 10: one Euler step and one RK4 step against the slides' numbers.
    Logistic(LogisticArgs),
}

#[derive(Args, Debug)]
struct LogisticArgs {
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

#[derive(Args, Debug)]
struct SolveArgs {
    /// A zoo problem (see `stepwise list`), instead of --rhs.
    #[arg(long, conflicts_with_all = ["rhs", "var", "accel"])]
    problem: Option<String>,
    /// Right-hand side of one equation, e.g. "6*y - 0.007*y^2"; repeat for systems (one per --var name).
    #[arg(long, allow_hyphen_values = true)]
    rhs: Vec<String>,
    /// Acceleration of one position variable, x'' = a(t, x, x_v) (x_v is the velocity of x); repeat for
    /// systems, one per --var name. Instead of --rhs; the initial state is --x0 and --v0.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "rhs")]
    accel: Vec<String>,
    /// Comma-separated state variable names (default y, or y1, y2, ... for systems); with --accel the
    /// position names (default x, or x1, x2, ...). t is the time.
    #[arg(long)]
    var: Option<String>,
    /// A parameter of the expressions, NAME=VALUE; repeat, or several comma-separated (a=1,b=2). With
    /// --problem: one of the zoo problem's constants (e.g. van-der-pol's mu).
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    param: Vec<String>,
    /// Initial positions with --accel, comma-separated in --var order.
    #[arg(long, allow_hyphen_values = true)]
    x0: Option<String>,
    /// Initial velocities with --accel, comma-separated in --var order.
    #[arg(long, allow_hyphen_values = true)]
    v0: Option<String>,
    /// An energy E(t, variables, velocities, parameters): its value at every sample and its drift
    /// max |E - E0| are added to the table, JSON and CSV.
    #[arg(long, allow_hyphen_values = true)]
    energy: Option<String>,
    /// Initial state, comma-separated (e.g. 1,0).
    #[arg(long, allow_hyphen_values = true)]
    y0: Option<String>,
    /// Start time (default 0, or the zoo problem's).
    #[arg(long, allow_hyphen_values = true)]
    t0: Option<f64>,
    /// End time (required with --rhs).
    #[arg(long, allow_hyphen_values = true)]
    t_end: Option<f64>,
    /// Step size of fixed-step schemes (required with --rhs; default the zoo problem's h_max); the initial
    /// step of adaptive schemes (default: chosen automatically).
    #[arg(long, allow_hyphen_values = true)]
    h: Option<f64>,
    #[arg(long, default_value = "rk4", help = scheme_help(), long_help = scheme_long_help())]
    scheme: String,
    /// Relative tolerance of adaptive schemes (default 1e-6).
    #[arg(long, allow_hyphen_values = true)]
    rtol: Option<f64>,
    /// Absolute tolerance of adaptive schemes (default 1e-9).
    #[arg(long, allow_hyphen_values = true)]
    atol: Option<f64>,
    /// Comma-separated output times for adaptive schemes (dense output; steps are not shortened to hit
    /// them); the trajectory then holds only these times.
    #[arg(long, value_name = "T1,T2,...", allow_hyphen_values = true)]
    t_eval: Option<String>,
    #[arg(long, help = jacobian_help())]
    jacobian: Option<String>,
    /// Print every stage of every step (stage time, stage state, slope), as the slides do for RK4.
    #[arg(long)]
    trace: bool,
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

#[derive(Args, Debug)]
struct ConvergeArgs {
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

#[derive(Args, Debug)]
struct PrecisionArgs {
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

#[derive(Args, Debug)]
struct StabilityArgs {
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

#[derive(Args, Debug)]
struct StiffnessArgs {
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

#[derive(Args, Debug)]
struct ReproduceArgs {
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

#[derive(Args, Debug)]
struct ListArgs {
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn bar(quiet: bool, len: usize) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    if let Ok(s) = ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg}") {
        b.set_style(s.progress_chars("=> "));
    }
    b
}

fn out(text: &str) -> Result<()> {
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|_| o.flush()) {
        // A closed pipe (`stepwise ... | head`) is not an error of the run.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to stdout"),
    }
}

fn write_svg(path: &std::path::Path, chart: &stepwise_studies::plot::Chart) -> Result<()> {
    let name = path.display().to_string();
    let svg = render_svg(chart, &name)?;
    write_atomic(path, svg.as_bytes())?;
    Ok(())
}

fn names(s: &str) -> Vec<String> {
    s.split(',')
        .map(|x| x.trim().to_string())
        .filter(|x| !x.is_empty())
        .collect()
}

/// The help of `solve --scheme`, from the scheme registry.
fn scheme_help() -> String {
    format!(
        "Scheme name (see `stepwise list`); {} adapt their step",
        schemes::ADAPTIVE_NAMES.join(", ")
    )
}

/// The long help of `solve --scheme`: every scheme of the registry with its summary.
fn scheme_long_help() -> String {
    let w = schemes::NAMES.iter().map(|n| n.len()).max().unwrap_or(0);
    let mut s = scheme_help();
    s.push_str(":\n");
    for i in schemes::REGISTRY {
        let step = if i.adaptive { "adaptive" } else { "fixed" };
        s.push_str(&format!("\n  {:<w$}  {step:<8}  {}", i.name, i.summary));
    }
    s
}

/// The help of `solve --jacobian`, from the scheme registry and the Jacobian methods.
fn jacobian_help() -> String {
    let users: Vec<&str> = schemes::registry::using_jacobian()
        .map(|i| i.name)
        .collect();
    format!(
        "How the schemes that use a Jacobian ({}) get it: {} (auto: the problem's own, exact for --rhs \
         through symbolic differentiation, else finite differences; accepted for every scheme)",
        users.join(", "),
        stepwise_ode::jacobian::JacobianMethod::NAMES.join(", ")
    )
}

#[derive(Serialize)]
struct SchemeRow {
    name: String,
    order: u32,
    family: String,
    explicit: bool,
    implicit: bool,
    symplectic: bool,
    adaptive: bool,
    evals_per_step: usize,
    summary: String,
}

#[derive(Serialize)]
struct ProblemRow {
    name: String,
    dim: usize,
    t0: f64,
    t_end: f64,
    components: Vec<String>,
    reference: String,
    second_order: bool,
    summary: String,
}

#[derive(Serialize)]
struct ListOut {
    schemes: Vec<SchemeRow>,
    problems: Vec<ProblemRow>,
}

fn list() -> ListOut {
    let schemes = schemes::REGISTRY
        .iter()
        .map(|i| {
            let s = i.scheme();
            SchemeRow {
                name: i.name.to_string(),
                order: i.order,
                family: stepwise_studies::studies::family_name(&s).into(),
                adaptive: i.adaptive,
                explicit: !s.is_implicit(),
                implicit: s.is_implicit(),
                symplectic: i.symplectic,
                evals_per_step: s.evals_per_step(),
                summary: i.summary.to_string(),
            }
        })
        .collect();
    let problems = zoo::all()
        .into_iter()
        .map(|e| ProblemRow {
            name: e.name.into(),
            dim: e.problem.dim(),
            t0: e.t0,
            t_end: e.t_end,
            components: e.components.iter().map(|c| c.to_string()).collect(),
            reference: match &e.reference {
                zoo::Reference::Exact => "exact".into(),
                zoo::Reference::Values { .. } => "reference values".into(),
                #[allow(unreachable_patterns)]
                _ => "other".into(),
            },
            second_order: e.accepts_verlet(),
            summary: e.summary.into(),
        })
        .collect();
    ListOut { schemes, problems }
}

fn run(cli: Cli) -> Result<()> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Example(Example::Logistic(a)) => {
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
                out(&to_json(&d))?;
            } else {
                out(&logistic::table(&d))?;
                out(&format!("\n{}\n", logistic::caption(&d)))?;
            }
        }
        Command::Solve(a) => {
            let t_eval = a
                .t_eval
                .as_deref()
                .map(|s| solve::parse_vector("--t-eval", s))
                .transpose()?;
            let y0 =
                a.y0.as_deref()
                    .map(|s| solve::parse_vector("--y0", s))
                    .transpose()?;
            let spec = SolveSpec {
                problem: a.problem,
                rhs: a.rhs,
                vars: a.var.as_deref().map(solve::parse_vars),
                y0,
                t0: a.t0,
                t_end: a.t_end,
                h: a.h,
                scheme: a.scheme,
                rtol: a.rtol,
                atol: a.atol,
                t_eval,
                jacobian: a.jacobian,
                trace: a.trace,
                params: solve::parse_params(&a.param)?,
                accel: a.accel,
                x0: a
                    .x0
                    .as_deref()
                    .map(|s| solve::parse_vector("--x0", s))
                    .transpose()?,
                v0: a
                    .v0
                    .as_deref()
                    .map(|s| solve::parse_vector("--v0", s))
                    .transpose()?,
                energy: a.energy,
            };
            let csv_stdout = a
                .csv
                .as_deref()
                .is_some_and(|p| p == std::path::Path::new("-"));
            if csv_stdout && a.json {
                return Err(stepwise_studies::Error::arg(
                    "--csv",
                    "--csv without a file prints CSV, --json prints JSON: give --csv a FILE to have both",
                )
                .into());
            }
            let plot = a.plot.as_deref().map(solve::parse_vars);
            // The chart's request is checked before the run, and the data computed before anything is drawn.
            let o = solve::solve(&spec)?;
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
                out(&to_json(&o))?;
            } else if csv_stdout {
                out(&solve::csv(&o))?;
            } else {
                out(&solve::table(&o, a.stats))?;
            }
        }
        Command::Converge(a) => {
            let size = if a.quick { Size::Quick } else { Size::Full };
            let cfg = converge::ConvergeConfig {
                problem: a.problem,
                schemes: names(&a.schemes),
                h_max: a.h_max,
                levels: a.levels.unwrap_or(match size {
                    Size::Quick => converge::QUICK_LEVELS,
                    Size::Full => converge::FULL_LEVELS,
                }),
            };
            let b = bar(quiet, cfg.schemes.len());
            b.set_prefix("converge");
            let d = converge::run_with(&cfg, |n| {
                b.set_message(n.to_string());
                b.inc(1)
            })?;
            b.finish_and_clear();
            if let Some(p) = &a.svg {
                write_svg(p, &converge::chart(&d))?;
            }
            out(&if a.json {
                to_json(&d)
            } else {
                converge::table(&d)
            })?;
        }
        Command::Precision(a) => {
            use stepwise_studies::studies::precision;
            let size = if a.quick { Size::Quick } else { Size::Full };
            let mut cfg = precision::PrecisionConfig::for_size(&a.problem, size);
            if let Some(s) = &a.schemes {
                cfg.schemes = names(s);
            }
            if let Some(t) = &a.tolerances {
                cfg.tolerances = names(t)
                    .iter()
                    .map(|x| {
                        x.parse::<f64>().map_err(|_| {
                            stepwise_studies::Error::arg(
                                "--tolerances",
                                format!("'{x}' is not a number"),
                            )
                        })
                    })
                    .collect::<std::result::Result<_, _>>()?;
            }
            if let Some(r) = a.runs {
                cfg.runs = r;
            }
            let b = bar(quiet, cfg.schemes.len());
            b.set_prefix("precision");
            let d = precision::run_with(&cfg, |n| {
                b.set_message(n.to_string());
                b.inc(1)
            })?;
            b.finish_and_clear();
            if let Some(dir) = &a.out {
                stepwise_studies::output::prepare_dir(dir)?;
                write_atomic(&dir.join("precision.json"), to_json(&d).as_bytes())?;
                for f in precision::figures(&d) {
                    write_svg(&dir.join(format!("{}.svg", f.stem)), &f.chart)?;
                }
            }
            out(&if a.json {
                to_json(&d)
            } else {
                precision::table(&d)
            })?;
        }
        Command::Stability(a) => {
            let size = if a.quick { Size::Quick } else { Size::Full };
            let cfg = stability::StabilityConfig::for_size(size, Some(names(&a.schemes)))?;
            let b = bar(quiet, cfg.schemes.len());
            b.set_prefix("stability");
            let d = stability::run_with(&cfg, |n| {
                b.set_message(n.to_string());
                b.inc(1)
            })?;
            b.finish_and_clear();
            if let Some(p) = &a.svg {
                write_svg(p, &stability::chart(&d))?;
            }
            out(&if a.json {
                to_json(&d)
            } else {
                stability::table(&d)
            })?;
        }
        Command::Stiffness(a) => {
            use stepwise_studies::studies::stiffness;
            let size = if a.quick { Size::Quick } else { Size::Full };
            let mut cfg = stiffness::StiffnessConfig::for_size(size);
            cfg.schemes = names(&a.schemes);
            if let Some(t) = &a.stiffnesses {
                cfg.stiffnesses = names(t)
                    .iter()
                    .map(|x| {
                        x.parse::<f64>().map_err(|_| {
                            stepwise_studies::Error::arg(
                                "--stiffnesses",
                                format!("'{x}' is not a number"),
                            )
                        })
                    })
                    .collect::<std::result::Result<_, _>>()?;
            }
            let b = bar(quiet, 3 * cfg.stiffnesses.len());
            b.set_prefix("stiffness");
            let d = stiffness::run_with(&cfg, |sys, k| {
                b.set_message(format!("{sys} k = {k}"));
                b.inc(1)
            })?;
            b.finish_and_clear();
            if let Some(dir) = &a.out {
                stepwise_studies::output::prepare_dir(dir)?;
                write_atomic(&dir.join("stiffness.json"), to_json(&d).as_bytes())?;
                for f in stiffness::figures(&d) {
                    write_svg(&dir.join(format!("{}.svg", f.stem)), &f.chart)?;
                }
            }
            out(&if a.json {
                to_json(&d)
            } else {
                stiffness::table(&d)
            })?;
        }
        Command::Reproduce(a) => {
            let size = if a.quick { Size::Quick } else { Size::Full };
            let b = bar(quiet, stepwise_studies::studies::REGISTRY.len());
            b.set_prefix("reproduce");
            let r = stepwise_studies::reproduce::reproduce(&a.out, size, |i, _, name| {
                b.set_position(i as u64);
                b.set_message(name.to_string());
            })?;
            b.finish_and_clear();
            if a.json {
                out(&to_json(&r))?;
            } else {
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
                out(&s)?;
            }
        }
        Command::Scene(c) => scene::run(c)?,
        Command::List(a) => {
            let l = list();
            if a.json {
                out(&to_json(&l))?;
            } else {
                let h = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
                let rows: Vec<Vec<String>> = l
                    .schemes
                    .iter()
                    .map(|s| {
                        vec![
                            s.name.clone(),
                            s.order.to_string(),
                            if s.implicit { "implicit" } else { "explicit" }.into(),
                            if s.symplectic { "symplectic" } else { "-" }.into(),
                            if s.adaptive { "adaptive" } else { "fixed" }.into(),
                            s.family.clone(),
                            s.summary.clone(),
                        ]
                    })
                    .collect();
                let mut text = String::from("Schemes\n");
                text.push_str(&stepwise_studies::output::aligned_table(
                    &h(&[
                        "name",
                        "order",
                        "kind",
                        "symplectic",
                        "step",
                        "family",
                        "summary",
                    ]),
                    &rows,
                ));
                text.push_str("\nProblems\n");
                let rows: Vec<Vec<String>> = l
                    .problems
                    .iter()
                    .map(|p| vec![p.name.clone(), p.dim.to_string(), p.summary.clone()])
                    .collect();
                // Summaries are left-aligned text: pad the name column only.
                let w = rows.iter().map(|r| r[0].len()).max().unwrap_or(4);
                for r in rows {
                    text.push_str(&format!("{:<w$}  dim {:<2} {}\n", r[0], r[1], r[2]));
                }
                out(&text)?;
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
