//! Writers: every file is written atomically (a temporary file in the same directory, then a rename), so an
//! interrupted run never leaves a half-written chart or data file in place of a good one.

use crate::{Error, Result};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Creates `dir` (and its parents) and checks that a file can be written in it.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    // Probe now, so an unwritable directory is reported before minutes of computation.
    tempfile::NamedTempFile::new_in(dir)
        .map(drop)
        .map_err(|source| Error::Write {
            path: dir.to_path_buf(),
            source,
        })
}

/// The file a write to `path` lands in: a symlink's target (written through, so the link stays a link);
/// `path` itself otherwise. Anything but a regular file (a directory, a device, a FIFO) is refused rather
/// than replaced.
fn write_target(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    // A bounded walk down a chain of links (a loop is an error, as the OS reports it).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let t = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(d) if t.is_relative() => d.join(t),
                    _ => t,
                };
            }
            Ok(m) if !m.is_file() => {
                return Err(std::io::Error::other(
                    "not a regular file; refusing to replace it",
                ));
            }
            Ok(_) => return Ok(p),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(p),
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// Writes `bytes` to `path` atomically. A symlink is written through (its target is replaced); a path that is
/// not a regular file is an error, never replaced.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let err = |source| Error::Write {
        path: path.to_path_buf(),
        source,
    };
    let path = &write_target(path).map_err(err)?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(&dir).map_err(err)?;
    tmp.write_all(bytes).map_err(err)?;
    // Readable like any file the user writes (tempfile creates 0600), so a served gallery works.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(err)?;
    }
    tmp.as_file().sync_all().map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// Pretty JSON of any serializable value (with a trailing newline).
pub fn to_json<T: Serialize + ?Sized>(value: &T) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("study data serializes");
    s.push('\n');
    s
}

/// A CSV table built row by row; fields are quoted only when they need it.
#[derive(Debug, Clone, Default)]
pub struct Csv {
    text: String,
}

impl Csv {
    /// A table with this header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        let mut c = Csv::default();
        c.row(header);
        c
    }

    /// Appends a row.
    pub fn row<S: AsRef<str>>(&mut self, fields: &[S]) {
        let line: Vec<String> = fields
            .iter()
            .map(|f| {
                let f = f.as_ref();
                if f.contains([',', '"', '\n']) {
                    format!("\"{}\"", f.replace('"', "\"\""))
                } else {
                    f.to_string()
                }
            })
            .collect();
        self.text.push_str(&line.join(","));
        self.text.push('\n');
    }

    /// The table as text.
    pub fn as_str(&self) -> &str {
        &self.text
    }
}

/// Formats a float for CSV and tables with full precision (shortest round-trip representation).
pub fn num(v: f64) -> String {
    format!("{v}")
}

/// Lays out rows as an aligned text table, two spaces apart: numeric columns right-aligned, text columns
/// left-aligned.
pub fn aligned_table(header: &[String], rows: &[Vec<String>]) -> String {
    let cols = header.len();
    let mut w: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (i, c) in r.iter().enumerate().take(cols) {
            w[i] = w[i].max(c.chars().count());
        }
    }
    let numeric: Vec<bool> = (0..cols)
        .map(|i| {
            rows.iter().filter_map(|r| r.get(i)).all(|c| {
                c.is_empty()
                    || c.split_whitespace()
                        .next()
                        .is_some_and(|x| x.parse::<f64>().is_ok())
            })
        })
        .collect();
    let line = |r: &[String]| {
        let cells: Vec<String> = r
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if numeric[i] {
                    format!("{:>width$}", c, width = w[i])
                } else {
                    format!("{:<width$}", c, width = w[i])
                }
            })
            .collect();
        cells.join("  ").trim_end().to_string() + "\n"
    };
    let mut out = line(header);
    for r in rows {
        out.push_str(&line(r));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_only_when_needed() {
        let mut c = Csv::new(&["a", "b"]);
        c.row(&["1", "x,y"]);
        assert_eq!(c.as_str(), "a,b\n1,\"x,y\"\n");
    }

    #[cfg(unix)]
    #[test]
    fn atomic_write_goes_through_symlinks_and_spares_other_files() {
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real.csv");
        let link = d.path().join("link.csv");
        std::fs::write(&real, "old").unwrap();
        std::os::unix::fs::symlink("real.csv", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        let sub = d.path().join("dir");
        std::fs::create_dir(&sub).unwrap();
        let e = format!("{:#}", anyhow_free(write_atomic(&sub, b"x").unwrap_err()));
        assert!(e.contains("not a regular file"), "{e}");
        assert!(sub.is_dir());
    }

    fn anyhow_free(e: Error) -> String {
        let mut s = e.to_string();
        let mut src = std::error::Error::source(&e);
        while let Some(c) = src {
            s.push_str(&format!(": {c}"));
            src = c.source();
        }
        s
    }

    #[test]
    fn atomic_write_replaces() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("f.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }
}
