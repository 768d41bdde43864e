//! Work–precision: final-time error against CPU time and against right-hand-side evaluations, one line per
//! scheme. Adaptive schemes sweep rtol = atol = tol over the tolerances; fixed-step schemes sweep as many
//! step sizes, halving from 8× the problem's h_max. Each point is timed as the median (and minimum) of at
//! least 5 runs after one warm-up run; a run builds its solver and integrates without storing the steps.
//!
//! The stiff problems ([`STIFF_PROBLEMS`]) get their own defaults ([`PrecisionConfig::stiff`]): the implicit
//! schemes plus one explicit pair, atol scaled below rtol to the size of the small components, and the
//! relative error per component (the Test Set's measure). A run that fails — an explicit pair stopped by
//! the stiffness test, a fixed step whose Newton iteration diverges — is not a point: it is recorded in
//! [`PrecisionData::omitted`] with its typed error and named in the chart's notes.

use super::{Figure, Size};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Item, color};
use serde::Serialize;
use std::time::Instant;
use stepwise_ode::driver_adaptive::adaptive_stepper;
use stepwise_ode::{
    AdaptiveOptions, FixedOptions, Scheme, Stats, integrate_adaptive, integrate_fixed, zoo,
};

/// Fewest timed runs per point (the median of fewer would be noise).
pub const MIN_RUNS: usize = 5;

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct PrecisionConfig {
    /// Zoo problem name.
    pub problem: String,
    /// Scheme names (adaptive pairs and fixed-step schemes may be mixed).
    pub schemes: Vec<String>,
    /// Tolerances for the adaptive schemes (rtol = atol); their count is also the number of step sizes of
    /// the fixed-step schemes.
    pub tolerances: Vec<f64>,
    /// Timed runs per point (≥ 5), after one warm-up run.
    pub runs: usize,
    /// atol = `atol_ratio` × rtol for the adaptive schemes (1 for the non-stiff problems).
    pub atol_ratio: f64,
    /// Step sizes of the fixed-step schemes (halvings from 8 × h_max); `None`: as many as tolerances.
    pub fixed_points: Option<usize>,
    /// How the final-time error is measured.
    pub error_norm: ErrorNorm,
}

/// How the final-time error is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ErrorNorm {
    /// maxᵢ |yᵢ − refᵢ|.
    MaxAbsolute,
    /// maxᵢ |yᵢ − refᵢ| / |refᵢ| (absolute where refᵢ = 0): the Test Set's measure, which weighs a
    /// component of size 1e-5 (Robertson's y₂) like one of size 1.
    MaxRelative,
}

impl ErrorNorm {
    fn label(self) -> &'static str {
        match self {
            ErrorNorm::MaxAbsolute => "error at t_end (max norm)",
            ErrorNorm::MaxRelative => "relative error at t_end (max over components)",
        }
    }

    fn measure(self, y: &[f64], reference: &[f64]) -> f64 {
        y.iter().zip(reference).fold(0.0f64, |m, (x, r)| {
            let d = (x - r).abs();
            match self {
                ErrorNorm::MaxRelative if *r != 0.0 => m.max(d / r.abs()),
                _ => m.max(d),
            }
        })
    }
}

/// The stiff zoo problems with their atol/rtol ratio: each ratio puts atol about 1e-3 below the smallest
/// component at t_end, so every component is resolved (Robertson's y₂ ≈ 9e-6, van der Pol's y₂ ≈ −1e-3,
/// HIRES's smallest ≈ 6e-5).
pub const STIFF_PROBLEMS: &[(&str, f64)] =
    &[("robertson", 1e-8), ("van-der-pol", 1e-6), ("hires", 1e-7)];

/// The stiff defaults: both high-order implicit schemes, implicit Euler at fixed steps, and DOPRI5 to show
/// where an explicit pair stops.
pub const STIFF_SCHEMES: &[&str] = &["radau5", "rodas4", "implicit-euler", "dopri5"];

