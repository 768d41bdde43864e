//! The seed's instability problem: p′ = −10p with explicit Euler. The step multiplies p by 1 + hλ = 1 − 10h:
//! monotone decay for h < 1/|λ| = 0.1, decaying oscillation for 0.1 < h < 2/|λ| = 0.2, and growing
//! oscillation (divergence) past 0.2.

use super::{Figure, Size};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Color, Item, color};
use serde::Serialize;
use stepwise_ode::{FixedOptions, Problem, Scheme, integrate_fixed, zoo};

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct InstabilityConfig {
    /// λ of p′ = λp.
    pub lambda: f64,
    /// The step sizes shown.
    pub steps: Vec<f64>,
    /// End time.
    pub t_end: f64,
    /// The stiff comparison's step as a multiple of the explicit limit 2/|λ|.
    pub stiff_multiple: f64,
    /// Steps of the stiff comparison.
    pub stiff_steps: usize,
}

impl InstabilityConfig {
    /// λ = −10 at h = 0.05, 0.15 and 0.25 over [0, 1.5], and the stiff comparison at 100 × 2/|λ| = 20
    /// over five steps (cheap at both sizes).
    pub fn for_size(_size: Size) -> Self {
        InstabilityConfig {
            lambda: -10.0,
            steps: vec![0.05, 0.15, 0.25],
            t_end: 1.5,
            stiff_multiple: 100.0,
            stiff_steps: 5,
        }
    }
}

/// Explicit and implicit Euler at a step far beyond the explicit stability limit.
#[derive(Debug, Clone, Serialize)]
pub struct StiffComparison {
    /// Step size.
    pub h: f64,
    /// The explicit limit 2/|λ|.
    pub explicit_limit: f64,
    /// h / (2/|λ|).
    pub multiple: f64,
    /// Explicit Euler (factor 1 + hλ).
    pub explicit: Run,
    /// Implicit (backward) Euler (factor 1/(1 − hλ)).
    pub implicit: Run,
    /// Every implicit iterate positive and smaller than the one before.
    pub implicit_monotone: bool,
    /// |p| of the explicit iterates grows every step.
    pub explicit_diverges: bool,
}

/// One Euler run.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    /// Step size.
    pub h: f64,
    /// The amplification factor 1 + hλ.
    pub factor: f64,
    /// "converges", "oscillates" or "diverges".
    pub behaviour: String,
    /// Times.
    pub t: Vec<f64>,
    /// Values.
    pub p: Vec<f64>,
}

/// Everything the study computes.
#[derive(Debug, Clone, Serialize)]
pub struct InstabilityData {
    /// λ.
    pub lambda: f64,
    /// 1/|λ|: past it the iterates alternate in sign.
    pub oscillation_threshold: f64,
    /// 2/|λ|: past it they grow.
    pub divergence_threshold: f64,
    /// The runs.
    pub runs: Vec<Run>,
    /// The exact solution sampled.
    pub exact: Vec<[f64; 2]>,
    /// Explicit against implicit Euler at a multiple of the explicit limit.
    pub stiff: StiffComparison,
}

/// One fixed-step run of `scheme` on p′ = λp, p(0) = 1, with its amplification factor.
fn euler_run(p: &zoo::Decay, scheme: &str, h: f64, t_end: f64, factor: f64) -> crate::Result<Run> {
    let s = Scheme::by_name(scheme)?;
    let mut solver = s.solver(p, 0.0, &[1.0])?;
    let (mut t, mut v) = (Vec::new(), Vec::new());
    integrate_fixed(
        p,
        solver.as_mut(),
        &FixedOptions::new(h, t_end)?,
        |tt, y| {
            t.push(tt);
            v.push(y[0]);
        },
    )?;
    let behaviour = if factor.abs() > 1.0 {
        "diverges"
    } else if factor < 0.0 {
        "oscillates"
    } else {
        "converges"
    };
    Ok(Run {
        h,
        factor,
        behaviour: behaviour.into(),
        t,
        p: v,
    })
}

