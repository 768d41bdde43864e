//! The layering of `stepwise-ode`, checked from its sources: every `.rs` file under `crates/ode/src` is read
//! with `std::fs`, its `crate::…`, `super::…` and `self::…` paths (in `use` trees and in code, with
//! `super::` resolved against the file's module and its inline modules, and `crate::X` resolved through
//! the crate root's `pub use`s) become edges between top-level modules, and each rule is a `#[test]` that
//! names the offending `file:line`:
//!
//! - no import circle between the top-level modules;
//! - `schemes/` never refers to `solver`, `method`, `integrate` or `driver*`;
//! - `method/` and `solver/` never refer to `integrate`, `driver*` or `events`;
//! - `kernel/` and `control/` (shared arithmetic and step-size control) never refer to `schemes`, `method`,
//!   `solver`, `integrate`, `driver*` or `events`;
//! - only `schemes/` matches on `Scheme::` variants (a match arm or another pattern);
//! - no file above 800 lines without a `// Long file: <reason>` line at its top.
//!
//! Two rules read the whole workspace (every `.rs` file and `Cargo.toml` outside `target/` and hidden
//! directories, test code included):
//!
//! - only `crates/linalg` (`stepwise-linalg`) names `faer`, in code and as a dependency;
//! - `crates/linalg` depends on nothing in the workspace (no `stepwise-*` dependency, no `stepwise_*`
//!   path), so no import circle can run through it.
//!
//! Comments, doc comments and string literals are skipped, and so is code in `#[cfg(test)]` modules (the
//! layering is the library's; a unit test may drive its module through a higher layer). Dependency-free:
//! a small lexer, not `syn`.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::Path;

// ---------------------------------------------------------------------------------------------------
// Lexer: identifiers and punctuation with line numbers; comments, strings and chars dropped.

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Punct(&'static str),
    Other,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    line: usize,
}

impl Token {
    fn is(&self, p: &str) -> bool {
        matches!(&self.tok, Tok::Punct(q) if *q == p)
    }
    fn ident(&self) -> Option<&str> {
        match &self.tok {
            Tok::Ident(s) => Some(s.as_str()),
            _ => None,
        }
    }
    fn is_ident(&self, s: &str) -> bool {
        self.ident() == Some(s)
    }
}

const PUNCT2: &[&str] = &[
    "::", "=>", "==", "!=", "<=", ">=", "->", "&&", "||", "..", "+=", "-=",
];
const PUNCT1: &[&str] = &[
    "{", "}", "(", ")", "[", "]", ";", ",", ":", "=", "|", "!", "#", "<", ">", "&", "*", "+", "-",
    "/", ".", "$", "?", "@", "^", "%", "~",
];

fn lex(src: &str) -> Vec<Token> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let count_lines = |a: usize, b: usize, line: &mut usize| {
        *line += c[a..b].iter().filter(|&&x| x == '\n').count();
    };
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && c.get(i + 1) == Some(&'*') {
            let (start, mut depth) = (i, 0usize);
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            count_lines(start, i.min(c.len()), &mut line);
        } else if ch == '"' {
            let start = i;
            i = skip_quoted(&c, i + 1);
            count_lines(start, i, &mut line);
            out.push(Token {
                tok: Tok::Other,
                line,
            });
        } else if ch == '\'' {
            // A char literal ('x', '\n', '\u{..}') or a lifetime ('a).
            if c.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push(Token {
                    tok: Tok::Other,
                    line,
                });
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push(Token {
                    tok: Tok::Other,
                    line,
                });
            } else {
                i += 1;
                while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                    i += 1;
                }
                out.push(Token {
                    tok: Tok::Other,
                    line,
                });
            }
        } else if ch.is_alphabetic() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            let prefix = matches!(word.as_str(), "r" | "b" | "br" | "c" | "cr");
            if prefix && (c.get(i) == Some(&'"') || c.get(i) == Some(&'#')) {
                // A raw or byte string: r"…", r#"…"#, b"…", br#"…"#; r#ident is a raw identifier.
                let raw = word.contains('r');
                let mut hashes = 0;
                let mut j = i;
                while raw && c.get(j) == Some(&'#') {
                    hashes += 1;
                    j += 1;
                }
                if c.get(j) == Some(&'"') {
                    let start = i;
                    if raw {
                        j += 1;
                        loop {
                            if j >= c.len() {
                                break;
                            }
                            if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                                j += 1 + hashes;
                                break;
                            }
                            j += 1;
                        }
                        i = j;
                    } else {
                        i = skip_quoted(&c, j + 1);
                    }
                    count_lines(start, i, &mut line);
                    out.push(Token {
                        tok: Tok::Other,
                        line,
                    });
                    continue;
                }
                if word == "r" && hashes == 1 {
                    // r#ident
                    let s = j;
                    let mut k = j;
                    while k < c.len() && (c[k].is_alphanumeric() || c[k] == '_') {
                        k += 1;
                    }
                    out.push(Token {
                        tok: Tok::Ident(c[s..k].iter().collect()),
                        line,
                    });
                    i = k;
                    continue;
                }
            }
            out.push(Token {
                tok: Tok::Ident(word),
                line,
            });
        } else if ch.is_ascii_digit() {
            while i < c.len()
                && (c[i].is_alphanumeric()
                    || c[i] == '_'
                    || (c[i] == '.' && c.get(i + 1).is_some_and(|d| d.is_ascii_digit())))
            {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Other,
                line,
            });
        } else {
            let two: String = c[i..(i + 2).min(c.len())].iter().collect();
            if let Some(p) = PUNCT2.iter().find(|p| **p == two) {
                out.push(Token {
                    tok: Tok::Punct(p),
                    line,
                });
                i += 2;
            } else {
                let one = ch.to_string();
                let tok = match PUNCT1.iter().find(|p| **p == one) {
                    Some(p) => Tok::Punct(p),
                    None => Tok::Other,
                };
                out.push(Token { tok, line });
                i += 1;
            }
        }
    }
    out
}