/// The default schemes: the four embedded pairs and RK4 at fixed steps as the baseline.
pub const DEFAULT_SCHEMES: &[&str] = &["bs3", "dopri5", "tsit5", "dop853", "rk4"];

impl PrecisionConfig {
    /// The default sweep on `problem`: tolerances 1e-3 … 1e-12 and 7 runs (quick: 1e-3 … 1e-8, 5 runs);
    /// a stiff problem gets [`PrecisionConfig::stiff`].
    pub fn for_size(problem: &str, size: Size) -> Self {
        if let Some(&(_, ratio)) = STIFF_PROBLEMS.iter().find(|(n, _)| *n == problem) {
            return Self::stiff(problem, ratio, size);
        }
        let (last, runs) = match size {
            Size::Quick => (8, MIN_RUNS),
            Size::Full => (12, 7),
        };
        PrecisionConfig {
            problem: problem.into(),
            schemes: DEFAULT_SCHEMES.iter().map(|s| s.to_string()).collect(),
            tolerances: (3..=last).map(|k| 10f64.powi(-k)).collect(),
            runs,
            atol_ratio: 1.0,
            fixed_points: None,
            error_norm: ErrorNorm::MaxAbsolute,
        }
    }

    /// The stiff sweep: [`STIFF_SCHEMES`], rtol 1e-3 … 1e-10 with atol = `atol_ratio` × rtol, 8 fixed
    /// steps, relative error, 7 runs (quick: rtol 1e-3 … 1e-7, 5 fixed steps, 5 runs). Implicit Euler's
    /// steps are capped because its first order makes small ones cost much and show little.
    pub fn stiff(problem: &str, atol_ratio: f64, size: Size) -> Self {
        let (last, fixed, runs) = match size {
            Size::Quick => (7, 5, MIN_RUNS),
            Size::Full => (10, 8, 7),
        };
        PrecisionConfig {
            problem: problem.into(),
            schemes: STIFF_SCHEMES.iter().map(|s| s.to_string()).collect(),
            tolerances: (3..=last).map(|k| 10f64.powi(-k)).collect(),
            runs,
            atol_ratio,
            fixed_points: Some(fixed),
            error_norm: ErrorNorm::MaxRelative,
        }
    }
}

/// One measured point.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Point {
    /// Scheme name.
    pub scheme: &'static str,
    /// rtol = atol of an adaptive run (`null` at fixed steps).
    pub tolerance: Option<f64>,
    /// Step size of a fixed-step run (`null` for adaptive runs).
    pub h: Option<f64>,
    /// Final-time error against the exact or reference solution, in [`PrecisionData::error_norm`].
    pub error: f64,
    /// Median wall-clock seconds of one run.
    pub seconds: f64,
    /// Fastest run.
    pub seconds_min: f64,
    /// Right-hand-side evaluations of one run.
    pub rhs_evals: u64,
    /// Accepted steps of one run.
    pub steps: u64,
}

/// A run that produced no point.
#[derive(Debug, Clone, Serialize)]
pub struct Omitted {
    /// Scheme name.
    pub scheme: &'static str,
    /// rtol of an adaptive run (`null` at fixed steps).
    pub tolerance: Option<f64>,
    /// Step size of a fixed-step run (`null` for adaptive runs).
    pub h: Option<f64>,
    /// Short cause: `stiff`, `max-steps`, `newton`, `singular-matrix`, `step-size-too-small`,
    /// `non-finite` or `other`.
    pub cause: &'static str,
    /// The solver's error message.
    pub message: String,
}

fn cause(e: &stepwise_ode::Error) -> &'static str {
    use stepwise_ode::Error as E;
    match e {
        E::Stiff { .. } => "stiff",
        E::MaxStepsReached { .. } => "max-steps",
        E::NewtonDidNotConverge { .. } => "newton",
        E::SingularIterationMatrix { .. } => "singular-matrix",
        E::StepSizeTooSmall { .. } => "step-size-too-small",
        E::NonFinite { .. } => "non-finite",
        _ => "other",
    }
}

