//! Conversion of a scenario document to the engine's [`SystemConfig`]
//! (values in the scenario's units to SI), and the mapping of the engine's
//! [`ConfigError`]s back to scenario keys.

use std::path::Path;

use toml_edit::{Item, Table};

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{
    unit_vector, AppliedForceConfig, AxialLaw, BodyConfig, CircuitConfig, Damping, Deployment,
    DipoleConfig, ElectrodynamicConfig, EndMotion, Environment, ForceTarget, GroundContactConfig,
    InitialConditions, InitialShape, QuadConfig, ReelConfig, RetrievalConfig, RetrievalLaw,
    SeveranceConfig, SkipRopeConfig, SolverConfig, SpaceConfig, SteadyStateConfig, TetherConfig,
    Vec3,
};
use tether_core::drag_table::DragTable;
use tether_core::integrator::MethodKind;
use tether_core::reel::ResistanceLaw;
use tether_core::units::STANDARD_GRAVITY_M_S2;
use tether_core::wind::{GustTable, WindProfile};
use tether_core::{ConfigError, Simulation, SystemConfig};

use super::engine_errors::{engine_problem, Info};
use super::errors::{At, ErrorKind, Problem};
use super::read::{self, Tab};
use super::schema;
use super::tables;
use super::units::{mass_from_weight_n, Quantity as Q, Units};

/// Placeholder spool radius, m, for `fully-deployed` scenarios without a
/// reel (the engine requires a radius but does not use the reel then).
const NO_REEL_RADIUS_M: f64 = 0.1;

/// A read and validated scenario document.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Built {
    /// The engine configuration, SI, validated.
    pub config: SystemConfig,
    /// `name` or the default.
    pub name: String,
    /// `description`, if any.
    pub description: Option<String>,
    /// `units`.
    pub units: Units,
    /// `simulation.output_rate`, Hz.
    pub output_rate_hz: f64,
    /// For error mapping.
    pub info: Info,
}

pub(super) struct Reader<'b> {
    pub(super) units: Units,
    pub(super) base_dir: &'b Path,
    pub(super) info: Info,
}

/// The keys of the schema table `name`.
pub(super) fn keys_of(name: &str) -> Vec<&'static str> {
    schema::table_keys(name)
        .unwrap_or_default()
        .iter()
        .map(|k| k.name)
        .collect()
}

fn table<'a>(root: &Tab<'a>, name: &str) -> Result<Tab<'a>, Problem> {
    let t = root.child(name)?;
    t.check_keys(&keys_of(name))?;
    Ok(t)
}

fn vec3(v: Vec<f64>) -> Vec3 {
    [v[0], v[1], v[2]]
}

impl Reader<'_> {
    /// A number in quantity `q` at `key`, converted to SI.
    pub(super) fn qty(&mut self, tab: &Tab, key: &str, q: Q) -> Result<Option<f64>, Problem> {
        let v = tab.number(key)?;
        if v.is_some() {
            self.info.labels.push((tab.key(key), q.unit(self.units)));
        }
        Ok(v.map(|x| x * q.to_si(self.units)))
    }

    fn required(&mut self, tab: &Tab, key: &str, q: Q) -> Result<f64, Problem> {
        self.qty(tab, key, q)?.ok_or_else(|| tab.missing(key, ""))
    }

    /// An array of `n` numbers in quantity `q`, converted to SI.
    pub(super) fn vector(
        &mut self,
        tab: &Tab,
        key: &str,
        n: usize,
        q: Q,
    ) -> Result<Option<Vec<f64>>, Problem> {
        let v = tab.numbers(key, n)?;
        if v.is_some() {
            self.info.labels.push((tab.key(key), q.unit(self.units)));
        }
        let f = q.to_si(self.units);
        Ok(v.map(|v| v.into_iter().map(|x| x * f).collect()))
    }

    /// An array of `n` points `[x, y, z]` in quantity `q`, converted to SI.
    fn points(
        &mut self,
        tab: &Tab,
        key: &str,
        n: (usize, usize),
        q: Q,
    ) -> Result<Option<Vec<Vec3>>, Problem> {
        let v = tab.points(key, n)?;
        if v.is_some() {
            self.info.labels.push((tab.key(key), q.unit(self.units)));
        }
        let f = q.to_si(self.units);
        Ok(v.map(|v| v.into_iter().map(|p| p.map(|x| x * f)).collect()))
    }

    /// At most one of two keys; `Some((true, v))` for the first.
    fn either(
        &mut self,
        tab: &Tab,
        a: (&str, Q),
        b: (&str, Q),
    ) -> Result<Option<(bool, f64)>, Problem> {
        match (tab.has(a.0), tab.has(b.0)) {
            (true, true) => Err(Problem::named(
                ErrorKind::Conflict,
                &tab.key(b.0),
                format!(
                    "give either `{}` or `{}` in [{}], not both",
                    a.0, b.0, tab.path
                ),
                At::Key(tab.key(b.0)),
            )),
            (true, false) => Ok(self.qty(tab, a.0, a.1)?.map(|v| (true, v))),
            (false, true) => Ok(self.qty(tab, b.0, b.1)?.map(|v| (false, v))),
            (false, false) => Ok(None),
        }
    }

    fn neither(tab: &Tab, a: &str, b: &str) -> Problem {
        let mut p = tab.missing(a, "");
        p.message = format!(
            "missing: give exactly one of `{a}` or `{b}` {}",
            if tab.table.is_some() {
                format!("in [{}]", tab.path)
            } else {
                format!("(the scenario has no [{}] table)", tab.path)
            }
        );
        p
    }

    fn alias(&mut self, engine: &str, scenario: String) {
        self.info.aliases.push((engine.to_string(), scenario));
    }

    pub(super) fn warn_unused(&mut self, tab: &Tab, key: &str, why: &str) {
        if tab.has(key) {
            self.info
                .warnings
                .push(format!("{} is ignored: {why}", tab.key(key)));
        }
    }

    /// A mass given as `mass` or `weight` (standard gravity).
    fn mass(&mut self, tab: &Tab) -> Result<Option<f64>, Problem> {
        Ok(
            match self.either(tab, ("mass", Q::Mass), ("weight", Q::Force))? {
                None => None,
                Some((true, m)) => Some(m),
                Some((false, w)) => {
                    self.alias(&tab.key("mass"), tab.key("weight"));
                    Some(mass_from_weight_n(w))
                }
            },
        )
    }

    fn body(
        &mut self,
        root: &Tab,
        name: &str,
        default_drag: Option<&DragTable>,
    ) -> Result<Body, Problem> {
        let t = table(root, name)?;
        let mass_kg = self
            .mass(&t)?
            .ok_or_else(|| Self::neither(&t, "mass", "weight"))?;
        let reference_area_m2 = self.required(&t, "area", Q::Area)?;
        let drag_ratio = t.number("drag_ratio")?.unwrap_or(1.0);
        let drag = tables::drag(&t, &t.key("drag"), self.base_dir, &mut self.info.csv)?;
        let drag = match (drag, default_drag) {
            (Some(d), _) => d,
            (None, Some(d)) => d.clone(),
            (None, None) => DragTable::generic_low_drag_bomb(),
        };
        let motion_name = t.choice("motion", &["free", "fixed", "prescribed", "path"], "free")?;
        let velocity = self.vector(&t, "velocity", 3, Q::Speed)?.map(vec3);
        let motion = match motion_name {
            "prescribed" => EndMotion::PrescribedVelocity {
                velocity_m_s: velocity.ok_or_else(|| {
                    t.missing("velocity", " (required when motion = \"prescribed\")")
                })?,
            },
            "fixed" => EndMotion::Fixed,
            "path" => EndMotion::Path {
                path: self.path(&t)?,
            },
            _ => EndMotion::Free,
        };
        if motion_name != "path" && t.has("path") {
            self.warn_unused(&t, "path", "only used with motion = \"path\"");
        }
        let rigid = super::rigid::rigid(&t, self.units, self.base_dir, &mut self.info)?;
        Ok(Body {
            config: BodyConfig {
                mass_kg,
                reference_area_m2,
                drag,
                drag_ratio,
                motion,
                rigid,
            },
            velocity,
            tab_has_velocity: t.has("velocity"),
            motion: motion_name,
        })
    }
}

