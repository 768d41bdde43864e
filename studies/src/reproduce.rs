//! `stepwise reproduce`: runs every study of [`crate::studies::REGISTRY`], writes each figure's SVG and each
//! study's JSON into a directory, renders the example particle scenes of [`SCENES`] (frames and a player in
//! `scenes/<name>/`), and an `index.html` gallery showing every figure with its caption and linking the
//! scene players.

use crate::output::{prepare_dir, to_json, write_atomic};
use crate::plot::render_svg;
use crate::studies::{REGISTRY, Size};
use crate::{Error, Result};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

// What a rendered scene wrote lives with the scene views, which both scene renderers share.
pub use crate::view_scene::{ScenePath, WrittenScene};

/// One written figure.
#[derive(Debug, Clone, Serialize)]
pub struct WrittenFigure {
    /// The study that produced it.
    pub study: String,
    /// SVG file name.
    pub svg: String,
    /// Gallery title.
    pub title: String,
    /// Gallery caption.
    pub caption: String,
}

/// The example scenes `reproduce` renders, as (name, JSON): embedded, so the binary runs from any directory.
pub const SCENES: &[(&str, &str)] = &[
    ("fountain", include_str!("../../scenes/fountain.json")),
    ("waterfall", include_str!("../../scenes/waterfall.json")),
    ("vortex", include_str!("../../scenes/vortex.json")),
    ("snow", include_str!("../../scenes/snow.json")),
    ("rope", include_str!("../../scenes/rope.json")),
    (
        "cloth-corners",
        include_str!("../../scenes/cloth-corners.json"),
    ),
    (
        "cloth-sphere",
        include_str!("../../scenes/cloth-sphere.json"),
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
        return crate::cloth_view::render(out, name, &scene, frames);
    }
    let rec = crate::view_scene::record(&scene, frames, |_, _| {})?;
    let dir = out.join("scenes").join(name);
    let w = crate::view_scene::write_views(&dir, name, &rec, name)?;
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

/// What a reproduce run wrote and how long it took.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Output directory.
    pub out: String,
    /// The figures.
    pub figures: Vec<WrittenFigure>,
    /// JSON data files, one per study.
    pub data: Vec<String>,
    /// The rendered scenes.
    pub scenes: Vec<WrittenScene>,
    /// Seconds per study (computing, drawing and writing).
    pub seconds: Vec<(String, f64)>,
    /// Total seconds.
    pub total_seconds: f64,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The gallery page.
pub fn index_html(figures: &[WrittenFigure], data: &[String], scenes: &[WrittenScene]) -> String {
    let mut s = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>stepwise figures</title>\n\
         <style>body{font-family:'DejaVu Sans',sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#111}\
         figure{margin:2.5em 0}img{width:100%;border:1px solid #ddd}figcaption{margin-top:.6em;line-height:1.45}\
         h2{margin-bottom:.3em}</style>\n</head>\n<body>\n<h1>stepwise: figures reproduced from the lecture</h1>\n\
         <p>Every figure was computed by <code>stepwise reproduce</code>; the data behind each one is in the JSON \
         file linked under it.</p>\n",
    );
    for f in figures {
        let json = format!("{}.json", f.study);
        s.push_str(&format!(
            "<figure id=\"{stem}\">\n<h2>{title}</h2>\n<img src=\"{svg}\" alt=\"{title}\">\n<figcaption>{caption} \
             <a href=\"{svg}\">SVG</a> · <a href=\"{json}\">data</a></figcaption>\n</figure>\n",
            stem = escape(f.svg.trim_end_matches(".svg")),
            title = escape(&f.title),
            svg = escape(&f.svg),
            caption = escape(&f.caption),
            json = escape(&json),
        ));
    }
    if !scenes.is_empty() {
        s.push_str(
            "<h2 id=\"scenes\">Particle scenes</h2>\n<p>Each scene's frames (side and top views, particles coloured \
             and sized by their system's material over age, with short trails) play on its own page.</p>\n",
        );
        for sc in scenes {
            s.push_str(&format!(
                "<figure id=\"scene-{name}\">\n<h3>{name}</h3>\n<a href=\"{html}\"><img src=\"{poster}\" alt=\"{name}\"></a>\n\
                 <figcaption><a href=\"{html}\">play the {frames} frames</a> · {duration} s simulated, {emitted} particles \
                 emitted, {impacts} impacts located · path: {paths}</figcaption>\n</figure>\n",
                name = escape(&sc.name),
                html = escape(&sc.html),
                poster = escape(&sc.poster),
                frames = sc.frames,
                duration = crate::fmt::sig(sc.duration, 4),
                emitted = sc.emitted,
                impacts = sc.impacts,
                paths = escape(&sc.paths_summary()),
            ));
        }
    }
    s.push_str("<p>Data files: ");
    let links: Vec<String> = data
        .iter()
        .map(|d| format!("<a href=\"{0}\">{0}</a>", escape(d)))
        .collect();
    s.push_str(&links.join(", "));
    s.push_str("</p>\n</body>\n</html>\n");
    s
}

/// Runs every study at `size` and writes everything into `out`; `progress(done, total, name)` is called
/// before each study.
pub fn reproduce(
    out: &Path,
    size: Size,
    mut progress: impl FnMut(usize, usize, &str),
) -> Result<Report> {
    prepare_dir(out)?;
    let start = Instant::now();
    let mut figures = Vec::new();
    let mut data = Vec::new();
    let mut seconds = Vec::new();
    for (i, (name, runner)) in REGISTRY.iter().enumerate() {
        progress(i, REGISTRY.len(), name);
        let t = Instant::now();
        let o = runner(size)?;
        let json_name = format!("{}.json", o.name);
        write_atomic(&out.join(&json_name), to_json(&o.json).as_bytes())?;
        data.push(json_name);
        for f in &o.figures {
            let svg_name = format!("{}.svg", f.stem);
            let svg = render_svg(&f.chart, &svg_name)?;
            write_atomic(&out.join(&svg_name), svg.as_bytes())?;
            figures.push(WrittenFigure {
                study: o.name.to_string(),
                svg: svg_name,
                title: f.title.clone(),
                caption: f.caption.clone(),
            });
        }
        seconds.push((name.to_string(), t.elapsed().as_secs_f64()));
    }
    let mut scenes = Vec::new();
    for (name, json) in SCENES {
        progress(REGISTRY.len(), REGISTRY.len(), &format!("scene {name}"));
        let t = Instant::now();
        scenes.push(render_scene(out, name, json, size)?);
        seconds.push((format!("scene {name}"), t.elapsed().as_secs_f64()));
    }
    progress(REGISTRY.len(), REGISTRY.len(), "index.html");
    write_atomic(
        &out.join("index.html"),
        index_html(&figures, &data, &scenes).as_bytes(),
    )?;
    Ok(Report {
        out: out.display().to_string(),
        figures,
        data,
        scenes,
        seconds,
        total_seconds: start.elapsed().as_secs_f64(),
    })
}

/// An error for an output directory that cannot be used.
pub fn out_error(path: &Path, e: std::io::Error) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        source: e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
