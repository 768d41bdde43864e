//! The seed's worked example: dy/dt = 6y − 0.007y², y₀ = 10, Δt = 0.5, one Euler step and one RK4 step with
//! every slope and intermediate state, compared with the values the slides print; and the trajectories of
//! Euler, RK4 and the analytic solution over [0, 2] at two step sizes.

use super::{Figure, Size};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Color, Item, color};
use serde::Serialize;
use stepwise_ode::solver::{ExplicitRk, Method, Stepper};
use stepwise_ode::stability::{real_interval, rk_stability_function};
use stepwise_ode::{FixedOptions, Problem, Scheme, integrate_fixed, schemes, zoo};

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct LogisticConfig {
    /// The step of the worked example (the slides use 0.5).
    pub h: f64,
    /// Initial value (the slides use 10).
    pub y0: f64,
    /// End of the chart's time span.
    pub t_end: f64,
    /// Step sizes of the chart's trajectories.
    pub chart_steps: Vec<f64>,
}

impl LogisticConfig {
    /// The slides' set-up: h = 0.5, y₀ = 10, trajectories at h = 0.5 and 0.1 over [0, 2].
    pub fn seed() -> Self {
        LogisticConfig {
            h: 0.5,
            y0: 10.0,
            t_end: 2.0,
            chart_steps: vec![0.5, 0.1],
        }
    }

    /// The quick size (the example is already cheap; the same as [`LogisticConfig::seed`]).
    pub fn quick() -> Self {
        Self::seed()
    }

    /// The config for a study size.
    pub fn for_size(_size: Size) -> Self {
        Self::seed()
    }
}

/// Euler's step.
#[derive(Debug, Clone, Serialize)]
pub struct EulerStep {
    /// Slope f(y₀).
    pub slope: f64,
    /// Estimate y₀ + h·slope.
    pub y: f64,
}

/// RK4's step, in the slides' names: y1, y2, y3 are the states at which k2, k3, k4 are evaluated.
#[derive(Debug, Clone, Serialize)]
pub struct Rk4Step {
    /// Slope at y₀.
    pub k1: f64,
    /// y₀ + k1·h/2.
    pub y1: f64,
    /// Slope at y1.
    pub k2: f64,
    /// y₀ + k2·h/2.
    pub y2: f64,
    /// Slope at y2.
    pub k3: f64,
    /// y₀ + k3·h.
    pub y3: f64,
    /// Slope at y3.
    pub k4: f64,
    /// (k1 + 2k2 + 2k3 + k4)/6.
    pub weighted_slope: f64,
    /// Estimate y₀ + h·weighted slope.
    pub y: f64,
}

/// A value the slides print, with the computed one.
#[derive(Debug, Clone, Serialize)]
pub struct SlideValue {
    /// Name as on the slides (k1, y1, …).
    pub name: String,
    /// As printed on the slides.
    pub printed: String,
    /// Computed.
    pub computed: f64,
    /// More than one unit in the printed last digit apart.
    pub differs: bool,
}

/// A (t, y) sample.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// Value.
    pub y: f64,
}

/// One scheme's trajectory over the chart's span.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// Scheme name.
    pub scheme: String,
    /// Step size.
    pub h: f64,
    /// The steps (up to the first non-finite value, if the run diverged).
    pub points: Vec<Sample>,
    /// Time at which the run stopped on a non-finite value, if it did.
    pub diverged_at: Option<f64>,
    /// What the run does near the steady state, in words (from the data).
    pub outcome: String,
}

