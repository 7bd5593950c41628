//! Tables in scenarios: a body's drag curve `drag = { mach, cd }`, the
//! reel's tabulated resistance `table = { against, x, resistance }` and the
//! tether's strain–tension curve `tension_table = { strain, tension }`,
//! given inline or as a CSV file (path relative to the scenario file).

use std::path::Path;

use tether_core::drag_table::DragTable;
use tether_core::reel::ResistanceLaw;
use tether_core::table::Table1D;
use tether_core::ConfigError;

use super::errors::{io_message, At, ErrorKind, Problem};
use super::read::{self, raw_text, Tab};
use super::schema::{DRAG_TABLE, REEL_TABLE, TENSION_TABLE};
use super::spans::{position, Position};
use super::units::{Quantity, Units};

/// A table read from a CSV file, kept to point errors at its rows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CsvTable {
    /// The key that names the file (`lead.drag`, `reel.table`).
    pub key: String,
    /// The file as resolved.
    pub file: String,
    /// Its text.
    pub text: String,
    /// Column names in table order (`mach`, `cd` or `x`, `resistance`;
    /// `time`, `x`, `y`, `z` for a time history).
    pub columns: Vec<&'static str>,
    /// For each data row and each column: the field's byte range in `text`
    /// and its text.
    pub rows: Vec<Vec<(std::ops::Range<usize>, String)>>,
}

impl CsvTable {
    /// The position of row `row`, column `col` (`None`: the header).
    pub(crate) fn position(&self, row: Option<usize>, col: usize) -> Position {
        match row.and_then(|r| self.rows.get(r)) {
            Some(fields) => position(&self.text, fields[col.min(fields.len() - 1)].0.clone()),
            None => position(&self.text, header_span(&self.text)),
        }
    }

    /// The location of element `index` of column `column` (or of the
    /// header when the element does not exist).
    pub(crate) fn at(&self, column: &str, index: Option<usize>) -> (At, Option<String>) {
        let col = self.columns.iter().position(|c| *c == column).unwrap_or(0);
        let text = index
            .and_then(|i| self.rows.get(i))
            .map(|r| r[col].1.clone());
        (
            At::File {
                file: self.file.clone(),
                position: Box::new(self.position(index, col)),
            },
            text,
        )
    }
}

fn header_span(text: &str) -> std::ops::Range<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if !t.is_empty() && !t.starts_with('#') {
            let start = offset + (line.len() - line.trim_start().len());
            return start..start + t.len();
        }
        offset += line.len();
    }
    0..0
}

/// Splits the raw line starting at `start` into field byte ranges (naive
/// comma split: good enough to point at plain numeric fields).
fn field_spans(text: &str, start: usize) -> Vec<std::ops::Range<usize>> {
    let start = start.min(text.len());
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let mut spans = Vec::new();
    let mut at = start;
    for part in text[start..end].split(',') {
        let lead = part.len() - part.trim_start().len();
        let t = part.trim();
        spans.push(at + lead..at + lead + t.len());
        at += part.len() + 1;
    }
    spans
}

