//! JSON path → line and column, so that a value error points at the value as a parse error would.

/// The 1-based (line, column) of the value at the JSON path `path` (`a.b[2].c`) in the valid JSON `text`, or
/// of the deepest enclosing value that exists (a missing field points at its object).
pub fn locate(text: &str, path: &str) -> (usize, usize) {
    let bytes = text.as_bytes();
    let mut pos = skip_ws(bytes, 0);
    for part in path_parts(path) {
        match descend(bytes, pos, &part) {
            Some(p) => pos = p,
            None => break,
        }
    }
    line_column(text, pos)
}

enum Part<'a> {
    Key(&'a str),
    Index(usize),
}

fn path_parts(path: &str) -> Vec<Part<'_>> {
    let mut parts = Vec::new();
    for seg in path.split('.') {
        let (key, rest) = seg.split_at(seg.find('[').unwrap_or(seg.len()));
        if !key.is_empty() {
            parts.push(Part::Key(key));
        }
        for idx in rest.split('[').filter(|x| !x.is_empty()) {
            match idx.trim_end_matches(']').parse() {
                Ok(i) => parts.push(Part::Index(i)),
                Err(_) => return parts,
            }
        }
    }
    parts
}

fn line_column(text: &str, pos: usize) -> (usize, usize) {
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// The end of the string starting at the quote `b[i]`.
fn skip_string(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

/// The end of the value starting at `b[i]`.
fn skip_value(b: &[u8], i: usize) -> usize {
    match b.get(i) {
        Some(b'"') => skip_string(b, i),
        Some(b'{') | Some(b'[') => {
            let mut depth = 0usize;
            let mut j = i;
            while j < b.len() {
                match b[j] {
                    b'"' => {
                        j = skip_string(b, j);
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return j + 1;
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            b.len()
        }
        _ => {
            let mut j = i;
            while j < b.len() && !matches!(b[j], b',' | b'}' | b']') && !b[j].is_ascii_whitespace()
            {
                j += 1;
            }
            j
        }
    }
}

/// The start of the member or element `part` of the value at `b[i]`, if it has one.
fn descend(b: &[u8], i: usize, part: &Part<'_>) -> Option<usize> {
    match (b.get(i)?, part) {
        (b'{', Part::Key(key)) => {
            let mut j = skip_ws(b, i + 1);
            while b.get(j) == Some(&b'"') {
                let end = skip_string(b, j);
                let name = std::str::from_utf8(&b[j + 1..end.saturating_sub(1).max(j + 1)]).ok()?;
                j = skip_ws(b, end);
                if b.get(j) != Some(&b':') {
                    return None;
                }
                let value = skip_ws(b, j + 1);
                if name == *key {
                    return Some(value);
                }
                j = skip_ws(b, skip_value(b, value));
                if b.get(j) == Some(&b',') {
                    j = skip_ws(b, j + 1);
                }
            }
            None
        }
        (b'[', Part::Index(n)) => {
            let mut j = skip_ws(b, i + 1);
            for _ in 0..*n {
                if matches!(b.get(j), None | Some(b']')) {
                    return None;
                }
                j = skip_ws(b, skip_value(b, j));
                if b.get(j) != Some(&b',') {
                    return None;
                }
                j = skip_ws(b, j + 1);
            }
            if matches!(b.get(j), None | Some(b']')) {
                None
            } else {
                Some(j)
            }
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::locate;

    #[test]
    fn locate_finds_values_and_falls_back_to_the_parent() {
        let text = "{\"a\": {\"b\": [1, {\"c\": \"x,]}\"}, 3]},\n  \"d\":  [0, [5, 6]]}";
        assert_eq!(locate(text, "a.b[1].c"), (1, 23));
        assert_eq!(locate(text, "a.b[2]"), (1, 32));
        assert_eq!(locate(text, "d[1][1]"), (2, 17));
        // Missing: the deepest value that exists.
        assert_eq!(locate(text, "a.b[1].missing"), (1, 17));
        assert_eq!(locate(text, "nothing"), (1, 1));
    }
}
