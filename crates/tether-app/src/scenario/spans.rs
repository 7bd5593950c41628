//! Key paths (`lead.drag.mach[3]`) and source positions: byte offsets to
//! line/column, and the span of a key path in a parsed document.

use std::ops::Range;

use toml_edit::{Document, Item};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    /// A key of a table.
    Key(String),
    /// An element of an array.
    Index(usize),
}

/// Parses `a.b[2].c` into segments. Keys are bare TOML keys
/// (`A-Za-z0-9_-`). Errors carry the byte offset of the fault.
pub(crate) fn parse_path(text: &str) -> Result<Vec<Seg>, (usize, String)> {
    Ok(parse_path_spans(text)?
        .into_iter()
        .map(|(s, _)| s)
        .collect())
}

/// Key path segments with their byte ranges in the path's text.
pub(crate) type SpannedPath = Vec<(Seg, Range<usize>)>;

/// As [`parse_path`], with the byte range of each segment in `text`.
pub(crate) fn parse_path_spans(text: &str) -> Result<SpannedPath, (usize, String)> {
    let mut segs = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    let is_key_byte = |b: u8| b.is_ascii_alphanumeric() || b == b'_' || b == b'-';
    loop {
        let start = i;
        while i < bytes.len() && is_key_byte(bytes[i]) {
            i += 1;
        }
        if i == start {
            return Err((start, "expected a key name".to_string()));
        }
        segs.push((Seg::Key(text[start..i].to_string()), start..i));
        while i < bytes.len() && bytes[i] == b'[' {
            let open = i;
            i += 1;
            let digits = i;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            if i == digits || i >= bytes.len() || bytes[i] != b']' {
                return Err((open, "expected an index like `[0]`".to_string()));
            }
            let index = text[digits..i]
                .parse::<usize>()
                .map_err(|_| (digits, "index too large".to_string()))?;
            i += 1;
            segs.push((Seg::Index(index), open..i));
        }
        if i == bytes.len() {
            return Ok(segs);
        }
        if bytes[i] != b'.' {
            let c = text[i..].chars().next().unwrap_or(' ');
            return Err((i, format!("unexpected character {c:?} in a key path")));
        }
        i += 1;
    }
}

/// Writes segments back as `a.b[2].c`.
pub(crate) fn path_string(segs: &[Seg]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Parses a key path that is known to be well formed (paths built by this
/// module); a malformed one gives the segments parsed so far.
pub(crate) fn segs(path: &str) -> Vec<Seg> {
    match parse_path(path) {
        Ok(s) => s,
        Err(_) => path
            .split('.')
            .take_while(|p| !p.is_empty() && !p.contains('['))
            .map(|p| Seg::Key(p.to_string()))
            .collect(),
    }
}

/// A position in a source text, ready to print.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Position {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// Characters to underline from the column (at least 1, within the line).
    pub width: usize,
    /// The whole source line.
    pub source_line: String,
}

/// The position of the byte range `span` in `text` (clamped to the text and
/// to character boundaries, so any range is safe).
pub(crate) fn position(text: &str, span: Range<usize>) -> Position {
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = text[..start].matches('\n').count() + 1;
    let column = text[line_start..start].chars().count() + 1;
    let mut end = span.end.clamp(start, line_end);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let width = text[start..end].chars().count().max(1);
    Position {
        line,
        column,
        width,
        source_line: text[line_start..line_end]
            .trim_end_matches('\r')
            .to_string(),
    }
}

/// A table header line (`[a.b]` or `[[a.b]]`): its key path text and
/// whether it is an array of tables. Lines of a multi-line array (`[0, 1],`)
/// are not headers.
fn header_of(line: &str) -> Option<(String, bool)> {
    let t = line.trim();
    let t = match t.find('#') {
        // A comment after the header (a `#` inside a quoted key is rare).
        Some(i) if !t[..i].contains(['"', '\'']) => t[..i].trim_end(),
        _ => t,
    };
    let (inner, array) = if let Some(r) = t.strip_prefix("[[") {
        (r.strip_suffix("]]")?, true)
    } else {
        (t.strip_prefix('[')?.strip_suffix(']')?, false)
    };
    let ok = !inner.trim().is_empty()
        && inner
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | ' ' | '\t' | '"' | '\''))
        && inner
            .chars()
            .any(|c| c.is_alphabetic() || c == '"' || c == '\'');
    ok.then(|| (normalise_key(inner), array))
}

/// `a . "b" .c` → `a.b.c`.
fn normalise_key(text: &str) -> String {
    text.split('.')
        .map(|p| p.trim().trim_matches(['"', '\'']))
        .collect::<Vec<_>>()
        .join(".")
}

/// The key before `=` on a line, if the line has one.
fn line_key(line: &str) -> Option<String> {
    let eq = line.find('=')?;
    let k = line[..eq].trim();
    (!k.is_empty() && !k.starts_with('#') && !k.contains(['[', ']', '{', '}', ',']))
        .then(|| normalise_key(k))
}