/// Reads a two-column CSV file with the given header names. Returns the
/// table record and the two columns as numbers (unconverted).
pub(crate) fn read_csv<const N: usize>(
    path: &Path,
    key: &str,
    what: &str,
    columns: [&'static str; N],
) -> Result<(CsvTable, [Vec<f64>; N]), Problem> {
    let file = path.display().to_string();
    let bytes = crate::input::read_capped(path, crate::input::TEXT_LIMIT_BYTES).map_err(|e| {
        Problem::value(
            ErrorKind::Io,
            key,
            format!("cannot read {what} '{file}': {}", io_message(&e)),
        )
    })?;
    let text = crate::input::utf8_text(bytes).map_err(|f| {
        Problem::named(
            ErrorKind::Invalid,
            key,
            format!("{what} '{file}': {}", f.message()),
            At::File {
                file: file.clone(),
                position: Box::new(super::spans::Position {
                    line: f.line,
                    column: f.column,
                    width: 1,
                    source_line: f.source_line.clone(),
                }),
            },
        )
    })?;
    let mut table = CsvTable {
        key: key.to_string(),
        file: file.clone(),
        text,
        columns: columns.to_vec(),
        rows: Vec::new(),
    };
    let at_header = |t: &CsvTable, message: String| {
        Problem::named(
            ErrorKind::Invalid,
            key,
            message,
            At::File {
                file: file.clone(),
                position: Box::new(t.position(None, 0)),
            },
        )
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(table.text.as_bytes());
    let expected = columns.join(",");
    let header: Vec<String> = match reader.headers() {
        Ok(h) => h.iter().map(|s| s.to_ascii_lowercase()).collect(),
        Err(e) => return Err(at_header(&table, format!("invalid CSV: {e}"))),
    };
    let index: Vec<Option<usize>> = columns
        .iter()
        .map(|c| header.iter().position(|h| h == c))
        .collect();
    let Some(index) = index.into_iter().collect::<Option<Vec<usize>>>() else {
        return Err(at_header(
            &table,
            format!(
                "expected a header row naming the columns {expected}, found `{}`",
                header.join(",")
            ),
        ));
    };
    if header.len() != N {
        return Err(at_header(
            &table,
            format!(
                "expected exactly the columns {expected}, found `{}`",
                header.join(",")
            ),
        ));
    }
    let mut values: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
    for (row, record) in reader.records().enumerate() {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                let pos = e.position().map(|p| p.byte() as usize).unwrap_or(0);
                return Err(Problem::named(
                    ErrorKind::Invalid,
                    key,
                    format!("invalid CSV: {e}"),
                    At::File {
                        file: file.clone(),
                        position: Box::new(position(&table.text, pos..pos)),
                    },
                ));
            }
        };
        let start = record.position().map_or(0, |p| p.byte() as usize);
        let spans = field_spans(&table.text, start);
        let span = |i: usize| spans.get(i).cloned().unwrap_or(start..start);
        if record.len() != N {
            return Err(Problem::named(
                ErrorKind::Invalid,
                key,
                format!(
                    "data row {row}: expected {N} fields ({expected}), found {}",
                    record.len()
                ),
                At::File {
                    file: file.clone(),
                    position: Box::new(position(&table.text, span(0))),
                },
            ));
        }
        let fields: Vec<_> = index
            .iter()
            .map(|&i| (span(i), record[i].to_string()))
            .collect();
        for (c, (range, text)) in fields.iter().enumerate() {
            let x = text.parse::<f64>().ok().filter(|x| x.is_finite());
            let Some(x) = x else {
                return Err(Problem::named(
                    ErrorKind::Invalid,
                    &format!("{key}.{}[{row}]", columns[c]),
                    format!("expected a finite number, found `{text}`"),
                    At::File {
                        file: file.clone(),
                        position: Box::new(position(&table.text, range.clone())),
                    },
                ));
            };
            values[c].push(x);
        }
        table.rows.push(fields);
    }
    Ok((table, values))
}

/// The problem for an engine [`ConfigError`] about the value at `key`,
/// showing the user's text (in scenario units `unit`) beside the SI value
/// the engine printed.
pub(crate) fn config_problem(
    e: &ConfigError,
    key: &str,
    user: Option<&str>,
    unit: &str,
    at: At,
) -> Problem {
    let engine_number = e
        .value
        .split_whitespace()
        .next()
        .and_then(|v| v.parse::<f64>().ok());
    let message = match user.map(|u| (u, u.parse::<f64>().ok())) {
        Some((u, Some(x))) => {
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            if engine_number == Some(x) {
                format!("{u}{unit}: expected {}", e.expected)
            } else {
                format!("{u}{unit} (= {}): expected {}", e.value, e.expected)
            }
        }
        _ => format!("{}: expected {}", e.value, e.expected),
    };
    Problem::named(ErrorKind::Invalid, key, message, at)
}

/// Splits an engine key like `mach[3]` into (`mach`, Some(3)): only a
/// trailing index (`structure.quad[0].thickness` has none).
pub(crate) fn split_index(key: &str) -> (&str, Option<usize>) {
    if let Some(open) = key.strip_suffix(']').and_then(|k| k.rfind('[')) {
        if let Ok(i) = key[open + 1..key.len() - 1].parse() {
            return (&key[..open], Some(i));
        }
    }
    (key, None)
}

/// A table error raised by `DragTable::new` / `Table1D::new` for a table
/// read inline at `tab`.
fn inline_table_problem(e: &ConfigError, tab: &Tab, units: &[(&str, &str)]) -> Problem {
    let (column, index) = split_index(&e.key);
    let key = tab.key(&e.key);
    let user = index.and_then(|i| {
        tab.get(column)
            .and_then(|a| a.as_array())
            .and_then(|a| a.get(i))
            .map(raw_text)
    });
    let unit = units
        .iter()
        .find(|(c, _)| *c == column)
        .map_or("", |(_, u)| *u);
    config_problem(e, &key, user.as_deref(), unit, At::Value(key.clone()))
}

