//! One explicit Euler step and one explicit midpoint step drawn as geometric constructions, on the seed's
//! logistic example: the exact curve, the tangent at p(t), the half step, the midpoint slope, the estimate.

use super::Figure;
use crate::fmt;
use crate::render::plot::{Axis, Chart, Color, Item, color};
use serde::Serialize;
use stepwise_ode::solver::{ExplicitRk, Method, Stepper};
use stepwise_ode::{Problem, schemes, zoo};

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstructionConfig {
    /// Start time.
    pub t0: f64,
    /// Start value.
    pub y0: f64,
    /// Step.
    pub h: f64,
}

impl ConstructionConfig {
    /// The seed's worked example: y(0) = 10, Δt = 0.5.
    pub fn seed() -> Self {
        ConstructionConfig {
            t0: 0.0,
            y0: 10.0,
            h: 0.5,
        }
    }
}

/// The numbers of both constructions.
#[derive(Debug, Clone, Serialize)]
pub struct ConstructionData {
    /// Start time.
    pub t0: f64,
    /// Start value p(t).
    pub y0: f64,
    /// Step.
    pub h: f64,
    /// Slope F(p(t), t).
    pub slope0: f64,
    /// Euler's estimate p(t) + hF.
    pub euler: f64,
    /// The half step p(t) + (h/2)F.
    pub half_step: f64,
    /// The midpoint slope k = F(p(t) + (h/2)F, t + h/2).
    pub midpoint_slope: f64,
    /// The midpoint estimate p(t) + hk.
    pub midpoint: f64,
    /// Exact p(t + h).
    pub exact: f64,
    /// The exact curve over [t, t + h].
    pub curve: Vec<[f64; 2]>,
}

/// Computes both constructions through the library's Runge–Kutta loop (stages traced).
pub fn run(cfg: &ConstructionConfig) -> crate::Result<ConstructionData> {
    let p = zoo::Logistic::SEED;
    let (t0, y0, h) = (cfg.t0, cfg.y0, cfg.h);
    let mut e = ExplicitRk::new(schemes::euler::TABLEAU, 1)?.with_trace();
    Method::<zoo::Logistic>::reset(&mut e, &p, t0, &[y0])?;
    e.step(&p, h)?;
    let mut m = ExplicitRk::new(schemes::midpoint::TABLEAU, 1)?.with_trace();
    Method::<zoo::Logistic>::reset(&mut m, &p, t0, &[y0])?;
    m.step(&p, h)?;
    let curve = (0..=100)
        .map(|i| {
            let t = t0 + h * 1.1 * i as f64 / 100.0;
            let mut o = [0.0];
            p.exact(t0, &[y0], t, &mut o);
            [t, o[0]]
        })
        .collect();
    Ok(ConstructionData {
        t0,
        y0,
        h,
        slope0: e.stage_slope(0)[0],
        euler: Method::<zoo::Logistic>::y(&e)[0],
        half_step: m.stage_state(1).map_or(f64::NAN, |s| s[0]),
        midpoint_slope: m.stage_slope(1)[0],
        midpoint: Method::<zoo::Logistic>::y(&m)[0],
        exact: p.solution(t0, y0, t0 + h),
        curve,
    })
}

fn base(d: &ConstructionData, title: &str) -> Chart {
    let ymax = d.curve.iter().fold(d.exact, |m, c| m.max(c[1])) * 1.1;
    let mut c = Chart::new(
        title,
        Axis::linear("time t", d.t0 - 0.05 * d.h, d.t0 + 1.15 * d.h),
        Axis::linear("p", 0.0, ymax),
    );
    c.items.push(Item::line(
        d.curve.iter().map(|p| (p[0], p[1])).collect(),
        Color::BLACK,
        "exact p(t) of dp/dt = 6p − 0.007p²",
    ));
    for (t, name) in [(d.t0, "t"), (d.t0 + d.h, "t + h")] {
        c.items.push(Item::dashed(
            vec![(t, 0.0), (t, ymax)],
            Color::LIGHT_GREY,
            1,
        ));
        c.items
            .push(Item::text((t, ymax), (6, 4), name, Color::GREY));
    }
    c
}

fn point(at: (f64, f64), col: Color, label: String) -> Item {
    Item::Line {
        points: vec![at],
        color: col,
        width: 1,
        stroke: crate::render::plot::Stroke::None,
        marker: 7,
        label: Some(label),
    }
}

/// The Euler construction (never calls a solver).
pub fn euler_chart(d: &ConstructionData) -> Chart {
    let mut c = base(
        d,
        "One explicit Euler step: follow the tangent at p(t) for a time h",
    );
    let t1 = d.t0 + d.h;
    c.items.push(Item::Arrow {
        from: (d.t0, d.y0),
        to: (t1, d.euler),
        color: color(0),
        width: 3,
        head: 16.0,
    });
    c.items.push(Item::Line {
        points: vec![],
        color: color(0),
        width: 3,
        stroke: crate::render::plot::Stroke::Solid,
        marker: 0,
        label: Some(format!(
            "tangent, slope F(p(t), t) = {}",
            fmt::sig(d.slope0, 4)
        )),
    });
    c.items.push(point(
        (d.t0, d.y0),
        Color::BLACK,
        format!("p(t) = {}", fmt::sig(d.y0, 4)),
    ));
    c.items.push(point(
        (t1, d.euler),
        color(0),
        format!("estimate p(t) + hF = {}", fmt::sig(d.euler, 5)),
    ));
    c.items.push(point(
        (t1, d.exact),
        color(1),
        format!("exact p(t + h) = {}", fmt::sig(d.exact, 5)),
    ));
    c.items.push(Item::text(
        (t1, d.euler),
        (10, -4),
        "p(t) + hF(p(t), t)",
        color(0),
    ));
    c.notes.push(format!(
        "h = {}; local error {}",
        d.h,
        fmt::sig(d.exact - d.euler, 4)
    ));
    c
}

