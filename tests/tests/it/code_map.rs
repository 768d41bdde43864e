//! ARCHITECTURE.md's code map matches the tree: every top-level module of every library and of the
//! command line (a file `name.rs` or a directory `name/` under a package's `src/`) is named there as
//! `` `name.rs`` or `` `name/``, so a module added, moved or renamed without its map entry fails here.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every package's `src/`: the crates under `crates/` and the studies.
fn sources() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    dirs.push(root().join("studies/src"));
    dirs.sort();
    dirs
}

#[test]
fn every_top_level_module_is_on_the_code_map() {
    let map = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut missing = Vec::new();
    let mut seen = 0;
    for src in sources() {
        for e in std::fs::read_dir(&src).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let token = if p.is_dir() {
                format!("`{name}/")
            } else if name.ends_with(".rs") && name != "lib.rs" && name != "main.rs" {
                format!("`{name}")
            } else {
                continue;
            };
            seen += 1;
            if !map.contains(&token) {
                missing.push(format!(
                    "{}",
                    p.strip_prefix(root()).unwrap_or(&p).display()
                ));
            }
        }
    }
    assert!(seen > 30, "the scan found only {seen} modules");
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md does not name these modules: {missing:?}"
    );
}
