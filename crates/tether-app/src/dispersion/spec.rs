//! The dispersion spec file (TOML): the uncertain inputs with their
//! distributions, their correlation, the sampling method and seed, the
//! metrics studied and the line strength. Errors name the key, the value
//! and what was expected at file:line:column, as scenario errors do.
//!
//! ```toml
//! seed = 1999                 # any integer ≥ 0 (default 0)
//! sampling = "lhs"            # monte-carlo | lhs | sobol | saltelli
//! metrics = ["snatch_load_n", "max_tension_n"]   # statistics and sensitivity
//! strength_lbf = 2500         # or strength_n: P(snatch_load_n > strength)
//! bootstrap = 200             # bootstrap resamples of the intervals
//! confidence = 0.95           # of every interval
//!
//! [[input]]
//! param = "drop-speed"        # a sweep parameter or a scenario key path
//! dist = "uniform"
//! rel = 0.05                  # nominal × (1 ± 0.05)
//!
//! [[input]]
//! param = "altitude"
//! dist = "normal"
//! std = 250                   # mean: the scenario's value
//!
//! [correlation]
//! rank = [[1, 0.3], [0.3, 1]] # Spearman, between the inputs in order
//! ```

use std::ops::Range;
use std::path::Path;

use toml_edit::{Document, Item, Table, Value};

use super::dist::Distribution;
use super::sample::{Copula, Method};
use crate::scenario::{error_in_text, ErrorKind, Scenario, ScenarioError};
use crate::sweep::{apply_param, SweepParam, METRIC_COLUMNS};
use tether_core::units::POUND_FORCE_N as LBF_N;

/// The metrics summarised when the spec names none.
pub const DEFAULT_METRICS: &[&str] = &[
    "snatch_load_n",
    "max_tension_n",
    "max_follower_accel_g",
    "lead_range_m",
    "follower_range_m",
];

/// One uncertain input.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The parameter it sets (as for `tether envelope --param`).
    pub param: SweepParam,
    /// Its distribution (the parameter's units, the scenario's).
    pub dist: Distribution,
}

/// A parsed dispersion spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// The seed of every random number of the study.
    pub seed: u64,
    /// The sampling method.
    pub method: Method,
    /// The inputs, in file order.
    pub inputs: Vec<Input>,
    /// Their correlation (none: independent).
    pub copula: Option<Copula>,
    /// The metrics of the statistics and sensitivity tables.
    pub metrics: Vec<String>,
    /// The line strength (N) for P(snatch_load_n > strength).
    pub strength_n: Option<f64>,
    /// Bootstrap resamples of every interval.
    pub bootstrap: usize,
    /// The confidence level of every interval, in (0, 1).
    pub confidence: f64,
}

struct Ctx<'a> {
    text: &'a str,
    file: &'a str,
}

impl Ctx<'_> {
    fn err(
        &self,
        kind: ErrorKind,
        key: &str,
        message: impl Into<String>,
        span: Option<Range<usize>>,
    ) -> ScenarioError {
        error_in_text(
            kind,
            self.file,
            Some(key.to_string()),
            message.into(),
            self.text,
            span,
        )
    }
}

fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Integer(i) => Some(*i.value() as f64),
        Value::Float(f) => Some(*f.value()),
        _ => None,
    }
}

fn type_name(v: &Value) -> &'static str {
    v.type_name()
}

impl Spec {
    /// Reads and parses the spec file at `path` against `base` (the
    /// scenario it disperses: each input's nominal value and key are
    /// checked there).
    pub fn from_path(path: &Path, base: &Scenario) -> Result<Spec, ScenarioError> {
        let file = path.display().to_string();
        let io = |m: String| error_in_text(ErrorKind::Io, &file, None, m, "", None);
        let bytes = crate::input::read_capped(path, crate::input::TEXT_LIMIT_BYTES)
            .map_err(|e| io(format!("cannot read the dispersion spec: {e}")))?;
        let text = crate::input::utf8_text(bytes).map_err(|e| io(e.located(&file)))?;
        Spec::from_str(&text, &file, base)
    }