/// Everything the study computes.
#[derive(Debug, Clone, Serialize)]
pub struct PrecisionData {
    /// Problem name.
    pub problem: String,
    /// Its one-line summary.
    pub summary: String,
    /// End time at which the error is measured.
    pub t_end: f64,
    /// Timed runs per point.
    pub runs: usize,
    /// atol = `atol_ratio` × rtol for the adaptive runs.
    pub atol_ratio: f64,
    /// How `error` is measured.
    pub error_norm: ErrorNorm,
    /// The points, grouped by scheme in the configured order.
    pub points: Vec<Point>,
    /// Runs that failed with a typed error (or a non-finite error), in the same order.
    pub omitted: Vec<Omitted>,
}

fn leak_name(s: &Scheme) -> &'static str {
    // Registry names are static; user tableaux do not reach this study.
    stepwise_ode::schemes::NAMES
        .iter()
        .copied()
        .find(|n| *n == s.name())
        .unwrap_or("scheme")
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Times `f` (one warm-up, then `runs` runs) and returns its last result with (median, min) seconds.
fn timed<T>(runs: usize, mut f: impl FnMut() -> T) -> (T, f64, f64) {
    let mut last = f();
    let mut secs = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t = Instant::now();
        last = std::hint::black_box(f());
        secs.push(t.elapsed().as_secs_f64());
    }
    let min = secs.iter().copied().fold(f64::INFINITY, f64::min);
    (last, median(&mut secs), min)
}

/// Runs the study (allocates); `progress` is called after each scheme.
pub fn run_with(
    cfg: &PrecisionConfig,
    mut progress: impl FnMut(&str),
) -> crate::Result<PrecisionData> {
    let e = zoo::get(&cfg.problem).map_err(|e| crate::Error::arg("--problem", e.to_string()))?;
    if cfg.schemes.is_empty() {
        return Err(crate::Error::arg("--schemes", "name at least one scheme"));
    }
    if cfg.tolerances.is_empty() {
        return Err(crate::Error::arg(
            "--tolerances",
            "give at least one tolerance",
        ));
    }
    if let Some(t) = cfg
        .tolerances
        .iter()
        .find(|t| !(t.is_finite() && **t > 0.0 && **t < 1.0))
    {
        return Err(crate::Error::arg(
            "--tolerances",
            format!("every tolerance must lie in (0, 1), got {t}"),
        ));
    }
    if cfg.runs < MIN_RUNS {
        return Err(crate::Error::arg(
            "--runs",
            format!("at least {MIN_RUNS} timed runs per point, got {}", cfg.runs),
        ));
    }
    if !(cfg.atol_ratio.is_finite() && cfg.atol_ratio > 0.0) {
        return Err(crate::Error::arg(
            "atol_ratio",
            format!("must be finite and positive, got {}", cfg.atol_ratio),
        ));
    }
    let p = e.problem.as_ref();
    let reference = e.solution_at_end();
    let n_fixed = cfg.fixed_points.unwrap_or(cfg.tolerances.len());
    let mut points = Vec::new();
    let mut omitted = Vec::new();
    for name in &cfg.schemes {
        let sch =
            Scheme::by_name(name).map_err(|err| crate::Error::arg("--schemes", err.to_string()))?;
        let label = leak_name(&sch);
        let bad = |err: stepwise_ode::Error| {
            crate::Error::arg("--schemes", format!("{name} on {}: {err}", e.name))
        };
        let n = if sch.is_adaptive() {
            cfg.tolerances.len()
        } else {
            n_fixed
        };
        for k in 0..n {
            let (tolerance, h) = if sch.is_adaptive() {
                (Some(cfg.tolerances[k]), None)
            } else {
                (None, Some(e.h_max * 8.0 / (1u64 << k) as f64))
            };
            let mut once: Box<dyn FnMut() -> stepwise_ode::Result<(Vec<f64>, Stats)>> =
                match (tolerance, h) {
                    (Some(tol), _) => {
                        let opts = AdaptiveOptions::new(tol, tol * cfg.atol_ratio).map_err(bad)?;
                        let (sch, e) = (&sch, &e);
                        Box::new(move || {
                            let mut s = adaptive_stepper(sch, p, e.t0, &e.y0, None)?;
                            let out = integrate_adaptive(p, s.as_mut(), e.t_end, &opts, |_| {})?;
                            Ok((s.y().to_vec(), out.stats))
                        })
                    }
                    (None, h) => {
                        let opts = FixedOptions::new(h.unwrap_or(e.h_max), e.t_end).map_err(bad)?;
                        let sch = &sch;
                        let e = &e;
                        Box::new(move || {
                            let mut s = sch.solver(p, e.t0, &e.y0)?;
                            let st = integrate_fixed(p, s.as_mut(), &opts, |_, _| {})?;
                            Ok((s.y().to_vec(), st))
                        })
                    }
                };
            // A failing run (stiffness stop, diverging coarse fixed step) is recorded once, not timed.
            let (y, stats) = match once() {
                Ok(r) => r,
                Err(err) => {
                    omitted.push(Omitted {
                        scheme: label,
                        tolerance,
                        h,
                        cause: cause(&err),
                        message: err.to_string(),
                    });
                    continue;
                }
            };
            let error = cfg.error_norm.measure(&y, &reference);
            if !error.is_finite() {
                omitted.push(Omitted {
                    scheme: label,
                    tolerance,
                    h,
                    cause: "non-finite",
                    message: format!("the final state is not finite (error {error})"),
                });
                continue;
            }
            let (_, seconds, seconds_min) = timed(cfg.runs, &mut once);
            points.push(Point {
                scheme: label,
                tolerance,
                h,
                error,
                seconds,
                seconds_min,
                rhs_evals: stats.rhs_evals,
                steps: stats.steps,
            });
        }
        progress(name);
    }
    Ok(PrecisionData {
        problem: e.name.into(),
        summary: e.summary.into(),
        t_end: e.t_end,
        runs: cfg.runs,
        atol_ratio: cfg.atol_ratio,
        error_norm: cfg.error_norm,
        points,
        omitted,
    })
}