/// Runs the study.
pub fn run(cfg: &InstabilityConfig) -> crate::Result<InstabilityData> {
    let p = zoo::Decay { lambda: cfg.lambda };
    let mut runs = Vec::new();
    for &h in &cfg.steps {
        runs.push(euler_run(&p, "euler", h, cfg.t_end, 1.0 + h * cfg.lambda)?);
    }
    let limit = 2.0 / cfg.lambda.abs();
    let hs = cfg.stiff_multiple * limit;
    let span = hs * cfg.stiff_steps as f64;
    let explicit = euler_run(&p, "euler", hs, span, 1.0 + hs * cfg.lambda)?;
    let implicit = euler_run(
        &p,
        "implicit-euler",
        hs,
        span,
        1.0 / (1.0 - hs * cfg.lambda),
    )?;
    let stiff = StiffComparison {
        h: hs,
        explicit_limit: limit,
        multiple: cfg.stiff_multiple,
        implicit_monotone: implicit.p.iter().all(|v| *v > 0.0)
            && implicit.p.windows(2).all(|w| w[1] < w[0]),
        explicit_diverges: explicit.p.windows(2).all(|w| w[1].abs() > w[0].abs()),
        explicit,
        implicit,
    };
    let exact = (0..=300)
        .map(|i| {
            let t = cfg.t_end * i as f64 / 300.0;
            let mut o = [0.0];
            p.exact(0.0, &[1.0], t, &mut o);
            [t, o[0]]
        })
        .collect();
    Ok(InstabilityData {
        lambda: cfg.lambda,
        oscillation_threshold: 1.0 / cfg.lambda.abs(),
        divergence_threshold: 2.0 / cfg.lambda.abs(),
        runs,
        exact,
        stiff,
    })
}

/// Explicit against implicit Euler at the stiff step, |p| on a log axis (never calls a solver).
pub fn stiff_chart(d: &InstabilityData) -> Chart {
    let s = &d.stiff;
    let all = s.explicit.p.iter().chain(&s.implicit.p).map(|v| v.abs());
    let (lo, hi) =
        crate::render::plot::finite_range(all.filter(|v| *v > 0.0)).unwrap_or((1e-12, 1e12));
    let span = s.implicit.t.last().copied().unwrap_or(1.0);
    let mut c = Chart::new(
        format!(
            "p′ = {}p at h = {} = {} × the explicit limit 2/|λ|",
            d.lambda,
            fmt::sig(s.h, 4),
            fmt::sig(s.multiple, 4)
        ),
        Axis::linear("time t", 0.0, span),
        Axis::log("|p| (log scale)", lo, hi),
    );
    // The exact solution falls below the axis within a few time units; sample it densely there.
    let bottom = c.y.lo;
    let t_gone = (bottom.ln() / d.lambda).min(span);
    c.items.push(Item::line(
        (0..=200)
            .map(|i| {
                let t = t_gone * i as f64 / 200.0;
                (t, (d.lambda * t).exp())
            })
            .collect(),
        Color::BLACK,
        "exact e^(λt)",
    ));
    for (i, (r, name, what)) in [
        (
            &s.explicit,
            "explicit Euler",
            format!(
                "R = 1 + hλ = {}: |p| × {} per step, sign alternating",
                fmt::sig(s.explicit.factor, 4),
                fmt::sig(s.explicit.factor.abs(), 4)
            ),
        ),
        (
            &s.implicit,
            "implicit Euler",
            format!(
                "R = 1/(1 − hλ) = {}: {}",
                fmt::sig(s.implicit.factor, 4),
                if s.implicit_monotone {
                    "positive, decays monotonically"
                } else {
                    "not monotone"
                }
            ),
        ),
    ]
    .into_iter()
    .enumerate()
    {
        c.items.push(
            Item::line(
                r.t.iter().zip(&r.p).map(|(t, p)| (*t, p.abs())).collect(),
                color(i + 1),
                format!("{name}, h = {}: {what}", fmt::sig(r.h, 4)),
            )
            .with_markers(6),
        );
    }
    c.notes.push(format!(
        "Explicit Euler is stable only for h ≤ 2/|λ| = {}; implicit Euler for every h > 0.",
        fmt::sig(s.explicit_limit, 3)
    ));
    c
}

