//! Typed reading of values from a TOML document: numbers (finite), whole
//! numbers, strings, choices, vectors; and the checks for unknown keys.
//! Every failure is a [`Problem`] naming the key path.

use toml_edit::{Item, TableLike, Value};

use super::errors::{At, ErrorKind, Problem};
use super::schema::{suggest, unknown_key_message};

/// The user's text of a value (without comments and surrounding space),
/// shortened when long.
pub(crate) fn raw_text(v: &Value) -> String {
    let mut v = v.clone();
    v.decor_mut().clear();
    let text = v.to_string();
    let text = text.trim();
    if text.chars().count() > 60 {
        let short: String = text.chars().take(57).collect();
        format!("{short}...")
    } else {
        text.to_string()
    }
}

/// What an item is, for "found …" in type errors: `string "ten"`,
/// `float 1.5`, `table`.
pub(crate) fn describe(item: &Item) -> String {
    match item {
        Item::None => "nothing".to_string(),
        Item::Table(_) => "a table".to_string(),
        Item::ArrayOfTables(_) => "an array of tables".to_string(),
        Item::Value(v) => {
            let kind = match v {
                Value::String(_) => "string",
                Value::Integer(_) => "integer",
                Value::Float(_) => "float",
                Value::Boolean(_) => "boolean",
                Value::Datetime(_) => "datetime",
                Value::Array(_) => "array",
                Value::InlineTable(_) => return format!("a table {}", raw_text(v)),
            };
            format!("{kind} {}", raw_text(v))
        }
    }
}

fn type_error(key: &str, expected: &str, item: &Item) -> Problem {
    Problem::value(
        ErrorKind::Type,
        key,
        format!("expected {expected}, found {}", describe(item)),
    )
}

/// A finite number (integers are accepted as numbers).
pub(crate) fn number(item: &Item, key: &str) -> Result<f64, Problem> {
    let x = match item.as_value() {
        Some(Value::Float(f)) => *f.value(),
        Some(Value::Integer(i)) => *i.value() as f64,
        _ => return Err(type_error(key, "a number", item)),
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Problem::value(
            ErrorKind::Invalid,
            key,
            format!("expected a finite number, found {}", describe(item)),
        ))
    }
}

/// A whole number >= 0 (an integral float such as `1e7` is accepted).
pub(crate) fn whole(item: &Item, key: &str) -> Result<u64, Problem> {
    let negative = || {
        Problem::value(
            ErrorKind::Invalid,
            key,
            format!("expected a whole number >= 0, found {}", describe(item)),
        )
    };
    match item.as_value() {
        Some(Value::Integer(i)) => u64::try_from(*i.value()).map_err(|_| negative()),
        Some(Value::Float(f)) => {
            let x = *f.value();
            if !x.is_finite() || x.fract() != 0.0 {
                Err(type_error(key, "a whole number", item))
            } else if x < 0.0 {
                Err(negative())
            } else if x > 9.007_199_254_740_992e15 {
                Err(Problem::value(
                    ErrorKind::Invalid,
                    key,
                    format!(
                        "expected a whole number below 2^53, found {}",
                        describe(item)
                    ),
                ))
            } else {
                Ok(x as u64)
            }
        }
        _ => Err(type_error(key, "an integer", item)),
    }
}

/// `true` or `false`.
pub(crate) fn boolean(item: &Item, key: &str) -> Result<bool, Problem> {
    item.as_bool()
        .ok_or_else(|| type_error(key, "true or false", item))
}

/// A string.
pub(crate) fn string<'a>(item: &'a Item, key: &str) -> Result<&'a str, Problem> {
    item.as_str()
        .ok_or_else(|| type_error(key, "a string", item))
}

/// One of `choices`.
pub(crate) fn choice<'c>(item: &Item, key: &str, choices: &[&'c str]) -> Result<&'c str, Problem> {
    let s = string(item, key)?;
    if let Some(c) = choices.iter().find(|c| **c == s) {
        return Ok(c);
    }
    let list: Vec<String> = choices.iter().map(|c| format!("\"{c}\"")).collect();
    let hint = suggest(s, choices.iter().copied())
        .map(|c| format!(" (did you mean \"{c}\"?)"))
        .unwrap_or_default();
    Err(Problem::value(
        ErrorKind::Invalid,
        key,
        format!(
            "expected one of {}, found {}{hint}",
            list.join(", "),
            describe(item)
        ),
    ))
}

