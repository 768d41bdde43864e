//! Movies of the spring scenes (ropes and cloths, the scene key `springs`): a recorded run
//! ([`crate::record::SpringRecording`]) drawn as polylines — a rope as one line, a cloth as its rows and
//! columns of structural springs — with the scene's obstacles as outlines ([`movie`]; no solver).

use crate::Result;
use crate::output::prepare_dir;
use crate::record::SpringRecording;
use crate::render::plot::Color;
use crate::render::view::{Frame, Movie, MovieFiles, Outline, Polyline, write_movie};
use std::path::Path;
use stepwise_particles::Vec3;
use stepwise_particles::scene::ColliderSpec;

const LINE: Color = Color(31, 119, 180);
const PINNED: Color = Color(214, 39, 40);

fn arr(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The polylines of one body's particle positions: chains of the drawn segments (rows and columns of a
/// cloth, the rope), each chain one polyline, and a short red cross-free mark at each pin.
fn body_lines(positions: &[Vec3], segments: &[(usize, usize)], pins: &[usize]) -> Vec<Polyline> {
    let mut lines: Vec<Polyline> = Vec::new();
    let mut current: Vec<[f64; 3]> = Vec::new();
    let mut last = usize::MAX;
    for &(a, b) in segments {
        if a != last {
            if current.len() > 1 {
                lines.push(Polyline {
                    points: std::mem::take(&mut current),
                    color: LINE,
                    width: 1.0,
                    opacity: 0.9,
                });
            }
            current = vec![arr(&positions[a])];
        }
        current.push(arr(&positions[b]));
        last = b;
    }
    if current.len() > 1 {
        lines.push(Polyline {
            points: current,
            color: LINE,
            width: 1.0,
            opacity: 0.9,
        });
    }
    for &p in pins {
        let c = positions[p];
        let d = 0.02;
        lines.push(Polyline {
            points: vec![
                arr(&(c - Vec3::new(d, 0.0, 0.0))),
                arr(&(c + Vec3::new(d, 0.0, 0.0))),
            ],
            color: PINNED,
            width: 3.0,
            opacity: 1.0,
        });
    }
    lines
}

/// Segments reordered into chains: a rope's (k, k+1) already chain; a cloth's structural springs come
/// row-interleaved, so rows (horizontal) and columns (vertical) are collected separately.
fn chains(segments: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut horizontal: Vec<(usize, usize)> = segments
        .iter()
        .copied()
        .filter(|&(a, b)| b == a + 1)
        .collect();
    let mut vertical: Vec<(usize, usize)> = segments
        .iter()
        .copied()
        .filter(|&(a, b)| b != a + 1)
        .collect();
    horizontal.sort_unstable();
    // Columns: order by column (a mod stride) then row; the stride is b − a of a vertical segment.
    if let Some(&(a, b)) = vertical.first() {
        let stride = b - a;
        vertical.sort_unstable_by_key(|&(a, _)| (a % stride, a / stride));
    }
    horizontal.extend(vertical);
    horizontal
}

/// The movie of a recorded spring run: each body's chains of segments as polylines with its pins marked, and
/// the scene's obstacles as outlines. Draws data only.
pub fn movie(rec: &SpringRecording, title: &str) -> Movie {
    let chained: Vec<Vec<(usize, usize)>> =
        rec.bodies.iter().map(|b| chains(&b.segments)).collect();
    let frames = rec
        .frames
        .iter()
        .map(|f| {
            let mut lines = Vec::new();
            for ((b, segments), positions) in rec.bodies.iter().zip(&chained).zip(&f.positions) {
                lines.extend(body_lines(positions, segments, &b.pins));
            }
            Frame {
                t: f.t,
                dots: Vec::new(),
                lines,
            }
        })
        .collect();
    let obstacles = rec
        .colliders
        .iter()
        .map(|c| match *c {
            ColliderSpec::Plane { origin, normal, .. } => Outline::Plane { origin, normal },
            ColliderSpec::Sphere {
                center,
                radius,
                inside,
                ..
            } => Outline::Sphere {
                center,
                radius,
                inside,
            },
            ColliderSpec::Capsule { c1, c2, radius, .. } => Outline::Capsule {
                a: c1,
                b: c2,
                radius,
            },
            ColliderSpec::Box { min, max, .. } => Outline::Box { min, max },
        })
        .collect();
    Movie {
        title: title.to_string(),
        up: 1,
        obstacles,
        legend: Vec::new(),
        bounds: None,
        frames,
    }
}

/// Writes the recording's frames `<stem>-NNN.svg` and player `<stem>.html` into `dir` (created if needed).
pub fn write(dir: &Path, stem: &str, rec: &SpringRecording, title: &str) -> Result<MovieFiles> {
    prepare_dir(dir)?;
    write_movie(dir, stem, &movie(rec, title))
}
