//! The layout rules of `stepwise-particles`, checked from its sources (every `.rs` file under `src/` read
//! with `std::fs`; comments, string literals and `#[cfg(test)]` modules skipped; each rule names the
//! offending `file:line`):
//!
//! - only `physics/contact.rs` defines the contact rules (`resolve_impact`, `update_resting`,
//!   `resting_friction`, `friction_kick`, `clamp_inward`): both stepping paths call the one copy;
//! - the two kernels `world/flat.rs` and `world/fused.rs` never name each other (they share `world/mod.rs`,
//!   `physics/` and `pool.rs`);
//! - `physics/` and `pool.rs` never name `world` (no import circle between the layers);
//! - nothing matches on `Scheme` variants: the scheme registry of `stepwise-ode` answers for them.

use std::path::{Path, PathBuf};

/// Identifiers with their line numbers, comments and literals dropped, test modules skipped.
fn idents(src: &str) -> Vec<(String, usize)> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && c.get(i + 1) == Some(&'*') {
            i += 2;
            while i < c.len() && !(c[i] == '*' && c.get(i + 1) == Some(&'/')) {
                line += usize::from(c[i] == '\n');
                i += 1;
            }
            i += 2;
        } else if ch == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                line += usize::from(c.get(i) == Some(&'\n'));
                i += 1;
            }
            i += 1;
        } else if ch == '\'' {
            // A char literal ('x', '\n') or a lifetime ('a): skip the quote and, for a char, its body.
            if c.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
        } else if ch.is_alphabetic() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push((c[start..i].iter().collect(), line));
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(("::".to_string(), line));
            i += 2;
        } else {
            i += 1;
        }
    }
    // Drop everything from `#[cfg(test)] mod` on: the crate keeps its unit tests at the end of a file.
    if let Some(at) = out
        .windows(3)
        .position(|w| w[0].0 == "cfg" && w[1].0 == "test" && w[2].0 == "mod")
    {
        out.truncate(at);
    }
    out
}

fn sources() -> Vec<(String, Vec<(String, usize)>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p: PathBuf = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p
                    .strip_prefix(&root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                files.push((rel, idents(&std::fs::read_to_string(&p).unwrap())));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn only_physics_contact_defines_the_contact_rules() {
    let rules = [
        "resolve_impact",
        "update_resting",
        "resting_friction",
        "friction_kick",
        "clamp_inward",
    ];
    let mut bad = Vec::new();
    for (file, ids) in sources() {
        for w in ids.windows(2) {
            if w[0].0 == "fn" && rules.contains(&w[1].0.as_str()) && file != "physics/contact.rs" {
                bad.push(format!("{file}:{}: fn {}", w[1].1, w[1].0));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "contact rules outside physics/contact.rs: {bad:#?}"
    );
}

#[test]
fn the_kernels_do_not_name_each_other_and_physics_does_not_name_world() {
    let rules: [(&str, &[&str]); 4] = [
        ("world/flat.rs", &["fused", "FusedWorld", "FusedOptions"]),
        ("world/fused.rs", &["flat", "World", "SystemProblem"]),
        ("physics/", &["world"]),
        ("pool.rs", &["world"]),
    ];
    let mut bad = Vec::new();
    for (file, ids) in sources() {
        for (prefix, banned) in rules {
            if !file.starts_with(prefix) {
                continue;
            }
            for (id, line) in &ids {
                if banned.contains(&id.as_str()) {
                    bad.push(format!("{file}:{line}: names {id}"));
                }
            }
        }
    }
    assert!(bad.is_empty(), "layering broken: {bad:#?}");
}

#[test]
fn no_match_on_scheme_variants() {
    let variants = [
        "ExplicitRk",
        "Verlet",
        "VelocityVerlet",
        "Splitting",
        "Implicit",
        "LinearImplicitEuler",
        "Embedded",
        "Rosenbrock",
        "Radau5",
    ];
    let mut bad = Vec::new();
    for (file, ids) in sources() {
        for w in ids.windows(3) {
            if w[0].0 == "Scheme" && w[1].0 == "::" && variants.contains(&w[2].0.as_str()) {
                bad.push(format!("{file}:{}: Scheme::{}", w[2].1, w[2].0));
            }
        }
    }
    assert!(bad.is_empty(), "matches on Scheme variants: {bad:#?}");
}
