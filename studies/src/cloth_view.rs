//! Movies of the spring scenes (ropes and cloths, the scene key `springs`): the bodies run by
//! [`SpringBodies::run`] with frames recorded at even times (data), drawn by the view layer
//! ([`crate::view`]) as polylines — a rope as one line, a cloth as its rows and columns of structural
//! springs — with the scene's obstacles as outlines. `stepwise reproduce` writes the three example scenes.

use crate::Result;
use crate::output::prepare_dir;
use crate::plot::Color;
use crate::view::{Frame, Movie, MovieFiles, Outline, Polyline, write_movie};
use std::path::Path;
use stepwise_particles::Scene;
use stepwise_particles::Vec3;
use stepwise_particles::cloth::End;
use stepwise_particles::cloth_scene::SpringBodies;
use stepwise_particles::scene::ColliderSpec;

/// The example spring scenes that `stepwise reproduce` renders (file stems in `scenes/`).
pub const SCENES: [&str; 3] = ["rope", "cloth-corners", "cloth-sphere"];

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

/// Runs the spring bodies of `scene` to its duration, recording `frames` frames evenly in time, and
/// returns the movie.
pub fn record(
    scene: &Scene,
    frames: usize,
    title: &str,
) -> std::result::Result<Movie, stepwise_particles::Error> {
    let frames = frames.max(2);
    let dt = scene.integrator.dt;
    let times: Vec<f64> = (0..frames)
        .map(|k| scene.duration * k as f64 / (frames - 1) as f64)
        .collect();
    let mut next = 0;
    let mut out = Vec::with_capacity(frames);
    SpringBodies::run(scene, |t, bodies| {
        // The first step at or after each frame time (to half a step).
        while next < times.len() && t >= times[next] - 0.5 * dt {
            let mut lines = Vec::new();
            for b in &bodies.bodies {
                let pins: Vec<usize> = (0..b.system.n_particles())
                    .filter(|&k| matches!(b.system.role(k), End::Pinned(_)))
                    .collect();
                lines.extend(body_lines(&b.positions(), &chains(&b.segments), &pins));
            }
            out.push(Frame {
                t,
                dots: Vec::new(),
                lines,
            });
            next += 1;
        }
    })?;
    let obstacles = scene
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
    Ok(Movie {
        title: title.to_string(),
        up: 1,
        obstacles,
        legend: Vec::new(),
        bounds: None,
        frames: out,
    })
}

/// Writes `<stem>-NNN.svg` frames and the `<stem>.html` player of a spring scene into `dir`.
pub fn write(
    dir: &Path,
    stem: &str,
    scene: &Scene,
    frames: usize,
    title: &str,
) -> Result<MovieFiles> {
    prepare_dir(dir)?;
    let movie = record(scene, frames, title).map_err(crate::Error::from)?;
    write_movie(dir, stem, &movie)
}

/// Simulated time \[s\] of a spring scene in `reproduce --quick`.
pub const QUICK_DURATION: f64 = 0.3;

/// Frames of a spring scene's movie in a full `reproduce`.
pub const FRAMES: usize = 60;

/// `stepwise reproduce`'s rendering of a spring scene into `out/scenes/<name>/` (`frames`: `None` for
/// [`FRAMES`]). Spring bodies emit nothing and their contacts are filtered, not located: both counts are 0.
pub fn render(
    out: &Path,
    name: &str,
    scene: &Scene,
    frames: Option<usize>,
) -> Result<crate::view_scene::WrittenScene> {
    let dir = out.join("scenes").join(name);
    // A quick run (frames given) keeps the first QUICK_DURATION seconds: a 32×32 cloth costs tens of
    // milliseconds a step even optimised.
    let mut scene = scene.clone();
    if frames.is_some() {
        scene.duration = scene.duration.min(QUICK_DURATION);
    }
    let scene = &scene;
    let w = write(&dir, name, scene, frames.unwrap_or(FRAMES), name)?;
    Ok(crate::view_scene::WrittenScene {
        name: name.to_string(),
        html: format!("scenes/{name}/{}", w.html),
        // Two thirds in, like the particle scenes: the bodies have moved.
        poster: format!("scenes/{name}/{}", w.frames[w.frames.len() * 2 / 3]),
        frames: w.frames.len(),
        bytes: w.bytes,
        duration: scene.duration,
        emitted: 0,
        impacts: 0,
        // Spring bodies have no particle systems (and so no fused or flat path).
        systems: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(name: &str) -> Scene {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenes")
            .join(format!("{name}.json"));
        Scene::from_file(&path).unwrap()
    }

    #[test]
    fn spring_scene_movies_draw_every_body_as_lines() {
        let mut s = scene("cloth-corners");
        s.duration = 0.1;
        let movie = record(&s, 4, "cloth-corners").unwrap();
        assert_eq!(movie.frames.len(), 4);
        // 24 rows + 24 columns + 2 pin marks.
        assert_eq!(movie.frames[0].lines.len(), 24 + 24 + 2);
        let dir = tempfile::tempdir().unwrap();
        let w = write(dir.path(), "cloth", &s, 4, "cloth-corners").unwrap();
        assert_eq!(w.frames.len(), 4);
        assert!(dir.path().join(&w.html).exists());
    }

    /// Writes the full example movies into `$CLOTH_MOVIES` (for looking at them; not run by CI).
    #[test]
    #[ignore]
    fn write_full_example_movies() {
        let out = std::env::var("CLOTH_MOVIES").unwrap_or("/tmp/cloth_movies".into());
        for name in SCENES {
            let w = write(Path::new(&out), name, &scene(name), 40, name).unwrap();
            eprintln!("{name}: {} frames, {} bytes", w.frames.len(), w.bytes);
        }
    }
}
