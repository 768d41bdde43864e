//! The plot layer: a [`Chart`] is plain data (axes, lines, fills, arrows, labels, legend entries) that a study
//! builds from its results; [`render_svg`] draws it with plotters' SVG backend. Nothing here calls a solver.
//!
//! Layout rules for lecture slides: the legend sits in its own panel to the right of the plot, so it never
//! hides data; every tick label is formatted by [`crate::fmt`] (at most four significant digits, log axes
//! labelled by powers of ten); lines are clipped to the axes so a diverging trajectory cannot draw over the
//! labels. Text is laid out with an embedded DejaVu Sans (no system font libraries).

use crate::fmt;
use crate::{Error, Result};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;
use plotters::style::Color as _;
use plotters::style::FontStyle;

/// Font family name used for every text element (embedded, and named so SVG viewers find it).
pub const FONT: &str = "DejaVu Sans";

static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for name in [FONT, "sans-serif"] {
            // The bytes are a valid TrueType file shipped with the crate; failure here is a build defect.
            let _ = plotters::style::register_font(name, FontStyle::Normal, FONT_BYTES);
        }
    });
}

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    /// Black.
    pub const BLACK: Color = Color(0, 0, 0);
    /// Mid grey, for reference curves and construction lines.
    pub const GREY: Color = Color(120, 120, 120);
    /// Light grey, for velocity fields.
    pub const LIGHT_GREY: Color = Color(175, 175, 175);

    /// The colour mixed with white: `t = 0` is the colour, `t = 1` white (opaque tints for filled regions).
    pub fn tint(self, t: f64) -> Color {
        let m = |c: u8| (c as f64 + (255.0 - c as f64) * t).round() as u8;
        Color(m(self.0), m(self.1), m(self.2))
    }

    fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// The Okabe–Ito palette (distinguishable under the common colour-vision deficiencies), without yellow.
pub const PALETTE: [Color; 7] = [
    Color(0, 114, 178),
    Color(213, 94, 0),
    Color(0, 158, 115),
    Color(204, 121, 167),
    Color(230, 159, 0),
    Color(86, 180, 233),
    Color(0, 0, 0),
];

/// Colour number `i` of the palette (cycling).
pub fn color(i: usize) -> Color {
    PALETTE[i % PALETTE.len()]
}

/// One axis: its name with units, its range and its scale.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Axis name, with units where there are any.
    pub label: String,
    /// Lower end of the shown range (> 0 on a log axis).
    pub lo: f64,
    /// Upper end of the shown range.
    pub hi: f64,
    /// Logarithmic (base-10) scale.
    pub log: bool,
}

impl Axis {
    /// A linear axis.
    pub fn linear(label: impl Into<String>, lo: f64, hi: f64) -> Self {
        Axis {
            label: label.into(),
            lo,
            hi,
            log: false,
        }
    }

    /// A log axis widened to whole decades around [lo, hi]; when the decades are too many to label each,
    /// widened further to multiples of the label stride, so both ends carry a label.
    pub fn log(label: impl Into<String>, lo: f64, hi: f64) -> Self {
        let (mut klo, mut khi) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        if khi <= klo {
            khi = klo + 1;
        }
        let s = log_stride(khi - klo);
        if s > 1 {
            klo = klo.div_euclid(s) * s;
            khi = -((-khi).div_euclid(s) * s);
        }
        Axis {
            label: label.into(),
            lo: 10f64.powi(klo),
            hi: 10f64.powi(khi),
            log: true,
        }
    }

    /// A linear axis over the data with a 5 % margin each side.
    pub fn fit(label: impl Into<String>, values: impl IntoIterator<Item = f64>) -> Self {
        let (lo, hi) = finite_range(values).unwrap_or((0.0, 1.0));
        let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
        Axis::linear(label, lo - pad, hi + pad)
    }

    fn to_plot(&self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }
}

/// Smallest and largest finite value.
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((a.min(v), b.max(v))),
        })
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// Solid.
    Solid,
    /// Dashed.
    Dashed,
    /// No line, markers only.
    None,
}

