//! `--set key.path=value` assignments: parsing, checking the key path
//! against the schema, and editing the document.

use std::ops::Range;

use toml_edit::{Array, Document, DocumentMut, Item, Table, Value};

use super::errors::{ErrorKind, ScenarioError};
use super::read::{describe, raw_text};
use super::schema::{self, KeySpec, Kind, DRAG_TABLE, REEL_TABLE, TENSION_TABLE};
use super::spans::{
    find_in_item, parse_path_spans, path_string, position, segs, Aim, Position, Seg,
};
use super::units::Units;

/// The file name errors in assignments report.
pub(crate) const SET_FILE: &str = "--set";

/// One applied assignment, kept to point later errors into it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Override {
    /// The key path, normalised (`lead.drag.mach[3]`).
    pub key: String,
    /// The assignment as given.
    pub text: String,
    /// Byte range of the key in `text`.
    pub key_span: Range<usize>,
    /// Byte range of the value in `text`.
    pub value_span: Range<usize>,
    /// Whether the value was TOML (so its parts have spans), not a bare string.
    pub toml: bool,
}

impl Override {
    fn error(
        &self,
        kind: ErrorKind,
        key: Option<String>,
        span: Range<usize>,
        message: String,
    ) -> ScenarioError {
        ScenarioError::new(kind, SET_FILE, key, message).at(position(&self.text, span))
    }

    /// Where `path` is in this assignment, if it is this key or inside
    /// its value.
    pub(crate) fn locate(&self, path: &str, aim: Aim) -> Option<Position> {
        let rest = path.strip_prefix(&self.key)?;
        if !(rest.is_empty() || rest.starts_with('.') || rest.starts_with('[')) {
            return None;
        }
        if rest.is_empty() {
            let span = match aim {
                Aim::Key => self.key_span.clone(),
                Aim::Value => self.value_span.clone(),
            };
            return Some(position(&self.text, span));
        }
        let mut span = self.value_span.clone();
        if self.toml {
            let value = &self.text[self.value_span.clone()];
            if let Ok(doc) = Document::parse(format!("v = {value}")) {
                if let Some(s) = find_in_item(doc.as_item(), &segs(&format!("v{rest}")), aim) {
                    let shift = |x: usize| (x + self.value_span.start).saturating_sub(4);
                    span = shift(s.start)..shift(s.end);
                }
            }
        }
        Some(position(&self.text, span))
    }
}

/// Parses `key.path=value`. The value is TOML, or a bare word taken as a
/// string (`method=all-out`).
pub(crate) fn parse(text: &str) -> Result<(Override, Vec<Seg>, Value), ScenarioError> {
    let whole = |message: String| {
        ScenarioError::new(ErrorKind::Assignment, SET_FILE, None, message)
            .at(position(text, 0..text.len()))
    };
    let Some(eq) = text.find('=') else {
        return Err(whole(format!(
            "malformed assignment `{text}`: expected key.path=value (e.g. tether.stiffness=1e4)"
        )));
    };
    let key_text = &text[..eq];
    let key_start = key_text.len() - key_text.trim_start().len();
    let key_span = key_start..key_start + key_text.trim().len();
    let value_text = &text[eq + 1..];
    let value_start = eq + 1 + (value_text.len() - value_text.trim_start().len());
    let value_span = value_start..value_start + value_text.trim().len();
    let key = key_text.trim();
    let raw_value = value_text.trim();
    let mut o = Override {
        key: key.to_string(),
        text: text.to_string(),
        key_span: key_span.clone(),
        value_span: value_span.clone(),
        toml: true,
    };
    let path = parse_path_spans(key).map_err(|(at, why)| {
        let at = key_start + at;
        o.error(
            ErrorKind::Assignment,
            Some(key.to_string()),
            at..at + 1,
            format!("malformed key path `{key}`: {why}"),
        )
    })?;
    let segments: Vec<Seg> = path.iter().map(|(s, _)| s.clone()).collect();
    o.key = path_string(&segments);
    check_path(&path, &o)?;
    if raw_value.is_empty() {
        return Err(o.error(
            ErrorKind::Assignment,
            Some(o.key.clone()),
            value_span,
            format!("missing value after `=` in `{text}`"),
        ));
    }
    let value = match raw_value.parse::<Value>() {
        Ok(mut v) => {
            v.decor_mut().clear();
            v
        }
        Err(e) => {
            let first = raw_value.chars().next().unwrap_or(' ');
            if "\"'[{+-.".contains(first) || first.is_ascii_digit() {
                return Err(o.error(
                    ErrorKind::Assignment,
                    Some(o.key.clone()),
                    value_span,
                    format!("invalid value `{raw_value}`: {}", e.message()),
                ));
            }
            o.toml = false;
            Value::from(raw_value)
        }
    };
    Ok((o, segments, value))
}