/// Describes a trajectory's end relative to the steady state K, from its last steps.
fn outcome(points: &[Sample], diverged_at: Option<f64>, k: f64) -> String {
    if let Some(t) = diverged_at {
        return format!("overflows at t = {}", fmt::sig(t, 4));
    }
    let n = points.len();
    let last = points[n - 1].y;
    let crossings = points
        .windows(2)
        .filter(|w| (w[0].y - k) * (w[1].y - k) < 0.0)
        .count();
    let still = n >= 2 && (points[n - 1].y - points[n - 2].y).abs() <= 5e-3 * last.abs();
    if (last - k).abs() <= 0.01 * k && still {
        "settles on K".into()
    } else if still {
        format!(
            "settles at y ≈ {}, a spurious steady state of the step map, not K",
            fmt::sig(last, 4)
        )
    } else if crossings > 0 {
        format!(
            "crosses K {crossings} time(s) and ends at y = {}",
            fmt::sig(last, 4)
        )
    } else {
        format!("ends at y = {} (K = {})", fmt::sig(last, 4), fmt::sig(k, 4))
    }
}

/// hλ at the steady state for one step size, with the schemes' real stability intervals.
#[derive(Debug, Clone, Serialize)]
pub struct SteadyState {
    /// Step size.
    pub h: f64,
    /// h·f′(K) = h(r − 2aK) = −h·r.
    pub h_lambda: f64,
    /// Inside Euler's real stability interval.
    pub euler_stable: bool,
    /// Inside RK4's real stability interval.
    pub rk4_stable: bool,
}

/// Everything the example computes.
#[derive(Debug, Clone, Serialize)]
pub struct LogisticData {
    /// Step size of the worked example.
    pub h: f64,
    /// Start time.
    pub t0: f64,
    /// Initial value.
    pub y0: f64,
    /// Growth rate r.
    pub r: f64,
    /// Crowding coefficient a.
    pub a: f64,
    /// Steady state K = r/a.
    pub capacity: f64,
    /// Analytic y(t₀ + h).
    pub exact: f64,
    /// Euler's step.
    pub euler: EulerStep,
    /// RK4's step.
    pub rk4: Rk4Step,
    /// The slides' printed values compared (empty unless h = 0.5 and y₀ = 10, the slides' set-up).
    pub slides: Vec<SlideValue>,
    /// Lower ends of the real stability intervals of Euler and RK4.
    pub euler_real_interval_lo: f64,
    /// See `euler_real_interval_lo`.
    pub rk4_real_interval_lo: f64,
    /// hλ at the steady state for each chart step.
    pub steady_state: Vec<SteadyState>,
    /// End of the chart's span.
    pub t_end: f64,
    /// The analytic solution sampled over the span.
    pub analytic: Vec<Sample>,
    /// Euler and RK4 over the span, at each chart step.
    pub curves: Vec<Curve>,
}

impl LogisticData {
    /// The slide values that differ from the computed ones.
    pub fn flags(&self) -> Vec<&SlideValue> {
        self.slides.iter().filter(|s| s.differs).collect()
    }
}

/// The slides' printed values (Step 1–4 of the Runge–Kutta slides).
pub const SLIDES: [(&str, &str); 7] = [
    ("k1", "59.3"),
    ("y1", "24.82"),
    ("k2", "144.63"),
    ("y2", "46.2"),
    ("k3", "263.0"),
    ("y3", "141.0"),
    ("k4", "706.9"),
];

fn trajectory(
    p: &zoo::Logistic,
    name: &str,
    h: f64,
    t0: f64,
    y0: f64,
    t_end: f64,
) -> crate::Result<Curve> {
    let scheme = Scheme::by_name(name)?;
    let mut s = scheme.solver(p, t0, &[y0])?;
    let mut points = Vec::new();
    let r = integrate_fixed(p, s.as_mut(), &FixedOptions::new(h, t_end)?, |t, y| {
        points.push(Sample { t, y: y[0] })
    });
    let diverged_at = match r {
        Ok(_) => None,
        Err(stepwise_ode::Error::NonFinite { t, .. }) => Some(t),
        Err(e) => return Err(e.into()),
    };
    Ok(Curve {
        scheme: name.into(),
        h,
        outcome: outcome(&points, diverged_at, p.capacity()),
        points,
        diverged_at,
    })
}

