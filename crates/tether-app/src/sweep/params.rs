//! The parameters a sweep can vary, and how a value is put into a scenario.

use std::fmt;
use std::str::FromStr;

use toml_edit::{Array, Value};

use crate::scenario::{Scenario, ScenarioError, Units};
use tether_core::units::{FOOT_M, SLUG_KG};

/// A parameter of a sweep. Values are always in the scenario's units
/// (`units = "us"`: ft, ft/s, lbf, slug; `"si"`: m, m/s, N, kg).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum SweepParam {
    /// Follower-to-lead mass ratio as a **fraction** (0.01 = 1 %): sets
    /// `follower.mass` to value × the lead's mass (replacing a
    /// `follower.weight`).
    MassRatio,
    /// Follower/lead drag-coefficient ratio: `follower.drag_ratio`.
    DragRatio,
    /// Tether axial stiffness EA: `tether.stiffness` (lbf or N).
    Stiffness,
    /// Forward drop speed: the x component of `release.velocity` (ft/s or
    /// m/s), for both bodies (and of `follower.velocity` when the scenario
    /// gives the follower its own initial velocity).
    DropSpeed,
    /// Number of beads: `tether.beads` (a whole number; 2.5 is an error).
    Beads,
    /// Release altitude: `release.altitude` (ft or m).
    Altitude,
    /// Any numeric scenario key path, e.g. `tether.damping_ratio` or
    /// `release.velocity[2]` (checked against the scenario's schema when
    /// applied).
    Key(String),
}

impl SweepParam {
    /// The parameter's name as given on the command line (`mass-ratio`,
    /// …, or the key path).
    pub fn name(&self) -> &str {
        match self {
            SweepParam::MassRatio => "mass-ratio",
            SweepParam::DragRatio => "drag-ratio",
            SweepParam::Stiffness => "stiffness",
            SweepParam::DropSpeed => "drop-speed",
            SweepParam::Beads => "beads",
            SweepParam::Altitude => "altitude",
            SweepParam::Key(k) => k,
        }
    }

    /// The scenario key the parameter sets (`None` for the mass ratio,
    /// which sets `follower.mass` from the lead's mass).
    pub fn key(&self) -> Option<&str> {
        match self {
            SweepParam::MassRatio => None,
            SweepParam::DragRatio => Some("follower.drag_ratio"),
            SweepParam::Stiffness => Some("tether.stiffness"),
            SweepParam::DropSpeed => Some("release.velocity[0]"),
            SweepParam::Beads => Some("tether.beads"),
            SweepParam::Altitude => Some("release.altitude"),
            SweepParam::Key(k) => Some(k),
        }
    }

    /// The parameter's current value in `s` (scenario units), when it has
    /// one.
    pub fn current(&self, s: &Scenario) -> Option<f64> {
        match self {
            SweepParam::MassRatio => {
                let c = s.config();
                Some(c.follower.mass_kg / c.lead.mass_kg)
            }
            SweepParam::DropSpeed => {
                Some(s.config().initial.lead_velocity_m_s[0] / length_factor(s.units()))
            }
            other => s.get_f64(other.key()?),
        }
    }

    /// Axis label with the unit in the scenario's unit system.
    pub fn label(&self, units: Units) -> String {
        let us = units == Units::Us;
        match self {
            SweepParam::MassRatio => "follower/lead mass ratio".into(),
            SweepParam::DragRatio => "follower/lead drag-coefficient ratio".into(),
            SweepParam::Stiffness => {
                format!("tether stiffness EA ({})", if us { "lbf" } else { "N" })
            }
            SweepParam::DropSpeed => {
                format!("forward drop speed ({})", if us { "ft/s" } else { "m/s" })
            }
            SweepParam::Beads => "number of beads".into(),
            SweepParam::Altitude => format!("release altitude ({})", if us { "ft" } else { "m" }),
            SweepParam::Key(k) => k.clone(),
        }
    }
}

impl fmt::Display for SweepParam {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a parameter name was not accepted.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown sweep parameter '{0}': expected mass-ratio, drag-ratio, stiffness, drop-speed, beads, altitude, or a scenario key path such as tether.damping_ratio")]
pub struct ParamError(pub String);

impl FromStr for SweepParam {
    type Err = ParamError;

    /// Parses a named parameter or a key path (`table.key`, optionally
    /// with `[index]`; letters, digits, `_` and `-` in each part). Whether
    /// the key exists is checked when the value is applied to a scenario.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "mass-ratio" => SweepParam::MassRatio,
            "drag-ratio" => SweepParam::DragRatio,
            "stiffness" => SweepParam::Stiffness,
            "drop-speed" => SweepParam::DropSpeed,
            "beads" => SweepParam::Beads,
            "altitude" => SweepParam::Altitude,
            key if is_key_path(key) => SweepParam::Key(key.to_string()),
            other => return Err(ParamError(other.to_string())),
        })
    }
}

/// Whether `s` looks like a key path with at least one dot: `a.b`,
/// `a.b[0]`.
fn is_key_path(s: &str) -> bool {
    if !s.contains('.') {
        return false;
    }
    s.split('.').all(|part| {
        let (name, index) = match part.find('[') {
            Some(i) => (&part[..i], Some(&part[i..])),
            None => (part, None),
        };
        let name_ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        let index_ok = index.is_none_or(|ix| {
            ix.len() > 2
                && ix.starts_with('[')
                && ix.ends_with(']')
                && ix[1..ix.len() - 1].chars().all(|c| c.is_ascii_digit())
        });
        name_ok && index_ok
    })
}