    /// Parses spec `text` (named `file` in errors) against `base`.
    pub fn from_str(text: &str, file: &str, base: &Scenario) -> Result<Spec, ScenarioError> {
        let cx = Ctx { text, file };
        let doc = Document::parse(text.to_string()).map_err(|e| {
            error_in_text(
                ErrorKind::Syntax,
                file,
                None,
                e.message().to_string(),
                text,
                e.span(),
            )
        })?;
        let root = doc.as_table();
        let known = [
            "seed",
            "sampling",
            "metrics",
            "strength_n",
            "strength_lbf",
            "bootstrap",
            "confidence",
            "input",
            "correlation",
        ];
        unknown_keys(&cx, root, "", &known)?;
        let seed = match int_of(&cx, root, "seed", "seed")? {
            Some(s) if s >= 0 => s as u64,
            Some(s) => {
                return Err(cx.err(
                    ErrorKind::Invalid,
                    "seed",
                    format!("{s}: expected an integer ≥ 0"),
                    value_span(root, "seed"),
                ))
            }
            None => 0,
        };
        let method = match str_of(&cx, root, "sampling", "sampling")? {
            None => Method::LatinHypercube,
            Some(s) => Method::parse(&s).ok_or_else(|| {
                cx.err(
                    ErrorKind::Invalid,
                    "sampling",
                    format!("'{s}': expected monte-carlo, lhs, sobol or saltelli"),
                    value_span(root, "sampling"),
                )
            })?,
        };
        let metrics = match root.get("metrics") {
            None => DEFAULT_METRICS.iter().map(|s| s.to_string()).collect(),
            Some(item) => {
                let arr = item.as_array().ok_or_else(|| {
                    cx.err(
                        ErrorKind::Type,
                        "metrics",
                        "expected an array of metric names",
                        item.span(),
                    )
                })?;
                let mut out = Vec::new();
                for (i, v) in arr.iter().enumerate() {
                    let key = format!("metrics[{i}]");
                    let name = v.as_str().ok_or_else(|| {
                        cx.err(
                            ErrorKind::Type,
                            &key,
                            "expected a metric name (a string)",
                            v.span(),
                        )
                    })?;
                    if !METRIC_COLUMNS.contains(&name) || name == "wall_time_s" {
                        return Err(cx.err(
                            ErrorKind::Invalid,
                            &key,
                            format!("unknown metric '{name}': expected a summary.json metric such as snatch_load_n, max_tension_n or lead_range_m"),
                            v.span(),
                        ));
                    }
                    out.push(name.to_string());
                }
                if out.is_empty() {
                    return Err(cx.err(
                        ErrorKind::Invalid,
                        "metrics",
                        "expected at least one metric",
                        item.span(),
                    ));
                }
                out
            }
        };
        let strength_n = match (
            num_of(&cx, root, "strength_n", "strength_n")?,
            num_of(&cx, root, "strength_lbf", "strength_lbf")?,
        ) {
            (Some(_), Some(_)) => {
                return Err(cx.err(
                    ErrorKind::Conflict,
                    "strength_lbf",
                    "give strength_n or strength_lbf, not both",
                    key_span(root, "strength_lbf"),
                ))
            }
            (Some(n), None) => Some((n, "strength_n", 1.0)),
            (None, Some(l)) => Some((l, "strength_lbf", LBF_N)),
            (None, None) => None,
        };
        let strength_n = match strength_n {
            Some((x, key, f)) => {
                if !(x.is_finite() && x > 0.0) {
                    return Err(cx.err(
                        ErrorKind::Invalid,
                        key,
                        format!("{x}: expected a force > 0"),
                        value_span(root, key),
                    ));
                }
                Some(x * f)
            }
            None => None,
        };
        let bootstrap = match int_of(&cx, root, "bootstrap", "bootstrap")? {
            None => 200,
            Some(b) if (0..=100_000).contains(&b) => b as usize,
            Some(b) => {
                return Err(cx.err(
                    ErrorKind::Invalid,
                    "bootstrap",
                    format!("{b}: expected a number of resamples from 0 to 100000"),
                    value_span(root, "bootstrap"),
                ))
            }
        };
        let confidence = match num_of(&cx, root, "confidence", "confidence")? {
            None => 0.95,
            Some(c) if c > 0.0 && c < 1.0 => c,
            Some(c) => {
                return Err(cx.err(
                    ErrorKind::Invalid,
                    "confidence",
                    format!("{c}: expected a level between 0 and 1 (exclusive), e.g. 0.95"),
                    value_span(root, "confidence"),
                ))
            }
        };

        // Inputs.
        let Some(item) = root.get("input") else {
            return Err(cx.err(
                ErrorKind::Missing,
                "input",
                "no [[input]]: give at least one uncertain input (param, dist, …)",
                None,
            ));
        };
        let tables = item.as_array_of_tables().ok_or_else(|| {
            cx.err(
                ErrorKind::Type,
                "input",
                "expected an array of tables ([[input]] sections)",
                item.span(),
            )
        })?;
        let mut inputs = Vec::new();
        for (i, t) in tables.iter().enumerate() {
            inputs.push(input_of(&cx, t, i, base)?);
        }
        if inputs.is_empty() {
            return Err(cx.err(
                ErrorKind::Missing,
                "input",
                "give at least one [[input]]",
                item.span(),
            ));
        }
        for (i, a) in inputs.iter().enumerate() {
            if let Some(j) = inputs[..i].iter().position(|b| b.param == a.param) {
                return Err(cx.err(
                    ErrorKind::Conflict,
                    &format!("input[{i}].param"),
                    format!("'{}' is already input[{j}]", a.param),
                    value_span(&tables.get(i).cloned().unwrap_or_default(), "param"),
                ));
            }
        }

        // Correlation.
        let copula = match root.get("correlation") {
            None => None,
            Some(item) => {
                let t = item.as_table().ok_or_else(|| {
                    cx.err(
                        ErrorKind::Type,
                        "correlation",
                        "expected a table [correlation] with rank = … or cholesky = …",
                        item.span(),
                    )
                })?;
                unknown_keys(&cx, t, "correlation.", &["rank", "cholesky"])?;
                let (key, m) = match (t.get("rank"), t.get("cholesky")) {
                    (Some(_), Some(_)) => {
                        return Err(cx.err(
                            ErrorKind::Conflict,
                            "correlation.cholesky",
                            "give rank or cholesky, not both",
                            key_span(t, "cholesky"),
                        ))
                    }
                    (Some(r), None) => ("rank", r),
                    (None, Some(c)) => ("cholesky", c),
                    (None, None) => {
                        return Err(cx.err(
                            ErrorKind::Missing,
                            "correlation",
                            "give rank = [[…], …] (Spearman) or cholesky = [[…], …]",
                            item.span(),
                        ))
                    }
                };
                let full = format!("correlation.{key}");
                let mat = matrix_of(&cx, m, &full, inputs.len())?;
                let c = if key == "rank" {
                    Copula::from_rank_correlation(&mat)
                } else {
                    Copula::from_cholesky(mat)
                };
                let c = c.map_err(|e| cx.err(ErrorKind::Invalid, &full, e, m.span()))?;
                if method == Method::Saltelli {
                    return Err(cx.err(
                        ErrorKind::Conflict,
                        "correlation",
                        "Sobol' indices (sampling = \"saltelli\") need independent inputs: remove [correlation] or use lhs",
                        item.span(),
                    ));
                }
                Some(c)
            }
        };
        Ok(Spec {
            seed,
            method,
            inputs,
            copula,
            metrics,
            strength_n,
            bootstrap,
            confidence,
        })
    }
}

