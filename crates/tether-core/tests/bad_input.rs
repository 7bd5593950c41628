//! Bad input: every invalid parameter is refused by `Simulation::new` with a
//! typed [`ConfigError`] that names the parameter by its scenario key and
//! shows the offending value — never a panic, never a run that produces NaN.
//!
//! Each case starts from the (valid) nominal configuration and breaks one
//! field.

use std::panic::{catch_unwind, AssertUnwindSafe};

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Damping, Deployment, EndMotion};
use tether_core::drag_table::DragTable;
use tether_core::reel::ResistanceLaw;
use tether_core::table::Table1D;
use tether_core::{ConfigError, SimError, Simulation, SystemConfig};

type Edit = Box<dyn Fn(&mut SystemConfig)>;

/// (what, edit, expected key, text the value must contain)
fn cases() -> Vec<(&'static str, Edit, &'static str, &'static str)> {
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    vec![
        // Bodies.
        (
            "zero lead mass",
            Box::new(|c| c.lead.mass_kg = 0.0),
            "lead.mass",
            "0",
        ),
        (
            "negative follower mass",
            Box::new(|c| c.follower.mass_kg = -1.0),
            "follower.mass",
            "-1",
        ),
        (
            "NaN lead mass",
            Box::new(move |c| c.lead.mass_kg = nan),
            "lead.mass",
            "NaN",
        ),
        (
            "infinite follower mass",
            Box::new(move |c| c.follower.mass_kg = inf),
            "follower.mass",
            "inf",
        ),
        (
            "negative lead area",
            Box::new(|c| c.lead.reference_area_m2 = -0.1),
            "lead.area",
            "-0.1",
        ),
        (
            "negative follower area",
            Box::new(|c| c.follower.reference_area_m2 = -2.0),
            "follower.area",
            "-2",
        ),
        (
            "negative drag ratio",
            Box::new(|c| c.follower.drag_ratio = -2.0),
            "follower.drag_ratio",
            "-2",
        ),
        (
            "zero drag ratio",
            Box::new(|c| c.lead.drag_ratio = 0.0),
            "lead.drag_ratio",
            "0",
        ),
        (
            "NaN drag ratio",
            Box::new(move |c| c.lead.drag_ratio = nan),
            "lead.drag_ratio",
            "NaN",
        ),
        (
            "drag ratio overflowing the table",
            Box::new(|c| {
                c.lead.drag = DragTable::new(vec![0.0], vec![10.0]).unwrap();
                c.lead.drag_ratio = 1e308;
            }),
            "lead.drag_ratio",
            "1",
        ),
        (
            "NaN prescribed velocity",
            Box::new(move |c| {
                c.lead.motion = EndMotion::PrescribedVelocity {
                    velocity_m_s: [1.0, nan, 0.0],
                }
            }),
            "lead.velocity[1]",
            "NaN",
        ),
        // Tether.
        (
            "zero tether length",
            Box::new(|c| c.tether.length_m = 0.0),
            "tether.length",
            "0",
        ),
        (
            "negative tether length",
            Box::new(|c| c.tether.length_m = -5.0),
            "tether.length",
            "-5",
        ),
        (
            "NaN tether length",
            Box::new(move |c| c.tether.length_m = nan),
            "tether.length",
            "NaN",
        ),
        (
            "zero line density",
            Box::new(|c| c.tether.linear_density_kg_m = 0.0),
            "tether.linear_density",
            "0",
        ),
        (
            "negative diameter",
            Box::new(|c| c.tether.diameter_m = -0.001),
            "tether.diameter",
            "-0.001",
        ),
        (
            "zero stiffness",
            Box::new(|c| c.tether.axial_stiffness_n = 0.0),
            "tether.stiffness",
            "0",
        ),
        (
            "negative stiffness",
            Box::new(|c| c.tether.axial_stiffness_n = -1e5),
            "tether.stiffness",
            "-100000",
        ),
        (
            "NaN stiffness",
            Box::new(move |c| c.tether.axial_stiffness_n = nan),
            "tether.stiffness",
            "NaN",
        ),
        (
            "negative damping ratio",
            Box::new(|c| c.tether.damping = Damping::Ratio { ratio: -0.3 }),
            "tether.damping_ratio",
            "-0.3",
        ),
        (
            "NaN damping ratio",
            Box::new(move |c| c.tether.damping = Damping::Ratio { ratio: nan }),
            "tether.damping_ratio",
            "NaN",
        ),
        (
            "negative viscous damping",
            Box::new(|c| {
                c.tether.damping = Damping::Viscous {
                    coefficient_n_s: -1.0,
                }
            }),
            "tether.damping_coefficient",
            "-1",
        ),
        (
            "negative skin friction",
            Box::new(|c| c.tether.skin_friction_cd = -0.007),
            "tether.skin_friction_coefficient",
            "-0.007",
        ),
        (
            "negative flat plate",
            Box::new(|c| c.tether.flat_plate_cd = -1.1),
            "tether.flat_plate_coefficient",
            "-1.1",
        ),
        (
            "zero beads",
            Box::new(|c| c.tether.beads = 0),
            "tether.beads",
            "0",
        ),
        (
            "too many beads",
            Box::new(|c| c.tether.beads = 100_001),
            "tether.beads",
            "100001",
        ),
        // Reel.
        (
            "zero reel radius",
            Box::new(|c| c.reel.radius_m = 0.0),
            "reel.radius",
            "0",
        ),
        (
            "negative reel radius",
            Box::new(|c| c.reel.radius_m = -0.07),
            "reel.radius",
            "-0.07",
        ),
        (
            "negative reel mass",
            Box::new(|c| c.reel.mass_kg = -1.0),
            "reel.mass",
            "-1",
        ),
        (
            "negative friction",
            Box::new(|c| c.reel.friction_n = -3.0),
            "reel.friction",
            "-3",
        ),
        (
            "negative rate-law gain",
            Box::new(|c| {
                c.reel.resistance = ResistanceLaw::LineOutRate {
                    gain_n_s2_per_m2: -1.0,
                    threshold_m_s: 13.0,
                }
            }),
            "reel.r1",
            "-1",
        ),
        (
            "NaN line-out threshold",
            Box::new(move |c| {
                c.reel.resistance = ResistanceLaw::LineOut {
                    gain_n_per_m: 3.7,
                    threshold_m: nan,
                }
            }),
            "reel.r2",
            "NaN",
        ),
        (
            "negative tabulated resistance",
            Box::new(|c| {
                c.reel.resistance = ResistanceLaw::TableRate {
                    table: Table1D::new(vec![0.0, 10.0], vec![0.0, -5.0], "x", "y").unwrap(),
                }
            }),
            "reel.table.resistance[1]",
            "-5",
        ),
        // Deployment.
        (
            "initial line out equal to the length",
            Box::new(|c| {
                c.deployment = Deployment::AllOut {
                    initial_line_out_m: c.tether.length_m,
                    direction: None,
                }
            }),
            "deployment.initial_line_out",
            "304.8",
        ),
        (
            "initial line out beyond the length",
            Box::new(|c| {
                c.deployment = Deployment::AllOut {
                    initial_line_out_m: 1e4,
                    direction: None,
                }
            }),
            "deployment.initial_line_out",
            "10000",
        ),
        (
            "negative initial line out",
            Box::new(|c| {
                c.deployment = Deployment::AllOut {
                    initial_line_out_m: -1.0,
                    direction: None,
                }
            }),
            "deployment.initial_line_out",
            "-1",
        ),
        (
            "NaN initial line out",
            Box::new(move |c| {
                c.deployment = Deployment::AllOut {
                    initial_line_out_m: nan,
                    direction: None,
                }
            }),
            "deployment.initial_line_out",
            "NaN",
        ),
        (
            "zero fully-deployed direction",
            Box::new(|c| {
                c.deployment = Deployment::FullyDeployed {
                    direction: Some([0.0; 3]),
                }
            }),
            "deployment.direction",
            "0",
        ),
        (
            "zero all-out direction",
            Box::new(|c| {
                c.deployment = Deployment::AllOut {
                    initial_line_out_m: 10.0,
                    direction: Some([0.0; 3]),
                }
            }),
            "deployment.direction",
            "0",
        ),
        (
            "NaN direction",
            Box::new(move |c| {
                c.deployment = Deployment::FullyDeployed {
                    direction: Some([nan, 0.0, -1.0]),
                }
            }),
            "deployment.direction[0]",
            "NaN",
        ),
        (
            "fully deployed line underground",
            Box::new(|c| {
                // 100 m up, 304.8 m of line straight down.
                c.initial.lead_position_m = [0.0, 0.0, 100.0];
                c.deployment = Deployment::FullyDeployed {
                    direction: Some([0.0, 0.0, -1.0]),
                }
            }),
            "deployment.direction",
            "-1",
        ),
        (
            "all-out line underground",
            Box::new(|c| {
                c.initial.lead_position_m = [0.0, 0.0, 10.0];
                c.deployment = Deployment::AllOut {
                    initial_line_out_m: 50.0,
                    direction: Some([0.3, 0.0, -1.0]),
                }
            }),
            "deployment.direction",
            "",
        ),
        // Initial conditions.
        (
            "NaN release altitude",
            Box::new(move |c| c.initial.lead_position_m[2] = nan),
            "release.position[2]",
            "NaN",
        ),
        (
            "release below ground",
            Box::new(|c| c.initial.lead_position_m[2] = -1.0),
            "release.altitude",
            "-1",
        ),
        (
            "NaN lead velocity",
            Box::new(move |c| c.initial.lead_velocity_m_s[0] = nan),
            "release.velocity[0]",
            "NaN",
        ),
        (
            "infinite lead velocity",
            Box::new(move |c| c.initial.lead_velocity_m_s[2] = -inf),
            "release.velocity[2]",
            "inf",
        ),
        (
            "NaN follower velocity",
            Box::new(move |c| c.initial.follower_velocity_m_s = Some([0.0, nan, 0.0])),
            "follower.initial_velocity[1]",
            "NaN",
        ),
        (
            "negative separation time",
            Box::new(|c| c.initial.separation_time_s = -1.0),
            "release.separation_time",
            "-1",
        ),
        (
            "NaN separation time",
            Box::new(move |c| c.initial.separation_time_s = nan),
            "release.separation_time",
            "NaN",
        ),
        // Environment.
        (
            "negative gravity",
            Box::new(|c| c.environment.gravity_m_s2 = -9.8),
            "environment.gravity",
            "-9.8",
        ),
        (
            "NaN gravity",
            Box::new(move |c| c.environment.gravity_m_s2 = nan),
            "environment.gravity",
            "NaN",
        ),
        (
            "NaN wind",
            Box::new(move |c| c.environment.wind_m_s[1] = nan),
            "environment.wind[1]",
            "NaN",
        ),
        (
            "negative constant density",
            Box::new(|c| {
                c.environment.atmosphere = Atmosphere::Constant {
                    density_kg_m3: -1.0,
                    speed_of_sound_m_s: 340.0,
                }
            }),
            "atmosphere.density",
            "-1",
        ),
        (
            "zero speed of sound",
            Box::new(|c| {
                c.environment.atmosphere = Atmosphere::Constant {
                    density_kg_m3: 1.2,
                    speed_of_sound_m_s: 0.0,
                }
            }),
            "atmosphere.speed_of_sound",
            "0",
        ),
        // Solver.
        (
            "zero end time",
            Box::new(|c| c.solver.end_time_s = 0.0),
            "simulation.end_time",
            "0",
        ),
        (
            "negative end time",
            Box::new(|c| c.solver.end_time_s = -45.0),
            "simulation.end_time",
            "-45",
        ),
        (
            "NaN end time",
            Box::new(move |c| c.solver.end_time_s = nan),
            "simulation.end_time",
            "NaN",
        ),
        (
            "infinite end time",
            Box::new(move |c| c.solver.end_time_s = inf),
            "simulation.end_time",
            "inf",
        ),
        (
            "zero rtol",
            Box::new(|c| c.solver.rtol = 0.0),
            "simulation.rtol",
            "0",
        ),
        (
            "negative rtol",
            Box::new(|c| c.solver.rtol = -1e-6),
            "simulation.rtol",
            "-0.000001",
        ),
        (
            "rtol below 1e-14",
            Box::new(|c| c.solver.rtol = 1e-16),
            "simulation.rtol",
            "0.0000000000000001",
        ),
        (
            "NaN rtol",
            Box::new(move |c| c.solver.rtol = nan),
            "simulation.rtol",
            "NaN",
        ),
        (
            "zero atol",
            Box::new(|c| c.solver.atol = 0.0),
            "simulation.atol",
            "0",
        ),
        (
            "negative atol",
            Box::new(|c| c.solver.atol = -1e-6),
            "simulation.atol",
            "-0.000001",
        ),
        (
            "NaN atol",
            Box::new(move |c| c.solver.atol = nan),
            "simulation.atol",
            "NaN",
        ),
        (
            "zero max step",
            Box::new(|c| c.solver.max_step_s = Some(0.0)),
            "simulation.max_step",
            "0",
        ),
        (
            "NaN max step",
            Box::new(move |c| c.solver.max_step_s = Some(nan)),
            "simulation.max_step",
            "NaN",
        ),
        (
            "zero exit fraction",
            Box::new(|c| c.solver.exit_min_length_fraction = 0.0),
            "simulation.exit_min_length_fraction",
            "0",
        ),
        (
            "exit fraction 0.5",
            Box::new(|c| c.solver.exit_min_length_fraction = 0.5),
            "simulation.exit_min_length_fraction",
            "0.5",
        ),
        (
            "negative exit fraction",
            Box::new(|c| c.solver.exit_min_length_fraction = -0.1),
            "simulation.exit_min_length_fraction",
            "-0.1",
        ),
        (
            "NaN exit fraction",
            Box::new(move |c| c.solver.exit_min_length_fraction = nan),
            "simulation.exit_min_length_fraction",
            "NaN",
        ),
        (
            "zero max steps",
            Box::new(|c| c.solver.max_steps = 0),
            "simulation.max_steps",
            "0",
        ),
        (
            "zero steady-state band",
            Box::new(|c| c.steady_state.relative_speed_band_m_s = 0.0),
            "steady_state.band",
            "0",
        ),
    ]
}