/// An array of finite numbers, of length `len` when given.
pub(crate) fn numbers(item: &Item, key: &str, len: Option<usize>) -> Result<Vec<f64>, Problem> {
    let what = match len {
        Some(n) => format!("an array of {n} numbers"),
        None => "an array of numbers".to_string(),
    };
    let Some(array) = item.as_array() else {
        return Err(type_error(key, &what, item));
    };
    if let Some(n) = len {
        if array.len() != n {
            return Err(Problem::value(
                ErrorKind::Invalid,
                key,
                format!("expected {what}, found {} elements", array.len()),
            ));
        }
    }
    array
        .iter()
        .enumerate()
        .map(|(i, v)| number(&Item::Value(v.clone()), &format!("{key}[{i}]")))
        .collect()
}

/// A view of one table of the document (possibly absent) at a key path.
#[derive(Clone)]
pub(crate) struct Tab<'a> {
    /// Key path of the table (`""` for the top level).
    pub path: String,
    /// The table, if the document has it.
    pub table: Option<&'a dyn TableLike>,
}

impl<'a> Tab<'a> {
    /// The key path of `key` in this table.
    pub(crate) fn key(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// The item at `key`, if present.
    pub(crate) fn get(&self, key: &str) -> Option<&'a Item> {
        self.table?.get(key).filter(|i| !i.is_none())
    }