/// One thing drawn in the plot area, in data coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// A polyline, optionally with a circle marker at every point.
    Line {
        /// Points (x, y).
        points: Vec<(f64, f64)>,
        /// Colour.
        color: Color,
        /// Stroke width in pixels.
        width: u32,
        /// Stroke style.
        stroke: Stroke,
        /// Marker radius in pixels (0 for none).
        marker: u32,
        /// Legend entry, if any.
        label: Option<String>,
    },
    /// A filled polygon with an opaque colour.
    Fill {
        /// Vertices.
        polygon: Vec<(f64, f64)>,
        /// Fill colour.
        color: Color,
        /// Legend entry, if any (shown as a filled swatch).
        label: Option<String>,
    },
    /// A straight arrow from `from` to `to` with a head at `to`.
    Arrow {
        /// Tail.
        from: (f64, f64),
        /// Head.
        to: (f64, f64),
        /// Colour.
        color: Color,
        /// Stroke width in pixels.
        width: u32,
        /// Head length in pixels.
        head: f64,
    },
    /// A text label anchored at a data point (offset in pixels).
    Text {
        /// Anchor point.
        at: (f64, f64),
        /// Offset from the anchor in pixels (x right, y down).
        offset: (i32, i32),
        /// Text.
        text: String,
        /// Colour.
        color: Color,
        /// Font size in pixels.
        size: u32,
    },
}

impl Item {
    /// A solid line with a legend entry.
    pub fn line(points: Vec<(f64, f64)>, color: Color, label: impl Into<String>) -> Item {
        Item::Line {
            points,
            color,
            width: 3,
            stroke: Stroke::Solid,
            marker: 0,
            label: Some(label.into()),
        }
    }

    /// A dashed line without a legend entry.
    pub fn dashed(points: Vec<(f64, f64)>, color: Color, width: u32) -> Item {
        Item::Line {
            points,
            color,
            width,
            stroke: Stroke::Dashed,
            marker: 0,
            label: None,
        }
    }

    /// A text label.
    pub fn text(at: (f64, f64), offset: (i32, i32), text: impl Into<String>, color: Color) -> Item {
        Item::Text {
            at,
            offset,
            text: text.into(),
            color,
            size: 17,
        }
    }

    /// Sets the legend entry of a line or fill.
    pub fn labelled(mut self, l: impl Into<String>) -> Item {
        match &mut self {
            Item::Line { label, .. } | Item::Fill { label, .. } => *label = Some(l.into()),
            _ => {}
        }
        self
    }

    /// Sets the markers of a line.
    pub fn with_markers(mut self, r: u32) -> Item {
        if let Item::Line { marker, .. } = &mut self {
            *marker = r;
        }
        self
    }
}

/// A chart: title, axes, items, and extra legend-only notes.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title printed above the plot.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// What is drawn, in order (later items on top).
    pub items: Vec<Item>,
    /// Lines of text appended to the legend panel after the entries (e.g. the stability intervals).
    pub notes: Vec<String>,
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// Widen one axis so that one unit has the same length on both (for phase portraits and the complex
    /// plane).
    pub equal_aspect: bool,
}

impl Chart {
    /// An empty chart of the default slide size (1200 × 700).
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Chart {
            title: title.into(),
            x,
            y,
            items: Vec::new(),
            notes: Vec::new(),
            size: (1200, 700),
            equal_aspect: false,
        }
    }

    /// Every tick label the chart will print on its axes (for tests and for checking legibility).
    pub fn tick_labels(&self) -> Vec<String> {
        let (x, y) = (ticks(&self.x), ticks(&self.y));
        x.into_iter().chain(y).map(|(_, l)| l).collect()
    }
}

