//! The keys a scenario file may hold: their tables, value kinds,
//! quantities and defaults. Used to reject unknown keys (with a
//! suggestion), to check `--set` key paths, and for the defaults
//! [`Scenario::get_f64`](super::Scenario::get_f64) reports.
//! `docs/scenario.md` documents every key listed here.

use super::units::Quantity;
use tether_core::config::{SolverConfig, SteadyStateConfig};
use tether_core::units::STANDARD_GRAVITY_M_S2;

/// Default of `simulation.output_rate`, Hz.
pub(crate) const DEFAULT_OUTPUT_RATE_HZ: f64 = 100.0;

/// Default of `environment.turbulence.seed`.
pub(crate) const DEFAULT_TURBULENCE_SEED: u64 = 1;

/// Default of `environment.turbulence.modes` (per component).
pub(crate) const DEFAULT_TURBULENCE_MODES: u64 = 200;

/// Default of `structure.quad[i].friction` (μ).
pub(crate) const DEFAULT_QUAD_FRICTION: f64 = tether_core::config::DEFAULT_QUAD_FRICTION;

/// Default of `structure.quad[i].restitution`.
pub(crate) const DEFAULT_QUAD_RESTITUTION: f64 = tether_core::config::DEFAULT_QUAD_RESTITUTION;

/// The kind of value a key holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A table of the schema (by its name in [`TABLES`]).
    Table,
    /// A number in the key's quantity.
    Num,
    /// A non-negative whole number.
    Int,
    /// true / false.
    Bool,
    /// A string (free text or one of a set of choices).
    Str,
    /// An array of this many numbers in the key's quantity.
    Vec(usize),
    /// A drag table `{ mach = [...], cd = [...] }` or a CSV file name.
    DragTable,
    /// A reel resistance table `{ against, x, resistance }` or a CSV file name.
    ReelTable,
    /// A strain–tension table `{ strain, tension }` or a CSV file name.
    TensionTable,
    /// An array of tables (`[[structure.quad]]`, or an inline array of
    /// inline tables), each with the keys of the schema table of this name
    /// in [`TABLES`].
    TableArray(&'static str),
    /// An array of from `.0` to `.1` points `[x, y, z]` in the key's
    /// quantity.
    Points(usize, usize),
    /// An array of numbers of any length, or of rows of numbers (a table
    /// over a grid).
    Array,
}

/// One key of a table.
#[derive(Debug, Clone, Copy)]
pub(crate) struct KeySpec {
    /// The key.
    pub name: &'static str,
    /// Its kind.
    pub kind: Kind,
    /// Its quantity (for `Num` and `Vec`; `None` when it depends on another
    /// key, as R1 and R2 of the reel do).
    pub quantity: Option<Quantity>,
    /// Its default in SI (each element, for vectors), when it has one that
    /// is a plain number and is not the engine's (see [`default_si`]).
    pub default_si: Option<f64>,
    /// The key that excludes this one (mass / weight and the like).
    pub partner: Option<&'static str>,
}

const fn key(name: &'static str, kind: Kind, q: Option<Quantity>, d: Option<f64>) -> KeySpec {
    KeySpec {
        name,
        kind,
        quantity: q,
        default_si: d,
        partner: None,
    }
}

const fn num(name: &'static str, q: Quantity, d: Option<f64>) -> KeySpec {
    key(name, Kind::Num, Some(q), d)
}

const fn pair(name: &'static str, q: Quantity, partner: &'static str) -> KeySpec {
    KeySpec {
        name,
        kind: Kind::Num,
        quantity: Some(q),
        default_si: None,
        partner: Some(partner),
    }
}

const fn text(name: &'static str) -> KeySpec {
    key(name, Kind::Str, None, None)
}

const fn table(name: &'static str) -> KeySpec {
    key(name, Kind::Table, None, None)
}

use Quantity as Q;

