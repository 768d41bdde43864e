//! Every `stepwise` command of a code block in README.md and docs/*.md runs as shown: lines starting with
//! `stepwise ` in a block succeed (run in a scratch directory, so the files they write land there), and
//! transcripts (`$ stepwise ...` followed by its output) fail with exit 1 printing exactly that output.
//! Inline mentions in prose (`stepwise reproduce`) name subcommands and are not run.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Splits a command line as a POSIX shell does for plain words and double-quoted ones.
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let (mut quoted, mut any) = (false, false);
    for c in line.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    assert!(!quoted, "unbalanced quotes in {line}");
    if any {
        out.push(cur);
    }
    out
}

/// (file, command, expected stderr of a transcript) of every command in a code block.
fn commands() -> Vec<(PathBuf, String, Option<String>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let mut in_block = false;
        let mut transcript: Option<(String, usize, Vec<String>)> = None;
        let mut flush = |t: &mut Option<(String, usize, Vec<String>)>| {
            if let Some((cmd, _, lines)) = t.take() {
                out.push((f.clone(), cmd, Some(lines.join("\n"))));
            }
        };
        let mut block_cmds = Vec::new();
        for line in text.lines() {
            let trimmed = line.trim_start();
            if trimmed.starts_with("```") {
                flush(&mut transcript);
                in_block = !in_block;
                continue;
            }
            if !in_block {
                continue;
            }
            let indent = line.len() - trimmed.len();
            if let Some(cmd) = trimmed.strip_prefix("$ stepwise ") {
                flush(&mut transcript);
                transcript = Some((cmd.to_string(), indent, Vec::new()));
            } else if let Some((_, ind, lines)) = &mut transcript {
                lines.push(line.get(*ind..).unwrap_or("").to_string());
            } else if let Some(cmd) = trimmed.strip_prefix("stepwise ") {
                // A trailing comment is not part of the command.
                let cmd = cmd.split("  #").next().unwrap().trim();
                block_cmds.push((f.clone(), cmd.to_string(), None));
            }
        }
        out.extend(block_cmds);
    }
    out
}

#[test]
fn every_documented_command_runs_as_shown() {
    let cmds = commands();
    // The guide's "Your own equation" section is in the scan (its commands cannot silently drop out).
    for want in ["--accel", "--param mu=100", "--energy", "--plot x,x_v"] {
        assert!(
            cmds.iter().any(|(_, c, _)| c.contains(want)),
            "no documented command uses {want}"
        );
    }
    assert!(cmds.iter().filter(|c| c.2.is_some()).count() >= 4);
    let dir = tempfile::tempdir().unwrap();
    for (file, cmd, expected) in &cmds {
        let o = Command::new(env!("CARGO_BIN_EXE_stepwise"))
            .args(words(cmd))
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        match expected {
            None => assert!(
                o.status.success(),
                "{}: stepwise {cmd} failed: {stderr}",
                file.display()
            ),
            Some(want) => {
                assert_eq!(
                    o.status.code(),
                    Some(1),
                    "{}: stepwise {cmd}",
                    file.display()
                );
                assert_eq!(
                    stderr.trim_end(),
                    want.trim_end(),
                    "{}: stepwise {cmd}",
                    file.display()
                );
            }
        }
    }
}