struct Body {
    config: BodyConfig,
    velocity: Option<Vec3>,
    tab_has_velocity: bool,
    motion: &'static str,
}

/// The `units` of a document (SI when absent or invalid).
pub(crate) fn units_of(doc: &Table) -> Units {
    doc.get("units")
        .and_then(Item::as_str)
        .and_then(Units::parse)
        .unwrap_or(Units::Si)
}

/// Reads and validates a scenario document. `default_name` is the name
/// when the document has no `name`; CSV tables are read relative to
/// `base_dir`.
pub(crate) fn build(doc: &Table, default_name: &str, base_dir: &Path) -> Result<Built, Problem> {
    let root = Tab {
        path: String::new(),
        table: Some(doc),
    };
    let root_keys: Vec<&str> = schema::ROOT.iter().map(|k| k.name).collect();
    root.check_keys(&root_keys)?;
    let units = Units::parse(root.choice("units", &["si", "us"], "si")?).unwrap_or(Units::Si);
    let name = root.string("name")?.unwrap_or(default_name).to_string();
    let description = root.string("description")?.map(str::to_string);
    let mut r = Reader {
        units,
        base_dir,
        info: Info::default(),
    };

    // [simulation]
    let sim = table(&root, "simulation")?;
    let defaults = SolverConfig::default();
    let end_time_s = r
        .qty(&sim, "end_time", Q::Time)?
        .unwrap_or(defaults.end_time_s);
    let output_rate_hz = r
        .qty(&sim, "output_rate", Q::Frequency)?
        .unwrap_or(schema::DEFAULT_OUTPUT_RATE_HZ);
    if output_rate_hz <= 0.0 {
        let e = ConfigError::new(
            "simulation.output_rate",
            format!("{output_rate_hz} Hz"),
            "a sample rate > 0",
        );
        return Err(engine_problem(&e, doc, &r.info));
    }
    let solver = SolverConfig {
        end_time_s,
        rtol: sim.number("rtol")?.unwrap_or(defaults.rtol),
        atol: sim.number("atol")?.unwrap_or(defaults.atol),
        max_step_s: r.qty(&sim, "max_step", Q::Time)?,
        exit_min_length_fraction: sim
            .number("exit_min_length_fraction")?
            .unwrap_or(defaults.exit_min_length_fraction),
        max_steps: sim.whole("max_steps")?.unwrap_or(defaults.max_steps),
        method: {
            let names: Vec<&str> = MethodKind::NAMES.iter().map(|(n, _)| *n).collect();
            let key = if sim.has("method") && !sim.has("integrator") {
                "method"
            } else {
                "integrator"
            };
            let name = sim.choice(key, &names, defaults.method.as_str())?;
            MethodKind::from_name(name).unwrap_or(defaults.method)
        },
        controller_beta: sim
            .number("controller_beta")?
            .unwrap_or(defaults.controller_beta),
    };

    // [environment]
    let env = table(&root, "environment")?;
    let frame = match env.choice("frame", &["flat-earth", "orbital"], "flat-earth")? {
        "orbital" => tether_core::config::Frame::Orbital {
            mean_motion_rad_s: env.number("mean_motion")?.ok_or_else(|| {
                env.missing("mean_motion", " (required when frame = \"orbital\")")
            })?,
        },
        _ => {
            r.warn_unused(&env, "mean_motion", "only used when frame = \"orbital\"");
            tether_core::config::Frame::FlatEarth
        }
    };
    let flat = frame == tether_core::config::Frame::FlatEarth;
    let gravity_m_s2 = r
        .qty(&env, "gravity", Q::Acceleration)?
        .unwrap_or(STANDARD_GRAVITY_M_S2);
    let model = env.choice("atmosphere", &["us1976", "constant", "vacuum"], "us1976")?;
    let density = r.qty(&env, "density", Q::Density)?;
    let speed_of_sound = r.qty(&env, "speed_of_sound", Q::Speed)?;
    let atmosphere = match model {
        "constant" => {
            let why = " (required when atmosphere = \"constant\")";
            Atmosphere::Constant {
                density_kg_m3: density.ok_or_else(|| env.missing("density", why))?,
                speed_of_sound_m_s: speed_of_sound
                    .ok_or_else(|| env.missing("speed_of_sound", why))?,
            }
        }
        other => {
            let why = "only used when atmosphere = \"constant\"";
            r.warn_unused(&env, "density", why);
            r.warn_unused(&env, "speed_of_sound", why);
            if other == "vacuum" {
                Atmosphere::Vacuum
            } else {
                Atmosphere::Us1976
            }
        }
    };
    let wind_profile = match env.choice(
        "wind_profile",
        &["uniform", "power-law", "log", "table"],
        "uniform",
    )? {
        "power-law" => {
            let why = "only used when wind_profile = \"log\"";
            r.warn_unused(&env, "wind_roughness_length", why);
            WindProfile::PowerLaw {
                reference_altitude_m: r
                    .qty(&env, "wind_reference_altitude", Q::Length)?
                    .ok_or_else(|| {
                        env.missing(
                            "wind_reference_altitude",
                            " (required when wind_profile = \"power-law\")",
                        )
                    })?,
                exponent: r
                    .qty(&env, "wind_exponent", Q::Dimensionless)?
                    .unwrap_or(1.0 / 7.0),
            }
        }
        "log" => {
            let why = "only used when wind_profile = \"power-law\"";
            r.warn_unused(&env, "wind_exponent", why);
            WindProfile::Log {
                reference_altitude_m: r
                    .qty(&env, "wind_reference_altitude", Q::Length)?
                    .ok_or_else(|| {
                        env.missing(
                            "wind_reference_altitude",
                            " (required when wind_profile = \"log\")",
                        )
                    })?,
                roughness_length_m: r
                    .qty(&env, "wind_roughness_length", Q::Length)?
                    .unwrap_or(0.03),
            }
        }
        other => {
            let laws = "only used when wind_profile = \"power-law\" or \"log\"";
            r.warn_unused(&env, "wind_reference_altitude", laws);
            r.warn_unused(&env, "wind_exponent", laws);
            r.warn_unused(&env, "wind_roughness_length", laws);
            if other == "table" {
                let rows = env.tables("wind_table")?;
                if rows.is_empty() {
                    return Err(env.missing(
                        "wind_table",
                        " (required when wind_profile = \"table\": \
                         [{ altitude = …, wind = [x, y, z] }, …])",
                    ));
                }
                let (mut altitude_m, mut wind_m_s) = (Vec::new(), Vec::new());
                for row in rows {
                    row.check_keys(&keys_of("environment.wind_table"))?;
                    altitude_m.push(r.required(&row, "altitude", Q::Length)?);
                    wind_m_s.push(
                        r.vector(&row, "wind", 3, Q::Speed)?
                            .map(vec3)
                            .ok_or_else(|| row.missing("wind", " ([x, y, z])"))?,
                    );
                }
                WindProfile::Table {
                    altitude_m,
                    wind_m_s,
                }
            } else {
                r.warn_unused(
                    &env,
                    "wind_table",
                    "only used when wind_profile = \"table\"",
                );
                WindProfile::Uniform
            }
        }
    };
    let gust = {
        let rows = env.tables("gust")?;
        if rows.is_empty() {
            None
        } else {
            let (mut time_s, mut wind_m_s) = (Vec::new(), Vec::new());
            for row in rows {
                row.check_keys(&keys_of("environment.gust"))?;
                time_s.push(r.required(&row, "time", Q::Time)?);
                wind_m_s.push(
                    r.vector(&row, "wind", 3, Q::Speed)?
                        .map(vec3)
                        .ok_or_else(|| row.missing("wind", " ([x, y, z])"))?,
                );
            }
            Some(GustTable { time_s, wind_m_s })
        }
    };
    let ground_keys = [
        ("ground_frequency", Q::Frequency),
        ("ground_damping_ratio", Q::Dimensionless),
        ("ground_friction", Q::Dimensionless),
        ("ground_slip_speed", Q::Speed),
    ];
    let mut ground_values = [None; 4];
    for (v, (key, q)) in ground_values.iter_mut().zip(ground_keys) {
        *v = r.qty(&env, key, q)?;
    }
    let ground_contact = match env.choice("ground_contact", &["stop", "contact"], "stop")? {
        "contact" => {
            let d = GroundContactConfig::default();
            Some(GroundContactConfig {
                frequency_hz: ground_values[0].unwrap_or(d.frequency_hz),
                damping_ratio: ground_values[1].unwrap_or(d.damping_ratio),
                friction: ground_values[2].unwrap_or(d.friction),
                slip_speed_m_s: ground_values[3].unwrap_or(d.slip_speed_m_s),
            })
        }
        _ => {
            for (key, _) in ground_keys {
                r.warn_unused(&env, key, "only used with ground_contact = \"contact\"");
            }
            None
        }
    };
    let mut environment = Environment {
        frame,
        gravity_m_s2,
        atmosphere,
        wind_profile,
        gust,
        wind_m_s: r.vector(&env, "wind", 3, Q::Speed)?.map_or([0.0; 3], vec3),
        // The orbital frame has no ground plane.
        ground: env.boolean("ground")?.unwrap_or(flat),
        ground_contact,
        turbulence: None,
    };

    // [release]
    let rel = table(&root, "release")?;
    let altitude = r.required(&rel, "altitude", Q::Length)?;
    let position = r
        .vector(&rel, "position", 2, Q::Length)?
        .unwrap_or(vec![0.0, 0.0]);
    let release_velocity = r.vector(&rel, "velocity", 3, Q::Speed)?.map(vec3);
    let separation_time_s = r.qty(&rel, "separation_time", Q::Time)?.unwrap_or(0.0);

    // [lead], [follower]
    let lead = r.body(&root, "lead", None)?;
    let follower = r.body(&root, "follower", Some(&lead.config.drag))?;
    let lead_velocity = match lead.motion {
        "prescribed" => {
            let v = lead.velocity.unwrap_or([0.0; 3]);
            match release_velocity {
                Some(rv) if rv != v => {
                    return Err(Problem::value(
                        ErrorKind::Conflict,
                        "release.velocity",
                        "differs from lead.velocity: a prescribed lead starts at its prescribed \
                         velocity (give only lead.velocity)",
                    ))
                }
                Some(_) => {}
                None => r.alias("release.velocity", "lead.velocity".to_string()),
            }
            v
        }
        "path" => {
            let EndMotion::Path { path } = &lead.config.motion else {
                unreachable!("a path lead has a path")
            };
            let (v, _) = path.velocity_acceleration(0.0);
            match release_velocity {
                Some(rv) if rv != v => {
                    return Err(Problem::value(
                        ErrorKind::Conflict,
                        "release.velocity",
                        format!(
                            "differs from the lead path's velocity at t = 0, {v:?} m/s: a lead \
                             on a path starts with it (leave release.velocity out)"
                        ),
                    ))
                }
                _ => {}
            }
            if lead.tab_has_velocity {
                r.warn_unused(
                    &root.child("lead")?,
                    "velocity",
                    "not used with motion = \"path\"",
                );
            }
            v
        }
        motion => {
            if lead.tab_has_velocity {
                r.info.warnings.push(format!(
                    "lead.velocity is ignored: a {motion} lead starts with release.velocity \
                     (lead.velocity is the prescribed velocity of motion = \"prescribed\")"
                ));
            }
            let v = release_velocity.unwrap_or([0.0; 3]);
            if motion == "fixed" && v != [0.0; 3] {
                return Err(Problem::value(
                    ErrorKind::Conflict,
                    "release.velocity",
                    "a fixed lead stays where it is: release.velocity must be [0, 0, 0] (or absent)",
                ));
            }
            v
        }
    };
    let follower_velocity = match follower.motion {
        "fixed" => {
            if follower.tab_has_velocity {
                r.info.warnings.push(
                    "follower.velocity is ignored: a fixed follower stays at rest".to_string(),
                );
            }
            Some([0.0; 3])
        }
        "path" => {
            let EndMotion::Path { path } = &follower.config.motion else {
                unreachable!("a path follower has a path")
            };
            let (v, _) = path.velocity_acceleration(0.0);
            if follower.velocity.is_some_and(|fv| fv != v) {
                return Err(Problem::value(
                    ErrorKind::Conflict,
                    "follower.velocity",
                    format!(
                        "differs from the follower path's velocity at t = 0, {v:?} m/s (leave it out)"
                    ),
                ));
            }
            Some(v)
        }
        _ => follower.velocity,
    };

    // [tether]
    let t = table(&root, "tether")?;
    let length_m = r.required(&t, "length", Q::Length)?;
    let linear_density_kg_m = match r.either(
        &t,
        ("linear_density", Q::LinearDensity),
        ("linear_weight", Q::ForcePerLength),
    )? {
        Some((true, m)) => m,
        Some((false, w)) => {
            r.alias("tether.linear_density", "tether.linear_weight".to_string());
            mass_from_weight_n(w)
        }
        None => return Err(Reader::neither(&t, "linear_density", "linear_weight")),
    };
    let diameter_m = r.required(&t, "diameter", Q::Length)?;
    let law = t.choice("law", &["linear", "table", "viscoelastic"], "linear")?;
    let tension_table =
        tables::tension_table(&t, r.units, r.base_dir, &mut r.info.csv, &mut r.info.labels)?;
    let stiffening = r.qty(&t, "stiffening", Q::Dimensionless)?;
    let axial_law = match law {
        "table" => {
            let (strain, tension_n) = tension_table
                .ok_or_else(|| t.missing("tension_table", " (required when law = \"table\")"))?;
            AxialLaw::Table { strain, tension_n }
        }
        other => {
            if tension_table.is_some() {
                r.warn_unused(&t, "tension_table", "only used with law = \"table\"");
            }
            if other == "viscoelastic" {
                AxialLaw::Viscoelastic {
                    stiffening: stiffening.unwrap_or(0.0),
                }
            } else {
                AxialLaw::Linear
            }
        }
    };
    if law != "viscoelastic" {
        r.warn_unused(&t, "stiffening", "only used with law = \"viscoelastic\"");
    }
    let axial_stiffness_n = match &axial_law {
        // The table's steepest slope unless given.
        AxialLaw::Table { strain, tension_n } => match r.qty(&t, "stiffness", Q::Force)? {
            Some(ea) => ea,
            None => AxialLaw::table_max_slope_n(strain, tension_n),
        },
        _ => r.required(&t, "stiffness", Q::Force)?,
    };
    let damping = match r.either(
        &t,
        ("damping_ratio", Q::Dimensionless),
        ("damping_coefficient", Q::ForceTime),
    )? {
        None => Damping::Ratio { ratio: 0.30 },
        Some((true, ratio)) => Damping::Ratio { ratio },
        Some((false, coefficient_n_s)) => Damping::Viscous { coefficient_n_s },
    };
    let beads = t.whole("beads")?.unwrap_or(100);
    let tether = TetherConfig {
        length_m,
        linear_density_kg_m,
        diameter_m,
        axial_stiffness_n,
        damping,
        skin_friction_cd: t.number("skin_friction_coefficient")?.unwrap_or(0.007),
        flat_plate_cd: t.number("flat_plate_coefficient")?.unwrap_or(1.1),
        beads: usize::try_from(beads).unwrap_or(usize::MAX),
        axial_law,
        bending_stiffness_n_m2: r
            .qty(&t, "bending_stiffness", Q::BendingStiffness)?
            .unwrap_or(0.0),
        lead_tangent: r.vector(&t, "lead_tangent", 3, Q::Dimensionless)?.map(vec3),
        follower_tangent: r
            .vector(&t, "follower_tangent", 3, Q::Dimensionless)?
            .map(vec3),
    };

    // [deployment]
    let d = table(&root, "deployment")?;
    let method = d.choice(
        "method",
        &["pop-out", "all-out", "fully-deployed"],
        "pop-out",
    )?;
    let initial_line_out = r.qty(&d, "initial_line_out", Q::Length)?;
    let direction = r.vector(&d, "direction", 3, Q::Dimensionless)?.map(vec3);
    let (shape, span_m) = read_initial_shape(&mut r, &d, method == "fully-deployed")?;
    let deployment = match method {
        "all-out" => Deployment::AllOut {
            initial_line_out_m: initial_line_out.unwrap_or(0.0),
            direction,
        },
        "fully-deployed" => {
            r.warn_unused(
                &d,
                "initial_line_out",
                "only used with method = \"all-out\"",
            );
            Deployment::FullyDeployed { direction }
        }
        _ => {
            let why = "not used with method = \"pop-out\"";
            r.warn_unused(&d, "initial_line_out", why);
            r.warn_unused(&d, "direction", why);
            Deployment::PopOut
        }
    };

    // [reel]
    let reel = read_reel(&mut r, &root, method == "fully-deployed")?;

    // [steady_state]
    let ss = table(&root, "steady_state")?;
    let steady_state = SteadyStateConfig {
        relative_speed_band_m_s: r
            .qty(&ss, "band", Q::Speed)?
            .unwrap_or(SteadyStateConfig::default().relative_speed_band_m_s),
    };

    // The space-tether tables, and the skip rope of [deployment].
    let space = read_space(&mut r, &root, &d, tether.beads)?;
    // Inputs that vary (`inputs.rs`).
    environment.turbulence = r.turbulence(&env, altitude)?;
    let force_histories = r.force_histories(&root, tether.beads)?;

    let config = SystemConfig {
        lead: lead.config,
        follower: follower.config,
        tether,
        reel,
        deployment,
        initial: InitialConditions {
            lead_position_m: [position[0], position[1], altitude],
            lead_velocity_m_s: lead_velocity,
            follower_velocity_m_s: follower_velocity,
            separation_time_s,
            shape,
            span_m,
        },
        environment,
        solver,
        steady_state,
        space,
        force_histories,
    };
    config
        .validate()
        .map_err(|e| engine_problem(&e, doc, &r.info))?;
    Simulation::new(&config).map_err(|e| engine_problem(&e, doc, &r.info))?;
    check_output_size(end_time_s, output_rate_hz, config.tether.beads)
        .map_err(|e| engine_problem(&e, doc, &r.info))?;
    if let Some(w) = tolerance_warning(&config) {
        r.info.warnings.push(w);
    }
    Ok(Built {
        config,
        name,
        description,
        units,
        output_rate_hz,
        info: r.info,
    })
}

