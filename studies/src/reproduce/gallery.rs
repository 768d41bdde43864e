//! The gallery page `index.html`: every figure with its caption and data link, and the scene players.

use super::scenes::WrittenScene;
use serde::Serialize;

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