fn csv_table_problem(e: &ConfigError, csv: &CsvTable, units: &[(&str, &str)]) -> Problem {
    let (column, index) = split_index(&e.key);
    let key = format!("{}.{}", csv.key, e.key);
    let (at, user) = csv.at(column, index);
    let unit = units
        .iter()
        .find(|(c, _)| *c == column)
        .map_or("", |(_, u)| *u);
    config_problem(e, &key, user.as_deref(), unit, at)
}

fn required(tab: &Tab, key: &str, len: Option<usize>) -> Result<Vec<f64>, Problem> {
    match tab.get(key) {
        Some(item) => read::numbers(item, &tab.key(key), len),
        None => Err(tab.missing(key, "")),
    }
}

/// What a table key holds: nothing, an inline table, or a file name.
enum Source<'a> {
    Inline(Tab<'a>),
    File(&'a str),
}

fn source<'a>(
    parent: &Tab<'a>,
    key: &str,
    path: &str,
    what: &str,
) -> Result<Option<Source<'a>>, Problem> {
    let Some(item) = parent.get(key) else {
        return Ok(None);
    };
    if let Some(name) = item.as_str() {
        return Ok(Some(Source::File(name)));
    }
    match item.as_table_like() {
        Some(t) => Ok(Some(Source::Inline(Tab {
            path: path.to_string(),
            table: Some(t),
        }))),
        None => Err(Problem::value(
            ErrorKind::Type,
            path,
            format!(
                "expected {what} or the name of a CSV file, found {}",
                read::describe(item)
            ),
        )),
    }
}

/// Reads `drag` of a body table at `path` (`lead.drag` / `follower.drag`).
/// `None` when absent.
pub(crate) fn drag(
    body: &Tab,
    path: &str,
    base_dir: &Path,
    csv: &mut Vec<CsvTable>,
) -> Result<Option<DragTable>, Problem> {
    match source(body, "drag", path, "a table { mach = [...], cd = [...] }")? {
        None => Ok(None),
        Some(Source::Inline(tab)) => {
            tab.check_keys(DRAG_TABLE)?;
            let mach = required(&tab, "mach", None)?;
            let cd = required(&tab, "cd", None)?;
            DragTable::new(mach, cd)
                .map(Some)
                .map_err(|e| inline_table_problem(&e, &tab, &[]))
        }
        Some(Source::File(name)) => {
            let (table, [mach, cd]) =
                read_csv(&base_dir.join(name), path, "drag table", ["mach", "cd"])?;
            let result = DragTable::new(mach, cd).map_err(|e| csv_table_problem(&e, &table, &[]));
            csv.push(table);
            result.map(Some)
        }
    }
}

