//! Scenario files with the space-tether tables: `[[structure.quad]]`,
//! `[electrodynamic]`, `[[applied_force]]`, `[severance]`, `[retrieval]`
//! and the skip rope of `[deployment]`. Parsing, unit conversion, defaults,
//! `--set` into arrays of tables, the resolved document, and the errors (key,
//! line and column) of bad input. Nothing here runs a simulation.

use std::path::Path;
use std::process::Command;

use tether_app::scenario::{ErrorKind, Scenario, ScenarioError};
use tether_core::config::{
    AppliedForceConfig, ElectrodynamicConfig, ForceTarget, QuadConfig, RetrievalConfig,
    RetrievalLaw, SeveranceConfig, SkipRopeConfig, SpaceConfig,
};
use tether_core::units::{FOOT_M, POUND_FORCE_N};

/// An orbital scenario (Hill frame, vacuum, the station as a fixed lead, a
/// fully deployed line hanging 100 length units below it) without space
/// tables. `UNITS` is replaced by the unit system.
const ORBITAL: &str = r#"name = "space"
units = "UNITS"

[simulation]
end_time = 20

[environment]
frame = "orbital"
mean_motion = 0.00113
atmosphere = "vacuum"

[release]
altitude = 0

[lead]
mass = 400000
area = 0
motion = "fixed"

[follower]
mass = 50
area = 0

[tether]
length = 100
linear_density = 0.01
diameter = 0.002
stiffness = 1e4
beads = 10

[reel]
radius = 0.1

[deployment]
method = "fully-deployed"
direction = [0, 0, -1]
"#;

/// Every space table, each key given (the skip rope goes in [deployment],
/// which is the last table of `ORBITAL`).
const SPACE: &str = r#"skip_rope_speed = 0.3
skip_rope_direction = [0, 2, 0]

[[structure.quad]]
name = "solar panel"
corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40], [-5, 15, -40]]
thickness = 0.05
friction = 0.4
restitution = 0.6

[[structure.quad]]
corners = [[-5, -5, -60], [5, -5, -60], [5, -5, -50], [-5, -5, -50]]
thickness = 0.1

[electrodynamic]
current = 2.0
magnetic_field = [0, 3e-5, 0]

[[applied_force]]
target = "follower"
force = [0, 0, 1.5]
start = 0
end = 2

[[applied_force]]
target = "bead 3"
force = [1, 0, 0]
start = 1
end = 1.5

[severance]
element = 5
time = 12.0
breaking_load = 200

[retrieval]
law = "rate"
start_time = 1
rate = 0.5
stop_line_out = 10
"#;

fn orbital(units: &str) -> String {
    ORBITAL.replace("UNITS", units)
}

fn good(units: &str) -> String {
    orbital(units) + SPACE
}

fn load(text: &str) -> Scenario {
    Scenario::from_str(text, "space.toml", Path::new("."))
        .unwrap_or_else(|e| panic!("rejected:\n{e}\n---\n{text}"))
}