/// Runs the example.
pub fn run(cfg: &LogisticConfig) -> crate::Result<LogisticData> {
    let p = zoo::Logistic::SEED;
    let (t0, y0, h) = (0.0, cfg.y0, cfg.h);
    if !(h.is_finite() && h > 0.0) {
        return Err(crate::Error::arg(
            "--h",
            format!("the step must be a positive number, got {h}"),
        ));
    }
    if !y0.is_finite() {
        return Err(crate::Error::arg(
            "--y0",
            format!("must be finite, got {y0}"),
        ));
    }
    // Euler through the library's solver.
    let mut e = Scheme::by_name("euler")?.solver(&p, t0, &[y0])?;
    let mut slope = [0.0];
    p.rhs(t0, &[y0], &mut slope);
    e.step(&p, h)?;
    let euler = EulerStep {
        slope: slope[0],
        y: e.y()[0],
    };
    // RK4 through the generic loop with tracing on, so the stages are the ones the solver really used.
    let mut rk = ExplicitRk::new(schemes::rk4::TABLEAU, 1)?.with_trace();
    Method::<zoo::Logistic>::reset(&mut rk, &p, t0, &[y0])?;
    rk.step(&p, h)?;
    let k = |i: usize| rk.stage_slope(i)[0];
    let st = |i: usize| rk.stage_state(i).map_or(f64::NAN, |s| s[0]);
    let tab = rk.tableau();
    let weighted: f64 = (0..4).map(|i| tab.b[i] * k(i)).sum();
    let rk4 = Rk4Step {
        k1: k(0),
        y1: st(1),
        k2: k(1),
        y2: st(2),
        k3: k(2),
        y3: st(3),
        k4: k(3),
        weighted_slope: weighted,
        y: Method::<zoo::Logistic>::y(&rk)[0],
    };
    let slides = if h == 0.5 && y0 == 10.0 {
        let computed = [rk4.k1, rk4.y1, rk4.k2, rk4.y2, rk4.k3, rk4.y3, rk4.k4];
        SLIDES
            .iter()
            .zip(computed)
            .map(|(&(name, printed), c)| SlideValue {
                name: name.into(),
                printed: printed.into(),
                computed: c,
                differs: fmt::differs_from_printed(c, printed),
            })
            .collect()
    } else {
        Vec::new()
    };
    let lo = |name: &str| -> crate::Result<f64> {
        let Scheme::ExplicitRk(t) = Scheme::by_name(name)? else {
            unreachable!("{name} is a Runge-Kutta scheme")
        };
        Ok(real_interval(|z| rk_stability_function(&t, z))
            .lo
            .unwrap_or(f64::NEG_INFINITY))
    };
    let (euler_lo, rk4_lo) = (lo("euler")?, lo("rk4")?);
    let fprime_k = p.r - 2.0 * p.a * p.capacity();
    let steady_state = cfg
        .chart_steps
        .iter()
        .map(|&h| {
            let hl = h * fprime_k;
            SteadyState {
                h,
                h_lambda: hl,
                euler_stable: hl >= euler_lo,
                rk4_stable: hl >= rk4_lo,
            }
        })
        .collect();
    let n = 200;
    let analytic = (0..=n)
        .map(|i| {
            let t = t0 + (cfg.t_end - t0) * i as f64 / n as f64;
            Sample {
                t,
                y: p.solution(t0, y0, t),
            }
        })
        .collect();
    let mut curves = Vec::new();
    for &hc in &cfg.chart_steps {
        for name in ["euler", "rk4"] {
            curves.push(trajectory(&p, name, hc, t0, y0, cfg.t_end)?);
        }
    }
    Ok(LogisticData {
        h,
        t0,
        y0,
        r: p.r,
        a: p.a,
        capacity: p.capacity(),
        exact: p.solution(t0, y0, t0 + h),
        euler,
        rk4,
        slides,
        euler_real_interval_lo: euler_lo,
        rk4_real_interval_lo: rk4_lo,
        steady_state,
        t_end: cfg.t_end,
        analytic,
        curves,
    })
}