fn key_span(t: &Table, key: &str) -> Option<Range<usize>> {
    t.get_key_value(key)
        .and_then(|(k, v)| k.span().or_else(|| v.span()))
}

fn value_span(t: &Table, key: &str) -> Option<Range<usize>> {
    t.get(key)
        .and_then(|v| v.span())
        .or_else(|| key_span(t, key))
}

fn unknown_keys(cx: &Ctx, t: &Table, prefix: &str, known: &[&str]) -> Result<(), ScenarioError> {
    for (k, _) in t.iter() {
        if !known.contains(&k) {
            return Err(cx.err(
                ErrorKind::UnknownKey,
                &format!("{prefix}{k}"),
                format!("unknown key: expected one of {}", known.join(", ")),
                key_span(t, k),
            ));
        }
    }
    Ok(())
}

fn value_of<'t>(
    cx: &Ctx,
    t: &'t Table,
    key: &str,
    full: &str,
) -> Result<Option<&'t Value>, ScenarioError> {
    match t.get(key) {
        None => Ok(None),
        Some(Item::Value(v)) => Ok(Some(v)),
        Some(other) => Err(cx.err(
            ErrorKind::Type,
            full,
            "expected a value, got a table",
            other.span(),
        )),
    }
}

fn num_of(cx: &Ctx, t: &Table, key: &str, full: &str) -> Result<Option<f64>, ScenarioError> {
    let Some(v) = value_of(cx, t, key, full)? else {
        return Ok(None);
    };
    let x = number(v).ok_or_else(|| {
        cx.err(
            ErrorKind::Type,
            full,
            format!("expected a number, got {}", type_name(v)),
            v.span(),
        )
    })?;
    if !x.is_finite() {
        return Err(cx.err(
            ErrorKind::Invalid,
            full,
            format!("{x}: expected a finite number"),
            v.span(),
        ));
    }
    Ok(Some(x))
}

