//! Stability regions |R(z)| ≤ 1 of the Runge–Kutta schemes in the complex plane of z = hλ, their stability
//! intervals on the real and imaginary axes, and the Verlet family's interval on the imaginary axis (its
//! amplification on the oscillator q'' = −ω²q, where hλ = ±ihω).

use super::{Figure, Size};
use crate::fmt;
use crate::render::plot::{Axis, Chart, Color, Item, color};
use num_complex::Complex64;
use serde::Serialize;
use stepwise_ode::Scheme;
use stepwise_ode::stability::{
    Interval, imaginary_interval, oscillator_interval, real_interval, rk_stability_function,
    scheme_stability_function,
};

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityConfig {
    /// Scheme names.
    pub schemes: Vec<String>,
    /// Shown range of Re z.
    pub re: (f64, f64),
    /// Shown range of Im z.
    pub im: (f64, f64),
    /// Rows of the region scan (the row spacing is (im.1 − im.0)/rows).
    pub rows: usize,
}

/// The schemes drawn by default: one per distinct stability function, plus two of the Verlet family.
pub const DEFAULT_SCHEMES: &[&str] = &["euler", "midpoint", "rk3", "rk4", "verlet", "yoshida4"];

/// The implicit schemes of the second figure of `stepwise reproduce`, with explicit Euler for contrast.
pub const IMPLICIT_SCHEMES: &[&str] = &[
    "implicit-euler",
    "linear-implicit-euler",
    "implicit-midpoint",
    "trapezoid",
    "euler",
];

/// How far beyond the shown window the regions are scanned: the chart widens one axis for equal units,
/// and unbounded (A-stable) regions must fill whatever is shown; the scan's own edges then fall outside.
const SCAN_PAD: (f64, f64) = (2.5, 1.0);

impl StabilityConfig {
    /// A config at a size; `schemes` defaults to [`DEFAULT_SCHEMES`].
    pub fn for_size(size: Size, schemes: Option<Vec<String>>) -> crate::Result<Self> {
        let schemes =
            schemes.unwrap_or_else(|| DEFAULT_SCHEMES.iter().map(|s| s.to_string()).collect());
        if schemes.is_empty() {
            return Err(crate::Error::arg("--schemes", "name at least one scheme"));
        }
        Ok(StabilityConfig {
            schemes,
            re: (-4.5, 1.5),
            im: (-3.5, 3.5),
            rows: match size {
                Size::Quick => 140,
                Size::Full => 700,
            },
        })
    }
}

/// A stability interval `[lo, hi]`; `None` marks an unbounded end (serialized as `null`).
pub type JsonInterval = [Option<f64>; 2];

fn to_json(i: Interval) -> JsonInterval {
    [i.lo, i.hi]
}

/// One scheme's results.
#[derive(Debug, Clone, Serialize)]
pub struct SchemeStability {
    /// Scheme name.
    pub scheme: String,
    /// `"explicit-runge-kutta"` or `"verlet"`.
    pub family: String,
    /// Stability interval on the real axis of z = hλ; `null` for the Verlet family (whose test equation
    /// is the oscillator, not y′ = λy).
    pub real_interval: Option<JsonInterval>,
    /// Stability interval on the imaginary axis (Im z).
    pub imaginary_interval: JsonInterval,
    /// What the intervals refer to.
    pub model: String,
    /// The region |R(z)| ≤ 1 as polygons of [Re z, Im z], scanned row by row over the shown window padded
    /// by 2.5 in Re and 1 in Im (empty for the Verlet family, which has no scalar R(z)). Each polygon is a
    /// left boundary chain bottom to top followed by a right boundary chain top to bottom, of equal length.
    pub region: Vec<Vec<[f64; 2]>>,
    /// For each polygon, whether its bottom and top rows are the region's own boundary (`false` where the
    /// scan split or merged polygons); only the chart uses it.
    #[serde(skip)]
    pub region_caps: Vec<[bool; 2]>,
}