/// Top-level keys.
pub(crate) const ROOT: &[KeySpec] = &[
    text("name"),
    text("description"),
    text("units"),
    table("simulation"),
    table("environment"),
    table("release"),
    table("lead"),
    table("follower"),
    table("tether"),
    table("reel"),
    table("deployment"),
    table("steady_state"),
    table("structure"),
    key(
        "applied_force",
        Kind::TableArray("applied_force"),
        None,
        None,
    ),
    table("electrodynamic"),
    table("severance"),
    table("retrieval"),
    key(
        "force_history",
        Kind::TableArray("force_history"),
        None,
        None,
    ),
];

// The solver and steady-state defaults are the engine's
// (`SolverConfig::default()`, `SteadyStateConfig::default()`): see
// [`default_si`].
const SIMULATION: &[KeySpec] = &[
    num("end_time", Q::Time, None),
    num("output_rate", Q::Frequency, Some(DEFAULT_OUTPUT_RATE_HZ)),
    num("rtol", Q::Dimensionless, None),
    num("atol", Q::Dimensionless, None),
    num("max_step", Q::Time, None),
    num("exit_min_length_fraction", Q::Dimensionless, None),
    key("max_steps", Kind::Int, None, None),
    text("integrator"),
    text("method"),
    num("controller_beta", Q::Dimensionless, None),
];

const ENVIRONMENT: &[KeySpec] = &[
    text("frame"),
    num("mean_motion", Q::Dimensionless, None),
    num("gravity", Q::Acceleration, Some(STANDARD_GRAVITY_M_S2)),
    text("atmosphere"),
    num("density", Q::Density, None),
    num("speed_of_sound", Q::Speed, None),
    key("wind", Kind::Vec(3), Some(Q::Speed), Some(0.0)),
    text("wind_profile"),
    num("wind_reference_altitude", Q::Length, None),
    num("wind_exponent", Q::Dimensionless, Some(1.0 / 7.0)),
    num("wind_roughness_length", Q::Length, Some(0.03)),
    key(
        "wind_table",
        Kind::TableArray("environment.wind_table"),
        None,
        None,
    ),
    key("gust", Kind::TableArray("environment.gust"), None, None),
    key("ground", Kind::Bool, None, None),
    text("ground_contact"),
    num("ground_frequency", Q::Frequency, Some(50.0)),
    num("ground_damping_ratio", Q::Dimensionless, Some(1.0)),
    num("ground_friction", Q::Dimensionless, Some(0.5)),
    num("ground_slip_speed", Q::Speed, Some(0.01)),
    table("turbulence"),
];

/// `[environment.turbulence]` (`tether_core::turbulence`).
const TURBULENCE: &[KeySpec] = &[
    text("model"),
    key(
        "seed",
        Kind::Int,
        None,
        Some(DEFAULT_TURBULENCE_SEED as f64),
    ),
    text("scales"),
    key("sigma", Kind::Vec(3), Some(Q::Speed), None),
    key("length_scale", Kind::Vec(3), Some(Q::Length), None),
    num("wind_20ft", Q::Speed, None),
    num("altitude", Q::Length, None),
    key("direction", Kind::Vec(3), Some(Q::Dimensionless), None),
    key(
        "modes",
        Kind::Int,
        None,
        Some(DEFAULT_TURBULENCE_MODES as f64),
    ),
    num("min_wavelength", Q::Length, None),
];

/// `[lead.path]` / `[follower.path]`: a prescribed path (`motion = "path"`).
const PATH: &[KeySpec] = &[
    text("kind"),
    key("time", Kind::Array, Some(Q::Time), None),
    key("position", Kind::Array, Some(Q::Length), None),
    key("velocity", Kind::Array, Some(Q::Speed), None),
    text("file"),
];

/// One `[[force_history]]`.
const FORCE_HISTORY: &[KeySpec] = &[
    text("target"),
    text("axes"),
    key("time", Kind::Array, Some(Q::Time), None),
    key("force", Kind::Array, Some(Q::Force), None),
    text("file"),
];

/// One point of `environment.wind_table`.
const WIND_TABLE: &[KeySpec] = &[
    num("altitude", Q::Length, None),
    key("wind", Kind::Vec(3), Some(Q::Speed), None),
];

/// One point of `environment.gust`.
const GUST: &[KeySpec] = &[
    num("time", Q::Time, None),
    key("wind", Kind::Vec(3), Some(Q::Speed), None),
];