fn int_of(cx: &Ctx, t: &Table, key: &str, full: &str) -> Result<Option<i64>, ScenarioError> {
    let Some(v) = value_of(cx, t, key, full)? else {
        return Ok(None);
    };
    v.as_integer().map(Some).ok_or_else(|| {
        cx.err(
            ErrorKind::Type,
            full,
            format!("expected an integer, got {}", type_name(v)),
            v.span(),
        )
    })
}

fn str_of(cx: &Ctx, t: &Table, key: &str, full: &str) -> Result<Option<String>, ScenarioError> {
    let Some(v) = value_of(cx, t, key, full)? else {
        return Ok(None);
    };
    v.as_str().map(|s| Some(s.to_string())).ok_or_else(|| {
        cx.err(
            ErrorKind::Type,
            full,
            format!("expected a string, got {}", type_name(v)),
            v.span(),
        )
    })
}

fn num_array(
    cx: &Ctx,
    t: &Table,
    key: &str,
    full: &str,
) -> Result<Option<Vec<f64>>, ScenarioError> {
    let Some(v) = value_of(cx, t, key, full)? else {
        return Ok(None);
    };
    let arr = v.as_array().ok_or_else(|| {
        cx.err(
            ErrorKind::Type,
            full,
            "expected an array of numbers",
            v.span(),
        )
    })?;
    let mut out = Vec::new();
    for (i, x) in arr.iter().enumerate() {
        match number(x) {
            Some(n) if n.is_finite() => out.push(n),
            _ => {
                return Err(cx.err(
                    ErrorKind::Type,
                    &format!("{full}[{i}]"),
                    "expected a finite number",
                    x.span(),
                ))
            }
        }
    }
    Ok(Some(out))
}

fn matrix_of(cx: &Ctx, item: &Item, full: &str, d: usize) -> Result<Vec<Vec<f64>>, ScenarioError> {
    let expected = format!("expected a {d}×{d} matrix (one row per input, in [[input]] order)");
    let rows = item
        .as_array()
        .ok_or_else(|| cx.err(ErrorKind::Type, full, expected.clone(), item.span()))?;
    if rows.len() != d {
        return Err(cx.err(
            ErrorKind::Invalid,
            full,
            format!("{} rows: {expected}", rows.len()),
            item.span(),
        ));
    }
    let mut m = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let key = format!("{full}[{i}]");
        let a = r
            .as_array()
            .ok_or_else(|| cx.err(ErrorKind::Type, &key, expected.clone(), r.span()))?;
        if a.len() != d {
            return Err(cx.err(
                ErrorKind::Invalid,
                &key,
                format!("{} entries: {expected}", a.len()),
                r.span(),
            ));
        }
        let mut row = Vec::new();
        for (j, x) in a.iter().enumerate() {
            match number(x) {
                Some(n) if n.is_finite() => row.push(n),
                _ => {
                    return Err(cx.err(
                        ErrorKind::Type,
                        &format!("{key}[{j}]"),
                        "expected a finite number",
                        x.span(),
                    ))
                }
            }
        }
        m.push(row);
    }
    Ok(m)
}

const DIST_KEYS: &[&str] = &[
    "param",
    "dist",
    "mean",
    "std",
    "std_rel",
    "low",
    "high",
    "half_width",
    "rel",
    "median",
    "sigma",
    "x",
    "cdf",
];