/// The index after the closing quote of a string whose body starts at `i`.
fn skip_quoted(c: &[char], mut i: usize) -> usize {
    while i < c.len() {
        match c[i] {
            '\\' => i += 2,
            '"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

// ---------------------------------------------------------------------------------------------------
// Modules, references and the graph.

/// A source file: its path relative to the crate's `src/` (with `/`) and its text.
#[derive(Debug, Clone)]
struct SourceFile {
    rel: String,
    text: String,
}

/// A reference from one place of the sources to a module path (absolute, from the crate root).
#[derive(Debug, Clone)]
struct Ref {
    file: String,
    line: usize,
    /// The referring module (file module plus inline modules).
    from: Vec<String>,
    /// The referenced path, absolute; its first segment is a top-level module after root re-exports are
    /// resolved (see [`Crate::top_of`]).
    to: Vec<String>,
}

/// A `Scheme::Variant` used as a pattern.
#[derive(Debug, Clone)]
struct Hit {
    file: String,
    line: usize,
    what: String,
}

/// What the scan of one file found.
#[derive(Debug, Default)]
struct Scan {
    refs: Vec<Ref>,
    scheme_patterns: Vec<Hit>,
    /// Child modules declared with `mod x;` under `#[cfg(test)]`.
    test_children: Vec<String>,
}

/// The module path of a file: `lib.rs` is the root, `a/mod.rs` and `a.rs` are `a`, `a/b.rs` is `a::b`.
fn module_of(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    let last = parts.pop().expect("a file name");
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && !(parts.is_empty() && (stem == "lib" || stem == "main")) {
        parts.push(stem.to_string());
    }
    parts
}

/// Parses a path starting at `toks[i]` (`crate`, `super`, `self`, or a relative first segment), expanding
/// use groups; pushes each path (segments as written, its line, its `as` alias) and returns the index
/// after the path.
fn parse_path(
    toks: &[Token],
    mut i: usize,
    prefix: Vec<String>,
    out: &mut Vec<(Vec<String>, usize, Option<String>)>,
) -> usize {
    let mut path = prefix;
    loop {
        match toks.get(i) {
            Some(t) if t.is("{") => {
                // A use group: comma-separated subtrees sharing the prefix.
                i += 1;
                loop {
                    match toks.get(i) {
                        None => return i,
                        Some(t) if t.is("}") => return i + 1,
                        Some(t) if t.is(",") => i += 1,
                        Some(_) => {
                            let before = i;
                            i = parse_path(toks, i, path.clone(), out);
                            if i == before {
                                i += 1;
                            }
                        }
                    }
                }
            }
            Some(t) if t.is("*") => {
                out.push((path, t.line, None));
                return i + 1;
            }
            Some(t) => match t.ident() {
                Some(id) => {
                    path.push(id.to_string());
                    let line = t.line;
                    i += 1;
                    if toks.get(i).is_some_and(|t| t.is("::"))
                        && toks
                            .get(i + 1)
                            .is_some_and(|t| t.ident().is_some() || t.is("{") || t.is("*"))
                    {
                        i += 1;
                        continue;
                    }
                    let mut alias = None;
                    if toks.get(i).is_some_and(|t| t.is_ident("as")) {
                        alias = toks.get(i + 1).and_then(|t| t.ident()).map(str::to_string);
                        i += 2;
                    }
                    out.push((path, line, alias));
                    return i;
                }
                None => {
                    if !path.is_empty() {
                        out.push((path, t.line, None));
                    }
                    return i;
                }
            },
            None => return i,
        }
    }
}

/// Resolves `crate`/`super`/`self` against the module `at`; `None` for a path that starts elsewhere.
fn resolve(at: &[String], path: &[String]) -> Option<Vec<String>> {
    let mut segs = path.iter().peekable();
    let mut base: Vec<String> = match segs.peek().map(|s| s.as_str()) {
        Some("crate") => {
            segs.next();
            Vec::new()
        }
        Some("super") | Some("self") => at.to_vec(),
        _ => return None,
    };
    while let Some(s) = segs.peek() {
        match s.as_str() {
            "super" => {
                base.pop();
            }
            "self" => {}
            _ => break,
        }
        segs.next();
    }
    base.extend(segs.cloned());
    Some(base)
}

fn is_variant_name(s: &str) -> bool {
    s.chars().next().is_some_and(|c| c.is_ascii_uppercase())
        && s.chars().any(|c| c.is_ascii_lowercase())
}

/// The index after a balanced `(…)` or `{…}` group starting at `i` (or `i` if none starts there).
fn skip_group(toks: &[Token], i: usize) -> usize {
    let (open, close) = match toks.get(i) {
        Some(t) if t.is("(") => ("(", ")"),
        Some(t) if t.is("{") => ("{", "}"),
        _ => return i,
    };
    let mut depth = 0;
    let mut j = i;
    while j < toks.len() {
        if toks[j].is(open) {
            depth += 1;
        } else if toks[j].is(close) {
            depth -= 1;
            if depth == 0 {
                return j + 1;
            }
        }
        j += 1;
    }
    j
}

fn scan(file: &SourceFile) -> Scan {
    let toks = lex(&file.text);
    let file_mod = module_of(&file.rel);
    let mut scan = Scan::default();
    // Inline modules: (name, brace depth inside it, is cfg(test)).
    let mut inline: Vec<(String, usize, bool)> = Vec::new();
    let mut depth = 0usize;
    let mut cfg_test_pending = false;
    // `matches!(…)`: the paren depth of the macro's group and whether its pattern part has begun.
    let mut matches_stack: Vec<(usize, bool)> = Vec::new();
    let mut paren = 0usize;
    // Where the current statement began, to recognise `let PATTERN =`.
    let mut stmt_start = 0usize;
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        let in_test = inline.iter().any(|m| m.2);
        if t.is("#") && toks.get(i + 1).is_some_and(|t| t.is("[")) {
            // #[cfg(test)]
            let attr: Vec<Option<&str>> = toks[i + 2..(i + 7).min(toks.len())]
                .iter()
                .map(|t| {
                    t.ident().or(match &t.tok {
                        Tok::Punct(p) => Some(*p),
                        _ => None,
                    })
                })
                .collect();
            if attr == [Some("cfg"), Some("("), Some("test"), Some(")"), Some("]")] {
                cfg_test_pending = true;
            }
            let end = {
                let mut j = i + 1;
                let mut d = 0;
                while j < toks.len() {
                    if toks[j].is("[") {
                        d += 1;
                    } else if toks[j].is("]") {
                        d -= 1;
                        if d == 0 {
                            break;
                        }
                    }
                    j += 1;
                }
                j + 1
            };
            i = end;
            continue;
        }
        if t.is_ident("mod")
            && let Some(name) = toks.get(i + 1).and_then(|t| t.ident())
        {
            match toks.get(i + 2) {
                Some(n) if n.is("{") => {
                    depth += 1;
                    inline.push((name.to_string(), depth, cfg_test_pending || in_test));
                    cfg_test_pending = false;
                    i += 3;
                    stmt_start = i;
                    continue;
                }
                Some(n) if n.is(";") => {
                    if cfg_test_pending || in_test {
                        let mut child = current(&file_mod, &inline);
                        child.push(name.to_string());
                        scan.test_children.push(child.join("::"));
                    }
                    cfg_test_pending = false;
                    i += 3;
                    stmt_start = i;
                    continue;
                }
                _ => {}
            }
        }
        if t.is("{") {
            depth += 1;
            cfg_test_pending = false;
            stmt_start = i + 1;
        } else if t.is("}") {
            if inline.last().is_some_and(|m| m.1 == depth) {
                inline.pop();
            }
            depth = depth.saturating_sub(1);
            stmt_start = i + 1;
        } else if t.is(";") {
            cfg_test_pending = false;
            stmt_start = i + 1;
        } else if t.is("(") {
            paren += 1;
        } else if t.is(")") {
            if matches_stack.last().is_some_and(|m| m.0 == paren) {
                matches_stack.pop();
            }
            paren = paren.saturating_sub(1);
        } else if t.is(",")
            && let Some(m) = matches_stack.last_mut()
            && m.0 == paren
        {
            m.1 = true;
        }
        if t.is_ident("matches")
            && toks.get(i + 1).is_some_and(|t| t.is("!"))
            && toks.get(i + 2).is_some_and(|t| t.is("("))
        {
            matches_stack.push((paren + 1, false));
        }
        if in_test {
            i += 1;
            continue;
        }
        // Scheme::Variant in a pattern position.
        if t.is_ident("Scheme")
            && toks.get(i + 1).is_some_and(|t| t.is("::"))
            && toks
                .get(i + 2)
                .and_then(|t| t.ident())
                .is_some_and(is_variant_name)
        {
            let variant = toks[i + 2].ident().unwrap_or_default().to_string();
            let after = skip_group(&toks, i + 3);
            let next = toks.get(after);
            let in_let = toks[stmt_start..i].iter().any(|t| t.is_ident("let"));
            let pattern = next.is_some_and(|n| n.is("=>") || n.is("|") || n.is_ident("if"))
                || (next.is_some_and(|n| n.is("=")) && in_let)
                || matches_stack.last().is_some_and(|m| m.1 && m.0 == paren);
            if pattern {
                scan.scheme_patterns.push(Hit {
                    file: file.rel.clone(),
                    line: t.line,
                    what: format!("Scheme::{variant}"),
                });
            }
        }
        // Paths anchored at crate/super/self (not the tail of a longer path).
        let anchored = t.is_ident("crate") || t.is_ident("super") || t.is_ident("self");
        let tail = i > 0 && toks[i - 1].is("::");
        if anchored && !tail && toks.get(i + 1).is_some_and(|t| t.is("::")) {
            let mut paths = Vec::new();
            // The loop goes on from the next token, not the path's end: a path's tail is never
            // anchored again, and the `Scheme` of `crate::Scheme::X` must still reach the pattern check.
            parse_path(&toks, i, Vec::new(), &mut paths);
            let at = current(&file_mod, &inline);
            for (p, line, _) in paths {
                if let Some(to) = resolve(&at, &p) {
                    scan.refs.push(Ref {
                        file: file.rel.clone(),
                        line,
                        from: at.clone(),
                        to,
                    });
                }
            }
        }
        i += 1;
    }
    scan
}

/// The module at the current token: the file's module and the inline modules open around it.
fn current(file_mod: &[String], inline: &[(String, usize, bool)]) -> Vec<String> {
    let mut m = file_mod.to_vec();
    m.extend(inline.iter().map(|m| m.0.clone()));
    m
}

/// The whole crate: its files' scans, the top-level modules and the crate root's re-exports.
struct Crate {
    files: Vec<(SourceFile, Scan)>,
    top: BTreeSet<String>,
    /// Root re-exports: `pub use a::{B, C}` in `lib.rs` maps B and C to `a`.
    root_items: BTreeMap<String, String>,
}

/// An edge of the top-level module graph, with the first place that makes it.
#[derive(Debug, Clone)]
struct Edge {
    file: String,
    line: usize,
}

impl Crate {
    fn new(files: Vec<SourceFile>) -> Crate {
        let mut scans: Vec<(SourceFile, Scan)> = files
            .into_iter()
            .map(|f| {
                let s = scan(&f);
                (f, s)
            })
            .collect();
        let top: BTreeSet<String> = scans
            .iter()
            .filter_map(|(f, _)| module_of(&f.rel).first().cloned())
            .collect();
        let mut root_items = BTreeMap::new();
        if let Some((lib, _)) = scans.iter().find(|(f, _)| f.rel == "lib.rs") {
            let toks = lex(&lib.text);
            let mut i = 0;
            while i + 1 < toks.len() {
                if toks[i].is_ident("pub") && toks[i + 1].is_ident("use") {
                    let mut paths = Vec::new();
                    let mut j = i + 2;
                    if toks.get(j).is_some_and(|t| t.is_ident("crate"))
                        && toks.get(j + 1).is_some_and(|t| t.is("::"))
                    {
                        j += 2;
                    }
                    i = parse_path(&toks, j, Vec::new(), &mut paths);
                    for (p, _, alias) in paths {
                        if let (Some(first), Some(last)) = (p.first(), p.last())
                            && top.contains(first)
                            && p.len() > 1
                        {
                            root_items.insert(alias.unwrap_or(last.clone()), first.clone());
                        }
                    }
                } else {
                    i += 1;
                }
            }
        }
        // Files declared under #[cfg(test)] (and everything below them) are test code.
        let test_mods: BTreeSet<String> = scans
            .iter()
            .flat_map(|(_, s)| s.test_children.iter().cloned())
            .collect();
        for (f, s) in &mut scans {
            let m = module_of(&f.rel).join("::");
            if test_mods
                .iter()
                .any(|t| m == *t || m.starts_with(&format!("{t}::")))
            {
                *s = Scan::default();
            }
        }
        Crate {
            files: scans,
            top,
            root_items,
        }
    }

    fn load(src: &Path) -> Crate {
        let mut files = Vec::new();
        let mut stack = vec![src.to_path_buf()];
        while let Some(dir) = stack.pop() {
            for entry in std::fs::read_dir(&dir).expect("readable source directory") {
                let path = entry.expect("directory entry").path();
                if path.is_dir() {
                    stack.push(path);
                } else if path.extension().is_some_and(|e| e == "rs") {
                    let rel = path
                        .strip_prefix(src)
                        .expect("under src")
                        .components()
                        .map(|c| c.as_os_str().to_string_lossy().into_owned())
                        .collect::<Vec<_>>()
                        .join("/");
                    let text = std::fs::read_to_string(&path).expect("readable source file");
                    files.push(SourceFile { rel, text });
                }
            }
        }
        files.sort_by(|a, b| a.rel.cmp(&b.rel));
        Crate::new(files)
    }

    /// The top-level module a resolved path lands in (through a root re-export if needed).
    fn top_of(&self, path: &[String]) -> Option<String> {
        let first = path.first()?;
        if self.top.contains(first) {
            Some(first.clone())
        } else {
            self.root_items.get(first).cloned()
        }
    }

    /// Every reference with its source's and its target's top-level modules (root excluded).
    fn top_refs(&self) -> Vec<(String, String, &Ref)> {
        let mut out = Vec::new();
        for (_, s) in &self.files {
            for r in &s.refs {
                if let (Some(from), Some(to)) = (r.from.first().cloned(), self.top_of(&r.to))
                    && from != to
                {
                    out.push((from, to, r));
                }
            }
        }
        out
    }

    /// The top-level module graph: for each edge, the first reference that makes it.
    fn graph(&self) -> BTreeMap<String, BTreeMap<String, Edge>> {
        let mut g: BTreeMap<String, BTreeMap<String, Edge>> = BTreeMap::new();
        for (from, to, r) in self.top_refs() {
            g.entry(from).or_default().entry(to).or_insert(Edge {
                file: r.file.clone(),
                line: r.line,
            });
        }
        g
    }
}

/// One broken rule at one place.
#[derive(Debug, Clone, PartialEq)]
struct Violation {
    /// The directory `file` is relative to, from the workspace root ([`ODE`], or `""` for the rules on
    /// the whole workspace).
    root: &'static str,
    file: String,
    line: usize,
    message: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}:{}: {}",
            self.root, self.file, self.line, self.message
        )
    }
}

