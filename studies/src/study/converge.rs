//! Convergence orders: global errors against the exact (or reference) solution over halving steps, the
//! fitted observed order, and a log-log chart with a slope triangle per scheme.

use super::{Figure, Size};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Item, color};
use serde::Serialize;
use stepwise_ode::{Scheme, convergence_study, zoo};

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergeConfig {
    /// Zoo problem name.
    pub problem: String,
    /// Scheme names.
    pub schemes: Vec<String>,
    /// Largest step; `None` takes the zoo entry's `h_max`.
    pub h_max: Option<f64>,
    /// Number of halvings.
    pub levels: usize,
}

/// Default number of levels at full size.
pub const FULL_LEVELS: usize = 10;
/// Number of levels at quick size.
pub const QUICK_LEVELS: usize = 6;

fn levels(size: Size) -> usize {
    match size {
        Size::Quick => QUICK_LEVELS,
        Size::Full => FULL_LEVELS,
    }
}

impl ConvergeConfig {
    /// Every explicit Runge–Kutta scheme on the seed's Riccati equation (nonlinear, so no scheme
    /// superconverges).
    pub fn runge_kutta(size: Size) -> Self {
        ConvergeConfig {
            problem: "riccati".into(),
            schemes: ["euler", "midpoint", "heun", "ralston", "rk3", "rk4", "rk38"]
                .map(String::from)
                .to_vec(),
            h_max: None,
            levels: levels(size),
        }
    }

    /// The implicit schemes on the Riccati equation (the orders the implicit-Euler issue asks to show).
    pub fn implicit(size: Size) -> Self {
        ConvergeConfig {
            problem: "riccati".into(),
            schemes: [
                "implicit-euler",
                "linear-implicit-euler",
                "implicit-midpoint",
                "trapezoid",
            ]
            .map(String::from)
            .to_vec(),
            h_max: None,
            levels: levels(size),
        }
    }

    /// The Verlet family on the Kepler orbit.
    pub fn verlet(size: Size) -> Self {
        ConvergeConfig {
            problem: "kepler".into(),
            schemes: [
                "symplectic-euler",
                "verlet",
                "velocity-verlet",
                "leapfrog",
                "yoshida4",
            ]
            .map(String::from)
            .to_vec(),
            h_max: None,
            levels: levels(size),
        }
    }
}

/// One level.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Point {
    /// Step size.
    pub h: f64,
    /// Global error at t_end, max norm.
    pub error: f64,
    /// Steps taken.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Whether the level entered the fit.
    pub used: bool,
}

/// One scheme's study.
#[derive(Debug, Clone, Serialize)]
pub struct SchemeResult {
    /// Scheme name.
    pub scheme: String,
    /// Theoretical order.
    pub expected_order: u32,
    /// Fitted slope, `null` when fewer than three levels lie in the asymptotic window.
    pub observed_order: Option<f64>,
    /// log₁₀ of the fitted error constant.
    pub log10_constant: Option<f64>,
    /// The levels, largest h first.
    pub points: Vec<Point>,
}

/// Everything the study computes.
#[derive(Debug, Clone, Serialize)]
pub struct ConvergeData {
    /// Problem name.
    pub problem: String,
    /// The problem's one-line summary.
    pub summary: String,
    /// End time at which the error is measured.
    pub t_end: f64,
    /// Lower edge of the fit window (errors below are rounding-dominated).
    pub window_lo: f64,
    /// Upper edge of the fit window.
    pub window_hi: f64,
    /// One entry per scheme.
    pub schemes: Vec<SchemeResult>,
}