const RELEASE: &[KeySpec] = &[
    num("altitude", Q::Length, None),
    key("position", Kind::Vec(2), Some(Q::Length), Some(0.0)),
    key("velocity", Kind::Vec(3), Some(Q::Speed), Some(0.0)),
    num("separation_time", Q::Time, Some(0.0)),
];

const BODY: &[KeySpec] = &[
    pair("mass", Q::Mass, "weight"),
    pair("weight", Q::Force, "mass"),
    num("area", Q::Area, None),
    num("drag_ratio", Q::Dimensionless, Some(1.0)),
    key("drag", Kind::DragTable, None, None),
    text("motion"),
    key("velocity", Kind::Vec(3), Some(Q::Speed), None),
    table("rigid"),
    table("path"),
];

/// `[lead.rigid]` / `[follower.rigid]`: a rigid end body.
const RIGID: &[KeySpec] = &[
    key("inertia", Kind::Vec(3), Some(Q::MomentOfInertia), None),
    key(
        "products",
        Kind::Vec(3),
        Some(Q::MomentOfInertia),
        Some(0.0),
    ),
    key("attachment", Kind::Vec(3), Some(Q::Length), Some(0.0)),
    KeySpec {
        partner: Some("yaw_pitch_roll"),
        ..key("attitude", Kind::Vec(4), Some(Q::Dimensionless), None)
    },
    KeySpec {
        partner: Some("attitude"),
        ..key("yaw_pitch_roll", Kind::Vec(3), Some(Q::AngleDeg), Some(0.0))
    },
    key(
        "angular_velocity",
        Kind::Vec(3),
        Some(Q::AngularRate),
        Some(0.0),
    ),
    table("aero"),
];

/// `[lead.rigid.aero]` / `[follower.rigid.aero]`: body-axis aerodynamics.
const AERO: &[KeySpec] = &[
    num("area", Q::Area, None),
    num("length", Q::Length, None),
    key("reference_point", Kind::Vec(3), Some(Q::Length), Some(0.0)),
    text("table"),
    key("mach", Kind::Array, Some(Q::Dimensionless), None),
    key("alpha", Kind::Array, Some(Q::AngleDeg), None),
    key("ca", Kind::Array, Some(Q::Dimensionless), None),
    key("cn", Kind::Array, Some(Q::Dimensionless), None),
    key("cm", Kind::Array, Some(Q::Dimensionless), None),
    key("cmq", Kind::Array, Some(Q::Dimensionless), None),
    key("clp", Kind::Array, Some(Q::Dimensionless), None),
];

const TETHER: &[KeySpec] = &[
    num("length", Q::Length, None),
    pair("linear_density", Q::LinearDensity, "linear_weight"),
    pair("linear_weight", Q::ForcePerLength, "linear_density"),
    num("diameter", Q::Length, None),
    num("stiffness", Q::Force, None),
    KeySpec {
        default_si: Some(0.30),
        ..pair("damping_ratio", Q::Dimensionless, "damping_coefficient")
    },
    pair("damping_coefficient", Q::ForceTime, "damping_ratio"),
    num("skin_friction_coefficient", Q::Dimensionless, Some(0.007)),
    num("flat_plate_coefficient", Q::Dimensionless, Some(1.1)),
    key("beads", Kind::Int, None, Some(100.0)),
    text("law"),
    key("tension_table", Kind::TensionTable, None, None),
    num("stiffening", Q::Dimensionless, Some(0.0)),
    num("bending_stiffness", Q::BendingStiffness, Some(0.0)),
    key("lead_tangent", Kind::Vec(3), Some(Q::Dimensionless), None),
    key(
        "follower_tangent",
        Kind::Vec(3),
        Some(Q::Dimensionless),
        None,
    ),
];

const REEL: &[KeySpec] = &[
    num("radius", Q::Length, None),
    pair("mass", Q::Mass, "weight"),
    pair("weight", Q::Force, "mass"),
    text("law"),
    key("r1", Kind::Num, None, None),
    key("r2", Kind::Num, None, None),
    num("friction", Q::Force, Some(0.0)),
    key("table", Kind::ReelTable, None, None),
    text("table_against"),
];