/// Checks a key path against the schema: every key known, indices only
/// into arrays. Errors point at the offending segment.
fn check_path(path: &[(Seg, Range<usize>)], o: &Override) -> Result<(), ScenarioError> {
    let off = o.key_span.start;
    let at = |r: &Range<usize>| off + r.start..off + r.end;
    let unknown = |name: &str, table: &str, allowed: &[&str], r: &Range<usize>| {
        o.error(
            ErrorKind::UnknownKey,
            Some(o.key.clone()),
            at(r),
            schema::unknown_key_message(name, table, allowed),
        )
    };
    let too_deep = |r: &Range<usize>, what: String| {
        o.error(ErrorKind::UnknownKey, Some(o.key.clone()), at(r), what)
    };
    // The schema table of the current position, and how messages name it
    // (`structure.quad[0]` for an element of an array of tables).
    let mut table = String::new();
    let mut place = String::new();
    let mut i = 0;
    while i < path.len() {
        let (seg, range) = &path[i];
        let parent = path_string(&path[..i].iter().map(|(s, _)| s.clone()).collect::<Vec<_>>());
        let Seg::Key(name) = seg else {
            return Err(too_deep(
                range,
                format!("`{parent}` is a table, not an array"),
            ));
        };
        let Some(keys) = schema::table_keys(&table) else {
            return Err(too_deep(range, format!("`{parent}` holds no keys")));
        };
        let allowed: Vec<&str> = keys.iter().map(|k| k.name).collect();
        let Some(spec) = keys.iter().find(|k| k.name == name) else {
            return Err(unknown(name, &place, &allowed, range));
        };
        i += 1;
        let rest = &path[i..];
        let here = if parent.is_empty() {
            name.clone()
        } else {
            format!("{parent}.{name}")
        };
        match spec.kind {
            Kind::Table => {
                table = name.clone();
                place = table.clone();
                continue;
            }
            Kind::TableArray(element) => {
                let example = schema::table_keys(element)
                    .and_then(|k| k.iter().find(|k| k.kind == Kind::Num))
                    .map_or("key", |k| k.name);
                match rest {
                    [] => return Ok(()),
                    [(Seg::Index(_), r)] => {
                        return Err(too_deep(
                            r,
                            format!(
                                "`{here}` holds tables: set one of their keys \
                                 (e.g. `{here}[0].{example}`) or the whole `{here}`"
                            ),
                        ))
                    }
                    [(Seg::Index(_), _), ..] => {
                        table = element.to_string();
                        place = path_string(
                            &path[..=i]
                                .iter()
                                .map(|(s, _)| s.clone())
                                .collect::<Vec<_>>(),
                        );
                        i += 1;
                        continue;
                    }
                    [(Seg::Key(_), r), ..] => {
                        return Err(too_deep(
                            r,
                            format!(
                                "`{here}` is an array of tables: give an index \
                                 (e.g. `{here}[0].{example}`)"
                            ),
                        ))
                    }
                }
            }
            Kind::Vec(n) => {
                if let Some((seg, r)) = rest.first() {
                    match seg {
                        Seg::Index(k) if *k < n => {}
                        Seg::Index(k) => {
                            return Err(too_deep(
                                r,
                                format!("`{here}` has {n} elements: index {k} is out of range"),
                            ))
                        }
                        Seg::Key(_) => {
                            return Err(too_deep(r, format!("`{here}` is an array, not a table")))
                        }
                    }
                    if let Some((_, r)) = rest.get(1) {
                        return Err(too_deep(
                            r,
                            format!("`{here}` holds numbers, nothing below them"),
                        ));
                    }
                }
            }
            Kind::Points(_, n) => {
                for (depth, (seg, r)) in rest.iter().enumerate() {
                    let (len, what) = if depth == 0 {
                        (n, format!("`{here}` has at most {n} points"))
                    } else {
                        (3, "a point has 3 coordinates".to_string())
                    };
                    match seg {
                        _ if depth >= 2 => {
                            return Err(too_deep(
                                r,
                                format!("`{here}` holds points of numbers, nothing below them"),
                            ))
                        }
                        Seg::Index(k) if *k < len => {}
                        Seg::Index(k) => {
                            return Err(too_deep(r, format!("{what}: index {k} is out of range")))
                        }
                        Seg::Key(_) => {
                            return Err(too_deep(r, format!("`{here}` is an array, not a table")))
                        }
                    }
                }
            }
            Kind::DragTable | Kind::ReelTable | Kind::TensionTable => {
                check_table_path(spec, rest, o)?
            }
            _ => {
                if let Some((_, r)) = rest.first() {
                    return Err(too_deep(
                        r,
                        format!("`{here}` is a single value, not a table or an array"),
                    ));
                }
            }
        }
        return Ok(());
    }
    Ok(())
}

