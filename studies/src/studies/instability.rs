//! The seed's instability problem: p′ = −10p with explicit Euler. The step multiplies p by 1 + hλ = 1 − 10h:
//! monotone decay for h < 1/|λ| = 0.1, decaying oscillation for 0.1 < h < 2/|λ| = 0.2, and growing
//! oscillation (divergence) past 0.2.

use super::{Figure, Size};
use crate::fmt;
use crate::plot::{Axis, Chart, Color, Item, color};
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
}

impl InstabilityConfig {
    /// λ = −10 at h = 0.05, 0.15 and 0.25 over [0, 1.5] (cheap at both sizes).
    pub fn for_size(_size: Size) -> Self {
        InstabilityConfig {
            lambda: -10.0,
            steps: vec![0.05, 0.15, 0.25],
            t_end: 1.5,
        }
    }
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
}

/// Runs the study.
pub fn run(cfg: &InstabilityConfig) -> crate::Result<InstabilityData> {
    let p = zoo::Decay { lambda: cfg.lambda };
    let euler = Scheme::by_name("euler")?;
    let mut runs = Vec::new();
    for &h in &cfg.steps {
        let mut s = euler.solver(&p, 0.0, &[1.0])?;
        let (mut t, mut v) = (Vec::new(), Vec::new());
        integrate_fixed(
            &p,
            s.as_mut(),
            &FixedOptions::new(h, cfg.t_end)?,
            |tt, y| {
                t.push(tt);
                v.push(y[0]);
            },
        )?;
        let factor = 1.0 + h * cfg.lambda;
        let behaviour = if factor.abs() > 1.0 {
            "diverges"
        } else if factor < 0.0 {
            "oscillates"
        } else {
            "converges"
        };
        runs.push(Run {
            h,
            factor,
            behaviour: behaviour.into(),
            t,
            p: v,
        });
    }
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
    })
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
            stroke: crate::plot::Stroke::None,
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
    ]
}