/// `deployment.initial_shape`, its solver settings and `deployment.span`
/// (fully deployed only; with another method they are warned about as
/// unused). Ranges are left to `SystemConfig::validate`.
fn read_initial_shape(
    r: &mut Reader,
    d: &Tab,
    fully: bool,
) -> Result<(InitialShape, Option<f64>), Problem> {
    let shape = d.choice("initial_shape", &["straight", "equilibrium"], "straight")?;
    let tolerance = d.number("equilibrium_tolerance")?;
    let iterations = d.whole("equilibrium_max_iterations")?;
    let span = r.qty(d, "span", Q::Length)?;
    if !fully {
        let why = "only used with method = \"fully-deployed\"";
        for key in [
            "initial_shape",
            "span",
            "equilibrium_tolerance",
            "equilibrium_max_iterations",
        ] {
            r.warn_unused(d, key, why);
        }
        return Ok((InitialShape::Straight, None));
    }
    if shape != "equilibrium" {
        let why = "only used with initial_shape = \"equilibrium\"";
        r.warn_unused(d, "equilibrium_tolerance", why);
        r.warn_unused(d, "equilibrium_max_iterations", why);
        return Ok((InitialShape::Straight, span));
    }
    Ok((
        InitialShape::Equilibrium {
            tolerance: tolerance.unwrap_or(InitialShape::DEFAULT_TOLERANCE),
            max_iterations: iterations
                .map(|i| u32::try_from(i).unwrap_or(u32::MAX))
                .unwrap_or(InitialShape::DEFAULT_MAX_ITERATIONS),
        },
        span,
    ))
}