/// Runs the study.
pub fn run(cfg: &PrecisionConfig) -> crate::Result<PrecisionData> {
    run_with(cfg, |_| {})
}

/// A text table of the points.
pub fn table(d: &PrecisionData) -> String {
    let mut s = format!(
        "problem {} ({}), error at t = {}, median of {} runs\n\n",
        d.problem,
        d.summary,
        fmt::sig(d.t_end, 6),
        d.runs
    );
    let header: Vec<String> = [
        "scheme",
        "tol",
        "h",
        "error",
        "seconds",
        "min",
        "rhs evals",
        "steps",
    ]
    .iter()
    .map(|x| x.to_string())
    .collect();
    let rows: Vec<Vec<String>> = d
        .points
        .iter()
        .map(|p| {
            vec![
                p.scheme.to_string(),
                p.tolerance.map_or("-".into(), |t| format!("{t:.0e}")),
                p.h.map_or("-".into(), |h| fmt::sig(h, 4)),
                format!("{:.3e}", p.error),
                format!("{:.3e}", p.seconds),
                format!("{:.3e}", p.seconds_min),
                p.rhs_evals.to_string(),
                p.steps.to_string(),
            ]
        })
        .collect();
    s.push_str(&crate::output::aligned_table(&header, &rows));
    for o in &d.omitted {
        let at = match (o.tolerance, o.h) {
            (Some(t), _) => format!("tol {t:.0e}"),
            (_, Some(h)) => format!("h {}", fmt::sig(h, 4)),
            _ => String::new(),
        };
        s.push_str(&format!("omitted {} {at}: {}\n", o.scheme, o.message));
    }
    s
}

fn schemes_in_order(d: &PrecisionData) -> Vec<&'static str> {
    let mut v: Vec<&'static str> = Vec::new();
    for p in &d.points {
        if !v.contains(&p.scheme) {
            v.push(p.scheme);
        }
    }
    v
}