/// For a TOML syntax error at `span` of `text` (a duplicate key, an integer
/// out of range, …): the key path it concerns, found by reading the lines
/// (the document could not be parsed), and the line where a duplicated key
/// or table was first defined. `None` when the line shows no key.
pub(crate) fn syntax_error_key(text: &str, span: Range<usize>) -> Option<(String, Option<usize>)> {
    let mut at = span.start.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let lines: Vec<&str> = text.split('\n').collect();
    let line_no = text[..at].matches('\n').count();
    let this = *lines.get(line_no)?;
    // A duplicated table header.
    if let Some((path, array)) = header_of(this) {
        if array {
            return Some((path, None));
        }
        let first = lines[..line_no]
            .iter()
            .position(|l| header_of(l).is_some_and(|(p, a)| p == path && !a))
            .map(|i| i + 1);
        return Some((path, first));
    }
    if this.trim_start().starts_with('[') && !this.contains(['=', ',']) {
        return None; // a broken header, not a value
    }
    // The key of this line, or of the nearest line above with one (an
    // element of a multi-line array), inside the table of the nearest
    // header above.
    let mut key = None;
    let mut header = None;
    let mut header_line = 0;
    for i in (0..=line_no).rev() {
        if let Some(h) = header_of(lines[i]) {
            header = Some(h);
            header_line = i;
            break;
        }
        if key.is_none() {
            key = line_key(lines[i]).map(|k| (k, i));
        }
    }
    let (key, key_line) = key?;
    let table = match &header {
        None => String::new(),
        Some((p, false)) => p.clone(),
        Some((p, true)) => {
            let n = lines[..header_line]
                .iter()
                .filter(|l| header_of(l).is_some_and(|(q, a)| a && q == *p))
                .count();
            format!("{p}[{n}]")
        }
    };
    let full = if table.is_empty() {
        key.clone()
    } else {
        format!("{table}.{key}")
    };
    // The first definition of the same key in the same table.
    let first = lines[header_line..key_line]
        .iter()
        .position(|l| line_key(l).is_some_and(|k| k == key))
        .map(|i| header_line + i + 1);
    Some((full, first))
}

/// What of a key path to point at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Aim {
    /// The value (or the array element).
    Value,
    /// The key itself (unknown keys).
    Key,
}

/// The span of `path` in a parsed document: the value or the key. When the
/// path does not exist, the span of its deepest existing ancestor (a table
/// header or a value); `None` when not even the first key exists.
pub(crate) fn find_span(doc: &Document<String>, path: &[Seg], aim: Aim) -> Option<Range<usize>> {
    find_in_item(doc.as_item(), path, aim)
}

/// As [`find_span`], from an item.
pub(crate) fn find_in_item(root: &Item, path: &[Seg], aim: Aim) -> Option<Range<usize>> {
    let mut item = root;
    let mut best: Option<Range<usize>> = None;
    for (n, seg) in path.iter().enumerate() {
        let last = n + 1 == path.len();
        let next = match seg {
            Seg::Key(k) => {
                let Some(table) = item.as_table_like() else {
                    return best;
                };
                let Some((key, child)) = table.get_key_value(k) else {
                    return best;
                };
                if last && aim == Aim::Key {
                    return key.span().or_else(|| child.span()).or(best);
                }
                if child.is_none() {
                    return best;
                }
                child
            }
            Seg::Index(i) => match item.get(*i) {
                Some(child) => child,
                None => return best,
            },
        };
        if let Some(s) = next.span() {
            best = Some(s);
        }
        item = next;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths() {
        let p = parse_path("lead.drag.mach[3]").unwrap();
        assert_eq!(
            p,
            vec![
                Seg::Key("lead".into()),
                Seg::Key("drag".into()),
                Seg::Key("mach".into()),
                Seg::Index(3)
            ]
        );
        assert_eq!(path_string(&p), "lead.drag.mach[3]");
        assert!(parse_path("").is_err());
        assert!(parse_path("a..b").is_err());
        assert!(parse_path("a[").is_err());
        assert!(parse_path("a[x]").is_err());
        assert!(parse_path("a b").is_err());
        assert_eq!(parse_path("a.b c").unwrap_err().0, 3);
        assert!(parse_path("a[99999999999999999999999]").is_err());
    }

    #[test]
    fn syntax_error_keys() {
        let text = "name = \"x\"\n[tether]\nbeads = 3\nbeads = 4\n[[structure.quad]]\nid = 1\n\
                    [[structure.quad]]\nmach = [\n  1,\n  99999999999999999999]\n[tether]\n";
        let at = |needle: &str, nth: usize| {
            let i = text.match_indices(needle).nth(nth).unwrap().0;
            syntax_error_key(text, i..i + needle.len())
        };
        assert_eq!(at("beads", 1), Some(("tether.beads".into(), Some(3))));
        assert_eq!(
            at("99999999999999999999", 0),
            Some(("structure.quad[1].mach".into(), None))
        );
        assert_eq!(at("tether", 1), Some(("tether".into(), Some(2))));
        assert_eq!(at("name", 0), Some(("name".into(), None)));
    }

    #[test]
    fn positions() {
        let text = "a = 1\nbé = \"x\"\n";
        let p = position(text, 12..15);
        assert_eq!((p.line, p.column, p.width), (2, 6, 3));
        assert_eq!(p.source_line, "bé = \"x\"");
        // Out of range and mid-character offsets are clamped.
        let p = position(text, 8..1000);
        assert_eq!(p.line, 2);
        let p = position(text, 1000..2000);
        assert_eq!(p.line, 3);
        assert_eq!(p.width, 1);
    }

    #[test]
    fn spans() {
        let src = "[lead]\nmass = 5\ndrag = { mach = [0.0, 1.0], cd = [1, 2] }\n";
        let doc = Document::parse(src.to_string()).unwrap();
        let at = |p: &str, aim| find_span(&doc, &segs(p), aim).map(|r| &src[r]);
        assert_eq!(at("lead.mass", Aim::Value), Some("5"));
        assert_eq!(at("lead.mass", Aim::Key), Some("mass"));
        assert_eq!(at("lead.drag.mach[1]", Aim::Value), Some("1.0"));
        assert_eq!(at("lead.area", Aim::Value), Some("[lead]"));
        assert_eq!(at("lead.drag.mach[7]", Aim::Value), Some("[0.0, 1.0]"));
        assert_eq!(at("tether.length", Aim::Value), None);
    }
}