const DEPLOYMENT: &[KeySpec] = &[
    text("method"),
    num("initial_line_out", Q::Length, Some(0.0)),
    key("direction", Kind::Vec(3), Some(Q::Dimensionless), None),
    num("skip_rope_speed", Q::Speed, None),
    key(
        "skip_rope_direction",
        Kind::Vec(3),
        Some(Q::Dimensionless),
        None,
    ),
    text("initial_shape"),
    num("span", Q::Length, None),
    num("equilibrium_tolerance", Q::Dimensionless, Some(1e-9)),
    key("equilibrium_max_iterations", Kind::Int, None, Some(500.0)),
];

const STEADY_STATE: &[KeySpec] = &[num("band", Q::Speed, None)];

// The space-tether tables (`tether_core::config::SpaceConfig`).

const STRUCTURE: &[KeySpec] = &[
    key("quad", Kind::TableArray("structure.quad"), None, None),
    num(
        "entangled_wrap_turns",
        Q::Dimensionless,
        Some(tether_core::config::DEFAULT_ENTANGLED_WRAP_TURNS),
    ),
    // A structure from a mesh file (`scenario/mesh.rs`).
    text("mesh"),
    num("thickness", Q::Length, None),
    num("friction", Q::Dimensionless, Some(DEFAULT_QUAD_FRICTION)),
    num(
        "restitution",
        Q::Dimensionless,
        Some(DEFAULT_QUAD_RESTITUTION),
    ),
    key("merge_coplanar", Kind::Bool, None, None),
    key("object", Kind::TableArray("structure.object"), None, None),
];

/// One `[[structure.object]]`: the properties of one object of the mesh.
const MESH_OBJECT: &[KeySpec] = &[
    text("name"),
    num("thickness", Q::Length, None),
    num("friction", Q::Dimensionless, Some(DEFAULT_QUAD_FRICTION)),
    num(
        "restitution",
        Q::Dimensionless,
        Some(DEFAULT_QUAD_RESTITUTION),
    ),
];

/// One `[[structure.quad]]`.
const QUAD: &[KeySpec] = &[
    text("name"),
    key("corners", Kind::Points(3, 4), Some(Q::Length), None),
    num("thickness", Q::Length, None),
    num("friction", Q::Dimensionless, Some(DEFAULT_QUAD_FRICTION)),
    num(
        "restitution",
        Q::Dimensionless,
        Some(DEFAULT_QUAD_RESTITUTION),
    ),
];

const ELECTRODYNAMIC: &[KeySpec] = &[
    num("current", Q::Current, None),
    num("resistance", Q::Resistance, None),
    num("contactor_voltage", Q::Voltage, Some(0.0)),
    num("contactor_resistance", Q::Resistance, Some(0.0)),
    text("field"),
    key("magnetic_field", Kind::Vec(3), Some(Q::MagneticField), None),
    key("plasma_velocity", Kind::Vec(3), Some(Q::Speed), Some(0.0)),
    num(
        "dipole_moment",
        Q::MagneticMoment,
        Some(tether_core::config::space::DEFAULT_DIPOLE_MOMENT_A_M2),
    ),
    num(
        "dipole_tilt",
        Q::AngleDeg,
        Some(tether_core::config::space::DEFAULT_DIPOLE_TILT_DEG),
    ),
    num(
        "dipole_longitude",
        Q::AngleDeg,
        Some(tether_core::config::space::DEFAULT_DIPOLE_LONGITUDE_DEG),
    ),
    num("inclination", Q::AngleDeg, None),
    num("ascending_node", Q::AngleDeg, Some(0.0)),
    num("argument_of_latitude", Q::AngleDeg, Some(0.0)),
    num("orbit_radius", Q::Length, None),
    num(
        "earth_rotation_rate",
        Q::AngularRate,
        Some(tether_core::config::space::EARTH_ROTATION_RAD_S),
    ),
    text("plasma"),
];

/// One `[[applied_force]]`.
const APPLIED_FORCE: &[KeySpec] = &[
    text("target"),
    key("force", Kind::Vec(3), Some(Q::Force), None),
    num("start", Q::Time, None),
    num("end", Q::Time, None),
];