/// The circles of the graph: one per strongly connected component with more than one module, as the
/// path `a -> b -> … -> a` with the place of each edge.
fn cycles(g: &BTreeMap<String, BTreeMap<String, Edge>>) -> Vec<Vec<Violation>> {
    // Tarjan's strongly connected components (the graph has a few dozen nodes).
    struct State<'g> {
        g: &'g BTreeMap<String, BTreeMap<String, Edge>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        on: BTreeSet<&'g str>,
        stack: Vec<&'g str>,
        next: usize,
        comps: Vec<Vec<&'g str>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g str) {
        s.index.insert(v, s.next);
        s.low.insert(v, s.next);
        s.next += 1;
        s.stack.push(v);
        s.on.insert(v);
        if let Some(out) = s.g.get(v) {
            for w in out.keys() {
                let w = w.as_str();
                if !s.index.contains_key(w) {
                    visit(s, w);
                    let lw = s.low[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(lw);
                } else if s.on.contains(w) {
                    let iw = s.index[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(iw);
                }
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                comp.push(w);
                if w == v {
                    break;
                }
            }
            s.comps.push(comp);
        }
    }
    let mut s = State {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        on: BTreeSet::new(),
        stack: Vec::new(),
        next: 0,
        comps: Vec::new(),
    };
    let nodes: BTreeSet<&str> = g
        .iter()
        .flat_map(|(a, out)| std::iter::once(a.as_str()).chain(out.keys().map(String::as_str)))
        .collect();
    for v in nodes {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    let mut out = Vec::new();
    for comp in s.comps.into_iter().filter(|c| c.len() > 1) {
        let members: BTreeSet<&str> = comp.iter().copied().collect();
        let start = *members.iter().next().expect("non-empty");
        // Shortest path start -> … -> start inside the component (breadth first).
        let mut prev: BTreeMap<&str, &str> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([start]);
        let mut found = None;
        'bfs: while let Some(v) = queue.pop_front() {
            for w in g.get(v).map(|o| o.keys()).into_iter().flatten() {
                let w = w.as_str();
                if !members.contains(w) {
                    continue;
                }
                if w == start {
                    found = Some(v);
                    break 'bfs;
                }
                if !prev.contains_key(w) {
                    prev.insert(w, v);
                    queue.push_back(w);
                }
            }
        }
        let last = found.expect("a strongly connected component has a circle through each member");
        let mut path = vec![last];
        while let Some(&p) = prev.get(path.last().expect("non-empty")) {
            path.push(p);
        }
        path.reverse(); // start … last
        if path.first() != Some(&start) {
            path.insert(0, start);
        }
        path.push(start);
        let ring = path.join(" -> ");
        let edges = path
            .windows(2)
            .map(|w| {
                let e = &g[w[0]][w[1]];
                Violation {
                    root: ODE,
                    file: e.file.clone(),
                    line: e.line,
                    message: format!(
                        "{} refers to {} (part of the import circle {ring}; rule: no import circle between \
                         top-level modules)",
                        w[0], w[1]
                    ),
                }
            })
            .collect();
        out.push(edges);
    }
    out
}

/// References from modules under one of `from` (top-level names) to a top-level module matched by `to`.
fn forbidden(
    krate: &Crate,
    from: &[&str],
    to: &dyn Fn(&str) -> bool,
    rule: &str,
) -> Vec<Violation> {
    krate
        .top_refs()
        .into_iter()
        .filter(|(f, t, _)| from.contains(&f.as_str()) && to(t))
        .map(|(f, t, r)| Violation {
            root: ODE,
            file: r.file.clone(),
            line: r.line,
            message: format!("{f}/ refers to {t} via {} (rule: {rule})", r.to.join("::")),
        })
        .collect()
}

fn schemes_below_solvers(k: &Crate) -> Vec<Violation> {
    forbidden(
        k,
        &["schemes"],
        &|t| matches!(t, "solver" | "method" | "integrate") || t.starts_with("driver"),
        "schemes/ never refers to solver, method, integrate or driver*",
    )
}

fn solvers_below_drivers(k: &Crate) -> Vec<Violation> {
    forbidden(
        k,
        &["method", "solver"],
        &|t| matches!(t, "integrate" | "events") || t.starts_with("driver"),
        "method/ and solver/ never refer to integrate, driver* or events",
    )
}

fn kernels_below_methods(k: &Crate) -> Vec<Violation> {
    forbidden(
        k,
        &["kernel", "control"],
        &|t| {
            matches!(t, "schemes" | "method" | "solver" | "integrate" | "events")
                || t.starts_with("driver")
        },
        "kernel/ and control/ never refer to schemes, method, solver, integrate, driver* or events",
    )
}

fn scheme_matches_outside_schemes(k: &Crate) -> Vec<Violation> {
    k.files
        .iter()
        // The registry may not import solvers, so the one factory that turns a scheme into its solver
        // (`solver/build.rs`) is the other place allowed to match on the variants.
        .filter(|(f, _)| {
            module_of(&f.rel).first().map(String::as_str) != Some("schemes")
                && f.rel != "solver/build.rs"
        })
        .flat_map(|(_, s)| s.scheme_patterns.iter())
        .map(|h| Violation {
            root: ODE,
            file: h.file.clone(),
            line: h.line,
            message: format!(
                "pattern {} outside schemes/ and solver/build.rs (rule: only the scheme registry and the solver factory match on Scheme variants)",
                h.what
            ),
        })
        .collect()
}

/// The lines of a `Cargo.toml` that declare a dependency whose key or table (or `package`) is `name`:
/// `name = …`, `name.workspace = true`, `[dependencies.name]`, `alias = { package = "name", … }`.
fn manifest_deps_named(text: &str, name: &dyn Fn(&str) -> bool) -> Vec<usize> {
    let unquote = |s: &str| s.trim().trim_matches('"').trim_matches('\'').to_string();
    let mut out = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('#') || line.is_empty() {
            continue;
        }
        let hit = if let Some(header) = line.strip_prefix('[') {
            let header = header
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or_default();
            header.split('.').any(|seg| name(&unquote(seg)))
        } else if let Some((key, value)) = line.split_once('=') {
            let package = value
                .split_once("package")
                .and_then(|(_, rest)| rest.trim_start().strip_prefix('='))
                .and_then(|rest| rest.split([',', '}']).next())
                .is_some_and(|p| name(&unquote(p)));
            name(&unquote(key.split('.').next().unwrap_or_default())) || package
        } else {
            false
        };
        if hit {
            out.push(k + 1);
        }
    }
    out
}