/// The warning of tolerances too loose to resolve the line: the error
/// norm allows each position an error of `atol + rtol |x|`, which at the
/// release point (|x| up to the altitude) must stay below a tenth of an
/// element's length, or the elements' stretch — the line's tension — is
/// not resolved (the nominal drop at rtol = atol = 1e-3, 7.6 m against
/// 3.0 m elements: deployment load 3293 N against 218 N).
pub fn tolerance_warning(c: &SystemConfig) -> Option<String> {
    let scale = c
        .initial
        .lead_position_m
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let element = c.tether.length_m / (c.tether.beads + 1) as f64;
    let allowed = c.solver.atol + c.solver.rtol * scale;
    (allowed > 0.1 * element).then(|| {
        let rtol_max = (0.1 * element - c.solver.atol).max(0.0) / scale.max(f64::MIN_POSITIVE);
        format!(
            "simulation.rtol = {} and simulation.atol = {} allow a position error of {:.3} m \
             at the release point ({:.0} m from the origin), more than a tenth of an element's \
             length ({:.3} m): the elements' stretch is not resolved and line tensions (the \
             deployment load, peaks between steps) may be far off; use rtol ≤ {:.1e}",
            c.solver.rtol, c.solver.atol, allowed, scale, element, rtol_max
        )
    })
}

