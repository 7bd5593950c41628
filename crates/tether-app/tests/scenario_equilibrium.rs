//! `deployment.initial_shape = "equilibrium"` and `deployment.span` from a
//! scenario file: read in SI and US units, errors at the key's position,
//! warnings for keys that have no effect.

use std::path::Path;

use tether_app::scenario::Scenario;
use tether_core::config::InitialShape;
use tether_core::Simulation;

/// A 50 m line hanging between two fixed points 40 m apart (its keys as in
/// docs/scenario.md).
const HANGING: &str = r#"
name = "hanging"
units = "si"

[simulation]
end_time = 1

[environment]
atmosphere = "vacuum"
ground = false

[release]
altitude = 100

[lead]
mass = 10
area = 0
motion = "fixed"

[follower]
mass = 1
area = 0
motion = "fixed"

[tether]
length = 50
linear_density = 0.5
diameter = 0.005
stiffness = 1e5
beads = 10

[deployment]
method = "fully-deployed"
direction = [1, 0, 0]
span = 40
initial_shape = "equilibrium"
"#;

fn read(text: &str) -> Result<Scenario, tether_app::scenario::ScenarioError> {
    Scenario::from_str(text, "test.toml", Path::new("."))
}

#[test]
fn equilibrium_start_from_a_scenario_file() {
    let s = read(HANGING).unwrap();
    let c = s.config();
    assert_eq!(c.initial.shape, InitialShape::equilibrium());
    assert_eq!(c.initial.span_m, Some(40.0));
    let y = Simulation::new(c).unwrap().initial_state();
    // The follower is held 40 m from the lead; the middle bead sags
    // below both and every node is at rest.
    let n = c.tether.beads + 1;
    assert_eq!(y[6 * n], 40.0);
    assert!(
        y[6 * 6 + 2] < 100.0 - 5.0,
        "middle bead at z = {}",
        y[6 * 6 + 2]
    );
    assert!((0..=n).all(|i| y[6 * i + 3..6 * i + 6] == [0.0; 3]));
    // In US units the span is in feet; the solver settings are read.
    let us = HANGING.replace("units = \"si\"", "units = \"us\"").replace(
        "span = 40",
        "span = 40\nequilibrium_tolerance = 1e-10\nequilibrium_max_iterations = 50",
    );
    let s = read(&us).unwrap();
    assert!((s.config().initial.span_m.unwrap() - 40.0 * 0.3048).abs() < 1e-12);
    assert_eq!(
        s.config().initial.shape,
        InitialShape::Equilibrium {
            tolerance: 1e-10,
            max_iterations: 50
        }
    );
}

#[test]
fn equilibrium_errors_point_at_the_key() {
    // Both ends free: no equilibrium, reported at initial_shape.
    let free = HANGING.replace("motion = \"fixed\"", "motion = \"free\"");
    let e = read(&free).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("deployment.initial_shape"), "{text}");
    assert!(text.contains("it falls"), "{text}");
    assert_eq!(
        e.line,
        Some(
            HANGING
                .lines()
                .position(|l| l.starts_with("initial_shape"))
                .unwrap()
                + 1
        ),
        "{text}"
    );
    // A bad choice and a bad span.
    let e = read(&HANGING.replace("\"equilibrium\"", "\"curved\"")).unwrap_err();
    assert!(e.to_string().contains("straight"), "{e}");
    let e = read(&HANGING.replace("span = 40", "span = -1")).unwrap_err();
    assert!(e.to_string().contains("deployment.span"), "{e}");
    // Not fully deployed: the keys are unused (warned), the run pops out.
    let s = read(
        &HANGING
            .replace("method = \"fully-deployed\"", "method = \"pop-out\"")
            .replace("direction = [1, 0, 0]\n", "")
            .replace("[deployment]", "[reel]\nradius = 0.1\n\n[deployment]"),
    )
    .unwrap();
    assert!(s.config().initial.shape.is_straight());
    assert!(
        s.warnings().iter().any(|w| w.contains("initial_shape")),
        "{:?}",
        s.warnings()
    );
}
