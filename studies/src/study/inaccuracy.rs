//! The seed's inaccuracy problem: a particle in the circular velocity field v(p) = (p₂, −p₁) follows the
//! unit circle; explicit Euler spirals outwards at every step size, since each step multiplies the radius
//! by √(1 + h²). Only the limit h → 0 converges to the circle.

use super::{Figure, Size};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Color, Item, color};
use serde::Serialize;
use stepwise_ode::{FixedOptions, Scheme, solve_fixed, zoo};

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct InaccuracyConfig {
    /// The small and the large step.
    pub steps: Vec<f64>,
    /// How long to follow the particle (one turn is 2π).
    pub t_end: f64,
    /// Arrows per side of the velocity-field grid.
    pub field_grid: usize,
}

impl InaccuracyConfig {
    /// One turn at h = 0.05 and h = 0.4 (the same at both sizes: it is cheap).
    pub fn for_size(_size: Size) -> Self {
        InaccuracyConfig {
            steps: vec![0.05, 0.4],
            t_end: 2.0 * std::f64::consts::PI,
            field_grid: 13,
        }
    }
}

/// One Euler trajectory.
#[derive(Debug, Clone, Serialize)]
pub struct Spiral {
    /// Step size.
    pub h: f64,
    /// Positions [p₁, p₂] after each step.
    pub points: Vec<[f64; 2]>,
    /// Radius at the end.
    pub final_radius: f64,
    /// The predicted radius (1 + h²)^(n/2) after n steps.
    pub predicted_radius: f64,
}

/// Everything the study computes.
#[derive(Debug, Clone, Serialize)]
pub struct InaccuracyData {
    /// End time.
    pub t_end: f64,
    /// Start position (on the unit circle).
    pub start: [f64; 2],
    /// Euler trajectories, small step first.
    pub euler: Vec<Spiral>,
    /// Field arrows: [p₁, p₂, v₁, v₂].
    pub field: Vec<[f64; 4]>,
}

/// Runs the study.
pub fn run(cfg: &InaccuracyConfig) -> crate::Result<InaccuracyData> {
    let p = zoo::Harmonic { omega: 1.0 };
    let y0 = [1.0, 0.0];
    let euler = Scheme::by_name("euler")?;
    let mut out = Vec::new();
    for &h in &cfg.steps {
        let tr = solve_fixed(&p, &euler, 0.0, &y0, &FixedOptions::new(h, cfg.t_end)?)?;
        let points: Vec<[f64; 2]> = (0..tr.len())
            .map(|i| [tr.state(i)[0], tr.state(i)[1]])
            .collect();
        let last = tr.last();
        // The last step may be shortened to land on t_end: multiply its own factor.
        let hs: Vec<f64> = tr.t.windows(2).map(|w| w[1] - w[0]).collect();
        let predicted = hs.iter().map(|h| (1.0 + h * h).sqrt()).product();
        out.push(Spiral {
            h,
            points,
            final_radius: last[0].hypot(last[1]),
            predicted_radius: predicted,
        });
    }
    let n = cfg.field_grid.max(2);
    let mut field = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let x = -2.4 + 4.8 * i as f64 / (n - 1) as f64;
            let y = -2.4 + 4.8 * j as f64 / (n - 1) as f64;
            field.push([x, y, y, -x]);
        }
    }
    Ok(InaccuracyData {
        t_end: cfg.t_end,
        start: y0,
        euler: out,
        field,
    })
}