/// Places outside `crates/linalg/` that name faer: the identifier in Rust code (comments and strings are
/// skipped, test code is not), or a dependency in a `Cargo.toml` (the workspace's own included).
fn faer_outside_linalg(files: &[SourceFile]) -> Vec<Violation> {
    let mut out = Vec::new();
    for f in files
        .iter()
        .filter(|f| !f.rel.starts_with("crates/linalg/"))
    {
        let lines: Vec<usize> = if f.rel.ends_with(".rs") {
            lex(&f.text)
                .iter()
                .filter(|t| t.is_ident("faer"))
                .map(|t| t.line)
                .collect()
        } else {
            manifest_deps_named(&f.text, &|k| k == "faer")
        };
        out.extend(lines.into_iter().map(|line| Violation {
            root: "",
            file: f.rel.clone(),
            line,
            message:
                "names faer outside crates/linalg (rule: only crates/linalg names faer)".into(),
        }));
    }
    out
}

/// Places where `crates/linalg` depends on another package of the workspace: a `stepwise-*` dependency
/// in its `Cargo.toml`, or a `stepwise_*` path other than its own in its code.
fn linalg_depends_on_the_workspace(files: &[SourceFile]) -> Vec<Violation> {
    let mut out = Vec::new();
    for f in files.iter().filter(|f| f.rel.starts_with("crates/linalg/")) {
        let hits: Vec<(usize, String)> = if f.rel.ends_with(".rs") {
            lex(&f.text)
                .iter()
                .filter_map(|t| t.ident().map(|id| (t.line, id)))
                .filter(|(_, id)| id.starts_with("stepwise_") && *id != "stepwise_linalg")
                .map(|(line, id)| (line, id.to_string()))
                .collect()
        } else {
            manifest_deps_named(&f.text, &|k| k.starts_with("stepwise"))
                .into_iter()
                .map(|line| (line, "a stepwise-* dependency".to_string()))
                .collect()
        };
        out.extend(hits.into_iter().map(|(line, what)| Violation {
            root: "",
            file: f.rel.clone(),
            line,
            message: format!(
                "crates/linalg names {what} (rule: stepwise-linalg depends on nothing in the workspace)"
            ),
        }));
    }
    out
}

