//! JSON scenes (SI units): particles, forces, colliders and the integrator, parsed with errors that name the
//! JSON path, the line and the column. See `docs/scenes.md` for the schema with every default.
//!
//! - `schema.rs`: the serde types (what a file may say, with defaults);
//! - `build.rs`: validation and building — every rule, checked once, by the builders the run uses;
//! - `system.rs`: the built systems (flat or fused);
//! - `run.rs`: the frame loop on the ODE crate's time grid;
//! - `result.rs`: what a run produced;
//! - `locate.rs`: JSON path → line:column for errors.

mod build;
mod locate;
mod result;
mod run;
mod schema;
mod system;

pub use build::{SPRINGS_ONLY, SYSTEM_COLORS, View};
pub use locate::locate;
pub use result::{ParticleState, SceneResult, SystemSummary};
pub use schema::*;
pub use system::{Sim, SimPath, System};

use crate::Error;

impl Scene {
    /// Parses a scene; `file` names the source in errors.
    pub fn from_json(text: &str, file: &str) -> Result<Scene, Error> {
        Scene::from_json_with_path(text, file, None)
    }

    /// Parses a scene whose `integrator.path` is replaced by `path` when it is `Some` (a command line's
    /// `--path`), before validation: the file's own setting is then neither used nor checked, so a file
    /// that asks for `"fused"` where a system cannot take it still loads with `Some(PathSpec::Flat)`. The
    /// replacement itself is checked when the systems are built ([`Scene::build_systems`]), where the
    /// caller can say that it came from its override rather than from the file.
    pub fn from_json_with_path(
        text: &str,
        file: &str,
        path: Option<PathSpec>,
    ) -> Result<Scene, Error> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let mut scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = match e.path().to_string() {
                // serde_path_to_error's "?" is a value it never reached (the text ended or broke first).
                p if p == "?" || p == "." => "(top level)".to_string(),
                p => p,
            };
            let inner = e.into_inner();
            // serde_json ends its message with the position, which the error already carries.
            let full = inner.to_string();
            let suffix = format!(" at line {} column {}", inner.line(), inner.column());
            let what = full.strip_suffix(&suffix).unwrap_or(&full).to_string();
            Error::Parse {
                file: file.to_string(),
                line: inner.line().max(1),
                // serde_json reports column 0 right after a newline (at the end of a truncated file).
                column: inner.column().max(1),
                path,
                what,
            }
        })?;
        if path.is_some() {
            scene.integrator.path = path;
        }
        scene.validate(path.is_none()).map_err(|e| match e {
            // Point a value error at the value itself, as a parse error would be.
            Error::InvalidInput { field, what } => {
                let (line, column) = locate(text, &field);
                Error::Parse {
                    file: file.to_string(),
                    line,
                    column,
                    path: field,
                    what,
                }
            }
            other => other,
        })?;
        Ok(scene)
    }

    /// Reads and parses a scene file.
    pub fn from_file(path: &std::path::Path) -> Result<Scene, Error> {
        Scene::from_file_with_path(path, None)
    }

    /// Reads and parses a scene file, replacing its `integrator.path` by `stepping` when it is `Some`
    /// (see [`Scene::from_json_with_path`]).
    pub fn from_file_with_path(
        path: &std::path::Path,
        stepping: Option<PathSpec>,
    ) -> Result<Scene, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::invalid(
                path.display().to_string(),
                format!("cannot read the scene: {e}"),
            )
        })?;
        Scene::from_json_with_path(&text, &path.display().to_string(), stepping)
    }
}

/// The layout rules of `scene/` and `springs/`, checked from the sources (comment lines skipped).
#[cfg(test)]
mod layout {
    use std::path::{Path, PathBuf};

    fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                sources(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }

    /// A source file: path relative to `src/`, code lines with their numbers, total lines, first line.
    type Source = (String, Vec<(usize, String)>, usize, String);

    fn files() -> Vec<Source> {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut paths = Vec::new();
        sources(&src, &mut paths);
        paths
            .into_iter()
            .map(|p| {
                let text = std::fs::read_to_string(&p).unwrap();
                let rel = p.strip_prefix(&src).unwrap().display().to_string();
                let code = text
                    .lines()
                    .enumerate()
                    .filter(|(_, l)| !l.trim_start().starts_with("//"))
                    .map(|(i, l)| (i + 1, l.to_string()))
                    .collect();
                let first = text.lines().next().unwrap_or("").to_string();
                (rel, code, text.lines().count(), first)
            })
            .collect()
    }

    /// Only `scene/build.rs` (with its child `scene/build/`) validates a scene: the schema's value types are
    /// read nowhere else (`schema.rs` defines them, `mod.rs` and `lib.rs` re-export them), so no other file
    /// can check one.
    #[test]
    fn only_the_build_reads_the_schema() {
        const SPECS: &[&str] = &[
            "ColliderSpec",
            "ForceSpec",
            "FalloffSpec",
            "EmitterSpec",
            "EmitterShapeSpec",
            "ParticleSpec",
            "SystemSpec",
            "VisualSpec",
            "VisualKeySpec",
            "ViewSpec",
            "AxisSpec",
            "PoolSpec",
            "WhenFullSpec",
            "MaterialSpec",
            "IntegratorSpec",
            "SpringBodySpec",
            "CommonSpec",
            "KindSpec",
            "PinMotionSpec",
            "CornerSpec",
            "EdgeSpec",
            "SolverSpec",
            "RopePin",
        ];
        let allowed = |f: &str| {
            f == "scene/schema.rs"
                || f == "scene/build.rs"
                || f.starts_with("scene/build/")
                || f == "scene/mod.rs"
                || f == "lib.rs"
        };
        let mut bad = Vec::new();
        for (f, code, _, _) in files().iter().filter(|(f, ..)| !allowed(f)) {
            for (n, l) in code {
                if let Some(s) = SPECS.iter().find(|s| l.contains(*s)) {
                    bad.push(format!("{f}:{n}: names {s}"));
                }
            }
        }
        assert!(bad.is_empty(), "{bad:#?}");
    }

    /// No import circle between `scene` and `springs`: `springs/` never refers to the scene module.
    #[test]
    fn springs_never_refer_to_the_scene() {
        let bad: Vec<String> = files()
            .iter()
            .filter(|(f, ..)| f.starts_with("springs/"))
            .flat_map(|(f, code, ..)| {
                code.iter()
                    .filter(|(_, l)| l.contains("crate::scene") || l.contains("Scene"))
                    .map(move |(n, _)| format!("{f}:{n}"))
            })
            .collect();
        assert!(bad.is_empty(), "{bad:#?}");
    }

    /// No file of `scene/` or `springs/` above 800 lines without a `// Long file: <reason>` line at its top.
    #[test]
    fn long_files_state_a_reason() {
        let bad: Vec<String> = files()
            .iter()
            .filter(|(f, _, lines, first)| {
                (f.starts_with("scene/") || f.starts_with("springs/"))
                    && *lines > 800
                    && !first.starts_with("// Long file:")
            })
            .map(|(f, _, lines, _)| format!("{f}: {lines} lines"))
            .collect();
        assert!(bad.is_empty(), "{bad:#?}");
    }
}