    /// Whether `key` is present.
    pub(crate) fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    /// The child table at `key` (absent when the document has none): an
    /// error if `key` holds something else.
    pub(crate) fn child(&self, key: &str) -> Result<Tab<'a>, Problem> {
        let path = self.key(key);
        match self.get(key) {
            None => Ok(Tab { path, table: None }),
            Some(item) => match item.as_table_like() {
                Some(t) => Ok(Tab {
                    path,
                    table: Some(t),
                }),
                None => Err(type_error(&path, "a table", item)),
            },
        }
    }

    /// Rejects keys not in `allowed`, naming the closest allowed key.
    pub(crate) fn check_keys(&self, allowed: &[&str]) -> Result<(), Problem> {
        let Some(table) = self.table else {
            return Ok(());
        };
        for (k, item) in table.iter() {
            if item.is_none() || allowed.contains(&k) {
                continue;
            }
            let full = self.key(k);
            return Err(Problem::named(
                ErrorKind::UnknownKey,
                &full,
                unknown_key_message(k, &self.path, allowed),
                At::Key(full.clone()),
            ));
        }
        Ok(())
    }

    /// A finite number at `key`, if present.
    pub(crate) fn number(&self, key: &str) -> Result<Option<f64>, Problem> {
        self.get(key).map(|i| number(i, &self.key(key))).transpose()
    }

    /// A whole number at `key`, if present.
    pub(crate) fn whole(&self, key: &str) -> Result<Option<u64>, Problem> {
        self.get(key).map(|i| whole(i, &self.key(key))).transpose()
    }

    /// A boolean at `key`, if present.
    pub(crate) fn boolean(&self, key: &str) -> Result<Option<bool>, Problem> {
        self.get(key)
            .map(|i| boolean(i, &self.key(key)))
            .transpose()
    }

    /// A string at `key`, if present.
    pub(crate) fn string(&self, key: &str) -> Result<Option<&'a str>, Problem> {
        let full = self.key(key);
        self.get(key).map(|i| string(i, &full)).transpose()
    }

    /// One of `choices` at `key`, or `default`.
    pub(crate) fn choice<'c>(
        &self,
        key: &str,
        choices: &[&'c str],
        default: &'c str,
    ) -> Result<&'c str, Problem> {
        match self.get(key) {
            None => Ok(default),
            Some(i) => choice(i, &self.key(key), choices),
        }
    }

    /// An array of `len` finite numbers at `key`, if present.
    pub(crate) fn numbers(&self, key: &str, len: usize) -> Result<Option<Vec<f64>>, Problem> {
        self.get(key)
            .map(|i| numbers(i, &self.key(key), Some(len)))
            .transpose()
    }

    /// An array of `n` points `[x, y, z]` of finite numbers at `key`, if
    /// present.
    pub(crate) fn points(
        &self,
        key: &str,
        (min, max): (usize, usize),
    ) -> Result<Option<Vec<[f64; 3]>>, Problem> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        let full = self.key(key);
        let what = match max - min {
            0 => format!("an array of {min} points [x, y, z]"),
            1 => format!("an array of {min} or {max} points [x, y, z]"),
            _ => format!("an array of {min} to {max} points [x, y, z]"),
        };
        let Some(array) = item.as_array() else {
            return Err(type_error(&full, &what, item));
        };
        if !(min..=max).contains(&array.len()) {
            return Err(Problem::value(
                ErrorKind::Invalid,
                &full,
                format!("expected {what}, found {} elements", array.len()),
            ));
        }
        array
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let p = numbers(&Item::Value(v.clone()), &format!("{full}[{i}]"), Some(3))?;
                Ok([p[0], p[1], p[2]])
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    }

    /// The elements of the array of tables at `key` — `[[key]]` sections,
    /// or an inline array of inline tables — each a table at `key[i]`;
    /// empty when absent.
    pub(crate) fn tables(&self, key: &str) -> Result<Vec<Tab<'a>>, Problem> {
        let Some(item) = self.get(key) else {
            return Ok(Vec::new());
        };
        let full = self.key(key);
        let len = match item {
            Item::ArrayOfTables(a) => a.len(),
            Item::Value(Value::Array(a)) => a.len(),
            _ => {
                let what =
                    format!("an array of tables ([[{full}]] sections, with double brackets)");
                return Err(type_error(&full, &what, item));
            }
        };
        (0..len)
            .map(|i| {
                let path = format!("{full}[{i}]");
                match item.get(i) {
                    Some(e) => match e.as_table_like() {
                        Some(t) => Ok(Tab {
                            path,
                            table: Some(t),
                        }),
                        None => Err(type_error(&path, "a table", e)),
                    },
                    None => Err(type_error(&path, "a table", &Item::None)),
                }
            })
            .collect()
    }

    /// The problem for a missing required `key`: points at this table's
    /// header (or the top of the file).
    pub(crate) fn missing(&self, key: &str, why: &str) -> Problem {
        let place = if self.path.is_empty() {
            "at the top level".to_string()
        } else if self.table.is_none() {
            format!("(the scenario has no [{}] table)", self.path)
        } else if self.path.ends_with(']') {
            // An element of an array of tables: `structure.quad[0]`.
            format!("in {}", self.path)
        } else {
            format!("in [{}]", self.path)
        };
        Problem::named(
            ErrorKind::Missing,
            &self.key(key),
            format!("missing required key `{key}` {place}{why}"),
            At::Value(self.path.clone()),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use toml_edit::DocumentMut;

    fn doc(text: &str) -> DocumentMut {
        text.parse().unwrap()
    }

    #[test]
    fn numbers_and_types() {
        let d =
            doc("a = 1\nb = 2.5\nc = \"ten\"\nd = nan\ne = 1e7\nf = -3\ng = [1, 2]\nh = 10.5\n");
        let t = Tab {
            path: "t".into(),
            table: Some(d.as_table()),
        };
        assert_eq!(t.number("a").unwrap(), Some(1.0));
        assert_eq!(t.number("b").unwrap(), Some(2.5));
        assert_eq!(t.number("zz").unwrap(), None);
        let e = t.number("c").unwrap_err();
        assert_eq!(e.message, "expected a number, found string \"ten\"");
        assert_eq!(e.key.as_deref(), Some("t.c"));
        let e = t.whole("c").unwrap_err();
        assert_eq!(e.message, "expected an integer, found string \"ten\"");
        let e = t.number("d").unwrap_err();
        assert_eq!(e.message, "expected a finite number, found float nan");
        assert_eq!(t.whole("e").unwrap(), Some(10_000_000));
        assert_eq!(t.whole("f").unwrap_err().kind, ErrorKind::Invalid);
        assert_eq!(t.whole("h").unwrap_err().kind, ErrorKind::Type);
        assert_eq!(t.numbers("g", 2).unwrap(), Some(vec![1.0, 2.0]));
        let e = t.numbers("g", 3).unwrap_err();
        assert_eq!(
            e.message,
            "expected an array of 3 numbers, found 2 elements"
        );
        let e = t.choice("c", &["one", "tan"], "one").unwrap_err();
        assert!(e.message.contains("did you mean \"tan\""), "{}", e.message);
        let e = t
            .check_keys(&["a", "b", "c", "d", "e", "f", "gg"])
            .unwrap_err();
        assert!(
            e.message
                .starts_with("unknown key `g` in [t] (did you mean `gg`?)"),
            "{}",
            e.message
        );
    }
}