const SEVERANCE: &[KeySpec] = &[
    key("element", Kind::Int, None, None),
    num("time", Q::Time, None),
    num("breaking_load", Q::Force, None),
    key("on_contact", Kind::Bool, None, None),
    num("proximity", Q::Length, None),
    num("delay", Q::Time, Some(0.0)),
];

const RETRIEVAL: &[KeySpec] = &[
    text("law"),
    num("start_time", Q::Time, Some(0.0)),
    num("rate", Q::Speed, None),
    num("torque", Q::Torque, None),
    num("stop_line_out", Q::Length, Some(0.0)),
];

/// Keys of an inline drag table.
pub(crate) const DRAG_TABLE: &[&str] = &["mach", "cd"];
/// Keys of an inline reel table.
pub(crate) const REEL_TABLE: &[&str] = &["against", "x", "resistance"];
/// Keys of an inline strain–tension table.
pub(crate) const TENSION_TABLE: &[&str] = &["strain", "tension"];

/// Every table of the schema, by name.
pub(crate) const TABLES: &[(&str, &[KeySpec])] = &[
    ("simulation", SIMULATION),
    ("environment", ENVIRONMENT),
    ("environment.wind_table", WIND_TABLE),
    ("environment.gust", GUST),
    ("environment.turbulence", TURBULENCE),
    ("lead.path", PATH),
    ("follower.path", PATH),
    ("force_history", FORCE_HISTORY),
    ("release", RELEASE),
    ("lead", BODY),
    ("follower", BODY),
    ("lead.rigid", RIGID),
    ("follower.rigid", RIGID),
    ("lead.rigid.aero", AERO),
    ("follower.rigid.aero", AERO),
    ("tether", TETHER),
    ("reel", REEL),
    ("deployment", DEPLOYMENT),
    ("steady_state", STEADY_STATE),
    ("structure", STRUCTURE),
    ("structure.quad", QUAD),
    ("structure.object", MESH_OBJECT),
    ("electrodynamic", ELECTRODYNAMIC),
    ("applied_force", APPLIED_FORCE),
    ("severance", SEVERANCE),
    ("retrieval", RETRIEVAL),
];

/// The keys of the table called `name` (`""` for the top level; the
/// element table of an array of tables is named by its key path without
/// indices, `structure.quad`).
pub(crate) fn table_keys(name: &str) -> Option<&'static [KeySpec]> {
    if name.is_empty() {
        return Some(ROOT);
    }
    TABLES.iter().find(|(n, _)| *n == name).map(|(_, k)| *k)
}

/// The spec of `key` in `table` (`""` for the top level).
pub(crate) fn spec(table: &str, key: &str) -> Option<&'static KeySpec> {
    table_keys(table)?.iter().find(|k| k.name == key)
}

/// The default of `key` in `table`, SI (each element, for vectors), when
/// it is a plain number.
pub(crate) fn default_si(table: &str, key: &str) -> Option<f64> {
    let solver = SolverConfig::default();
    match (table, key) {
        ("simulation", "end_time") => Some(solver.end_time_s),
        ("simulation", "rtol") => Some(solver.rtol),
        ("simulation", "atol") => Some(solver.atol),
        ("simulation", "exit_min_length_fraction") => Some(solver.exit_min_length_fraction),
        ("simulation", "max_steps") => Some(solver.max_steps as f64),
        ("simulation", "controller_beta") => Some(solver.controller_beta),
        ("steady_state", "band") => Some(SteadyStateConfig::default().relative_speed_band_m_s),
        _ => spec(table, key)?.default_si,
    }
}

/// Levenshtein distance between two keys.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == *cb {
                prev
            } else {
                1 + prev.min(cur).min(row[j])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

fn common_prefix(a: &str, b: &str) -> usize {
    a.chars().zip(b.chars()).take_while(|(x, y)| x == y).count()
}

/// The allowed key closest to `key`, if it is close enough to be a typo.
pub(crate) fn suggest<'a>(
    key: &str,
    allowed: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (key.chars().count() / 3).max(2);
    allowed
        .into_iter()
        .map(|a| (edit_distance(key, a), a))
        .filter(|(d, _)| *d <= limit)
        // Ties: prefer the key sharing the longest prefix.
        .min_by_key(|(d, a)| (*d, usize::MAX - common_prefix(key, a)))
        .map(|(_, a)| a)
}