/// The trajectories.
pub fn trajectories_chart(d: &InstabilityData) -> Chart {
    let mut c = Chart::new(
        format!("Instability: Euler on p′ = {}p", d.lambda),
        Axis::linear("time t", 0.0, d.exact.last().map_or(1.0, |e| e[0])),
        Axis::linear("p", -4.0, 4.0),
    );
    c.items.push(Item::line(
        d.exact.iter().map(|e| (e[0], e[1])).collect(),
        Color::BLACK,
        "exact e^(λt)",
    ));
    for (i, r) in d.runs.iter().enumerate() {
        c.items.push(
            Item::line(
                r.t.iter().copied().zip(r.p.iter().copied()).collect(),
                color(i),
                format!(
                    "h = {}: factor 1 + hλ = {}, {}",
                    r.h,
                    fmt::sig(r.factor, 3),
                    r.behaviour
                ),
            )
            .with_markers(5),
        );
    }
    c.notes.push(format!(
        "Oscillates past h = 1/|λ| = {}, diverges past h = 2/|λ| = {}.",
        fmt::sig(d.oscillation_threshold, 3),
        fmt::sig(d.divergence_threshold, 3)
    ));
    c
}

/// The amplification factor against h with both thresholds marked.
pub fn factor_chart(d: &InstabilityData) -> Chart {
    let hmax = 1.5 * d.divergence_threshold;
    let mut c = Chart::new(
        "Euler's amplification factor R = 1 + hλ",
        Axis::linear("step size h", 0.0, hmax),
        Axis::linear("R = p(n+1) / p(n)", -2.0, 1.2),
    );
    c.items.push(Item::line(
        vec![(0.0, 1.0), (hmax, 1.0 + hmax * d.lambda)],
        Color::BLACK,
        "R(h) = 1 + hλ",
    ));
    c.items.push(Item::dashed(
        vec![(0.0, -1.0), (hmax, -1.0)],
        Color::GREY,
        2,
    ));
    c.items
        .push(Item::dashed(vec![(0.0, 0.0), (hmax, 0.0)], Color::GREY, 1));
    for (x, what) in [
        (d.oscillation_threshold, "oscillation"),
        (d.divergence_threshold, "divergence"),
    ] {
        c.items
            .push(Item::dashed(vec![(x, -2.0), (x, 1.2)], Color::GREY, 2));
        c.items.push(Item::text(
            (x, 1.2),
            (6, 8),
            format!("{what}: h = {}", fmt::sig(x, 3)),
            Color::BLACK,
        ));
    }
    for (i, r) in d.runs.iter().enumerate() {
        c.items.push(Item::Line {
            points: vec![(r.h, r.factor)],
            color: color(i),
            width: 1,
            stroke: crate::render::plot::Stroke::None,
            marker: 8,
            label: Some(format!(
                "h = {}: R = {}, {}",
                r.h,
                fmt::sig(r.factor, 3),
                r.behaviour
            )),
        });
    }
    c.notes.push("|R| < 1: the error shrinks each step; R < 0: it changes sign each step; |R| > 1: it grows.".into());
    c
}