/// One chart: error (y) against `x` of each point, one line per scheme, log axes.
fn chart_by(d: &PrecisionData, x_label: &str, title: &str, x: impl Fn(&Point) -> f64) -> Chart {
    let ok = |p: &&Point| p.error > 0.0 && x(p) > 0.0;
    let (xlo, xhi) = crate::render::plot::finite_range(d.points.iter().filter(ok).map(&x))
        .unwrap_or((1e-6, 1.0));
    let (elo, ehi) = crate::render::plot::finite_range(d.points.iter().filter(ok).map(|p| p.error))
        .unwrap_or((1e-12, 1.0));
    let mut c = Chart::new(
        title.to_string(),
        Axis::log(x_label, xlo, xhi),
        Axis::log(d.error_norm.label(), elo, ehi),
    );
    for (i, name) in schemes_in_order(d).into_iter().enumerate() {
        let pts: Vec<(f64, f64)> = d
            .points
            .iter()
            .filter(|p| p.scheme == name)
            .filter(ok)
            .map(|p| (x(p), p.error))
            .collect();
        let kind = if d
            .points
            .iter()
            .any(|p| p.scheme == name && p.tolerance.is_some())
        {
            "adaptive"
        } else {
            "fixed h"
        };
        c.items
            .push(Item::line(pts, color(i), format!("{name} ({kind})")).with_markers(4));
    }
    c.notes.push(if d.atol_ratio == 1.0 {
        "Adaptive schemes: one point per rtol = atol; fixed-step schemes: one per halving of h.".into()
    } else {
        format!(
            "Adaptive schemes: one point per rtol, atol = {} rtol; fixed-step schemes: one per halving of h.",
            fmt::sig(d.atol_ratio, 3)
        )
    });
    c.notes.extend(omitted_notes(d));
    c
}

/// One line per scheme with omitted runs: how many, and the causes.
fn omitted_notes(d: &PrecisionData) -> Vec<String> {
    let mut names: Vec<&'static str> = Vec::new();
    for o in &d.omitted {
        if !names.contains(&o.scheme) {
            names.push(o.scheme);
        }
    }
    names
        .into_iter()
        .map(|name| {
            let runs: Vec<&Omitted> = d.omitted.iter().filter(|o| o.scheme == name).collect();
            let mut causes: Vec<&str> = Vec::new();
            for o in &runs {
                if !causes.contains(&o.cause) {
                    causes.push(o.cause);
                }
            }
            let all = !d.points.iter().any(|p| p.scheme == name);
            let what: Vec<String> = runs
                .iter()
                .map(|o| match (o.tolerance, o.h) {
                    (Some(t), _) => format!("{t:.0e}"),
                    (_, Some(h)) => format!("h = {}", fmt::sig(h, 3)),
                    _ => "?".into(),
                })
                .collect();
            format!(
                "{name}: {} run{} stopped ({}: {}){}",
                runs.len(),
                if runs.len() == 1 { "" } else { "s" },
                causes.join(", "),
                what.join(", "),
                if all { ", so no points" } else { ", not drawn" }
            )
        })
        .collect()
}

/// The two charts: error against median time, error against RHS evaluations (never calls a solver).
pub fn charts(d: &PrecisionData) -> [Chart; 2] {
    [
        chart_by(
            d,
            &format!("time per solve (s, median of {} runs)", d.runs),
            &format!("Work-precision on {}: error against time", d.problem),
            |p| p.seconds,
        ),
        chart_by(
            d,
            "right-hand-side evaluations per solve",
            &format!(
                "Work-precision on {}: error against RHS evaluations",
                d.problem
            ),
            |p| p.rhs_evals as f64,
        ),
    ]
}