/// Runs the study (allocates); `progress` is called after each scheme.
pub fn run_with(
    cfg: &ConvergeConfig,
    mut progress: impl FnMut(&str),
) -> crate::Result<ConvergeData> {
    let entry =
        zoo::get(&cfg.problem).map_err(|e| crate::Error::arg("--problem", e.to_string()))?;
    let reference = entry.solution_at_end();
    let h_max = cfg.h_max.unwrap_or(entry.h_max);
    if !(h_max.is_finite() && h_max > 0.0) {
        return Err(crate::Error::arg(
            "--h-max",
            format!("must be a positive number, got {h_max}"),
        ));
    }
    if cfg.levels < 3 || cfg.levels > 30 {
        return Err(crate::Error::arg(
            "--levels",
            format!(
                "must be between 3 and 30 (a fit needs three levels), got {}",
                cfg.levels
            ),
        ));
    }
    if cfg.schemes.is_empty() {
        return Err(crate::Error::arg("--schemes", "name at least one scheme"));
    }
    let mut out = Vec::new();
    let (mut lo, mut hi) = (0.0, 0.0);
    for name in &cfg.schemes {
        let scheme =
            Scheme::by_name(name).map_err(|e| crate::Error::arg("--schemes", e.to_string()))?;
        let st = convergence_study(
            entry.problem.as_ref(),
            &scheme,
            entry.t0,
            &entry.y0,
            entry.t_end,
            &reference,
            h_max,
            cfg.levels,
        )
        .map_err(|e| crate::Error::arg("--schemes", format!("{name} on {}: {e}", entry.name)))?;
        lo = st.window_lo;
        hi = st.window_hi;
        out.push(SchemeResult {
            scheme: st.scheme,
            expected_order: st.expected_order,
            observed_order: st.observed_order,
            log10_constant: st.log10_constant,
            points: st
                .points
                .iter()
                .map(|p| Point {
                    h: p.h,
                    error: p.error,
                    steps: p.steps,
                    rhs_evals: p.rhs_evals,
                    used: p.used,
                })
                .collect(),
        });
        progress(name);
    }
    Ok(ConvergeData {
        problem: entry.name.into(),
        summary: entry.summary.into(),
        t_end: entry.t_end,
        window_lo: lo,
        window_hi: hi,
        schemes: out,
    })
}

/// Runs the study.
pub fn run(cfg: &ConvergeConfig) -> crate::Result<ConvergeData> {
    run_with(cfg, |_| {})
}

/// A text table of the results.
pub fn table(d: &ConvergeData) -> String {
    let mut s = format!(
        "problem {} ({}), error at t = {}\n\n",
        d.problem, d.summary, d.t_end
    );
    let header: Vec<String> = ["scheme", "expected", "observed", "h", "error"]
        .iter()
        .map(|x| x.to_string())
        .collect();
    let mut rows = Vec::new();
    for r in &d.schemes {
        for (i, p) in r.points.iter().enumerate() {
            rows.push(vec![
                if i == 0 {
                    r.scheme.clone()
                } else {
                    String::new()
                },
                if i == 0 {
                    r.expected_order.to_string()
                } else {
                    String::new()
                },
                if i == 0 {
                    r.observed_order.map_or("n/a".into(), |o| format!("{o:.3}"))
                } else {
                    String::new()
                },
                fmt::sig(p.h, 6),
                format!(
                    "{:.3e}{}",
                    p.error,
                    if p.used { "" } else { " (not fitted)" }
                ),
            ]);
        }
    }
    s.push_str(&crate::output::aligned_table(&header, &rows));
    s
}