/// Everything the study computes.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityData {
    /// Shown range of Re z.
    pub re: [f64; 2],
    /// Shown range of Im z.
    pub im: [f64; 2],
    /// One entry per scheme.
    pub schemes: Vec<SchemeStability>,
}

/// The stable runs [a, b] of `stable(x)` on [x0, x1], scanned at `n` points and refined by bisection.
fn runs(stable: &impl Fn(f64) -> bool, x0: f64, x1: f64, n: usize) -> Vec<(f64, f64)> {
    let dx = (x1 - x0) / n as f64;
    let refine = |mut a: f64, mut b: f64| {
        // a stable, b unstable (or the reverse): bisect to the boundary.
        let sa = stable(a);
        for _ in 0..40 {
            let m = 0.5 * (a + b);
            if stable(m) == sa { a = m } else { b = m }
        }
        0.5 * (a + b)
    };
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    let mut prev = x0;
    let mut prev_st = false;
    for i in 0..=n {
        let x = x0 + i as f64 * dx;
        let st = stable(x);
        if i == 0 {
            if st {
                start = Some(x0);
            }
        } else if st != prev_st {
            let b = refine(prev, x);
            if st {
                start = Some(b);
            } else if let Some(a) = start.take() {
                out.push((a, b));
            }
        }
        prev = x;
        prev_st = st;
    }
    if let Some(a) = start {
        out.push((a, x1));
    }
    out
}

/// The region {z : stable(z)} in the window as polygons: each horizontal row is cut into stable runs, and
/// runs that continue one-to-one from row to row are stacked into one polygon (left ends up, right ends down).
fn region_polygons(
    stable: impl Fn(Complex64) -> bool,
    re: (f64, f64),
    im: (f64, f64),
    rows: usize,
) -> Vec<(Vec<[f64; 2]>, [bool; 2])> {
    let cols = ((re.1 - re.0) / (im.1 - im.0) * rows as f64 * 0.5).ceil() as usize;
    let dy = (im.1 - im.0) / rows as f64;
    struct Track {
        left: Vec<[f64; 2]>,
        right: Vec<[f64; 2]>,
        /// The region really ends below the first row (no stable run overlaps it there).
        bottom: bool,
    }
    let close = |t: Track, top: bool| -> (Vec<[f64; 2]>, [bool; 2]) {
        let mut p = t.left;
        p.extend(t.right.into_iter().rev());
        (p, [t.bottom, top])
    };
    let overlaps = |a: (f64, f64), b: (f64, f64)| a.0 <= b.1 && b.0 <= a.1;
    let mut done = Vec::new();
    let mut active: Vec<(Track, (f64, f64))> = Vec::new();
    for r in 0..=rows {
        let y = im.0 + r as f64 * dy;
        let row = runs(&|x| stable(Complex64::new(x, y)), re.0, re.1, cols);
        let mut next: Vec<(Track, (f64, f64))> = Vec::new();
        let mut taken = vec![false; active.len()];
        for &run in &row {
            let cand: Vec<usize> = (0..active.len())
                .filter(|&i| overlaps(active[i].1, run))
                .collect();
            let unique = cand.len() == 1
                && row
                    .iter()
                    .filter(|&&o| overlaps(active[cand[0]].1, o))
                    .count()
                    == 1
                && !taken[cand[0]];
            if unique {
                taken[cand[0]] = true;
                let i = cand[0];
                let t = Track {
                    left: std::mem::take(&mut active[i].0.left),
                    right: std::mem::take(&mut active[i].0.right),
                    bottom: active[i].0.bottom,
                };
                next.push((t, run));
            } else {
                let mut t = Track {
                    left: Vec::new(),
                    right: Vec::new(),
                    bottom: cand.is_empty(),
                };
                if !cand.is_empty() {
                    // A split or merge: start from the previous row, so no unfilled stripe is left between
                    // the polygons that end there and this one.
                    let lo = cand
                        .iter()
                        .map(|&i| active[i].1.0)
                        .fold(f64::INFINITY, f64::min);
                    let hi = cand
                        .iter()
                        .map(|&i| active[i].1.1)
                        .fold(f64::NEG_INFINITY, f64::max);
                    t.left.push([run.0.max(lo), y - dy]);
                    t.right.push([run.1.min(hi), y - dy]);
                }
                next.push((t, run));
            }
            let last = next.last_mut().expect("just pushed");
            last.0.left.push([run.0, y]);
            last.0.right.push([run.1, y]);
        }
        for (i, (t, run)) in active.into_iter().enumerate() {
            if !taken[i] && !t.left.is_empty() {
                let top = !row.iter().any(|&o| overlaps(run, o));
                done.push(close(t, top));
            }
        }
        active = next;
    }
    for (t, _) in active {
        done.push(close(t, true));
    }
    done.retain(|p| p.0.len() >= 3);
    done
}