/// The chart (never calls a solver).
pub fn chart(d: &InaccuracyData) -> Chart {
    let mut c = Chart::new(
        "Inaccuracy: Euler in a circular velocity field",
        Axis::linear("position p₁", -3.0, 3.0),
        Axis::linear("position p₂", -3.0, 3.0),
    );
    c.equal_aspect = true;
    for f in &d.field {
        let s = 0.12;
        c.items.push(Item::Arrow {
            from: (f[0], f[1]),
            to: (f[0] + s * f[2], f[1] + s * f[3]),
            color: Color::LIGHT_GREY,
            width: 1,
            head: 7.0,
        });
    }
    // The field's legend entry, drawn as a grey line.
    c.items.push(Item::Line {
        points: vec![],
        color: Color::LIGHT_GREY,
        width: 2,
        stroke: crate::render::plot::Stroke::Solid,
        marker: 0,
        label: Some("velocity field v(p) = (p₂, −p₁)".into()),
    });
    let circle: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / 200.0;
            (a.cos(), a.sin())
        })
        .collect();
    c.items.push(Item::line(
        circle,
        Color::BLACK,
        "ideal trajectory (h → 0): the unit circle",
    ));
    for (i, s) in d.euler.iter().enumerate() {
        let word = if i == 0 { "small" } else { "large" };
        let pts: Vec<(f64, f64)> = s.points.iter().map(|p| (p[0], p[1])).collect();
        let mut it = Item::line(
            pts,
            color(i),
            format!(
                "Euler, {word} step h = {}: radius {} after one turn",
                s.h,
                fmt::sig(s.final_radius, 3)
            ),
        );
        if s.h >= 0.2 {
            it = it.with_markers(4);
        }
        c.items.push(it);
    }
    c.items.push(Item::Line {
        points: vec![(d.start[0], d.start[1])],
        color: Color::BLACK,
        width: 1,
        stroke: crate::render::plot::Stroke::None,
        marker: 7,
        label: Some("particle at t = 0".into()),
    });
    c
}

/// The study as reproduce figures.
pub fn figures(d: &InaccuracyData) -> Vec<Figure> {
    let radii: Vec<String> = d
        .euler
        .iter()
        .map(|s| format!("{} at h = {}", fmt::sig(s.final_radius, 3), s.h))
        .collect();
    vec![Figure {
        stem: "inaccuracy".into(),
        title: "The inaccuracy problem".into(),
        caption: format!(
            "A particle in the circular velocity field p′ = (p₂, −p₁) moves on the unit circle (black). Every \
             explicit Euler step follows the tangent and multiplies the radius by √(1 + h²), so Euler spirals \
             out at every step size: after one turn the radius is {}. The slides call the small-step trajectory \
             \"convergent\", but it also spirals out; convergence is the statement that the spiral approaches \
             the circle as h → 0 (the radius after a turn tends to 1 like e^(πh)), not a property of one run.",
            radii.join(" and ")
        ),
        chart: chart(d),
    }]
}

/// The study (see the module docs).
pub struct Inaccuracy;

impl super::Study for Inaccuracy {
    const NAME: &'static str = "inaccuracy";
    type Config = InaccuracyConfig;
    type Data = InaccuracyData;

    fn config(size: Size) -> crate::Result<InaccuracyConfig> {
        Ok(InaccuracyConfig::for_size(size))
    }

    fn run(cfg: &InaccuracyConfig, _: &mut dyn FnMut(&str)) -> crate::Result<InaccuracyData> {
        run(cfg)
    }

    fn figures(d: &InaccuracyData, _: &str) -> Vec<Figure> {
        figures(d)
    }

    fn table(d: &InaccuracyData) -> String {
        table(d)
    }
}

/// Each Euler spiral's step, step count, and final radius beside the predicted (1 + h²)^(n/2).
pub fn table(d: &InaccuracyData) -> String {
    let header: Vec<String> = ["h", "steps", "final radius", "predicted (1 + h²)^(n/2)"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<Vec<String>> = d
        .euler
        .iter()
        .map(|s| {
            vec![
                crate::fmt::sig(s.h, 4),
                (s.points.len().saturating_sub(1)).to_string(),
                crate::fmt::sig(s.final_radius, 6),
                crate::fmt::sig(s.predicted_radius, 6),
            ]
        })
        .collect();
    format!(
        "explicit Euler on the unit circle, t in [0, {}] (exact radius 1)\n{}",
        crate::fmt::sig(d.t_end, 4),
        crate::output::aligned_table(&header, &rows)
    )
}