/// Files longer than `limit` lines whose first line is not `// Long file: <reason>`.
fn long_files(files: &[SourceFile], limit: usize) -> Vec<Violation> {
    files
        .iter()
        .filter(|f| f.text.lines().count() > limit)
        .filter(|f| {
            !f.text
                .lines()
                .next()
                .is_some_and(|l| l.starts_with("// Long file: ") && l.len() > "// Long file: ".len())
        })
        .map(|f| Violation {
            root: ODE,
            file: f.rel.clone(),
            line: 1,
            message: format!(
                "{} lines and no `// Long file: <reason>` first line (rule: no file above {limit} lines \
                 without a reason at its top)",
                f.text.lines().count()
            ),
        })
        .collect()
}

fn report(rule: &str, v: &[Violation]) {
    assert!(
        v.is_empty(),
        "{rule}: {} violation(s)\n{}",
        v.len(),
        v.iter()
            .map(|v| format!("  {v}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// The ODE crate's sources, from the workspace root (the prefix of its violations' paths).
const ODE: &str = "crates/ode/src/";

fn ode_src() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(ODE)
}

/// Every `.rs` file and `Cargo.toml` of the workspace, paths relative to its root with `/`; `target/` and
/// hidden directories (`.git`, …) are skipped.
fn workspace_files() -> Vec<SourceFile> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("readable workspace directory") {
            let path = entry.expect("directory entry").path();
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
            let name = name.unwrap_or_default();
            if path.is_dir() {
                if name != "target" && !name.starts_with('.') {
                    stack.push(path);
                }
            } else if name == "Cargo.toml" || name.ends_with(".rs") {
                let rel = path
                    .strip_prefix(&root)
                    .expect("under the workspace root")
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                let text = std::fs::read_to_string(&path).expect("readable source file");
                files.push(SourceFile { rel, text });
            }
        }
    }
    files.sort_by(|a, b| a.rel.cmp(&b.rel));
    files
}

fn ode() -> Crate {
    Crate::load(&ode_src())
}

// ---------------------------------------------------------------------------------------------------
// The rules, on crates/ode/src.

#[test]
fn no_import_circle_between_top_level_modules() {
    let k = ode();
    let all: Vec<Violation> = cycles(&k.graph()).into_iter().flatten().collect();
    report(
        "import circles between top-level modules of crates/ode/src",
        &all,
    );
}

#[test]
fn schemes_never_refer_to_solvers_or_drivers() {
    report("schemes/ imports", &schemes_below_solvers(&ode()));
}

#[test]
fn kernels_never_refer_to_methods_or_drivers() {
    report(
        "kernel/ and control/ imports",
        &kernels_below_methods(&ode()),
    );
}

#[test]
fn solvers_never_refer_to_drivers_or_events() {
    report(
        "method/ and solver/ imports",
        &solvers_below_drivers(&ode()),
    );
}

#[test]
fn only_schemes_match_on_scheme_variants() {
    report(
        "Scheme variant patterns",
        &scheme_matches_outside_schemes(&ode()),
    );
}

#[test]
fn only_linalg_names_faer() {
    report(
        "faer outside crates/linalg",
        &faer_outside_linalg(&workspace_files()),
    );
}

#[test]
fn linalg_depends_on_nothing_in_the_workspace() {
    report(
        "crates/linalg's dependencies",
        &linalg_depends_on_the_workspace(&workspace_files()),
    );
}

#[test]
fn long_files_state_a_reason_at_their_top() {
    let files: Vec<SourceFile> = ode().files.into_iter().map(|(f, _)| f).collect();
    report("long files", &long_files(&files, 800));
}

/// The scan must see the crate it checks: a scan that finds nothing would pass every rule.
#[test]
fn the_scan_sees_the_crate() {
    let k = ode();
    assert!(
        k.files.len() > 20,
        "only {} files under {:?}",
        k.files.len(),
        ode_src()
    );
    for m in ["schemes", "sparsity", "zoo", "problem"] {
        assert!(k.top.contains(m), "top-level module {m} not found");
    }
    let g = k.graph();
    assert!(
        g.get("zoo").is_some_and(|o| o.contains_key("problem")),
        "zoo -> problem not seen: {g:?}"
    );
    assert_eq!(
        k.root_items.get("Scheme").map(String::as_str),
        Some("schemes")
    );
    // The workspace rules must see every package, the linear algebra and its manifest among them.
    let ws = workspace_files();
    for want in [
        "Cargo.toml",
        "crates/linalg/Cargo.toml",
        "crates/linalg/src/dense_lu.rs",
        "crates/ode/Cargo.toml",
        "crates/particles/src/lib.rs",
        "studies/Cargo.toml",
        "tests/tests/it/architecture.rs",
    ] {
        assert!(ws.iter().any(|f| f.rel == want), "{want} not seen");
    }
    assert!(
        ws.iter().all(|f| !f.rel.starts_with("target/")),
        "target/ is scanned"
    );
}

// ---------------------------------------------------------------------------------------------------
// The checker itself, on a small synthetic crate with a planted circle and planted violations.

fn synthetic() -> Crate {
    let f = |rel: &str, text: &str| SourceFile {
        rel: rel.into(),
        text: text.into(),
    };
    Crate::new(vec![
        f(
            "lib.rs",
            "pub mod a; pub mod b; pub mod c; pub mod linalg; pub mod schemes; pub mod solver; pub mod driver;\n\
             pub mod driver_adaptive;\n\
             pub use a::{Thing, Other as Renamed};\npub use schemes::Scheme;\n",
        ),
        f(
            "a.rs",
            "// use crate::schemes::Hidden; (a comment)\n\
             /* crate::driver::Nope /* nested */ crate::driver::Nope */\n\
             use crate::b::X;\n\
             fn g<'a>(x: &'a str) -> char { let _ = \"crate::driver::InString\"; let _ = r#\"crate::driver::Raw\"#; '\"' }\n\
             fn h(s: &Scheme) -> u8 {\n\
                 match s {\n\
                     Scheme::Verlet => 1,\n\
                     crate::Scheme::ExplicitRk(t) | Scheme::Implicit(t) => 2,\n\
                     _ => 3,\n\
                 }\n\
             }\n\
             fn k(s: &Scheme) -> bool { let made = Scheme::Verlet; if let Scheme::Radau5 = s { return true; } \
             matches!(s, Scheme::Rosenbrock(_)) && made == Scheme::Verlet && f(Scheme::Euler, 1) }\n\
             pub struct Thing; pub struct Other;\n",
        ),
        f("b/mod.rs", "mod inner;\npub struct X;\n"),
        f(
            "b/inner.rs",
            "use super::super::Thing;\nmod deeper { use super::super::super::c::Y; }\n",
        ),
        f(
            "c.rs",
            "pub struct Y;\nfn m() -> faer::Mat<f64> { todo!() }\n",
        ),
        f("linalg/mod.rs", "use faer::Mat;\n"),
        f(
            "schemes/mod.rs",
            "use crate::{c::Y, solver::{Fast, Slow}};\npub enum Scheme { Verlet }\n\
             fn own(s: &Scheme) -> u8 { match s { Scheme::Verlet => 0 } }\n\
             #[cfg(test)]\nmod tests { use crate::driver::solve; }\n#[cfg(test)]\nmod more;\n",
        ),
        f("schemes/more.rs", "use crate::driver::Also;\n"),
        f(
            "solver/mod.rs",
            "pub struct Fast; pub struct Slow;\nfn run() { $crate::driver::go(); crate::driver_adaptive::go(); }\n",
        ),
        f("driver.rs", "use crate::solver::Fast;\n"),
        f("driver_adaptive.rs", "pub fn go() {}\n"),
    ])
}

#[test]
fn checker_resolves_paths_through_super_groups_and_root_reexports() {
    let k = synthetic();
    let g = k.graph();
    let edges = |m: &str| -> Vec<String> {
        g.get(m)
            .map(|o| o.keys().cloned().collect())
            .unwrap_or_default()
    };
    // a -> b (crate::b::X); nothing from comments or strings.
    assert_eq!(edges("a"), ["b", "schemes"], "{g:?}");
    // b/inner.rs: super::super::Thing is the root re-export of a::Thing; the inline module's
    // super::super::super::c resolves from b::inner::deeper to the root.
    assert_eq!(edges("b"), ["a", "c"], "{g:?}");
    assert_eq!(g["b"]["a"].file, "b/inner.rs");
    assert_eq!(g["b"]["a"].line, 1);
    // A use group expands to both targets; test modules (inline and in their own file) are skipped.
    assert_eq!(edges("schemes"), ["c", "solver"], "{g:?}");
    assert_eq!(edges("solver"), ["driver", "driver_adaptive"], "{g:?}");
    assert_eq!(k.root_items.get("Renamed").map(String::as_str), Some("a"));
}

#[test]
fn checker_finds_a_planted_circle_with_its_path() {
    let k = synthetic();
    let cyc = cycles(&k.graph());
    // a -> b -> a, and solver -> driver -> solver.
    assert_eq!(cyc.len(), 2, "{cyc:#?}");
    let text: Vec<String> = cyc
        .iter()
        .map(|c| {
            c.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        })
        .collect();
    assert!(text.iter().any(|t| t.contains("a -> b -> a")), "{text:#?}");
    assert!(
        text.iter()
            .any(|t| t.contains("driver -> solver -> driver")),
        "{text:#?}"
    );
    let ab = cyc
        .iter()
        .find(|c| c[0].message.contains("a -> b"))
        .expect("a-b circle");
    assert_eq!(
        ab.iter()
            .map(|v| (v.file.as_str(), v.line))
            .collect::<Vec<_>>(),
        [("a.rs", 3), ("b/inner.rs", 1)]
    );
    // A graph without circles has none.
    let mut g = k.graph();
    g.remove("b");
    g.remove("driver");
    assert!(cycles(&g).is_empty());
}

#[test]
fn checker_finds_planted_forbidden_imports() {
    let k = synthetic();
    let s = schemes_below_solvers(&k);
    assert_eq!(s.len(), 2, "{s:#?}");
    assert!(
        s.iter().all(|v| v.file == "schemes/mod.rs" && v.line == 1),
        "{s:#?}"
    );
    assert!(
        s[0].to_string()
            .starts_with("crates/ode/src/schemes/mod.rs:1: schemes/ refers to solver")
    );
    let d = solvers_below_drivers(&k);
    assert_eq!(
        d.iter()
            .map(|v| (v.file.as_str(), v.line))
            .collect::<Vec<_>>(),
        [("solver/mod.rs", 2), ("solver/mod.rs", 2)],
        "{d:#?}"
    );
}

#[test]
fn checker_finds_scheme_patterns_but_not_constructions() {
    let k = synthetic();
    let v = scheme_matches_outside_schemes(&k);
    let got: Vec<(usize, &str)> = v
        .iter()
        .map(|v| (v.line, v.message.split(' ').nth(1).unwrap_or_default()))
        .collect();
    assert_eq!(
        got,
        [
            (7, "Scheme::Verlet"),
            (8, "Scheme::ExplicitRk"),
            (8, "Scheme::Implicit"),
            (12, "Scheme::Radau5"),
            (12, "Scheme::Rosenbrock"),
        ],
        "{v:#?}"
    );
    assert!(v.iter().all(|v| v.file == "a.rs"));
}

/// A small synthetic workspace with planted faer names and a planted dependency of linalg.
fn synthetic_workspace() -> Vec<SourceFile> {
    let f = |rel: &str, text: &str| SourceFile {
        rel: rel.into(),
        text: text.into(),
    };
    vec![
        f(
            "Cargo.toml",
            "[workspace]\nmembers = [\"crates/linalg\"]\n# faer = \"0.24\" (a comment)\n\
             [workspace.dependencies]\nfaer = { version = \"0.24\" }\nfaerie = \"1\"\n",
        ),
        f(
            "crates/linalg/Cargo.toml",
            "[package]\nname = \"stepwise-linalg\"\ndescription = \"names faer\"\n\
             [dependencies]\nfaer = \"0.24\"\nstepwise-ode.workspace = true\n",
        ),
        f(
            "crates/linalg/src/lib.rs",
            "//! stepwise_ode::Error in a doc comment\nuse faer::Mat;\nfn f() -> stepwise_ode::Error { todo!() }\n\
             fn g() { stepwise_linalg::solve(); }\n",
        ),
        f(
            "crates/ode/Cargo.toml",
            "[dependencies]\nstepwise-linalg.workspace = true\n\
             [target.'cfg(unix)'.dependencies.faer]\nversion = \"0.24\"\n",
        ),
        f(
            "crates/particles/Cargo.toml",
            "[dev-dependencies]\nla = { version = \"0.24\", package = \"faer\" }\nfaer.workspace = true\n",
        ),
        f(
            "crates/ode/src/a.rs",
            "// faer in a comment\nfn s() -> &'static str { \"faer\" }\nfn m() -> faer::Mat<f64> { todo!() }\n\
             #[cfg(test)]\nmod tests { use faer::Mat; }\nfn faerie() {}\n",
        ),
    ]
}

#[test]
fn checker_finds_faer_outside_linalg() {
    let v = faer_outside_linalg(&synthetic_workspace());
    assert_eq!(
        v.iter()
            .map(|v| (v.file.as_str(), v.line))
            .collect::<Vec<_>>(),
        [
            ("Cargo.toml", 5),
            ("crates/ode/Cargo.toml", 3),
            ("crates/particles/Cargo.toml", 2),
            ("crates/particles/Cargo.toml", 3),
            ("crates/ode/src/a.rs", 3),
            ("crates/ode/src/a.rs", 5),
        ],
        "{v:#?}"
    );
    assert!(
        v[0].to_string()
            .starts_with("Cargo.toml:5: names faer outside crates/linalg"),
        "{}",
        v[0]
    );
}

#[test]
fn checker_finds_linalg_depending_on_the_workspace() {
    let v = linalg_depends_on_the_workspace(&synthetic_workspace());
    assert_eq!(
        v.iter()
            .map(|v| (v.file.as_str(), v.line))
            .collect::<Vec<_>>(),
        [
            ("crates/linalg/Cargo.toml", 6),
            ("crates/linalg/src/lib.rs", 3)
        ],
        "{v:#?}"
    );
}

#[test]
fn checker_finds_long_files_without_a_reason() {
    let body = "fn f() {}\n".repeat(5);
    let files = [
        SourceFile {
            rel: "long.rs".into(),
            text: body.clone(),
        },
        SourceFile {
            rel: "reasoned.rs".into(),
            text: format!("// Long file: one table.\n{body}"),
        },
        SourceFile {
            rel: "short.rs".into(),
            text: "fn f() {}\n".into(),
        },
    ];
    let v = long_files(&files, 4);
    assert_eq!(v.len(), 1, "{v:#?}");
    assert_eq!(v[0].file, "long.rs");
}
