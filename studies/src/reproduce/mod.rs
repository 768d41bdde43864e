//! `stepwise reproduce`: runs every study of [`crate::study::REGISTRY`], writes each figure's SVG and each
//! study's JSON into a directory, renders the example particle scenes of [`SCENES`] (frames and a player in
//! `scenes/<name>/`), and an `index.html` gallery showing every figure with its caption and linking the
//! scene players.

use crate::output::{prepare_dir, to_json, write_atomic};
use crate::render::plot::render_svg;
use crate::study::{REGISTRY, Size};
use crate::{Error, Result};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

mod gallery;
mod scenes;

pub use gallery::{WrittenFigure, index_html};
pub use scenes::{
    QUICK_SCENE_DURATION, QUICK_SCENE_FRAMES, QUICK_SPRING_DURATION, SCENES, SPRING_FRAMES,
    ScenePath, WrittenScene, render_scene, render_springs,
};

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
    for (i, study) in REGISTRY.iter().enumerate() {
        let name = study.name();
        progress(i, REGISTRY.len(), name);
        let t = Instant::now();
        let o = study.output(size)?;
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