/// R(z) of a scheme with a scalar stability function: Runge–Kutta tableaux explicit or implicit, the
/// linearly implicit Euler method, and the main (propagated) method of an embedded pair.
///
/// R is divided by 1 + [`ROUNDING_SLACK`], so that |R| = 1 computed as 1 + 1e-16 counts as stable: the
/// implicit midpoint rule and the trapezoid have |R(iy)| = 1 exactly on the whole imaginary axis.
fn stability_function(s: &Scheme) -> Option<Box<dyn Fn(Complex64) -> Option<Complex64> + '_>> {
    let slack = |v: Complex64| v / (1.0 + ROUNDING_SLACK);
    match s {
        Scheme::Embedded(e) => Some(Box::new(move |z| {
            rk_stability_function(&e.method, z).map(slack)
        })),
        _ => scheme_stability_function(s)
            .map(|f| Box::new(move |z| f(z).map(slack)) as Box<dyn Fn(_) -> _>),
    }
}

/// Relative slack on |R(z)| ≤ 1 for rounding (it moves a transversal boundary by about 1e-12).
pub const ROUNDING_SLACK: f64 = 1e-12;

/// Runs the study; `progress` is called after each scheme.
pub fn run_with(
    cfg: &StabilityConfig,
    mut progress: impl FnMut(&str),
) -> crate::Result<StabilityData> {
    let mut out = Vec::new();
    for name in &cfg.schemes {
        let scheme =
            Scheme::by_name(name).map_err(|e| crate::Error::arg("--schemes", e.to_string()))?;
        let entry = match stability_function(&scheme) {
            Some(r) => {
                let st = |z: Complex64| r(z).is_some_and(|v| v.norm() <= 1.0);
                let pad_rows = (2.0 * SCAN_PAD.1 / (cfg.im.1 - cfg.im.0) * cfg.rows as f64) as usize;
                let polys = region_polygons(
                    st,
                    (cfg.re.0 - SCAN_PAD.0, cfg.re.1 + SCAN_PAD.0),
                    (cfg.im.0 - SCAN_PAD.1, cfg.im.1 + SCAN_PAD.1),
                    cfg.rows + pad_rows,
                );
                SchemeStability {
                    scheme: name.clone(),
                    family: super::family_name(&scheme).into(),
                    real_interval: Some(to_json(real_interval(&r))),
                    imaginary_interval: to_json(imaginary_interval(&r)),
                    model: "y' = λy, z = hλ, stable where |R(z)| ≤ 1".into(),
                    region: polys.iter().map(|p| p.0.clone()).collect(),
                    region_caps: polys.into_iter().map(|p| p.1).collect(),
                }
            }
            None => SchemeStability {
                scheme: name.clone(),
                family: super::family_name(&scheme).into(),
                real_interval: None,
                imaginary_interval: to_json(oscillator_interval(&scheme)),
                model: "q'' = -ω²q, hλ = ±ihω, stable where the one-step map's eigenvalues stay on the unit circle"
                    .into(),
                region: Vec::new(),
                region_caps: Vec::new(),
            },
        };
        out.push(entry);
        progress(name);
    }
    Ok(StabilityData {
        re: [cfg.re.0, cfg.re.1],
        im: [cfg.im.0, cfg.im.1],
        schemes: out,
    })
}