fn input_of(cx: &Ctx, t: &Table, i: usize, base: &Scenario) -> Result<Input, ScenarioError> {
    let at = |k: &str| format!("input[{i}].{k}");
    unknown_keys(cx, t, &format!("input[{i}]."), DIST_KEYS)?;
    let Some(pname) = str_of(cx, t, "param", &at("param"))? else {
        return Err(cx.err(
            ErrorKind::Missing,
            &at("param"),
            "missing: the parameter to vary (mass-ratio, drag-ratio, stiffness, drop-speed, beads, altitude or a scenario key path)",
            t.span(),
        ));
    };
    let param: SweepParam = pname.parse().map_err(|e: crate::sweep::ParamError| {
        cx.err(
            ErrorKind::Invalid,
            &at("param"),
            e.to_string(),
            value_span(t, "param"),
        )
    })?;
    let nominal = param.current(base);
    // The key must exist in (and be settable on) the scenario.
    if let Err(e) = apply_param(&mut base.clone(), &param, nominal.unwrap_or(1.0)) {
        return Err(cx.err(
            ErrorKind::Invalid,
            &at("param"),
            format!("'{pname}' cannot be set on the scenario: {}", e.message),
            value_span(t, "param"),
        ));
    }
    let Some(kind) = str_of(cx, t, "dist", &at("dist"))? else {
        return Err(cx.err(
            ErrorKind::Missing,
            &at("dist"),
            "missing: normal, truncated-normal, uniform, lognormal or table",
            t.span(),
        ));
    };
    let num = |k: &str| num_of(cx, t, k, &at(k));
    let need_nominal = |what: &str| -> Result<f64, ScenarioError> {
        nominal.ok_or_else(|| {
            cx.err(
                ErrorKind::Missing,
                &at(what),
                format!(
                    "the scenario has no value of '{pname}' to take as the nominal: give {what}"
                ),
                t.span(),
            )
        })
    };
    let positive = |k: &str, x: f64| -> Result<f64, ScenarioError> {
        if x > 0.0 {
            Ok(x)
        } else {
            Err(cx.err(
                ErrorKind::Invalid,
                &at(k),
                format!("{x}: expected a value > 0"),
                value_span(t, k),
            ))
        }
    };
    let allowed = |keys: &[&str]| -> Result<(), ScenarioError> {
        for (k, _) in t.iter() {
            if k != "param" && k != "dist" && !keys.contains(&k) {
                return Err(cx.err(
                    ErrorKind::UnknownKey,
                    &at(k),
                    format!(
                        "not a parameter of a {kind} distribution: expected {}",
                        keys.join(", ")
                    ),
                    key_span(t, k),
                ));
            }
        }
        Ok(())
    };
    // The spread of a normal: std, or std_rel × |mean|.
    let spread = |mean: f64| -> Result<f64, ScenarioError> {
        match (num("std")?, num("std_rel")?) {
            (Some(_), Some(_)) => Err(cx.err(
                ErrorKind::Conflict,
                &at("std_rel"),
                "give std or std_rel, not both",
                key_span(t, "std_rel"),
            )),
            (Some(s), None) => positive("std", s),
            (None, Some(r)) => positive("std_rel", r).map(|r| r * mean.abs()),
            (None, None) => Err(cx.err(
                ErrorKind::Missing,
                &at("std"),
                "missing: give std (parameter units) or std_rel (a fraction of the mean)",
                t.span(),
            )),
        }
    };
    // Bounds: low & high, half_width (± around the nominal) or rel (± a
    // fraction of the nominal).
    let bounds = |centre: Option<f64>,
                  required: bool|
     -> Result<Option<(f64, f64)>, ScenarioError> {
        let (lo, hi, hw, rel) = (num("low")?, num("high")?, num("half_width")?, num("rel")?);
        let given = [lo.is_some() || hi.is_some(), hw.is_some(), rel.is_some()]
            .iter()
            .filter(|x| **x)
            .count();
        if given > 1 {
            return Err(cx.err(
                ErrorKind::Conflict,
                &at("low"),
                "give the bounds one way: low and high, half_width, or rel",
                t.span(),
            ));
        }
        let b = match (lo, hi, hw, rel) {
            (Some(l), Some(h), _, _) => Some((l, h)),
            (Some(_), None, _, _) | (None, Some(_), _, _) => {
                return Err(cx.err(
                    ErrorKind::Missing,
                    &at(if lo.is_some() { "high" } else { "low" }),
                    "give both low and high",
                    t.span(),
                ))
            }
            (_, _, Some(w), _) => {
                let c = match centre {
                    Some(c) => c,
                    None => need_nominal("half_width")?,
                };
                let w = positive("half_width", w)?;
                Some((c - w, c + w))
            }
            (_, _, _, Some(r)) => {
                let c = match centre {
                    Some(c) => c,
                    None => need_nominal("rel")?,
                };
                let r = positive("rel", r)?;
                Some((c - r * c.abs(), c + r * c.abs()))
            }
            _ if required => {
                return Err(cx.err(
                    ErrorKind::Missing,
                    &at("low"),
                    "missing bounds: give low and high, half_width (± around the nominal) or rel (± a fraction of it)",
                    t.span(),
                ))
            }
            _ => None,
        };
        if let Some((l, h)) = b {
            if l >= h {
                return Err(cx.err(
                    ErrorKind::Invalid,
                    &at("high"),
                    format!("bounds [{l}, {h}]: expected low < high"),
                    t.span(),
                ));
            }
        }
        Ok(b)
    };
    let dist = match kind.as_str() {
        "normal" => {
            allowed(&["mean", "std", "std_rel"])?;
            let mean = match num("mean")? {
                Some(m) => m,
                None => need_nominal("mean")?,
            };
            Distribution::Normal {
                mean,
                std: spread(mean)?,
            }
        }
        "truncated-normal" => {
            allowed(&["mean", "std", "std_rel", "low", "high", "half_width", "rel"])?;
            let mean = match num("mean")? {
                Some(m) => m,
                None => need_nominal("mean")?,
            };
            let std = spread(mean)?;
            let (low, high) = bounds(Some(mean), true)?.expect("required");
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            }
        }
        "uniform" => {
            allowed(&["low", "high", "half_width", "rel"])?;
            let (low, high) = bounds(nominal, true)?.expect("required");
            Distribution::Uniform { low, high }
        }
        "lognormal" => {
            allowed(&["median", "sigma"])?;
            let median = match num("median")? {
                Some(m) => positive("median", m)?,
                None => {
                    let m = need_nominal("median")?;
                    if m <= 0.0 {
                        return Err(cx.err(
                            ErrorKind::Invalid,
                            &at("median"),
                            format!("the nominal {m} of '{pname}' is not > 0: give median"),
                            t.span(),
                        ));
                    }
                    m
                }
            };
            let Some(sigma) = num("sigma")? else {
                return Err(cx.err(
                    ErrorKind::Missing,
                    &at("sigma"),
                    "missing: the standard deviation of ln X (dimensionless, e.g. 0.1)",
                    t.span(),
                ));
            };
            Distribution::LogNormal {
                median,
                sigma: positive("sigma", sigma)?,
            }
        }
        "table" => {
            allowed(&["x", "cdf"])?;
            let (Some(x), Some(cdf)) = (
                num_array(cx, t, "x", &at("x"))?,
                num_array(cx, t, "cdf", &at("cdf"))?,
            ) else {
                return Err(cx.err(
                    ErrorKind::Missing,
                    &at("x"),
                    "a table needs x = [...] (values) and cdf = [...] (P(X ≤ x), from 0 to 1)",
                    t.span(),
                ));
            };
            if x.len() != cdf.len() || x.len() < 2 {
                return Err(cx.err(
                    ErrorKind::Invalid,
                    &at("cdf"),
                    format!(
                        "{} values and {} probabilities: expected the same number, at least 2",
                        x.len(),
                        cdf.len()
                    ),
                    value_span(t, "cdf"),
                ));
            }
            if x.windows(2).any(|w| w[1] <= w[0]) {
                return Err(cx.err(
                    ErrorKind::Invalid,
                    &at("x"),
                    "expected strictly increasing values",
                    value_span(t, "x"),
                ));
            }
            if cdf.windows(2).any(|w| w[1] < w[0]) || cdf[0] != 0.0 || cdf[cdf.len() - 1] != 1.0 {
                return Err(cx.err(
                    ErrorKind::Invalid,
                    &at("cdf"),
                    "expected non-decreasing probabilities from 0 (first) to 1 (last)",
                    value_span(t, "cdf"),
                ));
            }
            Distribution::Table { x, cdf }
        }
        other => {
            return Err(cx.err(
                ErrorKind::Invalid,
                &at("dist"),
                format!(
                    "'{other}': expected normal, truncated-normal, uniform, lognormal or table"
                ),
                value_span(t, "dist"),
            ))
        }
    };
    Ok(Input { param, dist })
}