/// The most memory the samples of one run may need: 4 GiB
/// ([`check_output_size`]).
pub const MAX_SAMPLE_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// About how many bytes one output sample of a run with `beads` beads
/// takes: in memory, as Python's `tether.run` holds it (every array of the
/// result, with the copies made while building them), and about as much
/// as it adds to `timeseries.csv` and `run.mcap` on disk. 1536 bytes plus
/// 96 per element.
pub fn sample_bytes(beads: usize) -> f64 {
    3.0 * (512.0 + 32.0 * (beads as f64 + 1.0))
}

/// About how many bytes the node states add to one output sample of a run
/// with `beads` beads (`tether run --nodes`, Python's `tether.run(…,
/// nodes=True)`): 768 per element, an upper bound of what `nodes.csv`,
/// `elements.csv` and the MCAP topic `/nodes` take on disk (full-precision
/// numbers: about 270 + 95 + 280 bytes; the quickstart run measures about
/// 310 in all; the Python arrays take less).
pub fn node_sample_bytes(beads: usize) -> f64 {
    768.0 * (beads as f64 + 1.0)
}

/// [`check_output_size`] for a run that also records the node states:
/// samples of [`sample_bytes`] + [`node_sample_bytes`] each.
pub fn check_output_size_with_nodes(
    end_time_s: f64,
    output_rate_hz: f64,
    beads: usize,
) -> Result<(), ConfigError> {
    check_size(
        end_time_s,
        output_rate_hz,
        sample_bytes(beads) + node_sample_bytes(beads),
        " with the node states",
    )
}