/// Runs the study.
pub fn run(cfg: &StabilityConfig) -> crate::Result<StabilityData> {
    run_with(cfg, |_| {})
}

/// An interval as text, `[-2.785, 0]`, with ∞ for unbounded ends.
pub fn interval_text(i: &JsonInterval) -> String {
    let e = |v: Option<f64>, inf: &str| v.map_or(inf.to_string(), |x| fmt::sig(x, 4));
    format!("[{}, {}]", e(i[0], "-∞"), e(i[1], "∞"))
}

/// A text table of the intervals.
pub fn table(d: &StabilityData) -> String {
    let header: Vec<String> = ["scheme", "family", "real interval", "imaginary interval"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<Vec<String>> = d
        .schemes
        .iter()
        .map(|s| {
            vec![
                s.scheme.clone(),
                s.family.clone(),
                s.real_interval.as_ref().map_or("n/a".into(), interval_text),
                interval_text(&s.imaginary_interval),
            ]
        })
        .collect();
    crate::output::aligned_table(&header, &rows)
}

fn area(polys: &[Vec<[f64; 2]>]) -> f64 {
    polys
        .iter()
        .map(|p| {
            let n = p.len();
            0.5 * (0..n)
                .map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1])
                .sum::<f64>()
                .abs()
        })
        .sum()
}

/// The chart of every scheme's region (never calls a solver). Schemes with identical regions share one fill.
pub fn chart(d: &StabilityData) -> Chart {
    chart_subset(d, "Stability regions |R(hλ)| ≤ 1", |_| true)
}