fn length_factor(units: Units) -> f64 {
    match units {
        Units::Si => 1.0,
        Units::Us => FOOT_M,
    }
}

fn mass_factor(units: Units) -> f64 {
    match units {
        Units::Si => 1.0,
        Units::Us => SLUG_KG,
    }
}

/// A TOML number: an integer when `x` is whole and not huge, else a float.
fn number_value(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() < 9.0e15 {
        Value::from(x as i64)
    } else {
        Value::from(x)
    }
}

/// A 3-vector of the scenario (scenario units), from a key path.
fn vector3(s: &Scenario, key: &str, fallback_si: [f64; 3]) -> [f64; 3] {
    let f = length_factor(s.units());
    let mut v = [0.0; 3];
    for (i, c) in v.iter_mut().enumerate() {
        *c = s
            .get_f64(&format!("{key}[{i}]"))
            .unwrap_or(fallback_si[i] / f);
    }
    v
}

fn array3(v: [f64; 3]) -> Value {
    let mut a = Array::new();
    for c in v {
        a.push(number_value(c));
    }
    Value::Array(a)
}

/// Puts `value` (scenario units) of parameter `p` into the scenario and
/// re-validates it. On error the scenario is unchanged.
///
/// - `mass-ratio`: `follower.mass` = value × lead mass (value is a
///   fraction: 0.01 for the thesis' 1 %);
/// - `drag-ratio`: `follower.drag_ratio`;
/// - `stiffness`: `tether.stiffness`;
/// - `drop-speed`: x of `release.velocity` (both bodies start with it; an
///   explicit `follower.velocity` gets the same x);
/// - `beads`: `tether.beads`, a whole number (a fractional value is an error, as for `--set`);
/// - `altitude`: `release.altitude`;
/// - a key path: that key.
///
/// ```
/// # use std::path::Path;
/// use tether_app::scenario::Scenario;
/// use tether_app::sweep::{apply_param, SweepParam};
/// let text = "units = \"us\"\n[release]\naltitude = 25000\nvelocity = [500, 0, 0]\n\
///             [lead]\nweight = 1962\narea = 1.77\n[follower]\nweight = 19.62\narea = 1.77\n\
///             [tether]\nlength = 1000\nlinear_weight = 0.01\ndiameter = 0.0082\n\
///             stiffness = 62500\nbeads = 10\n[reel]\nradius = 0.25\n";
/// let mut s = Scenario::from_str(text, "t.toml", Path::new("."))?;
/// apply_param(&mut s, &SweepParam::MassRatio, 0.15)?;
/// let c = s.config();
/// assert!((c.follower.mass_kg / c.lead.mass_kg - 0.15).abs() < 1e-12);
/// apply_param(&mut s, &SweepParam::DropSpeed, 650.0)?;
/// assert!((s.config().initial.lead_velocity_m_s[0] - 650.0 * 0.3048).abs() < 1e-9);
/// # Ok::<(), tether_app::scenario::ScenarioError>(())
/// ```
pub fn apply_param(s: &mut Scenario, p: &SweepParam, value: f64) -> Result<(), ScenarioError> {
    match p {
        SweepParam::MassRatio => {
            let lead_kg = s.config().lead.mass_kg;
            let m = value * lead_kg / mass_factor(s.units());
            s.set_value("follower.mass", Value::from(m))
        }
        SweepParam::DragRatio => s.set_value("follower.drag_ratio", Value::from(value)),
        SweepParam::Stiffness => s.set_value("tether.stiffness", Value::from(value)),
        SweepParam::Altitude => s.set_value("release.altitude", Value::from(value)),
        SweepParam::Beads => {
            // A whole number goes in as an integer; anything else (2.5, a
            // negative or huge value) is rejected by the scenario with the
            // same message as `--set tether.beads=2.5`.
            if value.fract() == 0.0 && value.abs() < 9.007_199_254_740_992e15 {
                s.set_value("tether.beads", Value::from(value as i64))
            } else {
                s.set_value("tether.beads", Value::from(value))
            }
        }
        SweepParam::DropSpeed => {
            let c = s.config().clone();
            let mut v = vector3(s, "release.velocity", c.initial.lead_velocity_m_s);
            v[0] = value;
            let mut next = s.clone();
            next.set_value("release.velocity", array3(v))?;
            if let Some(fv) = c.initial.follower_velocity_m_s {
                if next.get_f64("follower.velocity[0]").is_some() {
                    let mut w = vector3(&next, "follower.velocity", fv);
                    w[0] = value;
                    next.set_value("follower.velocity", array3(w))?;
                }
            }
            *s = next;
            Ok(())
        }
        SweepParam::Key(k) => s.set_value(k, Value::from(value)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for name in [
            "mass-ratio",
            "drag-ratio",
            "stiffness",
            "drop-speed",
            "beads",
            "altitude",
        ] {
            let p: SweepParam = name.parse().unwrap();
            assert_eq!(p.name(), name);
            assert_eq!(p.to_string(), name);
        }
        assert_eq!(
            "tether.damping_ratio".parse::<SweepParam>().unwrap(),
            SweepParam::Key("tether.damping_ratio".into())
        );
        assert!("release.velocity[2]".parse::<SweepParam>().is_ok());
        for bad in ["stifness", "", "a..b", "a.b[x]", "a.b[]", ".a", "a b.c"] {
            assert!(bad.parse::<SweepParam>().is_err(), "{bad}");
        }
    }
}