fn check_table_path(
    spec: &KeySpec,
    rest: &[(Seg, Range<usize>)],
    o: &Override,
) -> Result<(), ScenarioError> {
    let allowed = match spec.kind {
        Kind::DragTable => DRAG_TABLE,
        Kind::TensionTable => TENSION_TABLE,
        _ => REEL_TABLE,
    };
    let off = o.key_span.start;
    let fail = |r: &Range<usize>, kind, message: String| {
        Err(o.error(
            kind,
            Some(o.key.clone()),
            off + r.start..off + r.end,
            message,
        ))
    };
    match rest {
        [] => Ok(()),
        [(Seg::Key(k), r), tail @ ..] => {
            if !allowed.contains(&k.as_str()) {
                let table = o.key.rsplit_once('.').map_or("", |(t, _)| t);
                let table = table.split('[').next().unwrap_or("");
                return fail(
                    r,
                    ErrorKind::UnknownKey,
                    schema::unknown_key_message(k, table, allowed),
                );
            }
            match tail {
                [] => Ok(()),
                [(Seg::Index(_), _)] if k != "against" => Ok(()),
                [(_, r), ..] => fail(
                    r,
                    ErrorKind::UnknownKey,
                    format!("`{}` goes too deep", o.key),
                ),
            }
        }
        [(_, r), ..] => fail(
            r,
            ErrorKind::UnknownKey,
            format!("`{}` goes too deep", o.key),
        ),
    }
}

/// The default array a vector key starts from when an element is set but
/// the document has none (`release.velocity[0]=600`).
fn default_array(path: &[Seg], units: Units) -> Option<Value> {
    let [Seg::Key(t), Seg::Key(k), Seg::Index(_)] = path else {
        return None;
    };
    let spec = schema::spec(t, k)?;
    let Kind::Vec(n) = spec.kind else {
        return None;
    };
    let d = schema::default_si(t, k)? / spec.quantity?.to_si(units);
    let mut a = Array::new();
    for _ in 0..n {
        a.push(d);
    }
    Some(Value::Array(a))
}

/// Puts `value` at `key` of a table, keeping the old value's comments.
fn put(table: &mut dyn toml_edit::TableLike, key: &str, mut value: Value) {
    if let Some(old) = table.get(key).and_then(Item::as_value) {
        *value.decor_mut() = old.decor().clone();
    }
    table.insert(key, Item::Value(value));
}