/// The samples of a run: `end_time_s` × `output_rate_hz` + 1.
pub fn sample_count(end_time_s: f64, output_rate_hz: f64) -> f64 {
    (end_time_s.max(0.0) * output_rate_hz).floor() + 1.0
}

/// Checks, before a run, that its samples fit in [`MAX_SAMPLE_BYTES`]:
/// `end_time_s` × `output_rate_hz` samples of [`sample_bytes`] each. The
/// error names `simulation.output_rate`, its value, and the highest rate
/// that fits. The scenario applies it when it is built (so the `tether`
/// command and Python get it); a front end that overrides the rate (Python's
/// `tether.run(…, output_rate=…)`) calls it with its own rate.
pub fn check_output_size(
    end_time_s: f64,
    output_rate_hz: f64,
    beads: usize,
) -> Result<(), ConfigError> {
    check_size(end_time_s, output_rate_hz, sample_bytes(beads), "")
}

/// The check of [`check_output_size`] with `per` bytes a sample; `what`
/// qualifies the samples in the message.
fn check_size(
    end_time_s: f64,
    output_rate_hz: f64,
    per: f64,
    what: &str,
) -> Result<(), ConfigError> {
    let n = sample_count(end_time_s, output_rate_hz);
    if n * per <= MAX_SAMPLE_BYTES {
        return Ok(());
    }
    let max_rate = ((MAX_SAMPLE_BYTES / per - 1.0) / end_time_s.max(f64::MIN_POSITIVE)).max(0.0);
    Err(ConfigError::new(
        "simulation.output_rate",
        format!("{output_rate_hz} Hz"),
        format!(
            "at most {} Hz for this scenario: {end_time_s} s at {output_rate_hz} Hz is {n:.3e} \
             samples{what} of about {} each ({} in all), more than the {} that a run's samples may use",
            round_down_3(max_rate),
            crate::input::format_bytes(per as u64),
            crate::input::format_bytes((n * per).min(u64::MAX as f64) as u64),
            crate::input::format_bytes(MAX_SAMPLE_BYTES as u64)
        ),
    ))
}

/// A rate shown with 3 significant digits, rounded down (so the rate shown
/// fits).
fn round_down_3(x: f64) -> String {
    if x <= 0.0 || !x.is_finite() {
        return "0".into();
    }
    let scale = 10f64.powf(x.log10().floor() - 2.0);
    format!("{}", (x / scale).floor() * scale)
}

fn read_reel(r: &mut Reader, root: &Tab, fully_deployed: bool) -> Result<ReelConfig, Problem> {
    let t = table(root, "reel")?;
    let radius_m = match r.qty(&t, "radius", Q::Length)? {
        Some(v) => v,
        None if fully_deployed => NO_REEL_RADIUS_M,
        None => {
            return Err(t.missing(
                "radius",
                " (the reel's radius is required unless method = \"fully-deployed\")",
            ))
        }
    };
    let mass_kg = r.mass(&t)?.unwrap_or(0.0);
    let law = t.choice(
        "law",
        &["none", "line-out", "line-out-rate", "table"],
        "none",
    )?;
    let gains = match law {
        "line-out" => Some((Q::ForcePerLength, Q::Length)),
        "line-out-rate" => Some((Q::ForcePerSpeedSquared, Q::Speed)),
        _ => None,
    };
    let resistance = match gains {
        Some((q1, q2)) => {
            let why = format!(" (required when law = \"{law}\")");
            let r1 = r.qty(&t, "r1", q1)?.ok_or_else(|| t.missing("r1", &why))?;
            let r2 = r.qty(&t, "r2", q2)?.ok_or_else(|| t.missing("r2", &why))?;
            if law == "line-out" {
                ResistanceLaw::LineOut {
                    gain_n_per_m: r1,
                    threshold_m: r2,
                }
            } else {
                ResistanceLaw::LineOutRate {
                    gain_n_s2_per_m2: r1,
                    threshold_m_s: r2,
                }
            }
        }
        None => {
            let why =
                format!("only used with law = \"line-out\" or \"line-out-rate\" (law = \"{law}\")");
            // Still type-checked, so that a typo'd value is not silently kept.
            t.number("r1")?;
            t.number("r2")?;
            r.warn_unused(&t, "r1", &why);
            r.warn_unused(&t, "r2", &why);
            if law == "table" {
                tables::reel_table(&t, r.units, r.base_dir, &mut r.info.csv, &mut r.info.labels)?
                    .ok_or_else(|| t.missing("table", " (required when law = \"table\")"))?
            } else {
                r.warn_unused(&t, "table", "only used with law = \"table\"");
                r.warn_unused(&t, "table_against", "only used with law = \"table\"");
                ResistanceLaw::None
            }
        }
    };
    if law != "table" && law != "none" {
        r.warn_unused(&t, "table", "only used with law = \"table\"");
        r.warn_unused(&t, "table_against", "only used with law = \"table\"");
    }
    Ok(ReelConfig {
        radius_m,
        mass_kg,
        resistance,
        friction_n: r.qty(&t, "friction", Q::Force)?.unwrap_or(0.0),
    })
}