/// `Simulation::new` on `c`, turning a panic into a test failure that names
/// the case.
fn build(what: &str, c: &SystemConfig) -> Result<Simulation, ConfigError> {
    catch_unwind(AssertUnwindSafe(|| Simulation::new(c)))
        .unwrap_or_else(|_| panic!("{what}: Simulation::new panicked"))
}

#[test]
fn every_invalid_parameter_is_a_named_config_error() {
    let mut failures = Vec::new();
    let all = cases();
    for (what, edit, key, value) in &all {
        let mut c = SystemConfig::frost1999_nominal();
        edit(&mut c);
        match build(what, &c) {
            Ok(_) => failures.push(format!("{what}: accepted")),
            Err(e) => {
                let text = e.to_string();
                if e.key != *key {
                    failures.push(format!(
                        "{what}: key {:?}, expected {key:?} ({text})",
                        e.key
                    ));
                } else if !e.value.contains(value) {
                    failures.push(format!(
                        "{what}: value {:?} does not show {value:?}",
                        e.value
                    ));
                } else if !text.contains(key) || !text.contains(&e.value) || e.expected.is_empty() {
                    failures.push(format!(
                        "{what}: message {text:?} lacks key, value or expectation"
                    ));
                }
                // The same error through validate(), where it comes from.
                if let Err(v) = c.validate() {
                    if v.key != e.key
                        && !key.starts_with("deployment.direction")
                        && !key.ends_with("drag_ratio")
                    {
                        failures.push(format!("{what}: validate() names {:?}", v.key));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases wrong:\n{}",
        failures.len(),
        all.len(),
        failures.join("\n")
    );
    println!(
        "{} invalid configurations refused with the right key",
        all.len()
    );
}

/// The nominal configuration and the edge values just inside every range are
/// accepted (so the checks above are not refusing everything).
#[test]
fn boundary_values_are_accepted() {
    let edits: Vec<(&str, Edit)> = vec![
        ("nominal", Box::new(|_| {})),
        ("zero area", Box::new(|c| c.lead.reference_area_m2 = 0.0)),
        ("zero diameter", Box::new(|c| c.tether.diameter_m = 0.0)),
        ("one bead", Box::new(|c| c.tether.beads = 1)),
        ("rtol 1e-14", Box::new(|c| c.solver.rtol = 1e-14)),
        ("rtol 1", Box::new(|c| c.solver.rtol = 1.0)),
        (
            "exit fraction 0.49",
            Box::new(|c| c.solver.exit_min_length_fraction = 0.49),
        ),
        (
            "zero gravity",
            Box::new(|c| c.environment.gravity_m_s2 = 0.0),
        ),
        (
            "zero damping",
            Box::new(|c| c.tether.damping = Damping::Ratio { ratio: 0.0 }),
        ),
        (
            "line out just under the length",
            Box::new(|c| {
                c.deployment = Deployment::AllOut {
                    initial_line_out_m: c.tether.length_m * (1.0 - 1e-12),
                    direction: None,
                }
            }),
        ),
        (
            "underground line without ground",
            Box::new(|c| {
                c.environment.ground = false;
                c.initial.lead_position_m = [0.0, 0.0, 100.0];
                c.deployment = Deployment::FullyDeployed {
                    direction: Some([0.0, 0.0, -1.0]),
                }
            }),
        ),
        (
            "release at ground level",
            Box::new(|c| c.initial.lead_position_m[2] = 0.0),
        ),
    ];
    for (what, edit) in edits {
        let mut c = SystemConfig::frost1999_nominal();
        edit(&mut c);
        if let Err(e) = build(what, &c) {
            panic!("{what}: refused: {e}");
        }
    }
}

/// Drag tables: unsorted, repeated, negative or non-finite Mach numbers,
/// negative or non-finite drag coefficients, mismatched lengths and empty
/// tables are refused by `DragTable::new`, naming the entry.
#[test]
fn bad_drag_tables_are_named_config_errors() {
    let nan = f64::NAN;
    let cases: Vec<(Vec<f64>, Vec<f64>, &str)> = vec![
        (vec![0.0, 1.0, 0.5], vec![0.2, 0.3, 0.4], "mach[2]"),
        (vec![0.0, 1.0, 1.0], vec![0.2, 0.3, 0.4], "mach[2]"),
        (vec![-0.1, 1.0], vec![0.2, 0.3], "mach[0]"),
        (vec![0.0, nan], vec![0.2, 0.3], "mach[1]"),
        (vec![0.0, f64::INFINITY], vec![0.2, 0.3], "mach[1]"),
        (vec![0.0, 1.0], vec![0.2, nan], "cd[1]"),
        (vec![0.0, 1.0], vec![f64::NEG_INFINITY, 0.2], "cd[0]"),
        (vec![0.0, 1.0], vec![0.2, -0.1], "cd[1]"),
        (vec![0.0, 1.0], vec![0.2], "cd"),
        (vec![], vec![], "mach"),
    ];
    for (mach, cd, key) in cases {
        let what = format!("mach {mach:?} cd {cd:?}");
        let r = catch_unwind(|| DragTable::new(mach, cd))
            .unwrap_or_else(|_| panic!("{what}: panicked"));
        let e = r.expect_err(&what);
        assert_eq!(e.key, key, "{what}: {e}");
        assert!(e.to_string().contains(key), "{what}: {e}");
    }
}

/// A scenario cannot smuggle an invalid table past the checks by
/// deserialisation: the serialised nominal case with its lead's Mach column
/// made non-increasing fails to load, and the error names the entry.
#[test]
fn deserialised_bad_drag_table_is_refused() {
    let c = SystemConfig::frost1999_nominal();
    let mut v = serde_json::to_value(&c).unwrap();
    let mach = v["lead"]["drag"]["mach"]
        .as_array_mut()
        .expect("drag serialises as {mach, cd}");
    assert!(mach.len() >= 3);
    mach[2] = serde_json::json!(-1.0);
    let err = serde_json::from_value::<SystemConfig>(v).expect_err("unsorted Mach column accepted");
    assert!(err.to_string().contains("mach[2]"), "{err}");
    // Round trip of the valid one works.
    let back: SystemConfig = serde_json::from_value(serde_json::to_value(&c).unwrap()).unwrap();
    assert_eq!(back, c);
}

/// A run-time option: a non-positive or NaN output rate is a named error
/// from `run_recorded`, not a panic or an endless loop.
#[test]
fn bad_output_rate_is_a_named_error() {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 2;
    c.solver.end_time_s = 0.1;
    let sim = Simulation::new(&c).unwrap();
    for rate in [0.0, -10.0, f64::NAN, f64::INFINITY] {
        match sim.run_recorded(rate) {
            Err(SimError::Config(e)) => assert_eq!(e.key, "simulation.output_rate", "{e}"),
            other => panic!("rate {rate}: {other:?}"),
        }
    }
}

/// A finite direction vector is a direction whatever its magnitude: a huge
/// one must either be refused or normalised properly (follower at distance
/// L from the lead), never silently collapse the line to a point.
#[test]
fn huge_direction_vector_is_normalised_or_refused() {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 2;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([-1e200, 0.0, 0.0]),
    };
    if let Ok(sim) = build("huge direction", &c) {
        let y = sim.initial_state();
        let n = sim.params().chain.elements;
        let d = ((y[6 * n] - y[0]).powi(2)
            + (y[6 * n + 1] - y[1]).powi(2)
            + (y[6 * n + 2] - y[2]).powi(2))
        .sqrt();
        let l = c.tether.length_m;
        assert!(
            (d - l).abs() < 1e-9 * l,
            "follower {d} m from the lead, expected {l}"
        );
    }
}
