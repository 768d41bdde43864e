//! The table and the charts, from the data only.

use super::DEFAULT_SCHEMES;
use super::Figure;
use super::data::{Outcome, PointData, SchemeResult, StiffnessData, SystemData};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Item, Stroke, color};

/// The table: one row per system, stiffness and scheme.
pub fn table(d: &StiffnessData) -> String {
    let head: Vec<String> = [
        "system",
        "k (N/m)",
        "omega_max (1/s)",
        "scheme",
        "max stable h (s)",
        "theory h (s)",
        "ratio",
        "outcome",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let o = |v: Option<f64>| v.map_or("-".to_string(), |x| fmt::sig(x, 4));
    let mut rows = Vec::new();
    for s in &d.systems {
        for p in &s.points {
            for r in &p.schemes {
                rows.push(vec![
                    s.system.to_string(),
                    fmt::sig(p.stiffness, 4),
                    fmt::sig(p.omega_max, 4),
                    r.scheme.clone(),
                    o(r.max_stable_h),
                    o(r.theory_h),
                    o(r.ratio),
                    match r.outcome {
                        Outcome::Bisected => "bisected".into(),
                        Outcome::StableAtCap => format!("stable at cap {}", o(r.stable_up_to)),
                        Outcome::UnstableAtFloor => {
                            format!("unstable down to {}", o(r.unstable_at))
                        }
                    },
                ]);
            }
        }
    }
    let mut t = crate::output::aligned_table(&head, &rows);
    t.push_str(&format!("\nstable: {}\n", d.criterion));
    t
}

/// How the legend names a scheme's theoretical bound.
fn bound_name(system: &SystemData, scheme: &str) -> String {
    let damped = system.system == "damped-chain";
    match scheme {
        "symplectic-euler" | "velocity-verlet" => "2/ω_max".into(),
        "rk4" if !damped => "2√2/ω_max".into(),
        "euler" if damped => "minᵢ 2ζᵢ/ωᵢ".into(),
        _ => "|R(hλᵢ)| ≤ 1 on every mode".into(),
    }
}

/// The chart of one system: largest stable step against stiffness, log–log. Measured steps are markers
/// (symplectic Euler's larger, so that velocity Verlet's on the same bound stays visible inside them),
/// theoretical bounds dashed lines in the scheme's colour, one per distinct bound.
pub fn chart(d: &StiffnessData, s: &SystemData) -> Chart {
    let ks: Vec<f64> = s.points.iter().map(|p| p.stiffness).collect();
    let mut ys: Vec<f64> = Vec::new();
    for p in &s.points {
        for r in &p.schemes {
            ys.extend(r.stable_up_to);
            ys.extend(r.theory_h.filter(|t| *t > 0.0));
        }
    }
    let (klo, khi) = crate::render::plot::finite_range(ks.iter().copied()).unwrap_or((1.0, 10.0));
    let (ylo, yhi) = crate::render::plot::finite_range(ys.iter().copied()).unwrap_or((1e-4, 1.0));
    let mut c = Chart::new(
        format!("Largest stable step against stiffness: {}", s.system),
        Axis::log("spring stiffness k (N/m)", klo, khi),
        // Half a decade of room, so that no marker sits on the frame.
        Axis::log("largest stable step h (s)", ylo / 3.0, yhi * 3.0),
    );
    let frame = 1.0 / 60.0;
    if c.y.lo < frame && frame < c.y.hi {
        c.items.push(Item::Line {
            points: vec![(c.x.lo, frame), (c.x.hi, frame)],
            color: crate::render::plot::Color::LIGHT_GREY,
            width: 2,
            stroke: Stroke::Solid,
            marker: 0,
            label: Some("1/60 s (one frame at 60 Hz)".into()),
        });
    }
    let names: Vec<&str> = s
        .points
        .first()
        .map(|p| p.schemes.iter().map(|r| r.scheme.as_str()).collect())
        .unwrap_or_default();
    let mut drawn_bounds: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut markers = Vec::new();
    for (i, name) in names.iter().enumerate() {
        // The same colour for a scheme in every system's chart.
        let col = color(DEFAULT_SCHEMES.iter().position(|n| n == name).unwrap_or(i));
        let of = |p: &PointData| p.schemes.iter().find(|r| r.scheme == *name).cloned();
        let pts = |f: &dyn Fn(&SchemeResult) -> Option<f64>| -> Vec<(f64, f64)> {
            s.points
                .iter()
                .filter_map(|p| of(p).and_then(|r| f(&r)).map(|h| (p.stiffness, h)))
                .collect()
        };
        let measured = pts(&|r| r.max_stable_h);
        let theory = pts(&|r| r.theory_h.filter(|t| *t > 0.0));
        let capped = pts(&|r| {
            (r.outcome == Outcome::StableAtCap)
                .then_some(r.stable_up_to)
                .flatten()
        });
        let floor = s.points.iter().any(|p| {
            of(p).is_some_and(|r| r.outcome == Outcome::UnstableAtFloor && r.theory_h == Some(0.0))
        });
        if !theory.is_empty() && !drawn_bounds.contains(&theory) {
            c.items.push(Item::Line {
                points: theory.clone(),
                color: col,
                width: 2,
                stroke: Stroke::Dashed,
                marker: 0,
                label: Some(format!("bound {}", bound_name(s, name))),
            });
            drawn_bounds.push(theory);
        }
        let dot = |points, r, label| Item::Line {
            points,
            color: col,
            width: 0,
            stroke: Stroke::None,
            marker: r,
            label: Some(label),
        };
        if !measured.is_empty() {
            let r = if *name == "symplectic-euler" { 9 } else { 5 };
            markers.push(dot(measured, r, format!("{name} (measured)")));
        }
        if !capped.is_empty() {
            markers.push(dot(
                capped,
                6,
                format!(
                    "{name}: stable at the cap {}×2/ω_max",
                    fmt::sig(d.implicit_factor, 3)
                ),
            ));
        }
        if floor {
            c.notes.push(format!(
                "{name}: unstable at every h ≥ (2/ω_max)/64 (theory 0)"
            ));
        }
    }
    // Markers on top of every line.
    c.items.extend(markers);
    for sk in &s.skipped {
        c.notes
            .push(format!("{}: not run (damping forces)", sk.scheme));
    }
    c
}

/// The study's figures, one per system.
pub fn figures(d: &StiffnessData) -> Vec<Figure> {
    d.systems
        .iter()
        .map(|s| Figure {
            stem: format!("stiffness-{}", s.system),
            title: format!("Largest stable step against stiffness: {}", s.system),
            caption: format!(
                "{}. For each stiffness, the largest step at which each scheme stays stable ({}), found by \
                 bisection to {} %; dashed lines are the theoretical bounds (2/ω_max for symplectic Euler and \
                 velocity Verlet, 2√2/ω_max for RK4 undamped, minᵢ 2ζᵢ/ωᵢ for Euler when damped).",
                s.description,
                d.criterion,
                fmt::sig(100.0 * d.rel_tol, 3)
            ),
            chart: chart(d, s),
        })
        .collect()
}