/// Applies one assignment to the document. Errors (a parent that is not a
/// table, an index past the end) are reported at the assignment.
pub(crate) fn apply(
    doc: &mut DocumentMut,
    o: &Override,
    path: &[Seg],
    value: Value,
    units: Units,
) -> Result<(), ScenarioError> {
    let fail = |message: String| {
        Err(o.error(
            ErrorKind::Type,
            Some(o.key.clone()),
            o.key_span.clone(),
            message,
        ))
    };
    let default = default_array(path, units);
    let mut item = doc.as_item_mut();
    for (n, seg) in path.iter().enumerate() {
        let last = n + 1 == path.len();
        let parent = path_string(&path[..n]);
        match seg {
            Seg::Key(k) => {
                if !item.is_table_like() {
                    return fail(format!(
                        "cannot set {}: {parent} is {}, not a table",
                        o.key,
                        describe(item)
                    ));
                }
                let Some(table) = item.as_table_like_mut() else {
                    return fail(format!("cannot set {}", o.key));
                };
                if last {
                    // Setting one of an exclusive pair replaces the other.
                    if let Some(p) = schema::spec(&parent, k).and_then(|s| s.partner) {
                        table.remove(p);
                    }
                    put(table, k, value);
                    return Ok(());
                }
                if table.get(k).is_none_or(Item::is_none) {
                    let next_is_index = matches!(path.get(n + 1), Some(Seg::Index(_)));
                    let new = match (&default, next_is_index, n) {
                        (Some(d), true, _) => Item::Value(d.clone()),
                        (_, false, 0) => Item::Table(Table::new()),
                        _ => {
                            let what = path_string(&path[..=n]);
                            return fail(format!(
                                "cannot set {}: the scenario has no {what} to change (set {what} as a whole)",
                                o.key
                            ));
                        }
                    };
                    table.insert(k, new);
                }
                let Some(child) = table.get_mut(k) else {
                    return fail(format!("cannot set {}", o.key));
                };
                item = child;
            }
            Seg::Index(i) => {
                let what = path_string(&path[..n]);
                let len = match &*item {
                    Item::ArrayOfTables(a) => a.len(),
                    Item::Value(Value::Array(a)) => a.len(),
                    _ => {
                        return fail(format!(
                            "cannot set {}: {what} is {}, not an array",
                            o.key,
                            describe(item)
                        ))
                    }
                };
                let Some(element) = item.get_mut(*i) else {
                    return fail(format!("cannot set {}: {what} has {len} elements", o.key));
                };
                if last {
                    let Item::Value(old) = element else {
                        return fail(format!(
                            "cannot set {}: {what}[{i}] is a table (set one of its keys, or the whole {what})",
                            o.key
                        ));
                    };
                    let mut value = value;
                    *value.decor_mut() = old.decor().clone();
                    *old = value;
                    return Ok(());
                }
                // Below an element: a key of a table (an array of tables) or
                // an element of an array (a point of `corners`).
                let fits = match path.get(n + 1) {
                    Some(Seg::Key(_)) => element.is_table_like(),
                    _ => element.is_array(),
                };
                if !fits {
                    return fail(format!(
                        "cannot set {}: {what}[{i}] is {}",
                        o.key,
                        describe(element)
                    ));
                }
                item = element;
            }
        }
    }
    Ok(())
}

