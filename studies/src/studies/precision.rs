//! Work–precision: final-time error against CPU time and against right-hand-side evaluations, one line per
//! scheme. Adaptive schemes sweep rtol = atol = tol over the tolerances; fixed-step schemes sweep as many
//! step sizes, halving from 8× the problem's h_max. Each point is timed as the median (and minimum) of at
//! least 5 runs after one warm-up run; a run builds its solver and integrates without storing the steps.

use super::{Figure, Size};
use crate::fmt;
use crate::plot::{Axis, Chart, Item, color};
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
}

/// The default schemes: the four embedded pairs and RK4 at fixed steps as the baseline.
pub const DEFAULT_SCHEMES: &[&str] = &["bs3", "dopri5", "tsit5", "dop853", "rk4"];

impl PrecisionConfig {
    /// The default sweep on `problem`: tolerances 1e-3 … 1e-12 and 7 runs (quick: 1e-3 … 1e-8, 5 runs).
    pub fn for_size(problem: &str, size: Size) -> Self {
        let (last, runs) = match size {
            Size::Quick => (8, MIN_RUNS),
            Size::Full => (12, 7),
        };
        PrecisionConfig {
            problem: problem.into(),
            schemes: DEFAULT_SCHEMES.iter().map(|s| s.to_string()).collect(),
            tolerances: (3..=last).map(|k| 10f64.powi(-k)).collect(),
            runs,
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
    /// Final-time error, max norm, against the exact or reference solution.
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
    /// The points, grouped by scheme in the configured order.
    pub points: Vec<Point>,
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

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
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
    let p = e.problem.as_ref();
    let reference = e.solution_at_end();
    let mut points = Vec::new();
    for name in &cfg.schemes {
        let sch =
            Scheme::by_name(name).map_err(|err| crate::Error::arg("--schemes", err.to_string()))?;
        let label = leak_name(&sch);
        let bad = |err: stepwise_ode::Error| {
            crate::Error::arg("--schemes", format!("{name} on {}: {err}", e.name))
        };
        for (k, &tol) in cfg.tolerances.iter().enumerate() {
            let (res, seconds, seconds_min) = if sch.is_adaptive() {
                let opts = AdaptiveOptions::new(tol, tol).map_err(bad)?;
                timed(cfg.runs, || -> stepwise_ode::Result<(Vec<f64>, Stats)> {
                    let mut s = adaptive_stepper(&sch, p, e.t0, &e.y0, None)?;
                    let out = integrate_adaptive(p, s.as_mut(), e.t_end, &opts, |_| {})?;
                    Ok((s.y().to_vec(), out.stats))
                })
            } else {
                let h = e.h_max * 8.0 / (1u64 << k) as f64;
                let opts = FixedOptions::new(h, e.t_end).map_err(bad)?;
                timed(cfg.runs, || -> stepwise_ode::Result<(Vec<f64>, Stats)> {
                    let mut s = sch.solver(p, e.t0, &e.y0)?;
                    let st = integrate_fixed(p, s.as_mut(), &opts, |_, _| {})?;
                    Ok((s.y().to_vec(), st))
                })
            };
            // A diverging coarse fixed step (NaN, overflow) is not a point of the curve.
            let Ok((y, stats)) = res else { continue };
            let error = max_diff(&y, &reference);
            if !error.is_finite() {
                continue;
            }
            points.push(Point {
                scheme: label,
                tolerance: sch.is_adaptive().then_some(tol),
                h: (!sch.is_adaptive()).then(|| e.h_max * 8.0 / (1u64 << k) as f64),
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
        points,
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
    let (xlo, xhi) =
        crate::plot::finite_range(d.points.iter().filter(ok).map(&x)).unwrap_or((1e-6, 1.0));
    let (elo, ehi) = crate::plot::finite_range(d.points.iter().filter(ok).map(|p| p.error))
        .unwrap_or((1e-12, 1.0));
    let mut c = Chart::new(
        title.to_string(),
        Axis::log(x_label, xlo, xhi),
        Axis::log("error at t_end (max norm)", elo, ehi),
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
    c.notes.push(
        "Adaptive pairs: one point per rtol = atol; fixed-step schemes: one per halving of h."
            .into(),
    );
    c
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
    vec![
        Figure {
            stem: format!("precision-{}-time", d.problem),
            title: format!("Work-precision on {}: error against time", d.problem),
            caption: format!(
                "Final-time error against the median wall-clock time of one solve ({} runs after a warm-up) \
                 on {} ({}), for {schemes}. Adaptive pairs sweep rtol = atol; fixed-step schemes halve h. \
                 Lower and further left is better; times depend on the machine.",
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
                 measure of work, on {} for {schemes}. Higher-order pairs win at tight tolerances; at loose \
                 ones their larger stage count does not pay.",
                d.problem
            ),
            chart: evals,
        },
    ]
}
