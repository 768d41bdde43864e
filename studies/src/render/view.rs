//! Frame views of particle data: each frame as one SVG with a side and a top projection, and an HTML page
//! that plays the frames. This layer draws plain data and never calls a solver; it knows nothing about
//! scenes, so any simulation with points and lines (particles, cloth, springs) can use it.
//!
//! The API, for a caller with its own data:
//!
//! 1. Build a [`Movie`]: a title, the index of the vertical axis (`up`: 0 x, 1 y, 2 z), the obstacles as
//!    [`Outline`]s, an optional legend and the [`Frame`]s. A frame holds its time, the [`Dot`]s (position in
//!    metres, colour, radius in metres; drawn at least [`MIN_DOT_PX`] wide) and [`Polyline`]s (trails,
//!    springs, cloth edges: points in metres, colour, width in pixels, opacity).
//! 2. [`write_movie`]`(dir, stem, &movie)` writes `<stem>-000.svg`, `<stem>-001.svg`, … and `<stem>.html`
//!    (a player with play/pause and a slider, showing the SVGs as `<img>`), atomically, within the byte
//!    budget [`MAX_BYTES`] and at most [`MAX_FRAMES`] frames (evenly thinned when over either).
//! 3. Or draw single frames with [`frame_svg`] and build the page with [`player_html`].
//!
//! ```
//! use stepwise_studies::render::plot::Color;
//! use stepwise_studies::render::view::{Dot, Frame, Movie, Outline, frame_svg};
//! let frame = Frame {
//!     t: 0.0,
//!     dots: vec![Dot { p: [0.0, 1.0, 0.0], color: Color(0, 114, 178), radius: 0.05 }],
//!     lines: vec![],
//! };
//! let movie = Movie {
//!     title: "one ball".into(),
//!     up: 1,
//!     obstacles: vec![Outline::Plane { origin: [0.0; 3], normal: [0.0, 1.0, 0.0] }],
//!     legend: vec![],
//!     bounds: None,
//!     frames: vec![frame],
//! };
//! assert!(frame_svg(&movie, 0).contains("h0\""));
//! ```
//!
//! Both panels use the same scale (metres per pixel) and fixed bounds over all frames, so the picture
//! does not jump while it plays.

use crate::Result;
use crate::fmt::{linear_ticks, tick_label};
use crate::output::write_atomic;
use crate::render::plot::{Color, FONT};
use std::fmt::Write as _;
use std::path::Path;

/// Most frames a movie writes (more are thinned evenly, keeping the first and the last).
pub const MAX_FRAMES: usize = 120;
/// Byte budget of a movie's SVG frames and page together: frames are thinned evenly until they fit.
pub const MAX_BYTES: usize = 4_000_000;
/// Smallest drawn dot diameter \[px\], so point particles stay visible.
pub const MIN_DOT_PX: f64 = 2.0;

const WIDTH: f64 = 1000.0;
const HEIGHT: f64 = 520.0;
const TOP: f64 = 66.0;
const BOTTOM: f64 = 52.0;
const LEFT: f64 = 58.0;
const GAP: f64 = 70.0;
const RIGHT: f64 = 16.0;

/// A disc drawn at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dot {
    /// Position \[m\].
    pub p: [f64; 3],
    /// Fill colour.
    pub color: Color,
    /// Radius \[m\] (drawn at least [`MIN_DOT_PX`] wide).
    pub radius: f64,
}

/// An open polyline: a trail, a spring (two points), a cloth edge.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// Vertices \[m\].
    pub points: Vec<[f64; 3]>,
    /// Stroke colour.
    pub color: Color,
    /// Stroke width \[px\].
    pub width: f64,
    /// Opacity in \[0, 1\].
    pub opacity: f64,
}

