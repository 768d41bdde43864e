//! Scene views: a particle scene run with a frame recorder ([`record`], data), turned into a
//! [`crate::view::Movie`] ([`movie`], no solver) and written as SVG frames with a player ([`write_views`]).

use crate::Result;
use crate::output::prepare_dir;
use crate::plot::Color;
use crate::view::{Dot, Frame as ViewFrame, Movie, MovieFiles, Outline, Polyline, write_movie};
use serde::Serialize;
use std::path::Path;
use stepwise_particles::frames::{Frame, Recorder};
use stepwise_particles::scene::{System, View};
use stepwise_particles::visual::{Rgb, VisualMaterial};
use stepwise_particles::world::ParticleView;
use stepwise_particles::{Scene, SceneResult, Shape};

/// One rendered scene.
#[derive(Debug, Clone, Serialize)]
pub struct WrittenScene {
    /// Scene name.
    pub name: String,
    /// The player page, relative to the output directory.
    pub html: String,
    /// The frame shown in the gallery (two thirds in), relative to the output directory.
    pub poster: String,
    /// Frames written.
    pub frames: usize,
    /// Bytes written (frames and page).
    pub bytes: usize,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Particles emitted (all systems).
    pub emitted: u64,
    /// Impacts located (all systems).
    pub impacts: usize,
    /// Each particle system and the path it ran on, as in `stepwise scene run --json`; empty for a scene of
    /// spring bodies, which Baraff–Witkin's implicit step integrates (neither particle path applies).
    pub systems: Vec<ScenePath>,
}

/// The integration path one particle system of a rendered scene took.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ScenePath {
    /// The system's name (`"default"` for a scene without `systems`).
    pub name: String,
    /// `"fused"` or `"flat"`.
    pub path: String,
    /// Why the system ran on the flat path (absent on the fused path).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flat_reason: Option<String>,
}

impl WrittenScene {
    /// One line saying how the scene was integrated: `fused`, `flat (why)`, `fused; grains flat (why)`
    /// per system when they differ, or the spring bodies' implicit step.
    pub fn paths_summary(&self) -> String {
        let one = |s: &ScenePath| match &s.flat_reason {
            Some(why) => format!("{} ({why})", s.path),
            None => s.path.clone(),
        };
        match self.systems.as_slice() {
            [] => "spring bodies, Baraff–Witkin's implicit step".to_string(),
            [s] => one(s),
            many => many
                .iter()
                .map(|s| format!("{} {}", s.name, one(s)))
                .collect::<Vec<_>>()
                .join("; "),
        }
    }
}

/// A scene run with its recorded frames.
#[derive(Debug, Clone)]
pub struct SceneRecording {
    /// The run's result (as `stepwise scene run` reports it).
    pub result: SceneResult,
    /// The frames, at the view's frame times.
    pub frames: Vec<Frame>,
    /// System names, in scene order.
    pub names: Vec<String>,
    /// System looks, in scene order.
    pub materials: Vec<VisualMaterial>,
    /// The obstacles.
    pub shapes: Vec<Shape>,
    /// The validated view settings (with the frame count actually used).
    pub view: View,
}

/// Runs `scene`, recording `frames` frames (default: the scene's `view.frames`) evenly over its duration;
/// `also(systems, output)` sees every step as [`Scene::run_systems`] shows it (for trajectories).
pub fn record(
    scene: &Scene,
    frames: Option<usize>,
    mut also: impl FnMut(&[System], bool),
) -> std::result::Result<SceneRecording, stepwise_particles::Error> {
    let mut view = scene.view()?;
    if let Some(n) = frames {
        view.frames = n.max(1);
    }
    let mut recorder = Recorder::new(
        Recorder::even_times(view.frames, scene.duration),
        view.trail,
        scene.integrator.dt,
    );
    let mut names = Vec::new();
    let mut materials = Vec::new();
    let mut shapes = Vec::new();
    let result = scene.run_systems(|systems, output| {
        if names.is_empty() {
            names = systems.iter().map(|s| s.name.clone()).collect();
            materials = systems.iter().map(|s| s.material.clone()).collect();
            shapes = systems[0].sim.colliders().iter().map(|c| c.shape).collect();
        }
        recorder.observe(systems[0].sim.time(), systems.iter().map(|s| &s.sim));
        also(systems, output);
    })?;
    Ok(SceneRecording {
        result,
        frames: recorder.into_frames(),
        names,
        materials,
        shapes,
        view,
    })
}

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
