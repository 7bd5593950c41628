//! Scenario files: TOML documents describing a run, in SI or US customary
//! units, converted to the engine's [`SystemConfig`] (SI) and validated.
//!
//! Every key is documented in `docs/scenario.md`. Errors name the file,
//! line, column and key, and show the source line:
//!
//! ```
//! use std::path::Path;
//! use tether_app::scenario::Scenario;
//!
//! let text = "units = \"us\"\n[release]\naltitude = 25000\n[lead]\nweight = 1962\narea = 1.77\n\
//!             [follower]\nweight = 19.62\narea = 1.77\ndrag_ratio = 2\n[tether]\nlength = 1000\n\
//!             linear_weight = 0.01\ndiameter = 0.0082\nstiffness = 62500\nbeads = \"ten\"\n\
//!             [reel]\nradius = 0.25\n";
//! let err = Scenario::from_str(text, "demo.toml", Path::new(".")).unwrap_err();
//! assert_eq!(
//!     err.to_string().lines().next().unwrap(),
//!     "demo.toml:16:9: tether.beads: expected an integer, found string \"ten\""
//! );
//!
//! let fixed = text.replace("\"ten\"", "10");
//! let mut s = Scenario::from_str(&fixed, "demo.toml", Path::new("."))?;
//! assert_eq!(s.config().tether.beads, 10);
//! s.set("tether.stiffness=1e4")?;
//! assert!((s.config().tether.axial_stiffness_n - 1e4 * 4.4482216152605).abs() < 1e-6);
//! # Ok::<(), tether_app::scenario::ScenarioError>(())
//! ```

mod build;
mod engine_errors;
mod errors;
mod inputs;
mod mesh;
mod overrides;
mod read;
mod rigid;
mod schema;
mod spans;
mod tables;
mod units;

use std::path::{Path, PathBuf};

use toml_edit::{Document, DocumentMut, Item, Value};

use tether_core::{ConfigError, SystemConfig};

use build::Built;
pub use build::{
    check_output_size, check_output_size_with_nodes, node_sample_bytes, sample_bytes, sample_count,
    MAX_SAMPLE_BYTES,
};
use errors::{At, Problem};
pub use errors::{ErrorKind, ScenarioError};
use overrides::Override;
use spans::{find_span, position, segs, Aim};
pub use units::Units;

/// A scenario read from a TOML document, with any `--set` overrides
/// applied, converted to SI and validated.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file name used in messages.
    origin: String,
    /// The file, when read from one.
    path: Option<PathBuf>,
    /// Where relative table file names are resolved.
    base_dir: PathBuf,
    /// The name when the document has no `name` key.
    default_name: String,
    /// The original text (for error positions).
    source: String,
    /// The document with the overrides applied.
    doc: DocumentMut,
    /// The overrides, in the order given.
    overrides: Vec<Override>,
    /// The converted result.
    built: Built,
}