/// The study as reproduce figures: `precision-<problem>-time` and `precision-<problem>-evals`.
pub fn figures(d: &PrecisionData) -> Vec<Figure> {
    let [time, evals] = charts(d);
    let schemes = schemes_in_order(d).join(", ");
    let sweep = if d.atol_ratio == 1.0 {
        "Adaptive schemes sweep rtol = atol".to_string()
    } else {
        format!(
            "Adaptive schemes sweep rtol with atol = {} rtol",
            fmt::sig(d.atol_ratio, 3)
        )
    };
    let mut extra = String::new();
    if d.error_norm == ErrorNorm::MaxRelative {
        extra.push_str(
            " The error is the largest relative error over the components (the Test Set's measure).",
        );
    }
    for n in omitted_notes(d) {
        extra.push_str(&format!(" Omitted: {n}."));
    }
    let remark = if d.omitted.iter().any(|o| o.cause == "stiff") {
        "An explicit pair is stopped by Hairer's stiffness test where stability, not accuracy, limits its \
         step; only tolerances tight enough to keep its step below the stability limit give points."
    } else {
        "Higher-order pairs win at tight tolerances; at loose ones their larger stage count does not pay."
    };
    vec![
        Figure {
            stem: format!("precision-{}-time", d.problem),
            title: format!("Work-precision on {}: error against time", d.problem),
            caption: format!(
                "Final-time error against the median wall-clock time of one solve ({} runs after a warm-up) \
                 on {} ({}), for {schemes}. {sweep}; fixed-step schemes halve h. \
                 Lower and further left is better; times depend on the machine.{extra}",
                d.runs, d.problem, d.summary
            ),
            chart: time,
        },
        Figure {
            stem: format!("precision-{}-evals", d.problem),
            title: format!(
                "Work-precision on {}: error against RHS evaluations",
                d.problem
            ),
            caption: format!(
                "The same runs against the number of right-hand-side evaluations, a machine-independent \
                 measure of work, on {} for {schemes}. {remark}{extra}",
                d.problem
            ),
            chart: evals,
        },
    ]
}

/// The stiff problems' sweeps together (the `precision-stiff` study).
#[derive(Debug, Clone, Serialize)]
pub struct StiffPrecisionData {
    /// One sweep per entry of [`STIFF_PROBLEMS`].
    pub problems: Vec<PrecisionData>,
}

/// Runs [`PrecisionConfig::stiff`] on every problem of [`STIFF_PROBLEMS`].
pub fn run_stiff(size: Size) -> crate::Result<StiffPrecisionData> {
    let problems = STIFF_PROBLEMS
        .iter()
        .map(|(name, ratio)| run(&PrecisionConfig::stiff(name, *ratio, size)))
        .collect::<crate::Result<_>>()?;
    Ok(StiffPrecisionData { problems })
}

/// The study (see the module docs).
pub struct Precision;

impl super::Study for Precision {
    const NAME: &'static str = "precision";
    type Config = PrecisionConfig;
    type Data = PrecisionData;

    /// The command line's default problem, Arenstorf's orbit.
    fn config(size: Size) -> crate::Result<PrecisionConfig> {
        Ok(PrecisionConfig::for_size("arenstorf", size))
    }

    fn work(cfg: &PrecisionConfig) -> usize {
        cfg.schemes.len()
    }

    fn run(cfg: &PrecisionConfig, progress: &mut dyn FnMut(&str)) -> crate::Result<PrecisionData> {
        run_with(cfg, progress)
    }

    fn figures(d: &PrecisionData, _: &str) -> Vec<Figure> {
        figures(d)
    }

    fn table(d: &PrecisionData) -> String {
        table(d)
    }
}

/// The stiff work-precision sweeps of [`STIFF_PROBLEMS`] as one study (its config is the size).
pub struct StiffPrecision;

impl super::Study for StiffPrecision {
    const NAME: &'static str = "precision-stiff";
    type Config = Size;
    type Data = StiffPrecisionData;

    fn config(size: Size) -> crate::Result<Size> {
        Ok(size)
    }

    fn run(size: &Size, _: &mut dyn FnMut(&str)) -> crate::Result<StiffPrecisionData> {
        run_stiff(*size)
    }

    fn figures(d: &StiffPrecisionData, _: &str) -> Vec<Figure> {
        d.problems.iter().flat_map(figures).collect()
    }

    fn table(d: &StiffPrecisionData) -> String {
        d.problems.iter().map(table).collect::<Vec<_>>().join("\n")
    }
}