/// The midpoint construction (never calls a solver).
pub fn midpoint_chart(d: &ConstructionData) -> Chart {
    let mut c = base(
        d,
        "One explicit midpoint step: the slope at the half step, used from p(t)",
    );
    let (tm, t1) = (d.t0 + 0.5 * d.h, d.t0 + d.h);
    c.items.push(Item::Arrow {
        from: (d.t0, d.y0),
        to: (tm, d.half_step),
        color: color(0),
        width: 2,
        head: 12.0,
    });
    c.items.push(Item::Line {
        points: vec![],
        color: color(0),
        width: 2,
        stroke: crate::render::plot::Stroke::Solid,
        marker: 0,
        label: Some(format!(
            "half step along F(p(t), t) = {}",
            fmt::sig(d.slope0, 4)
        )),
    });
    // The slope k drawn through the half-step point, as a short dashed segment.
    let dt = 0.18 * d.h;
    c.items.push(Item::Line {
        points: vec![
            (tm - dt, d.half_step - dt * d.midpoint_slope),
            (tm + dt, d.half_step + dt * d.midpoint_slope),
        ],
        color: color(2),
        width: 3,
        stroke: crate::render::plot::Stroke::Dashed,
        marker: 0,
        label: Some(format!(
            "slope k there: k = {}",
            fmt::sig(d.midpoint_slope, 5)
        )),
    });
    c.items.push(Item::Arrow {
        from: (d.t0, d.y0),
        to: (t1, d.midpoint),
        color: color(2),
        width: 3,
        head: 16.0,
    });
    c.items.push(point(
        (d.t0, d.y0),
        Color::BLACK,
        format!("p(t) = {}", fmt::sig(d.y0, 4)),
    ));
    c.items.push(point(
        (tm, d.half_step),
        color(0),
        format!("p(t) + (h/2)F = {}", fmt::sig(d.half_step, 5)),
    ));
    c.items.push(point(
        (t1, d.midpoint),
        color(2),
        format!("estimate p(t) + hk = {}", fmt::sig(d.midpoint, 5)),
    ));
    c.items.push(point(
        (t1, d.exact),
        color(1),
        format!("exact p(t + h) = {}", fmt::sig(d.exact, 5)),
    ));
    c.notes.push(format!(
        "h = {}; local error {}",
        d.h,
        fmt::sig(d.exact - d.midpoint, 4)
    ));
    c
}

/// Both constructions as reproduce figures.
pub fn figures(d: &ConstructionData) -> Vec<Figure> {
    vec![
        Figure {
            stem: "construction-euler".into(),
            title: "One Euler step, drawn".into(),
            caption: format!(
                "From p(t) = {} the explicit Euler step follows the tangent, slope F(p(t), t) = {}, for h = {}: \
                 p(t) + hF = {}, while the exact solution reaches {}. The curve bends upwards away from the \
                 tangent, which is the O(h²) local error.",
                fmt::sig(d.y0, 4),
                fmt::sig(d.slope0, 4),
                d.h,
                fmt::sig(d.euler, 5),
                fmt::sig(d.exact, 5)
            ),
            chart: euler_chart(d),
        },
        Figure {
            stem: "construction-midpoint".into(),
            title: "One midpoint step, drawn".into(),
            caption: format!(
                "The explicit midpoint step goes half a step along the tangent to p(t) + (h/2)F = {}, evaluates \
                 the slope there, k = {}, and then takes the whole step from p(t) with that slope: p(t) + hk = {} \
                 (exact {}). One more evaluation of F buys an O(h³) local error.",
                fmt::sig(d.half_step, 5),
                fmt::sig(d.midpoint_slope, 5),
                fmt::sig(d.midpoint, 5),
                fmt::sig(d.exact, 5)
            ),
            chart: midpoint_chart(d),
        },
    ]
}

/// The study (see the module docs).
pub struct Constructions;

impl super::Study for Constructions {
    const NAME: &'static str = "constructions";
    type Config = ConstructionConfig;
    type Data = ConstructionData;

    /// The lecture's construction at every size (it is one step).
    fn config(_: crate::study::Size) -> crate::Result<ConstructionConfig> {
        Ok(ConstructionConfig::seed())
    }

    fn run(cfg: &ConstructionConfig, _: &mut dyn FnMut(&str)) -> crate::Result<ConstructionData> {
        run(cfg)
    }

    fn figures(d: &ConstructionData, _: &str) -> Vec<Figure> {
        figures(d)
    }

    fn table(d: &ConstructionData) -> String {
        table(d)
    }
}

/// The constructions' quantities, one per line.
pub fn table(d: &ConstructionData) -> String {
    let header: Vec<String> = ["quantity", "value"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<Vec<String>> = [
        ("p(t)", d.y0),
        ("h", d.h),
        ("slope F(p(t), t)", d.slope0),
        ("Euler p(t) + hF", d.euler),
        ("half step p(t) + (h/2)F", d.half_step),
        ("midpoint slope k", d.midpoint_slope),
        ("midpoint p(t) + hk", d.midpoint),
        ("exact p(t + h)", d.exact),
    ]
    .iter()
    .map(|(n, v)| vec![n.to_string(), crate::fmt::sig(*v, 7)])
    .collect();
    format!(
        "one step from t = {}\n{}",
        crate::fmt::sig(d.t0, 4),
        crate::output::aligned_table(&header, &rows)
    )
}