/// An obstacle, drawn by its exact orthographic projection in each panel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outline {
    /// The half-space behind a plane through `origin` with outward `normal` (filled).
    Plane {
        /// \[m\].
        origin: [f64; 3],
        /// Outward normal (need not be unit).
        normal: [f64; 3],
    },
    /// A ball, or with `inside` a spherical container (outline only).
    Sphere {
        /// \[m\].
        center: [f64; 3],
        /// \[m\].
        radius: f64,
        /// A container rather than a solid.
        inside: bool,
    },
    /// The points within `radius` of the segment a–b.
    Capsule {
        /// \[m\].
        a: [f64; 3],
        /// \[m\].
        b: [f64; 3],
        /// \[m\].
        radius: f64,
    },
    /// An axis-aligned box.
    Box {
        /// \[m\].
        min: [f64; 3],
        /// \[m\].
        max: [f64; 3],
    },
}

/// One instant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Time \[s\].
    pub t: f64,
    /// Particles, drawn in order (later on top).
    pub dots: Vec<Dot>,
    /// Lines, drawn under the dots.
    pub lines: Vec<Polyline>,
}

/// Everything a movie shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Movie {
    /// Title, shown above each frame with its time.
    pub title: String,
    /// Index of the vertical axis: 0 x, 1 y, 2 z.
    pub up: usize,
    /// Obstacles, drawn under the lines and dots.
    pub obstacles: Vec<Outline>,
    /// Legend entries (name, colour), shown in the top right corner.
    pub legend: Vec<(String, Color)>,
    /// The box shown \[m\]; `None`: the bounds of every frame's dots and lines and the finite obstacles,
    /// padded by 5 %.
    pub bounds: Option<([f64; 3], [f64; 3])>,
    /// The frames.
    pub frames: Vec<Frame>,
}

const AXIS: [&str; 3] = ["x", "y", "z"];

/// One panel's projection: world axes `h` (right) and `v` (up on screen, or down when `flip`), the depth
/// axis `d`, and the placement on the canvas.
#[derive(Debug, Clone, Copy)]
struct Panel {
    h: usize,
    v: usize,
    d: usize,
    flip: bool,
    lo: [f64; 3],
    hi: [f64; 3],
    /// Pixels per metre.
    scale: f64,
    /// Canvas position of the world point (lo[h], lo[v] or hi[v] when flipped).
    x0: f64,
    y0: f64,
    name: &'static str,
}