/// Reads the reel's `table` (and `table_against` for a file) into a
/// tabulated resistance law. `None` when absent. Records the unit labels of
/// its columns in `labels`.
pub(crate) fn reel_table(
    reel: &Tab,
    units: Units,
    base_dir: &Path,
    csv: &mut Vec<CsvTable>,
    labels: &mut Vec<(String, &'static str)>,
) -> Result<Option<ResistanceLaw>, Problem> {
    const AGAINST: [&str; 3] = ["line-out", "rate", "time"];
    let path = "reel.table";
    let src = source(
        reel,
        "table",
        path,
        "a table { against, x = [...], resistance = [...] }",
    )?;
    let against_file = reel.get("table_against");
    let (against, x, y, origin) = match src {
        None => return Ok(None),
        Some(Source::Inline(tab)) => {
            tab.check_keys(REEL_TABLE)?;
            if against_file.is_some() {
                return Err(Problem::value(
                    ErrorKind::Conflict,
                    "reel.table_against",
                    "only used when reel.table names a CSV file; an inline table gives `against` itself",
                ));
            }
            let against = match tab.get("against") {
                Some(item) => read::choice(item, "reel.table.against", &AGAINST)?,
                None => return Err(tab.missing("against", " (\"line-out\", \"rate\" or \"time\")")),
            };
            let x = required(&tab, "x", None)?;
            let y = required(&tab, "resistance", None)?;
            (against, x, y, Ok(tab))
        }
        Some(Source::File(name)) => {
            let against = match against_file {
                Some(item) => read::choice(item, "reel.table_against", &AGAINST)?,
                None => {
                    return Err(reel.missing(
                        "table_against",
                        " (\"line-out\", \"rate\" or \"time\": what the file's x column is)",
                    ))
                }
            };
            let (table, [x, y]) = read_csv(
                &base_dir.join(name),
                path,
                "reel resistance table",
                ["x", "resistance"],
            )?;
            (against, x, y, Err(table))
        }
    };
    let xq = match against {
        "line-out" => Quantity::Length,
        "time" => Quantity::Time,
        _ => Quantity::Speed,
    };
    let column_units = [
        ("x", xq.unit(units)),
        ("resistance", Quantity::Force.unit(units)),
    ];
    for (c, u) in column_units {
        labels.push((format!("{path}.{c}"), u));
    }
    let fx = xq.to_si(units);
    let fy = Quantity::Force.to_si(units);
    let x: Vec<f64> = x.iter().map(|v| v * fx).collect();
    let y: Vec<f64> = y.iter().map(|v| v * fy).collect();
    let table = Table1D::new(x, y, "x", "resistance");
    let table = match origin {
        Ok(tab) => table.map_err(|e| inline_table_problem(&e, &tab, &column_units))?,
        Err(csv_table) => {
            let r = table.map_err(|e| csv_table_problem(&e, &csv_table, &column_units));
            csv.push(csv_table);
            r?
        }
    };
    Ok(Some(match against {
        "line-out" => ResistanceLaw::TableLineOut { table },
        "time" => ResistanceLaw::TableTime { table },
        _ => ResistanceLaw::TableRate { table },
    }))
}

/// A strain–tension table's columns: strains (dimensionless), tensions (N).
pub(crate) type StrainTension = (Vec<f64>, Vec<f64>);

/// Reads the tether's `tension_table` (strain, dimensionless; tension in
/// the scenario's force unit) as SI columns, checked by
/// [`AxialLaw::check_table`](tether_core::config::AxialLaw::check_table).
/// `None` when absent. Records the unit label of the tension column.
pub(crate) fn tension_table(
    tether: &Tab,
    units: Units,
    base_dir: &Path,
    csv: &mut Vec<CsvTable>,
    labels: &mut Vec<(String, &'static str)>,
) -> Result<Option<StrainTension>, Problem> {
    let path = "tether.tension_table";
    let src = source(
        tether,
        "tension_table",
        path,
        "a table { strain = [...], tension = [...] }",
    )?;
    let (strain, tension, origin) = match src {
        None => return Ok(None),
        Some(Source::Inline(tab)) => {
            tab.check_keys(TENSION_TABLE)?;
            let strain = required(&tab, "strain", None)?;
            let tension = required(&tab, "tension", None)?;
            (strain, tension, Ok(tab))
        }
        Some(Source::File(name)) => {
            let (table, [strain, tension]) = read_csv(
                &base_dir.join(name),
                path,
                "strain-tension table",
                ["strain", "tension"],
            )?;
            (strain, tension, Err(table))
        }
    };
    let force_unit = Quantity::Force.unit(units);
    labels.push((format!("{path}.tension"), force_unit));
    let column_units = [("tension", force_unit)];
    let f = Quantity::Force.to_si(units);
    let tension: Vec<f64> = tension.iter().map(|v| v * f).collect();
    let checked = tether_core::config::AxialLaw::check_table(&strain, &tension);
    match origin {
        Ok(tab) => checked.map_err(|e| inline_table_problem(&e, &tab, &column_units))?,
        Err(csv_table) => {
            let r = checked.map_err(|e| csv_table_problem(&e, &csv_table, &column_units));
            csv.push(csv_table);
            r?
        }
    }
    Ok(Some((strain, tension)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_spans_and_header() {
        let text = "# c\nmach, cd\n0.0 ,0.2\n";
        assert_eq!(&text[header_span(text)], "mach, cd");
        let s = field_spans(text, 13);
        assert_eq!(&text[s[0].clone()], "0.0");
        assert_eq!(&text[s[1].clone()], "0.2");
        assert_eq!(split_index("mach[3]"), ("mach", Some(3)));
        assert_eq!(split_index("cd"), ("cd", None));
        assert_eq!(
            split_index("structure.quad[0].thickness"),
            ("structure.quad[0].thickness", None)
        );
        assert_eq!(
            split_index("structure.quad[0].corners[2]"),
            ("structure.quad[0].corners", Some(2))
        );
    }
}