/// Tick positions (in plot coordinates: log₁₀ of the value on log axes) and their labels.
fn ticks(a: &Axis) -> Vec<(f64, String)> {
    if a.log {
        let (lo, hi) = (a.lo.log10().round() as i32, a.hi.log10().round() as i32);
        let mut ks: Vec<i32> = (lo..=hi).collect();
        // Thin out long ranges to at most MAX_LOG_LABELS labels at multiples of the stride (1e-12, 1e-9, …),
        // keeping every label a power of ten.
        let stride = log_stride(hi - lo);
        ks.retain(|k| k.rem_euclid(stride) == 0);
        let labels = fmt::pow10_labels(&ks);
        ks.iter().map(|&k| k as f64).zip(labels).collect()
    } else {
        fmt::linear_ticks(a.lo, a.hi, 7)
            .into_iter()
            .map(|v| (v, fmt::tick_label(v)))
            .collect()
    }
}

/// Most labels on a log axis.
const MAX_LOG_LABELS: i32 = 10;

/// Smallest stride (in decades; 1, 2, 3, 5, 10, …) that labels `decades` decades with at most
/// [`MAX_LOG_LABELS`] labels.
fn log_stride(decades: i32) -> i32 {
    [1, 2, 3, 5, 10, 20, 50, 100]
        .into_iter()
        .find(|s| decades / s < MAX_LOG_LABELS)
        .unwrap_or(100)
}

/// Minor (light) grid positions of a log axis: 2…9 × 10ᵏ.
fn minor_log(a: &Axis) -> Vec<f64> {
    if !a.log {
        return Vec::new();
    }
    let (lo, hi) = (a.lo.log10().floor() as i32, a.hi.log10().ceil() as i32);
    if hi - lo > 12 {
        return Vec::new();
    }
    (lo..hi)
        .flat_map(|k| (2..10).map(move |m| (m as f64).log10() + k as f64))
        .collect()
}