impl Panel {
    fn x(&self, p: &[f64; 3]) -> f64 {
        self.x0 + (p[self.h] - self.lo[self.h]) * self.scale
    }
    fn y(&self, p: &[f64; 3]) -> f64 {
        if self.flip {
            self.y0 + (p[self.v] - self.lo[self.v]) * self.scale
        } else {
            self.y0 - (p[self.v] - self.lo[self.v]) * self.scale
        }
    }
    fn w(&self) -> f64 {
        (self.hi[self.h] - self.lo[self.h]) * self.scale
    }
    fn ht(&self) -> f64 {
        (self.hi[self.v] - self.lo[self.v]) * self.scale
    }
    /// Top-left corner of the panel's plot area.
    fn top_left(&self) -> (f64, f64) {
        (
            self.x0,
            if self.flip {
                self.y0
            } else {
                self.y0 - self.ht()
            },
        )
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit_axis(k: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    e[k] = 1.0;
    e
}

fn extend(lo: &mut [f64; 3], hi: &mut [f64; 3], p: [f64; 3], r: f64) {
    for k in 0..3 {
        if p[k].is_finite() {
            lo[k] = lo[k].min(p[k] - r);
            hi[k] = hi[k].max(p[k] + r);
        }
    }
}

/// The box a movie shows: its own bounds, or the padded extent of its data and finite obstacles.
fn movie_bounds(m: &Movie) -> ([f64; 3], [f64; 3]) {
    if let Some(b) = m.bounds {
        return b;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for f in &m.frames {
        for d in &f.dots {
            extend(&mut lo, &mut hi, d.p, d.radius);
        }
        for l in &f.lines {
            for p in &l.points {
                extend(&mut lo, &mut hi, *p, 0.0);
            }
        }
    }
    for o in &m.obstacles {
        match *o {
            Outline::Plane { origin, .. } => extend(&mut lo, &mut hi, origin, 0.0),
            Outline::Sphere { center, radius, .. } => extend(&mut lo, &mut hi, center, radius),
            Outline::Capsule { a, b, radius } => {
                extend(&mut lo, &mut hi, a, radius);
                extend(&mut lo, &mut hi, b, radius);
            }
            Outline::Box { min, max } => {
                extend(&mut lo, &mut hi, min, 0.0);
                extend(&mut lo, &mut hi, max, 0.0);
            }
        }
    }
    if !(0..3).all(|k| lo[k] <= hi[k]) {
        return ([-1.0; 3], [1.0; 3]);
    }
    let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(0.2);
    for k in 0..3 {
        // Pad by 5 % of the largest span, and give a flat axis some depth so nothing divides by zero.
        let pad = 0.05 * span + 0.5 * (0.1 * span - (hi[k] - lo[k])).max(0.0);
        lo[k] -= pad;
        hi[k] += pad;
    }
    (lo, hi)
}

/// The side and top panels of a movie on the canvas, and the canvas height (as tall as the panels need, at
/// most [`HEIGHT`]).
fn panels(m: &Movie) -> ([Panel; 2], f64) {
    let up = m.up.min(2);
    let (lo, hi) = movie_bounds(m);
    let others: Vec<usize> = (0..3).filter(|&k| k != up).collect();
    let (a, b) = (others[0], others[1]);
    // Seen from above (+up), with a to the right: b points down the screen when a × b = −up.
    let flip_top = cross(unit_axis(a), unit_axis(b))[up] < 0.0;
    let span = |k: usize| hi[k] - lo[k];
    let avail_w = (WIDTH - 2.0 * LEFT - GAP - RIGHT) / 2.0;
    let avail_h = HEIGHT - TOP - BOTTOM;
    let scale = (avail_w / span(a))
        .min(avail_h / span(up))
        .min(avail_w / span(a))
        .min(avail_h / span(b));
    let used_h = span(up).max(span(b)) * scale;
    let mk = |v: usize, d: usize, flip: bool, left: f64, name| {
        let h_px = span(v) * scale;
        // Centre the plot area in its slot.
        let x0 = left + (avail_w - span(a) * scale) / 2.0;
        let top = TOP + (used_h - h_px) / 2.0;
        Panel {
            h: a,
            v,
            d,
            flip,
            lo,
            hi,
            scale,
            x0,
            y0: if flip { top } else { top + h_px },
            name,
        }
    };
    (
        [
            mk(up, b, false, LEFT, "side"),
            mk(b, up, flip_top, 2.0 * LEFT + GAP + avail_w, "top"),
        ],
        (TOP + used_h + BOTTOM).ceil(),
    )
}

fn hex(c: Color) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `x` with one decimal, without a trailing `.0` (pixel coordinates: 0.1 px is finer than any display).
fn px(x: f64) -> String {
    let r = (x * 10.0).round() / 10.0;
    if r == r.trunc() {
        format!("{}", r as i64)
    } else {
        format!("{r:.1}")
    }
}

const OBSTACLE_FILL: &str = "#dcdcdc";
const OBSTACLE_STROKE: &str = "#8a8a8a";

/// The half-plane of `o` on the panel's rectangle, as a polygon (empty if the plane is seen face-on or the
/// rectangle lies outside it).
/// A point of a panel's plane, (h, v) in metres.
type P2 = (f64, f64);

fn plane_polygon(p: &Panel, origin: [f64; 3], normal: [f64; 3]) -> (Vec<P2>, Option<[P2; 2]>) {
    let (nh, nv, nd) = (normal[p.h], normal[p.v], normal[p.d]);
    if (nh * nh + nv * nv).sqrt() < 1e-9 * (nh * nh + nv * nv + nd * nd).sqrt().max(1e-300) {
        return (Vec::new(), None);
    }
    // Inside where nh (x − oh) + nv (y − ov) + nd (dc − od) ≤ 0, taken at the depth centre dc.
    let dc = 0.5 * (p.lo[p.d] + p.hi[p.d]);
    let off = nd * (dc - origin[p.d]);
    let g = |q: (f64, f64)| nh * (q.0 - origin[p.h]) + nv * (q.1 - origin[p.v]) + off;
    let (x0, x1, y0, y1) = (p.lo[p.h], p.hi[p.h], p.lo[p.v], p.hi[p.v]);
    let rect = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let mut poly = Vec::new();
    let mut edge = Vec::new();
    for i in 0..4 {
        let (a, b) = (rect[i], rect[(i + 1) % 4]);
        let (ga, gb) = (g(a), g(b));
        if ga <= 0.0 {
            poly.push(a);
        }
        if (ga <= 0.0) != (gb <= 0.0) {
            let s = ga / (ga - gb);
            let q = (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
            poly.push(q);
            edge.push(q);
        }
    }
    let edge = (edge.len() == 2).then(|| [edge[0], edge[1]]);
    (poly, edge)
}

fn point_of(p: &Panel, h: f64, v: f64) -> [f64; 3] {
    let mut q = [0.0; 3];
    q[p.h] = h;
    q[p.v] = v;
    q
}

fn draw_obstacles(s: &mut String, p: &Panel, obstacles: &[Outline]) {
    for o in obstacles {
        match *o {
            Outline::Plane { origin, normal } => {
                let (poly, edge) = plane_polygon(p, origin, normal);
                if poly.len() >= 3 {
                    let pts: Vec<String> = poly
                        .iter()
                        .map(|&(h, v)| {
                            let q = point_of(p, h, v);
                            format!("{},{}", px(p.x(&q)), px(p.y(&q)))
                        })
                        .collect();
                    let _ = writeln!(
                        s,
                        r#"<polygon points="{}" fill="{OBSTACLE_FILL}"/>"#,
                        pts.join(" ")
                    );
                }
                if let Some([a, b]) = edge {
                    let (qa, qb) = (point_of(p, a.0, a.1), point_of(p, b.0, b.1));
                    let _ = writeln!(
                        s,
                        r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{OBSTACLE_STROKE}" stroke-width="1.5"/>"#,
                        px(p.x(&qa)),
                        px(p.y(&qa)),
                        px(p.x(&qb)),
                        px(p.y(&qb))
                    );
                }
            }
            Outline::Sphere {
                center,
                radius,
                inside,
            } => {
                let fill = if inside { "none" } else { OBSTACLE_FILL };
                let _ = writeln!(
                    s,
                    r#"<circle cx="{}" cy="{}" r="{}" fill="{fill}" stroke="{OBSTACLE_STROKE}" stroke-width="1.5"/>"#,
                    px(p.x(&center)),
                    px(p.y(&center)),
                    px(radius * p.scale)
                );
            }
            Outline::Capsule { a, b, radius } => {
                // A capsule projects to a stadium: the projected segment stroked with round caps 2r wide,
                // drawn twice for an outline.
                for (colour, extra) in [(OBSTACLE_STROKE, 3.0), (OBSTACLE_FILL, 0.0)] {
                    let _ = writeln!(
                        s,
                        r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="{}" stroke-linecap="round"/>"#,
                        px(p.x(&a)),
                        px(p.y(&a)),
                        px(p.x(&b)),
                        px(p.y(&b)),
                        px(2.0 * radius * p.scale + extra)
                    );
                }
            }
            Outline::Box { min, max } => {
                let (xa, xb) = (p.x(&min), p.x(&max));
                let (ya, yb) = (p.y(&min), p.y(&max));
                let _ = writeln!(
                    s,
                    r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{OBSTACLE_FILL}" stroke="{OBSTACLE_STROKE}" stroke-width="1.5"/>"#,
                    px(xa.min(xb)),
                    px(ya.min(yb)),
                    px((xb - xa).abs()),
                    px((yb - ya).abs())
                );
            }
        }
    }
}

fn draw_axes(s: &mut String, p: &Panel, clip: &str) {
    let (x, y) = p.top_left();
    let (w, h) = (p.w(), p.ht());
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#444" stroke-width="1"/>"##,
        px(x),
        px(y),
        px(w),
        px(h)
    );
    let font = format!(r##"font-family="{FONT}" font-size="13" fill="#222""##);
    for t in linear_ticks(p.lo[p.h], p.hi[p.h], 5) {
        let q = point_of(p, t, p.lo[p.v]);
        let cx = p.x(&q);
        let _ = writeln!(
            s,
            r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#444"/><text x="{0}" y="{3}" text-anchor="middle" {font}>{4}</text>"##,
            px(cx),
            px(y + h),
            px(y + h + 5.0),
            px(y + h + 19.0),
            tick_label(t)
        );
    }
    for t in linear_ticks(p.lo[p.v], p.hi[p.v], 5) {
        let q = point_of(p, p.lo[p.h], t);
        let cy = p.y(&q);
        let _ = writeln!(
            s,
            r##"<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="#444"/><text x="{3}" y="{4}" text-anchor="end" {font}>{5}</text>"##,
            px(x),
            px(cy),
            px(x - 5.0),
            px(x - 8.0),
            px(cy + 4.5),
            tick_label(t)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" {font}>{} [m]</text>"#,
        px(x + w / 2.0),
        px(y + h + 38.0),
        AXIS[p.h]
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})" {font}>{} [m]</text>"#,
        px(x - 40.0),
        px(y + h / 2.0),
        px(x - 40.0),
        px(y + h / 2.0),
        AXIS[p.v]
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" {font} font-weight="bold">{} ({}–{})</text><clipPath id="{clip}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
        px(x),
        px(y - 8.0),
        p.name,
        AXIS[p.h],
        AXIS[p.v],
        px(x),
        px(y),
        px(w),
        px(h)
    );
}

/// Frame `k` of `movie` as an SVG document (side panel left, top panel right).
pub fn frame_svg(movie: &Movie, k: usize) -> String {
    frame_svg_with(movie, &panels(movie), k)
}

fn frame_svg_with(movie: &Movie, (panels, height): &([Panel; 2], f64), k: usize) -> String {
    let mut s = String::with_capacity(64 * 1024);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let frame = movie.frames.get(k);
    let t = frame.map_or(0.0, |f| f.t);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="26" font-family="{FONT}" font-size="19" fill="black">{} — t = {} s</text>"#,
        px(LEFT),
        escape(&movie.title),
        format_time(t)
    );
    let mut lx = WIDTH - RIGHT;
    for (name, c) in movie.legend.iter().rev() {
        let w = 14.0 + 7.5 * name.chars().count() as f64;
        lx -= w + 12.0;
        let _ = writeln!(
            s,
            r#"<circle cx="{}" cy="21" r="5" fill="{}"/><text x="{}" y="26" font-family="{FONT}" font-size="14" fill="black">{}</text>"#,
            px(lx),
            hex(*c),
            px(lx + 9.0),
            escape(name)
        );
    }
    for (i, p) in panels.iter().enumerate() {
        let clip = format!("c{i}");
        draw_axes(&mut s, p, &clip);
        let _ = writeln!(s, r#"<g clip-path="url(#{clip})">"#);
        draw_obstacles(&mut s, p, &movie.obstacles);
        if let Some(f) = frame {
            draw_lines(&mut s, p, &f.lines);
            draw_dots(&mut s, p, &f.dots);
        }
        let _ = writeln!(s, "</g>");
    }
    s.push_str("</svg>\n");
    s
}

/// A colour rounded to 16 levels a channel, as 3-digit hex: dots and lines of nearly equal colour then share
/// one `<path>`, which keeps frames of many particles small (the rounding is below what a dot shows).
fn short_hex(c: Color) -> String {
    let q = |x: u8| (u32::from(x) + 8) / 17;
    format!("#{:x}{:x}{:x}", q(c.0), q(c.1), q(c.2))
}

/// Appends `key → d` to grouped path data, keeping the groups in order of first appearance.
fn group(groups: &mut Vec<(String, String)>, key: String, d: &str) {
    match groups.iter_mut().find(|(k, _)| *k == key) {
        Some((_, data)) => data.push_str(d),
        None => groups.push((key, d.to_string())),
    }
}

/// Lines grouped by colour, width and opacity into one path each; vertices closer than 0.1 px are merged
/// and lines shorter than that skipped (the trail of a particle at rest).
fn draw_lines(s: &mut String, p: &Panel, lines: &[Polyline]) {
    let mut groups = Vec::new();
    for l in lines {
        let mut d = String::new();
        let mut last = None;
        let mut count = 0;
        for q in &l.points {
            let xy = (px(p.x(q)), px(p.y(q)));
            if last.as_ref() == Some(&xy) {
                continue;
            }
            let _ = write!(
                d,
                "{}{} {}",
                match count {
                    0 => "M",
                    1 => "L",
                    _ => " ",
                },
                xy.0,
                xy.1
            );
            last = Some(xy);
            count += 1;
        }
        if count >= 2 {
            let key = format!(
                r#"stroke="{}" stroke-width="{}" stroke-opacity="{}""#,
                short_hex(l.color),
                px(l.width),
                px(l.opacity.clamp(0.0, 1.0))
            );
            group(&mut groups, key, &d);
        }
    }
    for (key, d) in groups {
        let _ = writeln!(
            s,
            r#"<path d="{d}" fill="none" {key} stroke-linecap="round" stroke-linejoin="round"/>"#
        );
    }
}

/// Dots grouped by colour and size, each a zero-length subpath with round caps (a disc of the stroke's
/// width).
fn draw_dots(s: &mut String, p: &Panel, dots: &[Dot]) {
    let mut groups = Vec::new();
    for dot in dots {
        let diameter = (2.0 * dot.radius * p.scale).max(MIN_DOT_PX);
        let key = format!(
            r#"stroke="{}" stroke-width="{}""#,
            short_hex(dot.color),
            px(diameter)
        );
        group(
            &mut groups,
            key,
            &format!("M{} {}h0", px(p.x(&dot.p)), px(p.y(&dot.p))),
        );
    }
    for (key, d) in groups {
        let _ = writeln!(s, r#"<path d="{d}" {key} stroke-linecap="round"/>"#);
    }
}

/// A time label with at most three decimals (frames are usually at round times).
fn format_time(t: f64) -> String {
    let s = format!("{t:.3}");
    let s = s.trim_end_matches('0');
    s.strip_suffix('.')
        .map_or(s.to_string(), |x| format!("{x}.0"))
}

/// The player page: `frames` are (SVG file name relative to the page, time \[s\]).
pub fn player_html(title: &str, frames: &[(String, f64)]) -> String {
    let files: Vec<String> = frames
        .iter()
        .map(|(f, _)| format!("\"{}\"", escape(f).replace('\\', "\\\\")))
        .collect();
    let times: Vec<String> = frames.iter().map(|(_, t)| format_time(*t)).collect();
    let first = frames.first().map_or(String::new(), |(f, _)| escape(f));
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>body{{font-family:'DejaVu Sans',sans-serif;max-width:1040px;margin:1.5em auto;padding:0 1em;color:#111}}
img{{width:100%;border:1px solid #ddd}}#bar{{display:flex;gap:.8em;align-items:center;margin:.6em 0}}
#slider{{flex:1}}button{{min-width:5em}}</style>
</head>
<body>
<h1>{title}</h1>
<div id="bar"><button id="play">play</button><input id="slider" type="range" min="0" max="{last}" value="0">
<span id="label">t = {t0} s</span></div>
<img id="frame" src="{first}" alt="{title}">
<p>{n} frames; space toggles play, ← → step. Each frame is an SVG file in this directory.</p>
<script>
const files = [{files}];
const times = [{times}];
const img = document.getElementById("frame"), slider = document.getElementById("slider");
const label = document.getElementById("label"), button = document.getElementById("play");
// Preload, so playing does not flicker.
const cache = files.map(f => {{ const i = new Image(); i.src = f; return i; }});
let k = 0, timer = null;
function show(i) {{ k = (i + files.length) % files.length; img.src = files[k]; slider.value = k;
  label.textContent = "t = " + times[k] + " s"; }}
function toggle() {{
  if (timer) {{ clearInterval(timer); timer = null; button.textContent = "play"; }}
  else {{ timer = setInterval(() => show(k + 1), 100); button.textContent = "pause"; }}
}}
button.onclick = toggle;
slider.oninput = () => show(parseInt(slider.value, 10));
document.onkeydown = e => {{
  if (e.key === " ") {{ e.preventDefault(); toggle(); }}
  else if (e.key === "ArrowRight") show(k + 1);
  else if (e.key === "ArrowLeft") show(k - 1);
}};
</script>
</body>
</html>
"#,
        title = escape(title),
        last = frames.len().saturating_sub(1),
        t0 = times.first().cloned().unwrap_or_default(),
        n = frames.len(),
        files = files.join(","),
        times = times.join(","),
    )
}

/// What [`write_movie`] wrote.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct MovieFiles {
    /// The player page's file name.
    pub html: String,
    /// The frames' file names, in order.
    pub frames: Vec<String>,
    /// Bytes written (frames and page).
    pub bytes: usize,
    /// Frames of the movie left out to stay within [`MAX_FRAMES`] and [`MAX_BYTES`].
    pub dropped: usize,
}

/// `count` indices spread evenly over `0..n`, keeping the first and the last.
fn thin(n: usize, count: usize) -> Vec<usize> {
    if count >= n {
        return (0..n).collect();
    }
    if count <= 1 {
        return vec![0];
    }
    let mut idx: Vec<usize> = (0..count)
        .map(|i| ((i as f64) * (n - 1) as f64 / (count - 1) as f64).round() as usize)
        .collect();
    idx.dedup();
    idx
}

/// The frames [`write_movie`] writes, as (frame index, SVG): at most [`MAX_FRAMES`], thinned evenly
/// until they fit in [`MAX_BYTES`] with the page.
fn within_budget(movie: &Movie) -> Vec<(usize, String)> {
    within(movie, MAX_FRAMES, MAX_BYTES)
}

fn within(movie: &Movie, max_frames: usize, max_bytes: usize) -> Vec<(usize, String)> {
    let panels = panels(movie);
    let mut svgs: Vec<(usize, String)> = thin(movie.frames.len(), max_frames)
        .into_iter()
        .map(|k| (k, frame_svg_with(movie, &panels, k)))
        .collect();
    loop {
        // The page grows by about 40 bytes a frame; leave it room.
        let page_room = 4096 + 64 * svgs.len();
        let total: usize = svgs.iter().map(|(_, s)| s.len()).sum();
        if total + page_room <= max_bytes || svgs.len() <= 1 {
            return svgs;
        }
        // Thin to the count that fits at the current mean frame size (at least one fewer).
        let mean = total / svgs.len();
        let fit = (max_bytes.saturating_sub(page_room) / mean.max(1))
            .min(svgs.len() - 1)
            .max(1);
        let pick = thin(svgs.len(), fit);
        svgs = pick.iter().map(|&i| svgs[i].clone()).collect();
    }
}

/// Writes the movie's frames as `<stem>-NNN.svg` and the player `<stem>.html` into `dir` (which must
/// exist), each atomically. Frames beyond [`MAX_FRAMES`], or beyond what fits in [`MAX_BYTES`] together
/// with the page, are left out, evenly spread, keeping the first and the last.
pub fn write_movie(dir: &Path, stem: &str, movie: &Movie) -> Result<MovieFiles> {
    let svgs = within_budget(movie);
    let n = movie.frames.len();
    let keep: Vec<usize> = svgs.iter().map(|(k, _)| *k).collect();
    let mut names = Vec::with_capacity(svgs.len());
    let mut bytes = 0;
    for (j, (_, svg)) in svgs.iter().enumerate() {
        let name = format!("{stem}-{j:03}.svg");
        write_atomic(&dir.join(&name), svg.as_bytes())?;
        bytes += svg.len();
        names.push(name);
    }
    let list: Vec<(String, f64)> = names
        .iter()
        .zip(&keep)
        .map(|(f, &k)| (f.clone(), movie.frames[k].t))
        .collect();
    let html = player_html(&movie.title, &list);
    let html_name = format!("{stem}.html");
    write_atomic(&dir.join(&html_name), html.as_bytes())?;
    bytes += html.len();
    Ok(MovieFiles {
        html: html_name,
        frames: names,
        bytes,
        dropped: n - keep.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn movie(frames: usize, dots: usize) -> Movie {
        Movie {
            title: "t".into(),
            up: 1,
            obstacles: vec![
                Outline::Plane {
                    origin: [0.0; 3],
                    normal: [0.0, 1.0, 0.0],
                },
                Outline::Sphere {
                    center: [0.5, 0.5, 0.0],
                    radius: 0.2,
                    inside: false,
                },
            ],
            legend: vec![("water".into(), Color(0, 0, 255))],
            bounds: None,
            frames: (0..frames)
                .map(|k| Frame {
                    t: k as f64 * 0.1,
                    dots: (0..dots)
                        .map(|i| Dot {
                            p: [i as f64 * 1e-3, 1.0 + k as f64 * 1e-3, 0.1],
                            color: Color(10, 20, 30),
                            radius: 0.01,
                        })
                        .collect(),
                    lines: vec![Polyline {
                        points: vec![[0.0, 1.0, 0.0], [0.1, 1.1, 0.0]],
                        color: Color(1, 2, 3),
                        width: 1.0,
                        opacity: 0.5,
                    }],
                })
                .collect(),
        }
    }

    #[test]
    fn thin_keeps_ends_and_count() {
        assert_eq!(thin(10, 3), vec![0, 5, 9]);
        assert_eq!(thin(3, 10), vec![0, 1, 2]);
        assert_eq!(thin(5, 1), vec![0]);
        assert_eq!(thin(200, MAX_FRAMES).len(), MAX_FRAMES);
    }

    #[test]
    fn frame_is_svg_with_both_panels_and_the_data() {
        let m = movie(2, 3);
        let s = frame_svg(&m, 1);
        roxmltree::Document::parse(&s).expect("well-formed SVG");
        // 3 dots in each of 2 panels (one path of one colour and size each), the legend's dot and the
        // sphere in both panels.
        assert_eq!(s.matches("h0").count(), 2 * 3);
        assert_eq!(
            s.matches("<path d=\"M").count(),
            2 + 2,
            "one dot path, one line path a panel"
        );
        assert_eq!(s.matches("<circle").count(), 1 + 2);
        assert!(s.contains("side (x–y)") && s.contains("top (x–z)"));
        assert!(s.contains("t = 0.1 s"));
        assert!(
            s.contains("<polygon"),
            "the ground's half-plane in the side view"
        );
    }

    #[test]
    fn top_view_orientation_is_right_handed() {
        // y up: seen from above with x to the right, +z points down the screen.
        let m = movie(1, 1);
        let [_, top] = panels(&m).0;
        assert!(top.flip);
        let a = top.y(&[0.0, 0.0, 0.0]);
        let b = top.y(&[0.0, 0.0, 1.0]);
        assert!(b > a);
        // z up: +y points up the screen.
        let mut m = movie(1, 1);
        m.up = 2;
        let [side, top] = panels(&m).0;
        assert!(!top.flip && side.v == 2 && top.v == 1);
    }

    #[test]
    fn movie_stays_within_the_frame_cap_and_the_byte_budget() {
        // 40 frames of 300 dots, about 2·300·14 B + 5 kB = 13 kB a frame, 0.5 MB in all, against a
        // budget of 200 kB (the same arithmetic as the real 4 MB, faster).
        let m = movie(40, 300);
        let svgs = within(&m, 30, 200_000);
        let total: usize = svgs.iter().map(|(_, s)| s.len()).sum();
        assert!(total + 4096 + 64 * svgs.len() <= 200_000, "{total} bytes");
        assert!(svgs.len() > 5 && svgs.len() < 30, "{} frames", svgs.len());
        assert_eq!(svgs[0].0, 0);
        assert_eq!(svgs.last().unwrap().0, 39);
        // Small frames: only the frame cap applies.
        let svgs = within_budget(&movie(MAX_FRAMES + 30, 1));
        assert_eq!(svgs.len(), MAX_FRAMES);
    }

    #[test]
    fn write_movie_writes_frames_and_player() {
        let dir = tempfile::tempdir().unwrap();
        let w = write_movie(dir.path(), "m", &movie(3, 2)).unwrap();
        assert_eq!(w.frames, ["m-000.svg", "m-001.svg", "m-002.svg"]);
        assert_eq!(w.dropped, 0);
        let on_disk: u64 = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().metadata().unwrap().len())
            .sum();
        assert_eq!(on_disk as usize, w.bytes);
        let html = std::fs::read_to_string(dir.path().join(&w.html)).unwrap();
        assert!(html.contains("\"m-000.svg\",\"m-001.svg\",\"m-002.svg\""));
        assert!(html.contains("type=\"range\"") && html.contains("id=\"play\""));
    }
}
