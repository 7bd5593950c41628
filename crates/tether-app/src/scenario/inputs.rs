//! Inputs that vary: `[environment.turbulence]`, an end body's
//! `motion = "path"` with its `[lead.path]` / `[follower.path]` table, and
//! `[[force_history]]` (`tether_core::turbulence`, `tether_core::history`).
//!
//! A time history is given inline (`time = [...]` and `position`,
//! `velocity` or `force = [[x, y, z], ...]`) or as a CSV file (`file`,
//! relative to the scenario) with the columns `time,x,y,z`; errors in a
//! file point at its line and column.

use tether_core::config::{ForceAxes, ForceHistoryConfig};
use tether_core::history::{MotionPath, PathKind, VectorHistory};
use tether_core::turbulence::{low_altitude, Spectrum, TurbulenceConfig, TurbulenceScales};
use tether_core::ConfigError;

use super::build::{force_target, keys_of, Reader};
use super::errors::{At, ErrorKind, Problem};
use super::read::{self, raw_text, Tab};
use super::tables::{config_problem, read_csv, split_index, CsvTable};
use super::units::Quantity as Q;

use super::schema::{
    DEFAULT_TURBULENCE_MODES as DEFAULT_MODES, DEFAULT_TURBULENCE_SEED as DEFAULT_SEED,
};

/// A history's columns in SI (times s, vectors) and where they came from.
type Columns<'t> = (Vec<f64>, Vec<[f64; 3]>, Origin<'t>);

/// Where a history came from: inline at a table, or a CSV file.
enum Origin<'a> {
    Inline(Tab<'a>),
    File(CsvTable),
}

/// A problem for an engine error about a history read from `origin`
/// (engine keys `{path}.time[i]` and `{path}.{what}[i]`).
fn history_problem(e: &ConfigError, origin: &Origin, unit: &str) -> Problem {
    let (base, index) = split_index(&e.key);
    let column = base.rsplit('.').next().unwrap_or(base);
    match origin {
        Origin::Inline(tab) => {
            let user = index.and_then(|i| {
                tab.get(column)
                    .and_then(|a| a.as_array())
                    .and_then(|a| a.get(i))
                    .map(raw_text)
            });
            let u = if column == "time" { "s" } else { unit };
            config_problem(e, &e.key, user.as_deref(), u, At::Value(e.key.clone()))
        }
        Origin::File(csv) => {
            let col = if column == "time" { "time" } else { "x" };
            let (at, user) = csv.at(col, index);
            let key = format!(
                "{}.{column}{}",
                csv.key,
                index.map(|i| format!("[{i}]")).unwrap_or_default()
            );
            config_problem(e, &key, user.as_deref(), "", at)
        }
    }
}