/// The chart of the schemes `include` accepts, with a title.
pub fn chart_subset(
    d: &StabilityData,
    title: &str,
    include: impl Fn(&SchemeStability) -> bool,
) -> Chart {
    let mut c = Chart::new(
        title,
        Axis::linear("Re(hλ)", d.re[0], d.re[1]),
        Axis::linear("Im(hλ)", d.im[0], d.im[1]),
    );
    c.equal_aspect = true;
    let shown: Vec<usize> = (0..d.schemes.len())
        .filter(|&i| include(&d.schemes[i]))
        .collect();
    // Colours follow the order of the shown schemes, so a subset still gets distinct ones.
    let colour_of = |i: usize| color(shown.iter().position(|&j| j == i).unwrap_or(i));
    // Group schemes whose regions coincide (e.g. midpoint, heun and ralston share R(z) = 1 + z + z²/2).
    let mut groups: Vec<(Vec<usize>, f64)> = Vec::new();
    for &i in &shown {
        let s = &d.schemes[i];
        if s.region.is_empty() {
            continue;
        }
        let same = |j: usize| {
            let (a, b) = (&d.schemes[j], s);
            a.real_interval == b.real_interval
                && a.imaginary_interval == b.imaginary_interval
                && a.region.len() == b.region.len()
                && a.region.iter().zip(&b.region).all(|(p, q)| {
                    p.len() == q.len()
                        && p.iter()
                            .zip(q)
                            .all(|(u, v)| (u[0] - v[0]).abs() < 1e-9 && (u[1] - v[1]).abs() < 1e-9)
                })
        };
        match groups.iter_mut().find(|g| same(g.0[0])) {
            Some(g) => g.0.push(i),
            None => groups.push((vec![i], area(&s.region))),
        }
    }
    // Largest first, so every smaller region stays visible on top; outlines after all fills.
    groups.sort_by(|a, b| b.1.total_cmp(&a.1));
    for (members, _) in &groups {
        let s = &d.schemes[members[0]];
        let names: Vec<&str> = members
            .iter()
            .map(|&j| d.schemes[j].scheme.as_str())
            .collect();
        let col = colour_of(members[0]);
        for (k, poly) in s.region.iter().enumerate() {
            let it = Item::Fill {
                polygon: poly.iter().map(|p| (p[0], p[1])).collect(),
                color: col.tint(0.72),
                label: None,
            };
            c.items.push(if k == 0 {
                it.labelled(format!(
                    "{}: real {}, imaginary {}",
                    names.join(", "),
                    s.real_interval.as_ref().map_or("n/a".into(), interval_text),
                    interval_text(&s.imaginary_interval)
                ))
            } else {
                it
            });
        }
    }
    // Outlines along the true boundary only: the left and right chains of each polygon. Its caps are
    // either a row spacing long or cuts where the scan started a new polygon, which would draw as
    // spurious horizontal lines.
    for (members, _) in &groups {
        let s = &d.schemes[members[0]];
        for (k, poly) in s.region.iter().enumerate() {
            let half = poly.len() / 2;
            let [bottom, top] = s.region_caps.get(k).copied().unwrap_or([true, true]);
            // The polygon is a loop: left chain up, top cap, right chain down, bottom cap back to the start.
            // Draw the caps only where they are the region's own boundary.
            let chains: Vec<Vec<[f64; 2]>> = match (bottom, top) {
                (true, true) => vec![poly.iter().chain(&poly[..1]).copied().collect()],
                (false, true) => vec![poly.clone()],
                (true, false) => vec![poly[half..].iter().chain(&poly[..half]).copied().collect()],
                (false, false) => vec![poly[..half].to_vec(), poly[half..].to_vec()],
            };
            for chain in chains.iter().filter(|c| c.len() >= 2) {
                c.items.push(Item::Line {
                    points: chain.iter().map(|p| (p[0], p[1])).collect(),
                    color: colour_of(members[0]),
                    width: 2,
                    stroke: crate::render::plot::Stroke::Solid,
                    marker: 0,
                    label: None,
                });
            }
        }
    }
    // The Verlet family: its stable segment of the imaginary axis, as bars just right of the axis.
    let verlet: Vec<(usize, &SchemeStability)> = shown
        .iter()
        .map(|&i| (i, &d.schemes[i]))
        .filter(|(_, s)| s.region.is_empty())
        .collect();
    for (k, (i, s)) in verlet.iter().enumerate() {
        let x = 0.06 + 0.09 * k as f64;
        let lo = s.imaginary_interval[0].unwrap_or(d.im[0]);
        let hi = s.imaginary_interval[1].unwrap_or(d.im[1]);
        c.items.push(Item::Line {
            points: vec![(x, lo), (x, hi)],
            color: colour_of(*i),
            width: 6,
            stroke: crate::render::plot::Stroke::Solid,
            marker: 0,
            label: Some(format!(
                "{} (oscillator q'' = −ω²q): stable for hλ = ±ihω with hω in {}",
                s.scheme,
                interval_text(&s.imaginary_interval)
            )),
        });
    }
    c.items.push(Item::Line {
        points: vec![(-1e3, 0.0), (1e3, 0.0)],
        color: Color::BLACK,
        width: 1,
        stroke: crate::render::plot::Stroke::Solid,
        marker: 0,
        label: None,
    });
    c.items.push(Item::Line {
        points: vec![(0.0, -1e3), (0.0, 1e3)],
        color: Color::BLACK,
        width: 1,
        stroke: crate::render::plot::Stroke::Solid,
        marker: 0,
        label: None,
    });
    c.notes.push(if verlet.is_empty() {
        "Intervals are [lo, hi] of hλ on each axis; ∞ marks an unbounded end. Smaller regions are drawn \
         over larger ones: a region continues under the ones on top of it, up to its own outline."
            .into()
    } else {
        "Intervals are [lo, hi] of hλ on each axis; bars beside the imaginary axis are the Verlet family's."
            .into()
    });
    c
}