/// Clips the segment a–b to the rectangle (Liang–Barsky); `None` if it lies outside.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    r: (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (x0, x1, y0, y1) = r;
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Splits a polyline into the pieces inside the rectangle.
fn clip_polyline(points: &[(f64, f64)], r: (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let ok = [w[0].0, w[0].1, w[1].0, w[1].1]
            .iter()
            .all(|v| v.is_finite());
        match ok.then(|| clip_segment(w[0], w[1], r)).flatten() {
            Some((p, q)) => {
                if cur.last() != Some(&p) {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(p);
                }
                cur.push(q);
                if q != w[1] {
                    out.push(std::mem::take(&mut cur));
                }
            }
            None => {
                if cur.len() > 1 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// Clips a polygon to the rectangle (Sutherland–Hodgman).
fn clip_polygon(poly: &[(f64, f64)], r: (f64, f64, f64, f64)) -> Vec<(f64, f64)> {
    let (x0, x1, y0, y1) = r;
    type Inside = fn((f64, f64), f64) -> bool;
    type Cut = fn((f64, f64), (f64, f64), f64) -> (f64, f64);
    let edges: [(Inside, Cut, f64); 4] = [
        (
            |p, v| p.0 >= v,
            |a, b, v| (v, a.1 + (b.1 - a.1) * (v - a.0) / (b.0 - a.0)),
            x0,
        ),
        (
            |p, v| p.0 <= v,
            |a, b, v| (v, a.1 + (b.1 - a.1) * (v - a.0) / (b.0 - a.0)),
            x1,
        ),
        (
            |p, v| p.1 >= v,
            |a, b, v| (a.0 + (b.0 - a.0) * (v - a.1) / (b.1 - a.1), v),
            y0,
        ),
        (
            |p, v| p.1 <= v,
            |a, b, v| (a.0 + (b.0 - a.0) * (v - a.1) / (b.1 - a.1), v),
            y1,
        ),
    ];
    let mut cur = poly.to_vec();
    for (inside, cut, v) in edges {
        if cur.is_empty() {
            break;
        }
        let mut next = Vec::with_capacity(cur.len() + 4);
        for i in 0..cur.len() {
            let (a, b) = (cur[i], cur[(i + 1) % cur.len()]);
            match (inside(a, v), inside(b, v)) {
                (true, true) => next.push(b),
                (true, false) => next.push(cut(a, b, v)),
                (false, true) => {
                    next.push(cut(a, b, v));
                    next.push(b);
                }
                (false, false) => {}
            }
        }
        cur = next;
    }
    cur
}

/// A linear coordinate whose tick positions we choose ourselves (plotters' own float ticks cannot be
/// told to put labels only at powers of ten).
struct Ticked {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        limit.0 + (t * (limit.1 - limit.0) as f64).round() as i32
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

fn plot_err(name: &str) -> impl Fn(String) -> Error + '_ {
    move |what| Error::Plot {
        name: name.to_string(),
        what,
    }
}

/// Greedy word wrap to at most `width` characters a line.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut cur = String::new();
    for w in text.split_whitespace() {
        if !cur.is_empty() && cur.chars().count() + 1 + w.chars().count() > width {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(w);
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Draws `chart` as an SVG document. `name` only labels errors.
pub fn render_svg(chart: &Chart, name: &str) -> Result<String> {
    register_font();
    let e = plot_err(name);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, chart.size).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let body = root
            .titled(&chart.title, (FONT, 26).into_font().color(&BLACK))
            .map_err(|x| e(x.to_string()))?;
        let (bw, _) = body.dim_in_pixel();
        let legend_w = (bw as f64 * 0.3) as u32;
        let (plot_area, legend_area) = body.split_horizontally(bw - legend_w);

        let (xl, yl) = (72u32, 96u32);
        let (margin_r, margin_t) = (20u32, 10u32);
        let mut x = chart.x.clone();
        let mut y = chart.y.clone();
        if chart.equal_aspect && !x.log && !y.log {
            let (pw, ph) = plot_area.dim_in_pixel();
            let w = (pw - yl - margin_r) as f64;
            let h = (ph - xl - margin_t) as f64;
            let (sx, sy) = ((x.hi - x.lo) / w, (y.hi - y.lo) / h);
            if sx > sy {
                let c = 0.5 * (y.lo + y.hi);
                y.lo = c - 0.5 * sx * h;
                y.hi = c + 0.5 * sx * h;
            } else {
                let c = 0.5 * (x.lo + x.hi);
                x.lo = c - 0.5 * sy * w;
                x.hi = c + 0.5 * sy * w;
            }
        }
        let (xt, yt) = (ticks(&x), ticks(&y));
        let xr = x.to_plot(x.lo)..x.to_plot(x.hi);
        let yr = y.to_plot(y.lo)..y.to_plot(y.hi);
        let rect = (xr.start, xr.end, yr.start, yr.end);
        let xc = Ticked {
            lo: xr.start,
            hi: xr.end,
            major: xt.iter().map(|t| t.0).collect(),
            minor: minor_log(&x),
        };
        let yc = Ticked {
            lo: yr.start,
            hi: yr.end,
            major: yt.iter().map(|t| t.0).collect(),
            minor: minor_log(&y),
        };
        let mut cc = ChartBuilder::on(&plot_area)
            .margin_right(margin_r)
            .margin_top(margin_t)
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(xc, yc)
            .map_err(|x| e(x.to_string()))?;
        let label_of = |ts: &[(f64, String)], v: f64| {
            ts.iter()
                .find(|t| (t.0 - v).abs() <= 1e-9 * (1.0 + v.abs()))
                .map(|t| t.1.clone())
                .unwrap_or_default()
        };
        let fx = |v: &f64| label_of(&xt, *v);
        let fy = |v: &f64| label_of(&yt, *v);
        cc.configure_mesh()
            .x_desc(x.label.as_str())
            .y_desc(y.label.as_str())
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, 20).into_font().color(&BLACK))
            .axis_desc_style((FONT, 22).into_font().color(&BLACK))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(238, 238, 238))
            .axis_style(BLACK.stroke_width(1))
            .draw()
            .map_err(|x| e(x.to_string()))?;

        let tp = |p: (f64, f64)| (x.to_plot(p.0), y.to_plot(p.1));
        let inside =
            |p: (f64, f64)| p.0 >= rect.0 && p.0 <= rect.1 && p.1 >= rect.2 && p.1 <= rect.3;
        for item in &chart.items {
            match item {
                Item::Fill { polygon, color, .. } => {
                    let pts: Vec<(f64, f64)> = polygon.iter().map(|&p| tp(p)).collect();
                    let pts = clip_polygon(&pts, rect);
                    if pts.len() >= 3 {
                        cc.draw_series(std::iter::once(Polygon::new(pts, color.rgb().filled())))
                            .map_err(|x| e(x.to_string()))?;
                    }
                }
                Item::Line {
                    points,
                    color,
                    width,
                    stroke,
                    marker,
                    ..
                } => {
                    let pts: Vec<(f64, f64)> = points.iter().map(|&p| tp(p)).collect();
                    let style = color.rgb().stroke_width(*width);
                    for piece in clip_polyline(&pts, rect) {
                        match stroke {
                            Stroke::Solid => {
                                cc.draw_series(LineSeries::new(piece, style))
                                    .map_err(|x| e(x.to_string()))?;
                            }
                            Stroke::Dashed => {
                                cc.draw_series(DashedLineSeries::new(piece, 10, 7, style))
                                    .map_err(|x| e(x.to_string()))?;
                            }
                            Stroke::None => {}
                        }
                    }
                    if *marker > 0 {
                        let m = *marker;
                        cc.draw_series(
                            pts.iter()
                                .filter(|p| p.0.is_finite() && p.1.is_finite() && inside(**p))
                                .map(|&p| Circle::new(p, m, color.rgb().filled())),
                        )
                        .map_err(|x| e(x.to_string()))?;
                    }
                }
                Item::Arrow {
                    from,
                    to,
                    color,
                    width,
                    head,
                } => {
                    let (a, b) = (tp(*from), tp(*to));
                    let style = color.rgb().stroke_width(*width);
                    if let Some((p, q)) = clip_segment(a, b, rect) {
                        cc.draw_series(LineSeries::new(vec![p, q], style))
                            .map_err(|x| e(x.to_string()))?;
                    }
                    if inside(b) {
                        // The head is built in pixels so it keeps its shape on any aspect ratio.
                        let (pa, pb) = (cc.backend_coord(&a), cc.backend_coord(&b));
                        let (dx, dy) = ((pb.0 - pa.0) as f64, (pb.1 - pa.1) as f64);
                        let len = (dx * dx + dy * dy).sqrt();
                        if len > 0.5 {
                            let (ux, uy) = (dx / len, dy / len);
                            let hl = head.min(0.6 * len);
                            let hw = 0.45 * hl;
                            let base = (pb.0 as f64 - ux * hl, pb.1 as f64 - uy * hl);
                            let l = ((base.0 - uy * hw) as i32, (base.1 + ux * hw) as i32);
                            let r = ((base.0 + uy * hw) as i32, (base.1 - ux * hw) as i32);
                            root.draw(&Polygon::new(vec![pb, l, r], color.rgb().filled()))
                                .map_err(|x| e(x.to_string()))?;
                        }
                    }
                }
                Item::Text {
                    at,
                    offset,
                    text,
                    color,
                    size,
                } => {
                    let p = tp(*at);
                    if inside(p) {
                        let (px, py) = cc.backend_coord(&p);
                        root.draw(&Text::new(
                            text.clone(),
                            (px + offset.0, py + offset.1),
                            (FONT, *size as f64 * 1.24).into_font().color(&color.rgb()),
                        ))
                        .map_err(|x| e(x.to_string()))?;
                    }
                }
            }
        }

        // The legend panel: one entry per labelled item, then the notes.
        let (lx, ly) = legend_area.get_base_pixel();
        let (lw, _) = legend_area.dim_in_pixel();
        let text_style = (FONT, 19.0 * 1.24).into_font().color(&BLACK);
        let chars = ((lw as f64 - 70.0) / 10.5).max(10.0) as usize;
        let mut row = ly + 30;
        for item in &chart.items {
            let (label, color, swatch) = match item {
                Item::Line {
                    label: Some(l),
                    color,
                    stroke,
                    marker,
                    width,
                    ..
                } => (l, color, (0u8, *stroke, *marker, *width)),
                Item::Fill {
                    label: Some(l),
                    color,
                    ..
                } => (l, color, (1u8, Stroke::Solid, 0, 0)),
                _ => continue,
            };
            let sy = row + 11;
            let (x0, x1) = (lx + 10, lx + 50);
            match swatch {
                (1, ..) => {
                    root.draw(&Rectangle::new(
                        [(x0, sy - 9), (x1, sy + 9)],
                        color.rgb().filled(),
                    ))
                    .map_err(|x| e(x.to_string()))?;
                }
                (_, stroke, marker, width) => {
                    let st = color.rgb().stroke_width(width.max(2));
                    match stroke {
                        Stroke::Solid => root.draw(&PathElement::new(vec![(x0, sy), (x1, sy)], st)),
                        Stroke::Dashed => root
                            .draw(&PathElement::new(vec![(x0, sy), (x0 + 14, sy)], st))
                            .and_then(|_| {
                                root.draw(&PathElement::new(vec![(x0 + 24, sy), (x1, sy)], st))
                            }),
                        Stroke::None => Ok(()),
                    }
                    .map_err(|x| e(x.to_string()))?;
                    if marker > 0 {
                        root.draw(&Circle::new(
                            ((x0 + x1) / 2, sy),
                            marker.max(4),
                            color.rgb().filled(),
                        ))
                        .map_err(|x| e(x.to_string()))?;
                    }
                }
            }
            for line in wrap(label, chars) {
                root.draw(&Text::new(line, (x1 + 12, row), text_style.clone()))
                    .map_err(|x| e(x.to_string()))?;
                row += 25;
            }
            row += 8;
        }
        row += 10;
        for note in &chart.notes {
            for line in wrap(note, chars + 5) {
                root.draw(&Text::new(line, (lx + 10, row), text_style.clone()))
                    .map_err(|x| e(x.to_string()))?;
                row += 25;
            }
            row += 6;
        }
        root.present().map_err(|x| e(x.to_string()))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_inside_pieces() {
        let r = (0.0, 1.0, 0.0, 1.0);
        let pieces = clip_polyline(&[(0.5, 0.5), (2.0, 0.5), (0.5, 0.6), (0.6, 0.6)], r);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.5, 0.5), (1.0, 0.5)]);
        let poly = clip_polygon(&[(-1.0, -1.0), (2.0, -1.0), (2.0, 2.0), (-1.0, 2.0)], r);
        assert_eq!(poly.len(), 4);
    }

    #[test]
    fn log_ticks_are_powers_of_ten() {
        let a = Axis::log("error", 3e-9, 0.4);
        let t = ticks(&a);
        assert_eq!(t.first().unwrap().1, "1e-9");
        assert_eq!(t.last().unwrap().1, "1e0");
        // Fifteen decades: every second one labelled, the axis widened so both ends carry a label.
        let t = ticks(&Axis::log("error", 3e-14, 5.0));
        let labels: Vec<&str> = t.iter().map(|x| x.1.as_str()).collect();
        assert_eq!(labels.first(), Some(&"1e-14"));
        assert_eq!(labels.last(), Some(&"1e2"));
        assert!(labels.len() <= 10, "{labels:?}");
    }

    #[test]
    fn renders_svg_with_text() {
        let mut c = Chart::new(
            "t",
            Axis::linear("x (s)", 0.0, 1.0),
            Axis::linear("y", -1.0, 1.0),
        );
        c.items
            .push(Item::line(vec![(0.0, 0.0), (1.0, 5.0)], color(0), "a line"));
        let s = render_svg(&c, "t.svg").unwrap();
        assert!(s.contains("a line") && s.contains("x (s)"));
    }
}