/// The table printed by `stepwise example logistic`, with a flag where the slides' value is off.
pub fn table(d: &LogisticData) -> String {
    let mut out = format!(
        "dy/dt = {}y - {}y^2, y0 = {}, dt = {}  (K = r/a = {})\n\n",
        d.r,
        d.a,
        d.y0,
        d.h,
        fmt::sig(d.capacity, 6)
    );
    let slide = |name: &str| d.slides.iter().find(|s| s.name == name);
    let header: Vec<String> = ["quantity", "formula", "computed", "slides", ""]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<(&str, &str, f64)> = vec![
        ("Euler slope", "f(y0)", d.euler.slope),
        ("Euler y(t0+dt)", "y0 + dt*slope", d.euler.y),
        ("k1", "f(y0)", d.rk4.k1),
        ("y1", "y0 + k1*dt/2", d.rk4.y1),
        ("k2", "f(y1)", d.rk4.k2),
        ("y2", "y0 + k2*dt/2", d.rk4.y2),
        ("k3", "f(y2)", d.rk4.k3),
        ("y3", "y0 + k3*dt", d.rk4.y3),
        ("k4", "f(y3)", d.rk4.k4),
        ("weighted slope", "(k1+2k2+2k3+k4)/6", d.rk4.weighted_slope),
        ("RK4 y(t0+dt)", "y0 + dt*weighted", d.rk4.y),
        (
            "analytic y(t0+dt)",
            "K y0 e^(r dt)/(K + y0(e^(r dt)-1))",
            d.exact,
        ),
    ];
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|(q, f, v)| {
            let s = slide(q);
            vec![
                q.to_string(),
                f.to_string(),
                fmt::sig(*v, 7),
                s.map_or(String::new(), |s| s.printed.clone()),
                match s {
                    Some(s) if s.differs => format!("<- differs: the slides print {}", s.printed),
                    _ => String::new(),
                },
            ]
        })
        .collect();
    out.push_str(&crate::output::aligned_table(&header, &body));
    let flags = d.flags();
    if !d.slides.is_empty() {
        out.push('\n');
        if flags.is_empty() {
            out.push_str(
                "Every printed slide value agrees to within one unit in its last digit.\n",
            );
        } else {
            for f in flags {
                out.push_str(&format!(
                    "note: the slides print {} = {}, but it is {} (more than one unit in the last printed digit off)\n",
                    f.name,
                    f.printed,
                    fmt::sig(f.computed, 6)
                ));
            }
        }
        out.push_str(
            "note: the slides write \"k4 = dy/dt at y2\"; their own formula evaluates it at y3 = 141.0, as RK4 does.\n",
        );
    }
    out
}

/// The caption of the chart: what happens at h = 0.5 near the steady state.
pub fn caption(d: &LogisticData) -> String {
    let mut s = format!(
        "Euler and RK4 against the analytic solution of dy/dt = {}y − {}y², y(0) = {}, over [0, {}]. Near the \
         steady state K = r/a = {} the linearisation is y′ ≈ λ(y − K) with λ = f′(K) = r − 2aK = −{}. ",
        d.r,
        d.a,
        d.y0,
        d.t_end,
        fmt::sig(d.capacity, 6),
        d.r
    );
    for ss in &d.steady_state {
        s.push_str(&format!(
            "At h = {} we get hλ = {}: {} Euler's real stability interval [{}, 0] and {} RK4's [{}, 0]. ",
            ss.h,
            fmt::sig(ss.h_lambda, 4),
            if ss.euler_stable { "inside" } else { "outside" },
            fmt::sig(d.euler_real_interval_lo, 4),
            if ss.rk4_stable { "inside" } else { "outside" },
            fmt::sig(d.rk4_real_interval_lo, 4),
        ));
    }
    s.push_str(
        "Outside the interval a perturbation of K is amplified by every step instead of damped, so K cannot \
         be the end state of the iteration. In this run: ",
    );
    let parts: Vec<String> = d
        .curves
        .iter()
        .map(|c| format!("{} at h = {} {}", display_name(&c.scheme), c.h, c.outcome))
        .collect();
    s.push_str(&parts.join("; "));
    s.push('.');
    s
}

