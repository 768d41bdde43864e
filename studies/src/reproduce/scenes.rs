//! The example scenes `reproduce` renders: each run and recorded ([`crate::record`]), drawn
//! ([`crate::render`]) as SVG frames with a player in `scenes/<name>/`, and what was written.

use crate::Result;
use crate::study::Size;
use serde::Serialize;
use std::path::Path;
use stepwise_particles::Scene;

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

/// The example scenes `reproduce` renders, as (name, JSON): embedded, so the binary runs from any directory.
pub const SCENES: &[(&str, &str)] = &[
    ("fountain", include_str!("../../../scenes/fountain.json")),
    ("waterfall", include_str!("../../../scenes/waterfall.json")),
    ("vortex", include_str!("../../../scenes/vortex.json")),
    ("snow", include_str!("../../../scenes/snow.json")),
    ("rope", include_str!("../../../scenes/rope.json")),
    (
        "cloth-corners",
        include_str!("../../../scenes/cloth-corners.json"),
    ),
    (
        "cloth-sphere",
        include_str!("../../../scenes/cloth-sphere.json"),
    ),
];

/// At [`Size::Quick`], scenes run at most this long \[s\]…
pub const QUICK_SCENE_DURATION: f64 = 1.0;
/// …and show this many frames.
pub const QUICK_SCENE_FRAMES: usize = 8;

/// Runs the scene `json` (named `name`) at `size` and writes its frames and player into `out/scenes/<name>/`.
pub fn render_scene(out: &Path, name: &str, json: &str, size: Size) -> Result<WrittenScene> {
    let mut scene = stepwise_particles::Scene::from_json(json, &format!("{name}.json"))?;
    let frames = match size {
        Size::Quick => {
            scene.duration = scene.duration.min(QUICK_SCENE_DURATION);
            Some(QUICK_SCENE_FRAMES)
        }
        Size::Full => None,
    };
    if !scene.springs.is_empty() {
        return render_springs(out, name, &scene, frames);
    }
    let rec = crate::record::record(&scene, frames, |_, _| {})?;
    let dir = out.join("scenes").join(name);
    let w = crate::render::scene::write_views(&dir, name, &rec, name)?;
    Ok(WrittenScene {
        name: name.to_string(),
        html: format!("scenes/{name}/{}", w.html),
        // Two thirds in: the scene is under way (the first frame is often nearly empty).
        poster: format!("scenes/{name}/{}", w.frames[w.frames.len() * 2 / 3]),
        frames: w.frames.len(),
        bytes: w.bytes,
        duration: scene.duration,
        emitted: rec.result.stats.emitted,
        impacts: rec.result.collisions.len(),
        systems: rec
            .result
            .systems
            .iter()
            .map(|s| ScenePath {
                name: s.name.clone(),
                path: s.path.name().to_string(),
                flat_reason: s.flat_reason.clone(),
            })
            .collect(),
    })
}

/// Simulated time \[s\] of a spring scene in `reproduce --quick`.
pub const QUICK_SPRING_DURATION: f64 = 0.3;

/// Frames of a spring scene's movie in a full `reproduce`.
pub const SPRING_FRAMES: usize = 60;