/// The study as reproduce figures.
pub fn figures(d: &StabilityData) -> Vec<Figure> {
    let implicit =
        |s: &SchemeStability| IMPLICIT_SCHEMES.contains(&s.scheme.as_str()) && s.scheme != "euler";
    let explicit = |s: &SchemeStability| !implicit(s);
    let parts: Vec<String> = d
        .schemes
        .iter()
        .filter(|s| explicit(s))
        .map(|s| {
            format!(
                "{}: real {}, imaginary {}",
                s.scheme,
                s.real_interval.as_ref().map_or("n/a".into(), interval_text),
                interval_text(&s.imaginary_interval)
            )
        })
        .collect();
    let mut figs = vec![Figure {
        stem: "stability".into(),
        title: "Stability regions of the explicit schemes".into(),
        caption: format!(
            "The filled regions are where |R(z)| ≤ 1 for z = hλ: a step h is stable on y′ = λy when hλ lies \
             inside. Explicit Runge–Kutta regions are bounded, so a stiff λ forces a small h. The Verlet family \
             has no scalar R(z); on the oscillator q″ = −ω²q (hλ = ±ihω) it is stable on a segment of the \
             imaginary axis, drawn as bars beside the axis. Intervals: {}.",
            parts.join("; ")
        ),
        chart: chart_subset(
            d,
            "Stability regions |R(hλ)| ≤ 1 of the explicit schemes",
            explicit,
        ),
    }];
    if d.schemes.iter().any(implicit) {
        let parts: Vec<String> = d
            .schemes
            .iter()
            .filter(|s| implicit(s))
            .map(|s| {
                format!(
                    "{}: real {}, imaginary {}",
                    s.scheme,
                    s.real_interval.as_ref().map_or("n/a".into(), interval_text),
                    interval_text(&s.imaginary_interval)
                )
            })
            .collect();
        figs.push(Figure {
            stem: "stability-implicit".into(),
            title: "Stability regions of the implicit schemes".into(),
            caption: format!(
                "The implicit schemes are A-stable: their regions contain the whole left half-plane, so any step                  is stable on a decaying y′ = λy, however stiff (the intervals are unbounded, ∞). The implicit                  midpoint rule and the trapezoid, R(z) = (1 + z/2)/(1 − z/2), are stable exactly on the left                  half-plane: |R(iy)| = 1, so an oscillation keeps its amplitude. Implicit Euler and the                  linearly implicit Euler method share R(z) = 1/(1 − z): stable everywhere outside the disk                  |z − 1| < 1, so |R(iy)| = 1/√(1 + y²) < 1 damps an oscillation that should persist (it                  over-damps), and R(z) → 0 as z → −∞ (L-stability). Their region is drawn under the half-plane;                  it shows to the right of the imaginary axis. Explicit Euler's disk |z + 1| ≤ 1 is shown for                  contrast. Intervals: {}.",
                parts.join("; ")
            ),
            chart: chart_subset(d, "Stability regions |R(hλ)| ≤ 1 of the implicit schemes", |s| {
                IMPLICIT_SCHEMES.contains(&s.scheme.as_str())
            }),
        });
    }
    figs
}

/// The study (see the module docs).
pub struct Stability;

impl super::Study for Stability {
    const NAME: &'static str = "stability";
    type Config = StabilityConfig;
    type Data = StabilityData;

    fn config(size: Size) -> crate::Result<StabilityConfig> {
        StabilityConfig::for_size(size, None)
    }

    fn work(cfg: &StabilityConfig) -> usize {
        cfg.schemes.len()
    }

    fn run(cfg: &StabilityConfig, progress: &mut dyn FnMut(&str)) -> crate::Result<StabilityData> {
        run_with(cfg, progress)
    }

    fn figures(d: &StabilityData, _: &str) -> Vec<Figure> {
        figures(d)
    }

    fn table(d: &StabilityData) -> String {
        table(d)
    }
}