/// The message for an unknown key: names it and its table, suggests the
/// closest allowed key and lists them all.
pub(crate) fn unknown_key_message(key: &str, table: &str, allowed: &[&str]) -> String {
    let place = if table.is_empty() {
        "at the top level".to_string()
    } else if table.ends_with(']') {
        // An element of an array of tables: `structure.quad[0]`.
        format!("in {table}")
    } else {
        format!("in [{table}]")
    };
    let hint = suggest(key, allowed.iter().copied())
        .map(|s| format!(" (did you mean `{s}`?)"))
        .unwrap_or_default();
    format!(
        "unknown key `{key}` {place}{hint}; allowed keys: {}",
        allowed.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_and_suggestions() {
        assert_eq!(edit_distance("stiffnes", "stiffness"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(
            suggest("stifness", ["length", "stiffness"]),
            Some("stiffness")
        );
        assert_eq!(suggest("zzzzzz", ["length", "stiffness"]), None);
        assert_eq!(suggest("lenght", ["length", "beads"]), Some("length"));
    }

    #[test]
    fn every_key_is_documented() {
        let docs = include_str!("../../../../docs/scenario.md");
        // A section is a `## title` or `### title` heading up to the next
        // heading of either level.
        let section = |title: &str| {
            let start = docs
                .find(&format!("\n## {title}\n"))
                .or_else(|| docs.find(&format!("\n### {title}\n")))
                .unwrap_or_else(|| panic!("docs/scenario.md has no section {title}"));
            let rest = &docs[start + 1..];
            let body = rest.find('\n').map_or(rest.len(), |i| i + 1);
            let rest = &rest[body..];
            let end = [rest.find("\n## "), rest.find("\n### ")]
                .into_iter()
                .flatten()
                .min()
                .unwrap_or(rest.len());
            &rest[..end]
        };
        let root = section("Top level");
        let nested = |k: &&KeySpec| !matches!(k.kind, Kind::Table | Kind::TableArray(_));
        for k in ROOT.iter().filter(nested) {
            assert!(root.contains(&format!("| `{}` |", k.name)), "{}", k.name);
        }
        for (table, keys) in TABLES {
            if !keys.iter().any(|k| nested(&k)) {
                continue;
            }
            let title = match *table {
                "lead" | "follower" => "[lead] and [follower]".to_string(),
                "lead.rigid" | "follower.rigid" => "[lead.rigid] and [follower.rigid]".to_string(),
                "lead.rigid.aero" | "follower.rigid.aero" => {
                    "[lead.rigid.aero] and [follower.rigid.aero]".to_string()
                }
                "structure.quad" | "structure.object" | "applied_force" | "force_history" => {
                    format!("[[{table}]]")
                }
                "lead.path" | "follower.path" => "[lead.path] and [follower.path]".to_string(),
                "environment.wind_table" | "environment.gust" => {
                    "[[environment.wind_table]] and [[environment.gust]]".to_string()
                }
                t => format!("[{t}]"),
            };
            let text = section(&title);
            for k in keys.iter().filter(nested) {
                assert!(
                    text.contains(&format!("| `{}` |", k.name)),
                    "docs/scenario.md: [{table}] {} is not documented",
                    k.name
                );
            }
        }
    }

    #[test]
    fn every_table_key_is_a_table_of_the_schema() {
        for k in ROOT.iter().filter(|k| k.kind == Kind::Table) {
            assert!(table_keys(k.name).is_some(), "{}", k.name);
        }
        for (_, keys) in TABLES.iter().chain([&("", ROOT)]) {
            for k in keys.iter() {
                if let Kind::TableArray(t) = k.kind {
                    assert!(table_keys(t).is_some(), "{}", k.name);
                }
                if let Some(p) = k.partner {
                    assert!(keys.iter().any(|o| o.name == p), "{}", k.name);
                }
            }
        }
    }
}