/// `stepwise reproduce`'s rendering of a spring scene into `out/scenes/<name>/` (`frames`: `None` for
/// [`SPRING_FRAMES`]). Spring bodies emit nothing and their contacts are filtered, not located: both counts are 0.
pub fn render_springs(
    out: &Path,
    name: &str,
    scene: &Scene,
    frames: Option<usize>,
) -> Result<WrittenScene> {
    let dir = out.join("scenes").join(name);
    // A quick run (frames given) keeps the first QUICK_SPRING_DURATION seconds: a 32×32 cloth costs tens of
    // milliseconds a step even optimised.
    let mut scene = scene.clone();
    if frames.is_some() {
        scene.duration = scene.duration.min(QUICK_SPRING_DURATION);
    }
    let scene = &scene;
    crate::output::prepare_dir(&dir)?;
    let rec = crate::record::record_springs(scene, frames.unwrap_or(SPRING_FRAMES))?;
    let w = crate::render::cloth::write(&dir, name, &rec, name)?;
    Ok(WrittenScene {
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
    use crate::output::to_json;
    use crate::reproduce::gallery::index_html;

    fn scene(name: &str) -> &'static str {
        SCENES.iter().find(|(n, _)| *n == name).unwrap().1
    }

    /// The summary names each system's path and why one ran flat, in the report, the printed line and the
    /// gallery; a spring-body scene says which stepper ran it instead.
    #[test]
    fn rendered_scenes_say_which_path_each_system_took() {
        let dir = tempfile::tempdir().unwrap();
        let fountain =
            render_scene(dir.path(), "fountain", scene("fountain"), Size::Quick).unwrap();
        assert_eq!(
            fountain.systems,
            [ScenePath {
                name: "default".into(),
                path: "fused".into(),
                flat_reason: None
            }]
        );
        assert_eq!(fountain.paths_summary(), "fused");
        let json = to_json(&fountain);
        assert!(json.contains("\"path\": \"fused\""), "{json}");
        assert!(!json.contains("flat_reason"), "{json}");

        let mixed = r#"{"format_version": 1, "seed": 3, "duration": 0.2,
          "integrator": {"scheme": "rk4", "dt": 0.01},
          "forces": [{"type": "gravity", "g": [0, -9.81, 0]}],
          "colliders": [{"type": "plane", "origin": [0, 0, 0], "normal": [0, 1, 0]}],
          "systems": [
            {"name": "free", "emitters": [{"shape": {"type": "point", "at": [0, 1, 0]}, "speed": 1.0,
              "radius": 0.02, "rate": 100}]},
            {"name": "grains", "particle_collisions": true,
             "emitters": [{"shape": {"type": "box", "min": [-0.2, 0.5, -0.2], "max": [0.2, 0.9, 0.2]},
              "radius": 0.03, "rate": 200}]}]}"#;
        let m = render_scene(dir.path(), "mixed", mixed, Size::Quick).unwrap();
        let paths: Vec<_> = m.systems.iter().map(|s| s.path.as_str()).collect();
        assert_eq!(paths, ["fused", "flat"]);
        let why = m.systems[1].flat_reason.as_deref().unwrap();
        assert!(why.contains("systems[1].particle_collisions"), "{why}");
        let summary = m.paths_summary();
        assert!(
            summary.starts_with("free fused; grains flat (systems[1].particle_collisions"),
            "{summary}"
        );

        let rope = render_scene(dir.path(), "rope", scene("rope"), Size::Quick).unwrap();
        assert!(rope.systems.is_empty());
        assert!(rope.paths_summary().contains("Baraff–Witkin"));

        let html = index_html(&[], &[], &[fountain, m, rope]);
        for want in [
            "· path: fused</figcaption>",
            "· path: free fused; grains flat (systems[1].particle_collisions",
            "· path: spring bodies, Baraff–Witkin",
        ] {
            assert!(html.contains(want), "missing {want:?} in the gallery");
        }
    }

    fn scene_file(name: &str) -> Scene {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenes")
            .join(format!("{name}.json"));
        Scene::from_file(&path).unwrap()
    }

    #[test]
    fn spring_scene_movies_draw_every_body_as_lines() {
        let mut s = scene_file("cloth-corners");
        s.duration = 0.1;
        let rec = crate::record::record_springs(&s, 4).unwrap();
        let movie = crate::render::cloth::movie(&rec, "cloth-corners");
        assert_eq!(movie.frames.len(), 4);
        // 24 rows + 24 columns + 2 pin marks.
        assert_eq!(movie.frames[0].lines.len(), 24 + 24 + 2);
        let dir = tempfile::tempdir().unwrap();
        let w = crate::render::cloth::write(dir.path(), "cloth", &rec, "cloth-corners").unwrap();
        assert_eq!(w.frames.len(), 4);
        assert!(dir.path().join(&w.html).exists());
    }

    /// Writes the full example movies into `$CLOTH_MOVIES` (for looking at them; not run by CI).
    #[test]
    #[ignore]
    fn write_full_example_movies() {
        let out = std::env::var("CLOTH_MOVIES").unwrap_or("/tmp/cloth_movies".into());
        for name in ["rope", "cloth-corners", "cloth-sphere"] {
            let rec = crate::record::record_springs(&scene_file(name), 40).unwrap();
            let w = crate::render::cloth::write(Path::new(&out), name, &rec, name).unwrap();
            eprintln!("{name}: {} frames, {} bytes", w.frames.len(), w.bytes);
        }
    }
}