/// Reads `[electrodynamic]`: a given `current` or a circuit `resistance`
/// (the motional EMF), and the field: `field = "uniform"` (with
/// `magnetic_field`, `plasma_velocity`) or `"dipole"` (the tilted dipole
/// along the orbit). Keys of the other mode are ignored with a warning;
/// ranges are left to `ElectrodynamicConfig::validate`.
fn read_electrodynamic(r: &mut Reader, ed: &Tab) -> Result<ElectrodynamicConfig, Problem> {
    let (current_a, circuit) =
        match r.either(ed, ("current", Q::Current), ("resistance", Q::Resistance))? {
            None => return Err(Reader::neither(ed, "current", "resistance")),
            Some((true, i)) => {
                let why = "only used with a circuit `resistance` (the motional EMF)";
                r.warn_unused(ed, "contactor_voltage", why);
                r.warn_unused(ed, "contactor_resistance", why);
                (i, None)
            }
            Some((false, resistance_ohm)) => (
                0.0,
                Some(CircuitConfig {
                    resistance_ohm,
                    contactor_voltage_v: r.qty(ed, "contactor_voltage", Q::Voltage)?.unwrap_or(0.0),
                    contactor_resistance_ohm: r
                        .qty(ed, "contactor_resistance", Q::Resistance)?
                        .unwrap_or(0.0),
                }),
            ),
        };
    let dipole_keys = [
        "dipole_moment",
        "dipole_tilt",
        "dipole_longitude",
        "inclination",
        "ascending_node",
        "argument_of_latitude",
        "orbit_radius",
        "earth_rotation_rate",
        "plasma",
    ];
    let (magnetic_field_t, plasma_velocity_m_s, dipole) =
        match ed.choice("field", &["uniform", "dipole"], "uniform")? {
            "dipole" => {
                let why = "only used with field = \"uniform\"";
                r.warn_unused(ed, "magnetic_field", why);
                r.warn_unused(ed, "plasma_velocity", why);
                let d = DipoleConfig::default();
                let deg = |r: &mut Reader, key: &str, default_rad: f64| -> Result<f64, Problem> {
                    Ok(r.qty(ed, key, Q::AngleDeg)?
                        .map_or(default_rad, f64::to_radians))
                };
                let dipole = DipoleConfig {
                    moment_a_m2: r
                        .qty(ed, "dipole_moment", Q::MagneticMoment)?
                        .unwrap_or(d.moment_a_m2),
                    tilt_rad: deg(r, "dipole_tilt", d.tilt_rad)?,
                    pole_longitude_rad: deg(r, "dipole_longitude", d.pole_longitude_rad)?,
                    inclination_rad: r
                        .qty(ed, "inclination", Q::AngleDeg)?
                        .ok_or_else(|| {
                            ed.missing(
                                "inclination",
                                " (degrees; required with field = \"dipole\")",
                            )
                        })?
                        .to_radians(),
                    ascending_node_rad: deg(r, "ascending_node", d.ascending_node_rad)?,
                    argument_of_latitude_rad: deg(
                        r,
                        "argument_of_latitude",
                        d.argument_of_latitude_rad,
                    )?,
                    orbit_radius_m: r.qty(ed, "orbit_radius", Q::Length)?,
                    earth_rotation_rad_s: r
                        .qty(ed, "earth_rotation_rate", Q::AngularRate)?
                        .unwrap_or(d.earth_rotation_rad_s),
                    corotating_plasma: ed.choice(
                        "plasma",
                        &["corotating", "inertial"],
                        "corotating",
                    )? == "corotating",
                };
                ([0.0; 3], [0.0; 3], Some(dipole))
            }
            _ => {
                for k in dipole_keys {
                    r.warn_unused(ed, k, "only used with field = \"dipole\"");
                }
                let b = r
                    .vector(ed, "magnetic_field", 3, Q::MagneticField)?
                    .map(vec3)
                    .ok_or_else(|| ed.missing("magnetic_field", " ([Bx, By, Bz], T)"))?;
                let v = r
                    .vector(ed, "plasma_velocity", 3, Q::Speed)?
                    .map_or([0.0; 3], vec3);
                (b, v, None)
            }
        };
    Ok(ElectrodynamicConfig {
        current_a,
        magnetic_field_t,
        plasma_velocity_m_s,
        circuit,
        dipole,
    })
}