fn err(text: &str) -> ScenarioError {
    match Scenario::from_str(text, "space.toml", Path::new(".")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

/// `good("si")` with the first `from` replaced by `to`.
fn bad(from: &str, to: &str) -> String {
    let text = good("si");
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

/// 1-based line and column of `needle` in `text` (its first occurrence):
/// of the `^` in it (which is not part of the text), else of its start.
fn pos(text: &str, needle: &str) -> (usize, usize) {
    let mark = needle.find('^').unwrap_or(0);
    let plain = needle.replacen('^', "", 1);
    let at = text
        .find(&plain)
        .unwrap_or_else(|| panic!("`{plain}` not in the text"))
        + mark;
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (
        text[..at].matches('\n').count() + 1,
        text[line_start..at].chars().count() + 1,
    )
}

/// The error of `text` names `key`, is of `kind`, says `says`, and points at
/// the first `needle` (see [`pos`]).
fn assert_error(text: &str, needle: &str, key: &str, kind: ErrorKind, says: &str) -> String {
    let e = err(text);
    let (line, column) = pos(text, needle);
    let shown = e.to_string();
    assert_eq!(e.key.as_deref(), Some(key), "{shown}");
    assert_eq!((e.line, e.column), (Some(line), Some(column)), "{shown}");
    assert_eq!(e.kind, kind, "{shown}");
    let head = shown.lines().next().unwrap();
    assert!(
        head.starts_with(&format!("space.toml:{line}:{column}: {key}: ")),
        "{shown}"
    );
    assert!(head.contains(says), "`{says}` not in: {shown}");
    shown
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300)
}

fn close3(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(&b).all(|(x, y)| close(*x, *y))
}

// ------------------------------------------------------------- parsing

#[test]
fn every_space_table_parses_into_the_engine_config() {
    let s = load(&good("si"));
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let expected = SpaceConfig {
        quads: vec![
            QuadConfig {
                name: "solar panel".to_string(),
                corners_m: vec![
                    [-5.0, 5.0, -40.0],
                    [5.0, 5.0, -40.0],
                    [5.0, 15.0, -40.0],
                    [-5.0, 15.0, -40.0],
                ],
                thickness_m: 0.05,
                friction: 0.4,
                restitution: 0.6,
            },
            QuadConfig {
                // Defaults: the name from the index, μ 0.3, RC 0.5.
                name: "quad 1".to_string(),
                corners_m: vec![
                    [-5.0, -5.0, -60.0],
                    [5.0, -5.0, -60.0],
                    [5.0, -5.0, -50.0],
                    [-5.0, -5.0, -50.0],
                ],
                thickness_m: 0.1,
                friction: 0.3,
                restitution: 0.5,
            },
        ],
        electrodynamic: Some(ElectrodynamicConfig {
            current_a: 2.0,
            magnetic_field_t: [0.0, 3e-5, 0.0],
            ..Default::default()
        }),
        applied_forces: vec![
            AppliedForceConfig {
                target: ForceTarget::Follower,
                force_n: [0.0, 0.0, 1.5],
                start_s: 0.0,
                end_s: 2.0,
            },
            AppliedForceConfig {
                target: ForceTarget::Bead(3),
                force_n: [1.0, 0.0, 0.0],
                start_s: 1.0,
                end_s: 1.5,
            },
        ],
        severance: Some(SeveranceConfig {
            element: Some(5),
            time_s: Some(12.0),
            breaking_load_n: Some(200.0),
            on_contact: false,
            proximity_m: None,
            delay_s: 0.0,
        }),
        retrieval: Some(RetrievalConfig {
            start_time_s: 1.0,
            law: RetrievalLaw::Rate { rate_m_s: 0.5 },
            stop_line_out_m: 10.0,
        }),
        skip_rope: Some(SkipRopeConfig {
            speed_m_s: 0.3,
            // Normalised.
            direction: [0.0, 1.0, 0.0],
        }),
        entangled_wrap_turns: None,
        contact: Default::default(),
    };
    assert_eq!(s.config().space, expected);
    assert!(s.config().space.is_active());
    // The rest of the scenario is the orbital base.
    assert_eq!(
        s.config().environment.frame,
        tether_core::config::Frame::Orbital {
            mean_motion_rad_s: 0.00113
        }
    );
    assert_eq!(
        s.config().lead.motion,
        tether_core::config::EndMotion::Fixed
    );
}

#[test]
fn without_space_tables_nothing_is_on() {
    let s = load(&orbital("si"));
    assert_eq!(s.config().space, SpaceConfig::default());
    assert!(!s.config().space.is_active());
}

#[test]
fn us_units_convert_to_si() {
    let text = good("us").replace(
        "law = \"rate\"\nstart_time = 1\nrate = 0.5\n",
        "law = \"torque\"\nstart_time = 1\ntorque = 2.0\n",
    );
    let s = load(&text);
    let sp = &s.config().space;
    let q = &sp.quads[0];
    assert!(close(q.thickness_m, 0.05 * FOOT_M), "{}", q.thickness_m);
    assert!(close(q.thickness_m, 0.01524));
    assert!(close3(
        q.corners_m[2],
        [5.0 * FOOT_M, 15.0 * FOOT_M, -40.0 * FOOT_M]
    ));
    // Pure numbers stay as they are.
    assert_eq!((q.friction, q.restitution), (0.4, 0.6));
    // Amperes and teslas in both systems.
    let ed = sp.electrodynamic.unwrap();
    assert_eq!(ed.current_a, 2.0);
    assert_eq!(ed.magnetic_field_t, [0.0, 3e-5, 0.0]);
    // lbf → N; seconds stay.
    let f = &sp.applied_forces[0];
    assert!(close3(f.force_n, [0.0, 0.0, 1.5 * POUND_FORCE_N]));
    assert_eq!((f.start_s, f.end_s), (0.0, 2.0));
    let sev = sp.severance.unwrap();
    let load_n = sev.breaking_load_n.unwrap();
    assert!(close(load_n, 200.0 * POUND_FORCE_N), "{load_n}");
    assert!((load_n - 889.644_323_052_1).abs() < 1e-9, "{load_n}");
    assert_eq!(sev.time_s, Some(12.0));
    // lbf·ft → N·m; ft → m.
    let r = sp.retrieval.unwrap();
    match r.law {
        RetrievalLaw::Torque { torque_n_m } => {
            assert!(
                close(torque_n_m, 2.0 * POUND_FORCE_N * FOOT_M),
                "{torque_n_m}"
            );
            assert!(
                (torque_n_m - 2.711_635_896_662_8).abs() < 1e-9,
                "{torque_n_m}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(close(r.stop_line_out_m, 10.0 * FOOT_M));
    // ft/s → m/s.
    let rope = sp.skip_rope.unwrap();
    assert!(close(rope.speed_m_s, 0.3 * FOOT_M));
    assert_eq!(rope.direction, [0.0, 1.0, 0.0]);
}

#[test]
fn us_rate_is_a_speed() {
    let s = load(&good("us"));
    match s.config().space.retrieval.unwrap().law {
        RetrievalLaw::Rate { rate_m_s } => assert!(close(rate_m_s, 0.5 * FOOT_M)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn defaults_of_retrieval_and_severance_by_load() {
    let text = orbital("si")
        + "[severance]\nbreaking_load = 150\n[retrieval]\nlaw = \"torque\"\ntorque = 3\n\
           [[applied_force]]\ntarget = \"lead\"\nforce = [0, 1, 0]\nstart = 0\nend = 1\n";
    let s = load(&text);
    let sp = &s.config().space;
    assert_eq!(
        sp.severance,
        Some(SeveranceConfig {
            element: None,
            time_s: None,
            breaking_load_n: Some(150.0),
            on_contact: false,
            proximity_m: None,
            delay_s: 0.0,
        })
    );
    assert_eq!(
        sp.retrieval,
        Some(RetrievalConfig {
            start_time_s: 0.0,
            law: RetrievalLaw::Torque { torque_n_m: 3.0 },
            stop_line_out_m: 0.0,
        })
    );
    assert_eq!(sp.applied_forces[0].target, ForceTarget::Lead);
    // The defaults are what get() reports for absent keys.
    assert_eq!(s.get_f64("retrieval.start_time"), Some(0.0));
    assert_eq!(s.get_f64("retrieval.stop_line_out"), Some(0.0));
    assert_eq!(s.get_f64("severance.time"), None);
}

#[test]
fn inline_arrays_of_tables_equal_the_sections() {
    let inline = orbital("si")
        + "[structure]\nquad = [{ name = \"solar panel\", corners = [[-5, 5, -40], [5, 5, -40], \
           [5, 15, -40], [-5, 15, -40]], thickness = 0.05, friction = 0.4, restitution = 0.6 }]\n";
    let sections = orbital("si")
        + "[[structure.quad]]\nname = \"solar panel\"\ncorners = [[-5, 5, -40], [5, 5, -40], \
           [5, 15, -40], [-5, 15, -40]]\nthickness = 0.05\nfriction = 0.4\nrestitution = 0.6\n";
    assert_eq!(load(&inline).config(), load(&sections).config());
    assert_eq!(load(&inline).config().space.quads.len(), 1);
}

#[test]
fn unused_law_key_is_type_checked_then_ignored_with_a_warning() {
    let s = load(&bad("rate = 0.5\n", "rate = 0.5\ntorque = 4\n"));
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    assert!(
        s.warnings()[0].starts_with("retrieval.torque is ignored"),
        "{:?}",
        s.warnings()
    );
    let text = bad("rate = 0.5\n", "rate = 0.5\ntorque = \"four\"\n");
    assert_error(
        &text,
        "\"four\"",
        "retrieval.torque",
        ErrorKind::Type,
        "expected a number, found string \"four\"",
    );
}

// ---------------------------------------------------------------- errors

#[test]
fn unknown_key_in_a_quad() {
    let text = bad("friction = 0.4", "frction = 0.4");
    let shown = assert_error(
        &text,
        "frction",
        "structure.quad[0].frction",
        ErrorKind::UnknownKey,
        "unknown key `frction` in structure.quad[0] (did you mean `friction`?); allowed keys: \
         name, corners, thickness, friction, restitution",
    );
    assert!(shown.contains("^^^^^^^"), "{shown}");
}

#[test]
fn unknown_keys_elsewhere() {
    let cases = [
        (
            "start = 1\n",
            "strat = 1\n",
            "strat",
            "applied_force[1].strat",
            "`start`",
        ),
        (
            "current = 2.0",
            "curent = 2.0",
            "curent",
            "electrodynamic.curent",
            "`current`",
        ),
        (
            "time = 12.0",
            "tme = 12.0",
            "tme",
            "severance.tme",
            "`time`",
        ),
        (
            "rate = 0.5",
            "rat = 0.5",
            "rat =",
            "retrieval.rat",
            "`rate`",
        ),
        (
            "skip_rope_speed = 0.3",
            "skip_rope_sped = 0.3",
            "skip_rope_sped",
            "deployment.skip_rope_sped",
            "`skip_rope_speed`",
        ),
        (
            "[[structure.quad]]\nname",
            "[[structure.quads]]\nname",
            "quads",
            "structure.quads",
            "`quad`",
        ),
        (
            "[severance]",
            "[severence]",
            "severence",
            "severence",
            "`severance`",
        ),
    ];
    for (from, to, needle, key, hint) in cases {
        assert_error(
            &bad(from, to),
            needle,
            key,
            ErrorKind::UnknownKey,
            &format!("(did you mean {hint}?)"),
        );
    }
}

#[test]
fn two_corners() {
    let text = bad(
        "corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40], [-5, 15, -40]]",
        "corners = [[-5, 5, -40], [5, 5, -40]]",
    );
    assert_error(
        &text,
        "[[-5, 5, -40], [5, 5, -40]]",
        "structure.quad[0].corners",
        ErrorKind::Invalid,
        "expected an array of 3 or 4 points [x, y, z], found 2 elements",
    );
}

#[test]
fn five_corners() {
    let text = bad(
        "corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40], [-5, 15, -40]]",
        "corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40], [0, 20, -40], [-5, 15, -40]]",
    );
    assert_error(
        &text,
        "[[-5, 5, -40], [5, 5, -40], [5, 15, -40], [0, 20, -40], [-5, 15, -40]]",
        "structure.quad[0].corners",
        ErrorKind::Invalid,
        "expected an array of 3 or 4 points [x, y, z], found 5 elements",
    );
}

#[test]
fn a_triangle_is_a_panel() {
    let text = bad(
        "corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40], [-5, 15, -40]]",
        "corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40]]",
    );
    let s = load(&text);
    let q = &s.config().space.quads[0];
    assert_eq!(q.corners_m.len(), 3);
    assert_eq!(q.corners_m[2], [5.0, 15.0, -40.0]);
    let p = tether_core::contact::Quad::new(q).unwrap();
    assert_eq!(p.edges.len(), 3);
    // Corners counter-clockwise seen from +z.
    assert_eq!(p.normal.z, 1.0);
    // Any order of three corners runs around the triangle: the reversed
    // order gives the other normal.
    let mut r = q.clone();
    r.corners_m.reverse();
    assert_eq!(tether_core::contact::Quad::new(&r).unwrap().normal.z, -1.0);
    // Three points on a line span no area.
    let text = bad(
        "corners = [[-5, 5, -40], [5, 5, -40], [5, 15, -40], [-5, 15, -40]]",
        "corners = [[-5, 5, -40], [0, 5, -40], [5, 5, -40]]",
    );
    assert_error(
        &text,
        "[[-5, 5, -40]",
        "structure.quad[0].corners",
        ErrorKind::Invalid,
        "expected corners spanning a non-zero area",
    );
}

#[test]
fn a_corner_of_two_numbers() {
    let text = bad("[5, 15, -40], [-5, 15, -40]]", "[5, 15], [-5, 15, -40]]");
    assert_error(
        &text,
        "[5, 15]",
        "structure.quad[0].corners[2]",
        ErrorKind::Invalid,
        "expected an array of 3 numbers, found 2 elements",
    );
}

#[test]
fn non_coplanar_corners() {
    let text = bad(
        "[5, 15, -40], [-5, 15, -40]]",
        "[5, 15, -40], [-5, 15, -39]]",
    );
    assert_error(
        &text,
        "[[-5, 5, -40]",
        "structure.quad[0].corners",
        ErrorKind::Invalid,
        "expected 4 coplanar corners",
    );
}

#[test]
fn non_convex_corners() {
    // A dart: the turn at the third corner goes the wrong way.
    let text = bad(
        "[5, 15, -40], [-5, 15, -40]]",
        "[0, 7, -40], [-5, 15, -40]]",
    );
    assert_error(
        &text,
        "[[-5, 5, -40]",
        "structure.quad[0].corners",
        ErrorKind::Invalid,
        "expected a convex quadrilateral",
    );
}

#[test]
fn negative_thickness() {
    let text = bad("thickness = 0.05", "thickness = -0.05");
    assert_error(
        &text,
        "thickness = ^-0.05",
        "structure.quad[0].thickness",
        ErrorKind::Invalid,
        "-0.05 m: expected a finite value > 0",
    );
    // In US units the SI value is shown beside the text.
    let text = good("us").replacen("thickness = 0.05", "thickness = -0.05", 1);
    assert_error(
        &text,
        "-0.05",
        "structure.quad[0].thickness",
        ErrorKind::Invalid,
        "-0.05 ft (= -0.01524000",
    );
}

#[test]
fn thickness_missing_in_the_second_quad() {
    let text = bad("thickness = 0.1\n", "");
    // The error points at the second quad's header.
    let second = text.match_indices("[[structure.quad]]").nth(1).unwrap().0;
    let e = err(&text);
    let header_line = text[..second].matches('\n').count() + 1;
    assert_eq!(e.key.as_deref(), Some("structure.quad[1].thickness"), "{e}");
    assert_eq!(e.kind, ErrorKind::Missing, "{e}");
    assert_eq!((e.line, e.column), (Some(header_line), Some(1)), "{e}");
    assert!(
        e.message
            .starts_with("missing required key `thickness` in structure.quad[1]"),
        "{e}"
    );
}

#[test]
fn restitution_above_one() {
    let text = bad("restitution = 0.6", "restitution = 1.5");
    assert_error(
        &text,
        "restitution = ^1.5",
        "structure.quad[0].restitution",
        ErrorKind::Invalid,
        "1.5: expected a coefficient of restitution from 0 to 1",
    );
}

#[test]
fn negative_friction() {
    let text = bad("friction = 0.4", "friction = -0.4");
    assert_error(
        &text,
        "-0.4",
        "structure.quad[0].friction",
        ErrorKind::Invalid,
        "expected a finite value >= 0",
    );
}

#[test]
fn single_bracket_quad_is_not_an_array_of_tables() {
    let text = orbital("si")
        + "[structure.quad]\ncorners = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]\nthickness = 1\n";
    assert_error(
        &text,
        "[structure.quad]",
        "structure.quad",
        ErrorKind::Type,
        "expected an array of tables ([[structure.quad]] sections, with double brackets), found a table",
    );
}

#[test]
fn target_bead_zero() {
    let text = bad("\"bead 3\"", "\"bead 0\"");
    assert_error(
        &text,
        "\"bead 0\"",
        "applied_force[1].target",
        ErrorKind::Invalid,
        "bead 0: expected a bead from 1 to 10",
    );
}

#[test]
fn target_past_the_last_bead() {
    let text = bad("\"bead 3\"", "\"bead 11\"");
    assert_error(
        &text,
        "\"bead 11\"",
        "applied_force[1].target",
        ErrorKind::Invalid,
        "bead 11: expected a bead from 1 to 10",
    );
}

#[test]
fn target_misspelt() {
    let text = bad("\"follower\"", "\"folower\"");
    assert_error(
        &text,
        "\"folower\"",
        "applied_force[0].target",
        ErrorKind::Invalid,
        "expected \"lead\", \"follower\" or \"bead N\" with N from 1 to 10, found string \
         \"folower\" (did you mean \"follower\"?)",
    );
    let text = bad("\"bead 3\"", "\"bead three\"");
    assert_error(
        &text,
        "\"bead three\"",
        "applied_force[1].target",
        ErrorKind::Invalid,
        "found string \"bead three\"",
    );
}

#[test]
fn force_end_before_start() {
    let text = bad("end = 1.5", "end = 0.5");
    assert_error(
        &text,
        "end = ^0.5",
        "applied_force[1].end",
        ErrorKind::Invalid,
        "0.5 s: expected a finite time after start (1 s)",
    );
}

#[test]
fn force_of_two_components() {
    let text = bad("force = [0, 0, 1.5]", "force = [0, 1.5]");
    assert_error(
        &text,
        "[0, 1.5]",
        "applied_force[0].force",
        ErrorKind::Invalid,
        "expected an array of 3 numbers, found 2 elements",
    );
}

#[test]
fn force_without_end() {
    let text = bad("end = 2\n", "");
    assert_error(
        &text,
        "[[applied_force]]",
        "applied_force[0].end",
        ErrorKind::Missing,
        "missing required key `end` in applied_force[0]",
    );
}

#[test]
fn severance_without_time_or_breaking_load() {
    let text = bad("time = 12.0\nbreaking_load = 200\n", "");
    assert_error(
        &text,
        "[severance]",
        "severance.time",
        ErrorKind::Missing,
        "give `time` (when to cut), `breaking_load` (the tension at which the line breaks), \
         `on_contact = true` or `proximity` (a distance from the structure) in [severance]",
    );
}

#[test]
fn severance_at_a_time_needs_an_element() {
    let text = bad(
        "element = 5\ntime = 12.0\nbreaking_load = 200\n",
        "time = 3\n",
    );
    assert_error(
        &text,
        "[severance]",
        "severance.element",
        ErrorKind::Missing,
        "missing required key `element` in [severance]",
    );
}

#[test]
fn severance_element_out_of_range() {
    let text = bad("element = 5", "element = 12");
    assert_error(
        &text,
        "element = ^12",
        "severance.element",
        ErrorKind::Invalid,
        "12: expected an element from 1 to 11",
    );
    let text = bad("element = 5", "element = 0");
    assert_error(
        &text,
        "element = ^0",
        "severance.element",
        ErrorKind::Invalid,
        "expected an element from 1 to 11",
    );
    let text = bad("element = 5", "element = 2.5");
    assert_error(
        &text,
        "element = ^2.5",
        "severance.element",
        ErrorKind::Type,
        "expected a whole number, found float 2.5",
    );
}

#[test]
fn negative_breaking_load() {
    let text = bad("breaking_load = 200", "breaking_load = -200");
    assert_error(
        &text,
        "-200",
        "severance.breaking_load",
        ErrorKind::Invalid,
        "-200 N: expected a finite value > 0",
    );
}

#[test]
fn rate_law_without_rate() {
    let text = bad("rate = 0.5\n", "");
    assert_error(
        &text,
        "[retrieval]",
        "retrieval.rate",
        ErrorKind::Missing,
        "missing required key `rate` in [retrieval] (required when law = \"rate\")",
    );
}

#[test]
fn torque_law_without_torque() {
    let text = bad("law = \"rate\"", "law = \"torque\"");
    assert_error(
        &text,
        "[retrieval]",
        "retrieval.torque",
        ErrorKind::Missing,
        "missing required key `torque` in [retrieval] (required when law = \"torque\")",
    );
}

#[test]
fn retrieval_law_missing_or_misspelt() {
    let text = bad("law = \"rate\"\n", "");
    assert_error(
        &text,
        "[retrieval]",
        "retrieval.law",
        ErrorKind::Missing,
        "missing required key `law` in [retrieval] (\"rate\" or \"torque\")",
    );
    let text = bad("law = \"rate\"", "law = \"rat\"");
    assert_error(
        &text,
        "\"rat\"",
        "retrieval.law",
        ErrorKind::Invalid,
        "expected one of \"rate\", \"torque\", found string \"rat\" (did you mean \"rate\"?)",
    );
}

#[test]
fn retrieval_out_of_range() {
    let text = bad("rate = 0.5", "rate = 0");
    assert_error(
        &text,
        "rate = ^0",
        "retrieval.rate",
        ErrorKind::Invalid,
        "0 m/s: expected a finite value > 0",
    );
    let text = bad("stop_line_out = 10", "stop_line_out = 100");
    assert_error(
        &text,
        "stop_line_out = ^100",
        "retrieval.stop_line_out",
        ErrorKind::Invalid,
        "100 m: expected 0 <= line out < tether.length (100 m)",
    );
    let text = bad("start_time = 1", "start_time = -1");
    assert_error(
        &text,
        "start_time = ^-1",
        "retrieval.start_time",
        ErrorKind::Invalid,
        "-1 s: expected a finite value >= 0",
    );
}

#[test]
fn zero_skip_rope_direction() {
    let text = bad(
        "skip_rope_direction = [0, 2, 0]",
        "skip_rope_direction = [0, 0, 0]",
    );
    assert_error(
        &text,
        "skip_rope_direction = ^[0, 0, 0]",
        "deployment.skip_rope_direction",
        ErrorKind::Invalid,
        "expected a non-zero direction vector",
    );
}

#[test]
fn skip_rope_keys_come_together() {
    let text = bad("skip_rope_direction = [0, 2, 0]\n", "");
    assert_error(
        &text,
        "[deployment]",
        "deployment.skip_rope_direction",
        ErrorKind::Missing,
        "missing required key `skip_rope_direction` in [deployment] (required with skip_rope_speed",
    );
    let text = bad("skip_rope_speed = 0.3\n", "");
    assert_error(
        &text,
        "[deployment]",
        "deployment.skip_rope_speed",
        ErrorKind::Missing,
        "missing required key `skip_rope_speed` in [deployment]",
    );
}

#[test]
fn electrodynamic_wrong_types_and_missing_field() {
    let text = bad("current = 2.0", "current = \"2 A\"");
    assert_error(
        &text,
        "\"2 A\"",
        "electrodynamic.current",
        ErrorKind::Type,
        "expected a number, found string \"2 A\"",
    );
    let text = bad("magnetic_field = [0, 3e-5, 0]\n", "");
    assert_error(
        &text,
        "[electrodynamic]",
        "electrodynamic.magnetic_field",
        ErrorKind::Missing,
        "missing required key `magnetic_field` in [electrodynamic]",
    );
    let text = bad("[0, 3e-5, 0]", "[0, nan, 0]");
    assert_error(
        &text,
        "[0, ^nan",
        "electrodynamic.magnetic_field[1]",
        ErrorKind::Invalid,
        "expected a finite number, found float nan",
    );
}

#[test]
fn a_table_where_an_array_of_tables_goes() {
    // (First: a key after a table header would belong to that table.)
    let text = format!("applied_force = 5\n{}", orbital("si"));
    assert_error(
        &text,
        "applied_force = ^5",
        "applied_force",
        ErrorKind::Type,
        "expected an array of tables",
    );
}

// ----------------------------------------------------- --set and the document

#[test]
fn set_reaches_into_arrays_of_tables() {
    let mut s = load(&good("si"));
    s.set("structure.quad[1].friction=0.7").unwrap();
    assert_eq!(s.config().space.quads[1].friction, 0.7);
    s.set("applied_force[1].target=lead").unwrap();
    assert_eq!(s.config().space.applied_forces[1].target, ForceTarget::Lead);
    s.set("structure.quad[0].corners[0][0]=-6").unwrap();
    assert_eq!(s.config().space.quads[0].corners_m[0], [-6.0, 5.0, -40.0]);
    s.set("severance.time=3").unwrap();
    assert_eq!(s.config().space.severance.unwrap().time_s, Some(3.0));
    // Defaults of absent keys of existing elements.
    let s0 = load(&good("si"));
    assert_eq!(s0.get_f64("structure.quad[1].friction"), Some(0.3));
    assert_eq!(s0.get_f64("structure.quad[1].restitution"), Some(0.5));
    assert_eq!(s0.get_f64("structure.quad[0].friction"), Some(0.4));
    assert_eq!(s0.get_f64("structure.quad[5].friction"), None);
    assert_eq!(s0.get_f64("structure.quad.friction"), None);
    assert_eq!(s0.get_f64("structure.quad[0].corners[1][2]"), Some(-40.0));
    assert_eq!(s0.get_f64("retrieval.rate"), Some(0.5));
    assert_eq!(s0.get_f64("applied_force[1].end"), Some(1.5));

    // Errors point into the assignment.
    let e = s.set("structure.quad[1].restitution=2").unwrap_err();
    assert_eq!(e.file, "--set", "{e}");
    assert_eq!(
        e.key.as_deref(),
        Some("structure.quad[1].restitution"),
        "{e}"
    );
    assert_eq!(e.column, Some(31), "{e}");
    let e = s.set("structure.quad[0].frction=1").unwrap_err();
    assert_eq!(e.kind, ErrorKind::UnknownKey, "{e}");
    assert_eq!(e.column, Some(19), "{e}");
    assert!(e.message.contains("did you mean `friction`"), "{e}");
    let e = s.set("structure.quad[7].friction=1").unwrap_err();
    assert!(e.message.contains("structure.quad has 2 elements"), "{e}");
    let e = s.set("structure.quad.friction=1").unwrap_err();
    assert!(e.message.contains("give an index"), "{e}");
    let e = s.set("structure.quad[0].corners[4]=1").unwrap_err();
    assert!(e.message.contains("has at most 4 points"), "{e}");
    let e = s
        .set("applied_force=[{ target = \"bead 0\", force = [0, 0, 1], start = 0, end = 1 }]")
        .unwrap_err();
    assert_eq!(e.key.as_deref(), Some("applied_force[0].target"), "{e}");
    assert_eq!(e.column, Some(27), "{e}");
    // A failed set leaves the scenario as it was.
    assert_eq!(s.config().space.quads[1].friction, 0.7);
}

#[test]
fn set_adds_space_tables() {
    let mut s = load(&orbital("si"));
    s.set("applied_force=[{ target = \"bead 2\", force = [0, 0, 1], start = 0, end = 1 }]")
        .unwrap();
    assert_eq!(
        s.config().space.applied_forces[0].target,
        ForceTarget::Bead(2)
    );
    let mut sets = vec![
        "retrieval.law=torque".to_string(),
        "retrieval.torque=2".to_string(),
    ];
    tether_app::scenario::apply_sets(&mut s, &sets).unwrap();
    assert!(s.config().space.retrieval.is_some());
    sets = vec!["severance.element=3".to_string()];
    let e = tether_app::scenario::apply_sets(&mut s, &sets).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("severance.time"), "{e}");
}

#[test]
fn resolved_document_keeps_the_space_tables() {
    for units in ["si", "us"] {
        let mut s = load(&good(units));
        s.set("structure.quad[0].thickness=0.07").unwrap();
        let toml = s.to_toml();
        for section in [
            "[[structure.quad]]",
            "[electrodynamic]",
            "[[applied_force]]",
            "[severance]",
            "[retrieval]",
            "skip_rope_speed",
        ] {
            assert!(toml.contains(section), "{section} missing from\n{toml}");
        }
        let again = load(&toml);
        assert_eq!(again.config(), s.config());
        assert_eq!(again.config().space.quads.len(), 2);
        // The JSON form (summary.json, Python's to_dict) has them too.
        let json = s.to_json();
        assert_eq!(json["structure"]["quad"][0]["thickness"], 0.07);
        assert_eq!(json["applied_force"][1]["target"], "bead 3");
        assert_eq!(json["retrieval"]["law"], "rate");
        // And it reads back when written as TOML by another writer.
        let text = toml::to_string(&json).unwrap();
        assert_eq!(load(&text).config(), s.config());
    }
}

#[test]
fn tether_check_accepts_a_space_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("space.toml");
    std::fs::write(&file, good("si")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(["check", file.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("valid"), "{stdout}");
    assert!(stderr.is_empty(), "{stderr}");

    // And names the culprit of a bad one, exit status 2.
    let text = bad("restitution = 0.6", "restitution = 1.5");
    std::fs::write(&file, &text).unwrap();
    let (line, column) = pos(&text, "restitution = ^1.5");
    let o = Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(["check", file.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "space.toml:{line}:{column}: structure.quad[0].restitution: 1.5: expected"
        )),
        "{stderr}"
    );
}