/// Assignment text for [`Scenario::set_value`](super::Scenario::set_value).
pub(crate) fn assignment_text(key: &str, value: &Value) -> String {
    format!("{key}={}", raw_text(value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsing() {
        let (o, p, v) = parse("tether.stiffness=1e4").unwrap();
        assert_eq!(o.key, "tether.stiffness");
        assert_eq!(p.len(), 2);
        assert_eq!(v.as_float(), Some(1e4));
        let (o, _, v) = parse(" deployment.method = all-out ").unwrap();
        assert_eq!(v.as_str(), Some("all-out"));
        assert!(!o.toml);
        assert_eq!(&o.text[o.value_span.clone()], "all-out");
        let e = parse("tether.stiffness").unwrap_err();
        assert_eq!(e.kind, ErrorKind::Assignment);
        let e = parse("tether.stifness=3").unwrap_err();
        assert_eq!(e.kind, ErrorKind::UnknownKey);
        assert_eq!(e.column, Some(8));
        assert!(
            e.message.contains("did you mean `stiffness`"),
            "{}",
            e.message
        );
        let e = parse("tether.beads=1e4x").unwrap_err();
        assert_eq!(e.column, Some(14));
        assert!(parse("release.velocity[3]=1").is_err());
        assert!(parse("release.velocity[2]=1").is_ok());
        assert!(parse("lead.drag.mach[2]=1").is_ok());
        assert!(parse("lead.drag.mac[2]=1").is_err());
        assert!(parse("reel.table.against[0]=1").is_err());
        assert!(parse("tether.length[0]=1").is_err());
        assert!(parse("tether=5").is_ok());
        assert!(parse("x.y=5").is_err());
        // Arrays of tables: an index, then a key of the element table.
        assert!(parse("structure.quad[0].friction=0.5").is_ok());
        assert!(parse("structure.quad[0].corners[3][2]=1").is_ok());
        assert!(parse("structure.quad[0].corners[4]=1").is_err());
        assert!(parse("structure.quad[0].corners[0][3]=1").is_err());
        assert!(parse("structure.quad=[]").is_ok());
        assert!(parse("structure.quad[0]=1").is_err());
        assert!(parse("structure.quad.friction=1").is_err());
        assert!(parse("applied_force[2].end=4").is_ok());
        let e = parse("applied_force[0].ned=4").unwrap_err();
        assert!(e.message.contains("in applied_force[0]"), "{}", e.message);
        assert!(e.message.contains("did you mean `end`"), "{}", e.message);
    }

    #[test]
    fn applying() {
        let mut doc: DocumentMut = "[lead]\nweight = 5 # lbf\n".parse().unwrap();
        let (o, p, v) = parse("lead.mass=2").unwrap();
        apply(&mut doc, &o, &p, v, Units::Us).unwrap();
        assert_eq!(doc.to_string(), "[lead]\nmass = 2\n");
        let (o, p, v) = parse("release.velocity[0]=600").unwrap();
        apply(&mut doc, &o, &p, v, Units::Us).unwrap();
        assert!(
            doc.to_string().contains("velocity = [600, 0.0, 0.0]"),
            "{doc}"
        );
        let (o, p, v) = parse("lead.mass=3").unwrap();
        apply(&mut doc, &o, &p, v, Units::Us).unwrap();
        assert!(doc.to_string().contains("mass = 3\n"), "{doc}");
        let (o, p, v) = parse("lead.drag.mach[0]=3").unwrap();
        assert!(apply(&mut doc, &o, &p, v, Units::Us).is_err());
        let mut doc: DocumentMut =
            "[[structure.quad]]\nthickness = 1 # m\ncorners = [[0, 0, 0], [1, 0, 0]]\n"
                .parse()
                .unwrap();
        let (o, p, v) = parse("structure.quad[0].thickness=2").unwrap();
        apply(&mut doc, &o, &p, v, Units::Si).unwrap();
        let (o, p, v) = parse("structure.quad[0].corners[1][0]=3").unwrap();
        apply(&mut doc, &o, &p, v, Units::Si).unwrap();
        assert_eq!(
            doc.to_string(),
            "[[structure.quad]]\nthickness = 2 # m\ncorners = [[0, 0, 0], [3, 0, 0]]\n"
        );
        let (o, p, v) = parse("structure.quad[1].thickness=2").unwrap();
        assert!(apply(&mut doc, &o, &p, v, Units::Si).is_err());
    }
}