impl Scenario {
    /// Reads a scenario file; CSV tables it names are read relative to it.
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        let origin = path.display().to_string();
        let bytes = crate::input::read_capped(path, crate::input::TEXT_LIMIT_BYTES)
            .map_err(|e| ScenarioError::io("scenario", &origin, &e))?;
        let text = crate::input::utf8_text(bytes).map_err(|f| {
            ScenarioError::new(
                ErrorKind::Syntax,
                &origin,
                None,
                format!("{} (a scenario file must be UTF-8)", f.message()),
            )
            .at(spans::Position {
                line: f.line,
                column: f.column,
                width: 1,
                source_line: f.source_line,
            })
        })?;
        let base_dir = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        let mut s = Self::from_str(&text, &origin, &base_dir)?;
        s.path = Some(path.to_path_buf());
        Ok(s)
    }

    /// Reads a scenario from its text. `origin` is the file name used in
    /// messages (its stem is the default `name`); CSV tables are read
    /// relative to `base_dir`.
    pub fn from_str(text: &str, origin: &str, base_dir: &Path) -> Result<Scenario, ScenarioError> {
        let parsed = Document::parse(text.to_string()).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let mut message = e.message().trim_end().replace('\n', "; ");
            // Name the key of a duplicate or an out-of-range number, as the
            // `--set` route does (other syntax errors are about the text
            // itself, at their position).
            let names_key = message.starts_with("duplicate key") || message.contains("overflow");
            let key = names_key
                .then(|| spans::syntax_error_key(text, span.clone()))
                .flatten();
            if let Some((_, Some(first))) = &key {
                if message.starts_with("duplicate key") {
                    message.push_str(&format!(" (first defined at line {first})"));
                }
            }
            ScenarioError::new(
                ErrorKind::Syntax,
                origin,
                key.map(|(k, _)| k),
                format!("invalid TOML: {message}"),
            )
            .at(position(text, span))
        })?;
        let default_name = Path::new(origin)
            .file_stem()
            .map_or_else(|| origin.to_string(), |s| s.to_string_lossy().into_owned());
        let built = build::build(parsed.as_table(), &default_name, base_dir)
            .map_err(|p| locate(origin, text, &[], p))?;
        Ok(Scenario {
            origin: origin.to_string(),
            path: None,
            base_dir: base_dir.to_path_buf(),
            default_name,
            source: text.to_string(),
            doc: parsed.into_mut(),
            overrides: Vec::new(),
            built,
        })
    }

    /// Applies one `key.path=value` assignment (the value in the
    /// scenario's units; TOML, or a bare word taken as a string, e.g.
    /// `deployment.method=all-out`) and re-validates. Setting one of an
    /// exclusive pair (`mass` / `weight`, …) removes the other. On error
    /// the scenario is unchanged.
    pub fn set(&mut self, assignment: &str) -> Result<(), ScenarioError> {
        self.apply(&[assignment.to_string()])
    }

    /// Sets the value at a key path (as [`set`](Self::set) does).
    pub fn set_value(&mut self, key: &str, value: Value) -> Result<(), ScenarioError> {
        let text = overrides::assignment_text(key, &value);
        let (mut o, path, _) = overrides::parse(&text).or_else(|e| {
            // The value's text may not reparse (e.g. a bare string); only
            // the key path matters here.
            overrides::parse(&format!("{key}=0")).map_err(|_| e)
        })?;
        o.text = text;
        o.value_span = key.len() + 1..o.text.len();
        let mut value = value;
        value.decor_mut().clear();
        self.commit(vec![(o, path, value)])
    }

    fn apply(&mut self, assignments: &[String]) -> Result<(), ScenarioError> {
        let parsed = assignments
            .iter()
            .map(|a| overrides::parse(a))
            .collect::<Result<Vec<_>, _>>()?;
        self.commit(parsed)
    }

    fn commit(
        &mut self,
        items: Vec<(Override, Vec<spans::Seg>, Value)>,
    ) -> Result<(), ScenarioError> {
        let mut doc = self.doc.clone();
        let mut all = self.overrides.clone();
        for (o, path, value) in items {
            // Units may change with an override; defaults follow the latest.
            let units = build::units_of(doc.as_table());
            overrides::apply(&mut doc, &o, &path, value, units)?;
            all.push(o);
        }
        let built = build::build(doc.as_table(), &self.default_name, &self.base_dir)
            .map_err(|p| locate(&self.origin, &self.source, &all, p))?;
        self.doc = doc;
        self.overrides = all;
        self.built = built;
        Ok(())
    }

    /// The current number at a key path (`tether.stiffness`,
    /// `release.velocity[0]`), in the scenario's units: the document's
    /// value, or the key's default when absent and numeric. `None` for
    /// keys that hold no number.
    pub fn get_f64(&self, key: &str) -> Option<f64> {
        let path = spans::parse_path(key).ok()?;
        let at = |segs: &[spans::Seg]| {
            let mut item = self.doc.as_item();
            for seg in segs {
                item = match seg {
                    spans::Seg::Key(k) => item.get(k.as_str()),
                    spans::Seg::Index(i) => item.get(*i),
                }
                .filter(|i| !i.is_none())?;
            }
            Some(item)
        };
        if let Some(item) = at(&path) {
            return match item.as_value()? {
                Value::Float(f) => Some(*f.value()),
                Value::Integer(i) => Some(*i.value() as f64),
                _ => None,
            };
        }
        // Defaults: `table.key`, `table.key[i]` (a vector element), or a
        // key of an existing element of an array of tables
        // (`structure.quad[0].friction`).
        let segs = match path.as_slice() {
            [rest @ .., spans::Seg::Index(_)] => rest,
            all => all,
        };
        let [parent @ .., spans::Seg::Key(k)] = segs else {
            return None;
        };
        if parent.is_empty() {
            return None;
        }
        let table = parent
            .iter()
            .filter_map(|s| match s {
                spans::Seg::Key(k) => Some(k.as_str()),
                spans::Seg::Index(_) => None,
            })
            .collect::<Vec<_>>()
            .join(".");
        let t = table.as_str();
        let spec = schema::spec(t, k)?;
        let parent_item = at(parent);
        // A top-level table may be absent; a deeper one (an element of an
        // array of tables) must exist.
        let table_like = parent_item.is_some_and(Item::is_table_like);
        if !(table_like || parent.len() == 1 && parent_item.is_none()) {
            return None;
        }
        if let Some(p) = spec.partner {
            // The other of an exclusive pair is given: this one has no value.
            if parent_item.and_then(|t| t.get(p)).is_some() {
                return None;
            }
        }
        let d = schema::default_si(t, k)?;
        let factor = spec.quantity.map_or(1.0, |q| q.to_si(self.units()));
        Some(d / factor)
    }

    /// The value at a key path, in the scenario's units (what
    /// `Scenario.get` of the Python package returns): the document's value
    /// (a number, string, boolean, array or inline table), else the key's
    /// default when it is a plain number or a vector of numbers
    /// ([`Scenario::get_f64`]'s defaults), else `None` (a valid key that is
    /// not set and has no such default).
    ///
    /// A key path that `--set` would reject is an error with the same
    /// message: malformed, an unknown key (with a suggestion), an index
    /// into a single value, an index past the end of an array; and so is a
    /// key that names a table (`tether`).
    pub fn get_value(&self, key: &str) -> Result<Option<Value>, ScenarioError> {
        // The checks of an assignment to the key, on a copy of the document.
        // (Reported without the position in the made-up `key=0`.)
        let plain = |e: ScenarioError| ScenarioError::new(e.kind, "get", e.key, e.message);
        let (o, path, _) = overrides::parse(&format!("{key}=0")).map_err(plain)?;
        let mut probe = self.doc.clone();
        overrides::apply(&mut probe, &o, &path, Value::from(0), self.units()).map_err(plain)?;
        let mut item = Some(self.doc.as_item());
        for seg in &path {
            item = item
                .and_then(|i| match seg {
                    spans::Seg::Key(k) => i.get(k.as_str()),
                    spans::Seg::Index(n) => i.get(*n),
                })
                .filter(|i| !i.is_none());
        }
        match item {
            Some(Item::Value(v)) => {
                let mut v = v.clone();
                v.decor_mut().clear();
                Ok(Some(v))
            }
            Some(_) => Err(ScenarioError::new(
                ErrorKind::Type,
                "get",
                Some(o.key.clone()),
                format!(
                    "`{}` is a table, not a value: get one of its keys, or the whole document",
                    o.key
                ),
            )),
            None => {
                // An unset vector: its default elements.
                if let [spans::Seg::Key(t), spans::Seg::Key(k)] = path.as_slice() {
                    if let Some(schema::KeySpec {
                        kind: schema::Kind::Vec(n),
                        ..
                    }) = schema::spec(t, k)
                    {
                        let element = self.get_f64(&format!("{key}[0]"));
                        return Ok(element
                            .map(|d| Value::Array((0..*n).map(|_| Value::from(d)).collect())));
                    }
                }
                Ok(self.get_f64(key).map(Value::from))
            }
        }
    }

    /// The engine configuration, SI, validated.
    pub fn config(&self) -> &SystemConfig {
        &self.built.config
    }

    /// The `name` key, or the file stem.
    pub fn name(&self) -> &str {
        &self.built.name
    }

    /// The `description` key, if any.
    pub fn description(&self) -> Option<&str> {
        self.built.description.as_deref()
    }

    /// The scenario's unit system.
    pub fn units(&self) -> Units {
        self.built.units
    }

    /// `simulation.output_rate`, Hz (default 100).
    pub fn output_rate_hz(&self) -> f64 {
        self.built.output_rate_hz
    }

    /// Keys that were given but have no effect (e.g. `reel.r1` with
    /// `law = "none"`), one sentence each.
    pub fn warnings(&self) -> &[String] {
        &self.built.info.warnings
    }

    /// The resolved document (the file with the `--set` overrides
    /// applied), as TOML. It reads back through [`from_str`](Self::from_str)
    /// (with the same base directory) to the same configuration.
    pub fn to_toml(&self) -> String {
        if self.overrides.is_empty() {
            return self.doc.to_string();
        }
        let mut head = format!("# Resolved from {} with\n", self.origin);
        for o in &self.overrides {
            head.push_str(&format!("#   --set {}\n", o.text.replace('\n', " ")));
        }
        head + &self.doc.to_string()
    }

    /// The resolved document as JSON (for `summary.json`).
    pub fn to_json(&self) -> serde_json::Value {
        toml::from_str::<serde_json::Value>(&self.doc.to_string())
            .unwrap_or(serde_json::Value::Null)
    }

    /// The scenario file, when read with [`from_path`](Self::from_path).
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Points an engine [`ConfigError`] (e.g. from `Simulation::new` on a
    /// modified copy of [`config`](Self::config)) at the key of this
    /// scenario it concerns.
    pub fn config_error(&self, error: &ConfigError) -> ScenarioError {
        let p = engine_errors::engine_problem(error, self.doc.as_table(), &self.built.info);
        locate(&self.origin, &self.source, &self.overrides, p)
    }
}