fn display_name(scheme: &str) -> String {
    match scheme {
        "euler" => "Euler".into(),
        "rk4" => "RK4".into(),
        s => s.into(),
    }
}

/// The trajectories chart (never calls a solver).
pub fn chart(d: &LogisticData) -> Chart {
    let ymax = 1.6 * d.capacity;
    let mut c = Chart::new(
        format!(
            "dy/dt = {}y − {}y², y(0) = {}: Euler and RK4 against the analytic solution",
            d.r, d.a, d.y0
        ),
        Axis::linear("time t", d.t0, d.t_end),
        Axis::linear("y", -0.1 * ymax, ymax),
    );
    c.items.push(Item::dashed(
        vec![(d.t0, d.capacity), (d.t_end, d.capacity)],
        Color::GREY,
        2,
    ));
    c.items.push(Item::text(
        (d.t0, d.capacity),
        (8, -24),
        format!("K = {}", fmt::sig(d.capacity, 4)),
        Color::GREY,
    ));
    // The analytic curve is drawn last and dashed: RK4 at h = 0.1 coincides with it, and both stay visible.
    let analytic = Item::Line {
        points: d.analytic.iter().map(|s| (s.t, s.y)).collect(),
        color: Color::BLACK,
        width: 2,
        stroke: crate::render::plot::Stroke::Dashed,
        marker: 0,
        label: Some("analytic".into()),
    };
    for (i, cv) in d.curves.iter().enumerate() {
        let mut label = format!("{} h = {}", display_name(&cv.scheme), cv.h);
        if cv.h >= 0.25 {
            label.push_str(&format!(": {}", cv.outcome));
        }
        let pts: Vec<(f64, f64)> = cv.points.iter().map(|s| (s.t, s.y)).collect();
        let off = pts.iter().any(|p| p.1 > ymax || p.1 < -0.1 * ymax);
        if off {
            label.push_str(" (leaves the plot)");
        }
        let mut it = Item::line(pts, color(i), label);
        if cv.h >= 0.25 {
            it = it.with_markers(5);
        }
        c.items.push(it);
    }
    c.items.push(analytic);
    c.notes.push(format!(
        "Near K: hλ = −{}·h. Stable real intervals: Euler [{}, 0], RK4 [{}, 0].",
        d.r,
        fmt::sig(d.euler_real_interval_lo, 4),
        fmt::sig(d.rk4_real_interval_lo, 4)
    ));
    c
}

/// The example as one reproduce figure.
pub fn figures(d: &LogisticData) -> Vec<Figure> {
    vec![Figure {
        stem: "logistic".into(),
        title: "The seed's worked example: Euler and RK4 on the logistic equation".into(),
        caption: caption(d),
        chart: chart(d),
    }]
}

/// The study (see the module docs).
pub struct Logistic;

impl super::Study for Logistic {
    const NAME: &'static str = "logistic";
    type Config = LogisticConfig;
    type Data = LogisticData;

    fn config(size: Size) -> crate::Result<LogisticConfig> {
        Ok(LogisticConfig::for_size(size))
    }

    fn run(cfg: &LogisticConfig, _: &mut dyn FnMut(&str)) -> crate::Result<LogisticData> {
        run(cfg)
    }

    fn figures(d: &LogisticData, _: &str) -> Vec<Figure> {
        figures(d)
    }

    fn table(d: &LogisticData) -> String {
        table(d)
    }
}
