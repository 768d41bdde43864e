//! Scene views: a recorded particle scene ([`crate::record::SceneRecording`]) turned into a
//! [`crate::render::view::Movie`] ([`movie`], no solver) and written as SVG frames with a player ([`write_views`]).

use crate::Result;
use crate::output::prepare_dir;
use crate::record::SceneRecording;
use crate::render::plot::Color;
use crate::render::view::{
    Dot, Frame as ViewFrame, Movie, MovieFiles, Outline, Polyline, write_movie,
};
use std::path::Path;
use stepwise_particles::Shape;
use stepwise_particles::visual::Rgb;

fn color(c: Rgb) -> Color {
    Color(c.0, c.1, c.2)
}

fn arr(v: &stepwise_particles::Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Opacity of trails: visible, but under the particles.
pub const TRAIL_OPACITY: f64 = 0.45;
/// Trail width \[px\].
pub const TRAIL_WIDTH: f64 = 1.5;

/// The movie of a recording: each particle a dot coloured and sized by its system's material at its age,
/// with its trail as a polyline; the obstacles as outlines. Draws data only.
pub fn movie(rec: &SceneRecording, title: &str) -> Movie {
    let frames = rec
        .frames
        .iter()
        .map(|f| {
            let mut dots = Vec::new();
            let mut lines = Vec::new();
            for (k, particles) in f.systems.iter().enumerate() {
                let look = &rec.materials[k];
                for p in particles {
                    let (c, size) = look.at(p.age, p.radius);
                    let c = color(c);
                    dots.push(Dot {
                        p: arr(&p.position),
                        color: c,
                        radius: size,
                    });
                    if !p.trail.is_empty() {
                        let mut points = vec![arr(&p.position)];
                        points.extend(p.trail.iter().map(arr));
                        lines.push(Polyline {
                            points,
                            color: c,
                            width: TRAIL_WIDTH,
                            opacity: TRAIL_OPACITY,
                        });
                    }
                }
            }
            ViewFrame {
                t: f.t,
                dots,
                lines,
            }
        })
        .collect();
    let obstacles = rec
        .shapes
        .iter()
        .map(|s| match *s {
            Shape::Plane { origin, normal } => Outline::Plane {
                origin: arr(&origin),
                normal: arr(&normal),
            },
            Shape::Sphere { center, radius } => Outline::Sphere {
                center: arr(&center),
                radius,
                inside: false,
            },
            Shape::SphereInside { center, radius } => Outline::Sphere {
                center: arr(&center),
                radius,
                inside: true,
            },
            Shape::Capsule { c1, c2, radius } => Outline::Capsule {
                a: arr(&c1),
                b: arr(&c2),
                radius,
            },
            Shape::Box { min, max } => Outline::Box {
                min: arr(&min),
                max: arr(&max),
            },
        })
        .collect();
    // A legend only says something when there is more than one system.
    let legend = if rec.names.len() > 1 {
        rec.names
            .iter()
            .zip(&rec.materials)
            .map(|(n, m)| (n.clone(), color(m.keys()[0].color)))
            .collect()
    } else {
        Vec::new()
    };
    Movie {
        title: title.to_string(),
        up: rec.view.up,
        obstacles,
        legend,
        bounds: rec.view.bounds.map(|(lo, hi)| (arr(&lo), arr(&hi))),
        frames,
    }
}

/// Writes the recording's frames `<stem>-NNN.svg` and player `<stem>.html` into `dir` (created if needed).
pub fn write_views(
    dir: &Path,
    stem: &str,
    rec: &SceneRecording,
    title: &str,
) -> Result<MovieFiles> {
    prepare_dir(dir)?;
    write_movie(dir, stem, &movie(rec, title))
}