/// The log-log chart with fitted orders and slope triangles (never calls a solver).
pub fn chart(d: &ConvergeData) -> Chart {
    let pts = d
        .schemes
        .iter()
        .flat_map(|r| r.points.iter())
        .filter(|p| p.error > 0.0 && p.error.is_finite());
    let (hlo, hhi) =
        crate::render::plot::finite_range(pts.clone().map(|p| p.h)).unwrap_or((1e-3, 1.0));
    let (elo, ehi) =
        crate::render::plot::finite_range(pts.map(|p| p.error)).unwrap_or((1e-12, 1.0));
    let mut c = Chart::new(
        format!(
            "Convergence on {} (error at t = {})",
            d.problem,
            fmt::sig(d.t_end, 4)
        ),
        Axis::log("step size h", hlo, hhi),
        Axis::log("global error at t_end (max norm)", elo, ehi),
    );
    let mut drawn_orders: Vec<u32> = Vec::new();
    for (i, r) in d.schemes.iter().enumerate() {
        let col = color(i);
        let line: Vec<(f64, f64)> = r
            .points
            .iter()
            .filter(|p| p.error > 0.0 && p.error.is_finite())
            .map(|p| (p.h, p.error))
            .collect();
        let obs = r.observed_order.map_or(
            "observed n/a (< 3 levels in the fit window)".to_string(),
            |o| format!("observed {o:.2}"),
        );
        c.items.push(
            Item::line(
                line,
                col,
                format!("{}: order {}, {obs}", r.scheme, r.expected_order),
            )
            .with_markers(4),
        );
        // Slope triangle of the expected order (one per order, so equal orders do not stack), under the
        // middle used level, one halving wide.
        let used: Vec<&Point> = r
            .points
            .iter()
            .filter(|p| p.used && p.error > 0.0)
            .collect();
        if used.len() >= 2 && !drawn_orders.contains(&r.expected_order) {
            drawn_orders.push(r.expected_order);
            let p = used[used.len() / 2];
            let (h1, h0) = (p.h, p.h * 0.5);
            let e1 = p.error * 0.25;
            let e0 = e1 * 0.5f64.powi(r.expected_order as i32);
            c.items.push(Item::Line {
                points: vec![(h0, e0), (h1, e0), (h1, e1), (h0, e0)],
                color: col,
                width: 2,
                stroke: crate::render::plot::Stroke::Solid,
                marker: 0,
                label: None,
            });
            c.items.push(Item::text(
                (h1, (e0 * e1).sqrt()),
                (6, -10),
                r.expected_order.to_string(),
                col,
            ));
        }
    }
    c.notes.push(format!(
        "Triangles: slope of the expected order. Fit over errors in [{}, {}].",
        fmt::sig(d.window_lo, 2),
        fmt::sig(d.window_hi, 2)
    ));
    c
}

/// The study as reproduce figures.
pub fn figures(d: &ConvergeData, stem: &str) -> Vec<Figure> {
    let orders: Vec<String> = d
        .schemes
        .iter()
        .map(|r| {
            format!(
                "{} {}",
                r.scheme,
                r.observed_order.map_or("n/a".into(), |o| format!("{o:.2}"))
            )
        })
        .collect();
    vec![Figure {
        stem: stem.into(),
        title: format!("Convergence orders on {}", d.problem),
        caption: format!(
            "Global error at t = {} against the step size on log-log axes for {} ({}). Each halving of h \
             divides the error by 2^p; the fitted slopes (observed orders) are {}. The triangles have the \
             slope of each scheme's theoretical order; levels outside the error window [{}, {}] (pre-asymptotic \
             or rounding-dominated) are drawn but not fitted.",
            fmt::sig(d.t_end, 4),
            d.problem,
            d.summary,
            orders.join(", "),
            fmt::sig(d.window_lo, 2),
            fmt::sig(d.window_hi, 2)
        ),
        chart: chart(d),
    }]
}

/// The study (see the module docs).
pub struct Converge;

impl super::Study for Converge {
    const NAME: &'static str = "converge";
    type Config = ConvergeConfig;
    type Data = ConvergeData;

    fn config(size: Size) -> crate::Result<ConvergeConfig> {
        Ok(ConvergeConfig::runge_kutta(size))
    }

    fn work(cfg: &ConvergeConfig) -> usize {
        cfg.schemes.len()
    }

    fn run(cfg: &ConvergeConfig, progress: &mut dyn FnMut(&str)) -> crate::Result<ConvergeData> {
        run_with(cfg, progress)
    }

    fn figures(d: &ConvergeData, stem: &str) -> Vec<Figure> {
        figures(d, stem)
    }

    fn table(d: &ConvergeData) -> String {
        table(d)
    }
}