impl Reader<'_> {
    /// Times (s) and vectors (in `q`, converted to SI) of a history table
    /// `tab` whose vector column is `what`, inline or from `file`.
    fn history<'t>(&mut self, tab: &Tab<'t>, what: &str, q: Q) -> Result<Columns<'t>, Problem> {
        let ft = Q::Time.to_si(self.units);
        let fv = q.to_si(self.units);
        if let Some(item) = tab.get("file") {
            let key = tab.key("file");
            if tab.has("time") || tab.has(what) {
                return Err(Problem::value(
                    ErrorKind::Conflict,
                    &key,
                    format!("give either `file` or `time` and `{what}`, not both"),
                ));
            }
            let name = read::string(item, &key)?;
            let (table, [t, x, y, z]) = read_csv(
                &self.base_dir.join(name),
                &tab.path,
                "time history",
                ["time", "x", "y", "z"],
            )?;
            let time = t.iter().map(|v| v * ft).collect();
            let values = (0..x.len())
                .map(|i| [x[i] * fv, y[i] * fv, z[i] * fv])
                .collect();
            return Ok((time, values, Origin::File(table)));
        }
        let time = match tab.get("time") {
            Some(item) => read::numbers(item, &tab.key("time"), None)?,
            None => return Err(tab.missing("time", " (or `file`: a CSV file time,x,y,z)")),
        };
        let values = tab
            .points(what, (time.len(), time.len()))?
            .ok_or_else(|| tab.missing(what, " ([[x, y, z], …], one per time)"))?;
        self.info
            .labels
            .push((tab.key("time"), Q::Time.unit(self.units)));
        self.info.labels.push((tab.key(what), q.unit(self.units)));
        Ok((
            time.iter().map(|v| v * ft).collect(),
            values.iter().map(|v| v.map(|c| c * fv)).collect(),
            Origin::Inline(tab.clone()),
        ))
    }

    /// The `path` table of a body with `motion = "path"`.
    pub(super) fn path(&mut self, body: &Tab) -> Result<MotionPath, Problem> {
        let p = body.child("path")?;
        if p.table.is_none() {
            return Err(body.missing(
                "path",
                " (required when motion = \"path\": { kind, time = [...], position = [[x, y, z], ...] })",
            ));
        }
        let table = if body.path == "lead" {
            "lead.path"
        } else {
            "follower.path"
        };
        p.check_keys(&keys_of(table))?;
        let kind = p.choice("kind", &["position", "velocity"], "position")?;
        let (kind, what, q) = if kind == "velocity" {
            (PathKind::Velocity, "velocity", Q::Speed)
        } else {
            (PathKind::Position, "position", Q::Length)
        };
        let other = if kind == PathKind::Velocity {
            "position"
        } else {
            "velocity"
        };
        if p.has(other) {
            return Err(Problem::value(
                ErrorKind::Conflict,
                &p.key(other),
                format!("only `{what}` is used with kind = \"{what}\""),
            ));
        }
        let (time, values, origin) = self.history(&p, what, q)?;
        MotionPath::new(kind, time, values, &p.path)
            .map_err(|e| history_problem(&e, &origin, q.unit(self.units)))
            .inspect(|_| {
                if let Origin::File(t) = origin {
                    self.info.csv.push(t);
                }
            })
    }

    /// Every `[[force_history]]`.
    pub(super) fn force_histories(
        &mut self,
        root: &Tab,
        beads: usize,
    ) -> Result<Vec<ForceHistoryConfig>, Problem> {
        let mut out = Vec::new();
        for f in root.tables("force_history")? {
            f.check_keys(&keys_of("force_history"))?;
            let target = force_target(&f, beads)?;
            let axes = match f.choice("axes", &["world", "body"], "world")? {
                "body" => ForceAxes::Body,
                _ => ForceAxes::World,
            };
            let (time_s, value, origin) = self.history(&f, "force", Q::Force)?;
            let force = VectorHistory { time_s, value };
            force
                .validate(&f.path, "force")
                .map_err(|e| history_problem(&e, &origin, Q::Force.unit(self.units)))?;
            if let Origin::File(t) = origin {
                self.info.csv.push(t);
            }
            out.push(ForceHistoryConfig {
                target,
                axes,
                force,
            });
        }
        Ok(out)
    }

    /// `[environment.turbulence]` (`None` when absent), with the release
    /// altitude the low-altitude scales default to.
    pub(super) fn turbulence(
        &mut self,
        env: &Tab,
        release_altitude_m: f64,
    ) -> Result<Option<TurbulenceConfig>, Problem> {
        let t = env.child("turbulence")?;
        if t.table.is_none() {
            return Ok(None);
        }
        t.check_keys(&keys_of("environment.turbulence"))?;
        if !t.has("model") {
            return Err(t.missing("model", " (\"dryden\" or \"von-karman\")"));
        }
        let spectrum = match t.choice("model", &["dryden", "von-karman"], "dryden")? {
            "von-karman" => Spectrum::VonKarman,
            _ => Spectrum::Dryden,
        };
        let seed = t.whole("seed")?.unwrap_or(DEFAULT_SEED);
        let modes = t.whole("modes")?.unwrap_or(DEFAULT_MODES);
        let sigma = self.vector(&t, "sigma", 3, Q::Speed)?;
        let length = self.vector(&t, "length_scale", 3, Q::Length)?;
        let w20 = self.qty(&t, "wind_20ft", Q::Speed)?;
        let altitude = self.qty(&t, "altitude", Q::Length)?;
        let direction = self.vector(&t, "direction", 3, Q::Dimensionless)?;
        let min_wavelength = self.qty(&t, "min_wavelength", Q::Length)?;
        let scales = t.choice(
            "scales",
            &["given", "low-altitude", "medium-high-altitude"],
            "given",
        )?;
        let v3 = |v: Vec<f64>| [v[0], v[1], v[2]];
        let computed = |key: &str, why: &str| {
            Problem::value(
                ErrorKind::Conflict,
                &t.key(key),
                format!("not used with scales = \"{why}\" (the scales are MIL-F-8785C's)"),
            )
        };
        let (sigma_m_s, length_scale_m, scales) = match scales {
            "low-altitude" => {
                if length.is_some() {
                    return Err(computed("length_scale", "low-altitude"));
                }
                let h = altitude.unwrap_or(release_altitude_m);
                let (s, l) = low_altitude(h, w20.unwrap_or(0.0));
                let s = match (sigma, w20) {
                    (Some(s), None) => v3(s),
                    (None, Some(_)) => s,
                    (Some(_), Some(_)) => return Err(Problem::value(
                        ErrorKind::Conflict,
                        &t.key("sigma"),
                        "give either `sigma` or `wind_20ft` (σ from the wind at 20 ft), not both",
                    )),
                    (None, None) => {
                        return Err(t.missing(
                            "wind_20ft",
                            " (or `sigma`: the low-altitude σ is 0.1 W₂₀ vertically)",
                        ))
                    }
                };
                (s, l, TurbulenceScales::LowAltitude)
            }
            other => {
                let why = "only used with scales = \"low-altitude\"";
                self.warn_unused(&t, "wind_20ft", why);
                self.warn_unused(&t, "altitude", why);
                let s = sigma.ok_or_else(|| t.missing("sigma", " ([σ_u, σ_v, σ_w])"))?;
                if other == "medium-high-altitude" {
                    if length.is_some() {
                        return Err(computed("length_scale", other));
                    }
                    let l = spectrum.medium_high_altitude_scale_m();
                    (v3(s), [l; 3], TurbulenceScales::MediumHighAltitude)
                } else {
                    let l =
                        length.ok_or_else(|| t.missing("length_scale", " ([L_u, L_v, L_w])"))?;
                    (v3(s), v3(l), TurbulenceScales::Given)
                }
            }
        };
        Ok(Some(TurbulenceConfig {
            spectrum,
            seed,
            sigma_m_s,
            length_scale_m,
            scales,
            direction: direction.map(v3),
            modes: usize::try_from(modes).unwrap_or(usize::MAX),
            min_wavelength_m: min_wavelength,
        }))
    }
}