/// Applies `--set` assignments in order, then validates once (so that
/// `reel.law=line-out reel.r1=… reel.r2=…` may be given together). On
/// error the scenario is unchanged.
pub fn apply_sets(s: &mut Scenario, sets: &[String]) -> Result<(), ScenarioError> {
    if sets.is_empty() {
        return Ok(());
    }
    s.apply(sets)
}

/// Gives a problem its position: in a `--set` assignment when it is about
/// an overridden key, else in the file.
fn locate(origin: &str, source: &str, overrides: &[Override], p: Problem) -> ScenarioError {
    let err = ScenarioError::new(p.kind, origin, p.key.clone(), p.message.clone());
    let (path, aim) = match &p.at {
        At::File { file, position } => {
            let mut e = err;
            e.file = file.clone();
            return e.at((**position).clone());
        }
        At::Value(path) => (path, Aim::Value),
        At::Key(path) => (path, Aim::Key),
    };
    let in_set = |e: ScenarioError, pos| {
        let mut e: ScenarioError = e;
        e.file = overrides::SET_FILE.to_string();
        e.at(pos)
    };
    if let Some(pos) = overrides.iter().rev().find_map(|o| o.locate(path, aim)) {
        return in_set(err, pos);
    }
    let span = Document::parse(source.to_string())
        .ok()
        .and_then(|d| find_span(&d, &segs(path), aim));
    match span {
        Some(span) => err.at(position(source, span)),
        None => {
            // Not in the file: perhaps a table only an override created.
            let prefix = format!("{path}.");
            if let Some(o) = overrides.iter().rev().find(|o| o.key.starts_with(&prefix)) {
                return in_set(err, position(&o.text, o.key_span.clone()));
            }
            err.at(position(source, 0..0))
        }
    }
}

/// An error of another TOML file of a study (a dispersion spec) at the
/// byte range `span` of its `text`, shown as scenario errors are
/// (`file:line:column: key: message` and the source line with a caret).
pub(crate) fn error_in_text(
    kind: ErrorKind,
    file: &str,
    key: Option<String>,
    message: String,
    text: &str,
    span: Option<std::ops::Range<usize>>,
) -> ScenarioError {
    let e = ScenarioError::new(kind, file, key, message);
    match span {
        Some(s) => e.at(position(text, s)),
        None => e,
    }
}