/// The study as reproduce figures.
pub fn figures(d: &InstabilityData) -> Vec<Figure> {
    let runs: Vec<String> = d
        .runs
        .iter()
        .map(|r| {
            format!(
                "h = {} (factor {}) {}",
                r.h,
                fmt::sig(r.factor, 3),
                r.behaviour
            )
        })
        .collect();
    vec![
        Figure {
            stem: "instability".into(),
            title: "The instability problem".into(),
            caption: format!(
                "Explicit Euler on p′ = {}p, p(0) = 1. Each step multiplies p by 1 + hλ: {}. The exact solution \
                 decays for every h; the diverging run is clipped at |p| = 4.",
                d.lambda,
                runs.join("; ")
            ),
            chart: trajectories_chart(d),
        },
        Figure {
            stem: "instability-factor".into(),
            title: "Thresholds of the instability problem".into(),
            caption: format!(
                "The factor 1 + hλ against h for λ = {}: it crosses 0 at h = 1/|λ| = {} (past it the iterates \
                 alternate in sign) and −1 at h = 2/|λ| = {} (past it they grow without bound). The dots are the \
                 three runs of the previous figure.",
                d.lambda,
                fmt::sig(d.oscillation_threshold, 3),
                fmt::sig(d.divergence_threshold, 3)
            ),
            chart: factor_chart(d),
        },
        Figure {
            stem: "instability-implicit".into(),
            title: "Implicit Euler far beyond the explicit limit".into(),
            caption: format!(
                "The same p′ = {}p at h = {} = {} × 2/|λ|, magnitudes on a log axis. Explicit Euler multiplies p                  by 1 + hλ = {} each step: the sign alternates and |p| reaches {} after {} steps. Implicit                  (backward) Euler solves p(n+1) = p(n) + h·λ·p(n+1), so p(n+1) = p(n)/(1 − hλ) = {}·p(n):                  positive and decreasing at every step (monotone: {}), although {} steps of a solution that                  decays like e^(−10t) are far too coarse to follow it (exact p(h) = {}).",
                d.lambda,
                fmt::sig(d.stiff.h, 4),
                fmt::sig(d.stiff.multiple, 4),
                fmt::sig(d.stiff.explicit.factor, 4),
                fmt::sig(
                    d.stiff.explicit.p.last().copied().unwrap_or(f64::NAN).abs(),
                    3
                ),
                d.stiff.explicit.p.len().saturating_sub(1),
                fmt::sig(d.stiff.implicit.factor, 4),
                if d.stiff.implicit_monotone {
                    "yes"
                } else {
                    "no"
                },
                fmt::sig(d.stiff.h, 4),
                fmt::sig((d.lambda * d.stiff.h).exp(), 3),
            ),
            chart: stiff_chart(d),
        },
    ]
}

/// The study (see the module docs).
pub struct Instability;

impl super::Study for Instability {
    const NAME: &'static str = "instability";
    type Config = InstabilityConfig;
    type Data = InstabilityData;

    fn config(size: Size) -> crate::Result<InstabilityConfig> {
        Ok(InstabilityConfig::for_size(size))
    }

    fn run(cfg: &InstabilityConfig, _: &mut dyn FnMut(&str)) -> crate::Result<InstabilityData> {
        run(cfg)
    }

    fn figures(d: &InstabilityData, _: &str) -> Vec<Figure> {
        figures(d)
    }

    fn table(d: &InstabilityData) -> String {
        table(d)
    }
}

/// Each run's step, amplification factor and behaviour, the thresholds, and the explicit/implicit pair.
pub fn table(d: &InstabilityData) -> String {
    let header: Vec<String> = ["scheme", "h", "factor", "behaviour"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let row = |scheme: &str, r: &Run| {
        vec![
            scheme.to_string(),
            crate::fmt::sig(r.h, 4),
            crate::fmt::sig(r.factor, 4),
            r.behaviour.clone(),
        ]
    };
    let mut rows: Vec<Vec<String>> = d.runs.iter().map(|r| row("euler", r)).collect();
    rows.push(row("euler", &d.stiff.explicit));
    rows.push(row("implicit-euler", &d.stiff.implicit));
    format!(
        "p' = {}p: oscillation past h = 1/|λ| = {}, divergence past h = 2/|λ| = {}\n{}",
        crate::fmt::sig(d.lambda, 4),
        crate::fmt::sig(d.oscillation_threshold, 4),
        crate::fmt::sig(d.divergence_threshold, 4),
        crate::output::aligned_table(&header, &rows)
    )
}