/// Reads the space-tether tables (`[[structure.quad]]`, `[electrodynamic]`,
/// `[[applied_force]]`, `[severance]`, `[retrieval]`) and the skip rope of
/// `[deployment]`. Ranges are left to `SpaceConfig::validate`, whose keys
/// are these tables' key paths.
fn read_space(
    r: &mut Reader,
    root: &Tab,
    deployment: &Tab,
    beads: usize,
) -> Result<SpaceConfig, Problem> {
    // [[structure.quad]]
    let structure = table(root, "structure")?;
    let mut quads = Vec::new();
    for (i, q) in structure.tables("quad")?.into_iter().enumerate() {
        q.check_keys(&keys_of("structure.quad"))?;
        let name = q
            .string("name")?
            .map_or_else(|| format!("quad {i}"), str::to_string);
        let corners = r.points(&q, "corners", (3, 4), Q::Length)?.ok_or_else(|| {
            q.missing(
                "corners",
                " (3 or 4 points [x, y, z] in order around the panel)",
            )
        })?;
        quads.push(QuadConfig {
            name,
            corners_m: corners,
            thickness_m: r.required(&q, "thickness", Q::Length)?,
            friction: q
                .number("friction")?
                .unwrap_or(schema::DEFAULT_QUAD_FRICTION),
            restitution: q
                .number("restitution")?
                .unwrap_or(schema::DEFAULT_QUAD_RESTITUTION),
        });
    }

    // [structure] mesh: panels from a mesh file, after the typed quads
    // (whose indices, `structure.quad[i]`, stay those of the file).
    quads.extend(super::mesh::structure_mesh(
        super::mesh::MeshContext {
            units: r.units,
            base_dir: r.base_dir,
            labels: &mut r.info.labels,
            warnings: &mut r.info.warnings,
        },
        &structure,
    )?);

    let entangled_wrap_turns = structure.number("entangled_wrap_turns")?;

    // [electrodynamic]
    let ed = table(root, "electrodynamic")?;
    let electrodynamic = match ed.table {
        None => None,
        Some(_) => Some(read_electrodynamic(r, &ed)?),
    };

    // [[applied_force]]
    let mut applied_forces = Vec::new();
    for f in root.tables("applied_force")? {
        f.check_keys(&keys_of("applied_force"))?;
        let target = force_target(&f, beads)?;
        let force_n = r
            .vector(&f, "force", 3, Q::Force)?
            .map(vec3)
            .ok_or_else(|| f.missing("force", " ([Fx, Fy, Fz])"))?;
        applied_forces.push(AppliedForceConfig {
            target,
            force_n,
            start_s: r.required(&f, "start", Q::Time)?,
            end_s: r.required(&f, "end", Q::Time)?,
        });
    }

    // [severance]
    let sv = table(root, "severance")?;
    let severance = match sv.table {
        None => None,
        Some(_) => {
            let element = sv
                .whole("element")?
                .map(|e| usize::try_from(e).unwrap_or(usize::MAX));
            let time_s = r.qty(&sv, "time", Q::Time)?;
            let breaking_load_n = r.qty(&sv, "breaking_load", Q::Force)?;
            let on_contact = sv.boolean("on_contact")?.unwrap_or(false);
            let proximity_m = r.qty(&sv, "proximity", Q::Length)?;
            let delay_s = r.qty(&sv, "delay", Q::Time)?.unwrap_or(0.0);
            let triggered = on_contact || proximity_m.is_some();
            if time_s.is_none() && breaking_load_n.is_none() && !triggered {
                let mut p = sv.missing("time", "");
                p.message = "missing: give `time` (when to cut), `breaking_load` (the tension \
                             at which the line breaks), `on_contact = true` or `proximity` (a \
                             distance from the structure) in [severance]"
                    .to_string();
                return Err(p);
            }
            if element.is_none() && (breaking_load_n.is_none() || triggered) {
                return Err(sv.missing(
                    "element",
                    " (the element to cut at `time`, on contact or proximity; without it \
                     give only a `breaking_load`, which lets whichever element first exceeds \
                     it break)",
                ));
            }
            if !triggered {
                r.warn_unused(&sv, "delay", "only used with on_contact or proximity");
            }
            Some(SeveranceConfig {
                element,
                time_s,
                breaking_load_n,
                on_contact,
                proximity_m,
                delay_s,
            })
        }
    };

    // [retrieval]
    let rt = table(root, "retrieval")?;
    let retrieval = match rt.table {
        None => None,
        Some(_) => {
            if !rt.has("law") {
                return Err(rt.missing("law", " (\"rate\" or \"torque\")"));
            }
            let law = rt.choice("law", &["rate", "torque"], "rate")?;
            let start_time_s = r.qty(&rt, "start_time", Q::Time)?.unwrap_or(0.0);
            let rate = r.qty(&rt, "rate", Q::Speed)?;
            let torque = r.qty(&rt, "torque", Q::Torque)?;
            let why = format!(" (required when law = \"{law}\")");
            let law = if law == "rate" {
                r.warn_unused(&rt, "torque", "only used with law = \"torque\"");
                RetrievalLaw::Rate {
                    rate_m_s: rate.ok_or_else(|| rt.missing("rate", &why))?,
                }
            } else {
                r.warn_unused(&rt, "rate", "only used with law = \"rate\"");
                RetrievalLaw::Torque {
                    torque_n_m: torque.ok_or_else(|| rt.missing("torque", &why))?,
                }
            };
            Some(RetrievalConfig {
                start_time_s,
                law,
                stop_line_out_m: r.qty(&rt, "stop_line_out", Q::Length)?.unwrap_or(0.0),
            })
        }
    };

    // [deployment] skip_rope_speed, skip_rope_direction
    let speed = r.qty(deployment, "skip_rope_speed", Q::Speed)?;
    let direction = r
        .vector(deployment, "skip_rope_direction", 3, Q::Dimensionless)?
        .map(vec3);
    let skip_rope = match (speed, direction) {
        (None, None) => None,
        (Some(speed_m_s), Some(d)) => Some(SkipRopeConfig {
            speed_m_s,
            // Normalised; a zero vector is left for validation to reject.
            direction: unit_vector(&d).map_or(d, |u| [u.x, u.y, u.z]),
        }),
        (Some(_), None) => {
            return Err(deployment.missing(
                "skip_rope_direction",
                " (required with skip_rope_speed: the direction of the motion)",
            ))
        }
        (None, Some(_)) => {
            return Err(deployment.missing(
                "skip_rope_speed",
                " (required with skip_rope_direction: the peak speed at mid-line)",
            ))
        }
    };

    Ok(SpaceConfig {
        quads,
        electrodynamic,
        applied_forces,
        severance,
        retrieval,
        skip_rope,
        entangled_wrap_turns,
        contact: Default::default(),
    })
}

/// The `target` of an applied force: `"lead"`, `"follower"` or `"bead N"`
/// (the range of N is checked by the engine's validation).
pub(super) fn force_target(f: &Tab, beads: usize) -> Result<ForceTarget, Problem> {
    let key = f.key("target");
    let Some(item) = f.get("target") else {
        return Err(f.missing(
            "target",
            &format!(" (\"lead\", \"follower\" or \"bead N\" with N from 1 to {beads})"),
        ));
    };
    let s = read::string(item, &key)?;
    match s {
        "lead" => return Ok(ForceTarget::Lead),
        "follower" => return Ok(ForceTarget::Follower),
        _ => {}
    }
    if let Some(n) = s
        .strip_prefix("bead ")
        .and_then(|n| n.trim().parse::<usize>().ok())
    {
        return Ok(ForceTarget::Bead(n));
    }
    let hint = schema::suggest(s, ["lead", "follower"])
        .map(|c| format!(" (did you mean \"{c}\"?)"))
        .unwrap_or_default();
    Err(Problem::value(
        ErrorKind::Invalid,
        &key,
        format!(
            "expected \"lead\", \"follower\" or \"bead N\" with N from 1 to {beads}, found {}{hint}",
            read::describe(item)
        ),
    ))
}
