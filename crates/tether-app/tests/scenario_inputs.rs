//! The keys of the inputs that vary: `[environment.turbulence]`,
//! `motion = "path"` with `[lead.path]`, `[[force_history]]` and
//! `reel.table` against time, read in SI and US units (inline and from CSV
//! files), and bad values refused naming the key and the place.

use std::path::Path;

use tether_app::scenario::Scenario;
use tether_core::config::{EndMotion, ForceAxes};
use tether_core::history::PathKind;
use tether_core::reel::ResistanceLaw;
use tether_core::turbulence::{Spectrum, TurbulenceScales};
use tether_core::units::FOOT_M;

const BASE: &str = "
[simulation]
end_time = 1
[release]
altitude = 300
[follower]
mass = 5
area = 0.05
[tether]
length = 100
linear_density = 0.01
diameter = 0.003
stiffness = 50000
beads = 10
[reel]
radius = 0.05
";

fn scenario(
    units: &str,
    extra: &str,
    dir: &Path,
) -> Result<Scenario, tether_app::scenario::ScenarioError> {
    Scenario::from_str(
        &format!("units = \"{units}\"\n{BASE}{extra}\n"),
        "t.toml",
        dir,
    )
}

const LEAD_PATH: &str = "
[lead]
mass = 100
area = 0.05
motion = \"path\"
path = { kind = \"velocity\", time = [0, 1, 2], velocity = [[50, 0, 0], [50, 0, 0], [40, 30, 0]] }
";

#[test]
fn turbulence_paths_force_histories_and_reel_schedules_are_read() {
    let s = scenario(
        "si",
        &format!(
            "{LEAD_PATH}
[environment.turbulence]
model = \"von-karman\"
seed = 9
scales = \"low-altitude\"
wind_20ft = 15
[[force_history]]
target = \"follower\"
time = [0, 10]
force = [[0, 0, 0], [100, 0, 0]]
"
        ),
        Path::new("."),
    )
    .unwrap();
    let c = s.config();
    let t = c.environment.turbulence.as_ref().unwrap();
    assert_eq!(t.spectrum, Spectrum::VonKarman);
    assert_eq!(
        (t.seed, t.modes, t.scales),
        (9, 200, TurbulenceScales::LowAltitude)
    );
    // h = 300 m = 984 ft: L_w = h, σ_w = 1.5 m/s.
    assert!((t.length_scale_m[2] - 300.0).abs() < 1e-9 && (t.sigma_m_s[2] - 1.5).abs() < 1e-12);
    let EndMotion::Path { path } = &c.lead.motion else {
        panic!("{:?}", c.lead.motion)
    };
    assert_eq!(path.kind(), PathKind::Velocity);
    assert_eq!(c.initial.lead_velocity_m_s, [50.0, 0.0, 0.0]);
    assert_eq!(c.force_histories.len(), 1);
    assert_eq!(c.force_histories[0].axes, ForceAxes::World);
    assert_eq!(c.force_histories[0].force.value[1], [100.0, 0.0, 0.0]);
    // It runs.
    tether_core::Simulation::new(c)
        .unwrap()
        .run_recorded(10.0)
        .unwrap();

    // US units, positions from a CSV file, a brake schedule against time.
    let dir = std::env::temp_dir().join(format!("tether-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("path.csv"),
        "time,x,y,z\n0,0,0,0\n1,100,0,0\n2,200,10,0\n",
    )
    .unwrap();
    let s = scenario(
        "us",
        "
[lead]
mass = 10
area = 0.5
motion = \"path\"
path = { file = \"path.csv\" }
[reel]
radius = 0.2
law = \"table\"
table = { against = \"time\", x = [0, 1], resistance = [0, 10] }
",
        &dir,
    );
    // [reel] twice is a TOML error: use the base without it.
    assert!(s.is_err());
    let text = format!(
        "units = \"us\"\n{}
[lead]
mass = 10
area = 0.5
motion = \"path\"
path = {{ file = \"path.csv\" }}
[reel]
radius = 0.2
law = \"table\"
table = {{ against = \"time\", x = [0, 1], resistance = [0, 10] }}
",
        BASE.replace("[reel]\nradius = 0.05\n", "")
    );
    let s = Scenario::from_str(&text, "t.toml", &dir).unwrap();
    let c = s.config();
    let EndMotion::Path { path } = &c.lead.motion else {
        panic!()
    };
    assert_eq!(path.kind(), PathKind::Position);
    assert!((path.values()[1][0] - 100.0 * FOOT_M).abs() < 1e-12);
    let ResistanceLaw::TableTime { table } = &c.reel.resistance else {
        panic!("{:?}", c.reel.resistance)
    };
    assert!((table.eval(1.0) - 10.0 * tether_core::units::POUND_FORCE_N).abs() < 1e-9);
    // A bad file row is named at its line and column.
    std::fs::write(dir.join("path.csv"), "time,x,y,z\n0,0,0,0\n0,100,0,0\n").unwrap();
    let e = Scenario::from_str(&text, "t.toml", &dir).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("lead.path.time[1]") && msg.contains("increasing"),
        "{msg}"
    );
    assert!(msg.contains("path.csv:3:"), "{msg}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_keys_are_refused_naming_them() {
    let lead = "[lead]\nmass = 100\narea = 0.05\n";
    let cases: Vec<(String, &str)> = vec![
        (format!("{lead}[environment.turbulence]\nseed = 1"), "environment.turbulence.model"),
        (
            format!("{lead}[environment.turbulence]\nmodel = \"dryden\"\nsigma = [1, 1, 1]"),
            "environment.turbulence.length_scale",
        ),
        (
            format!("{lead}[environment.turbulence]\nmodel = \"dryden\"\nsigma = [-1, 1, 1]\nlength_scale = [1, 1, 1]"),
            "environment.turbulence.sigma",
        ),
        (
            format!("{lead}[environment.turbulence]\nmodel = \"karman\""),
            "environment.turbulence.model",
        ),
        (
            "[lead]\nmass = 100\narea = 0.05\nmotion = \"path\"".to_string(),
            "lead.path",
        ),
        (
            "[lead]\nmass = 100\narea = 0.05\nmotion = \"path\"\npath = { time = [0, 1], position = [[0, 0, 0]] }".to_string(),
            "lead.path.position",
        ),
        (
            "[lead]\nmass = 100\narea = 0.05\nmotion = \"path\"\npath = { time = [0, 0], position = [[0, 0, 0], [1, 0, 0]] }".to_string(),
            "lead.path.time[1]",
        ),
        (
            format!("{lead}[[force_history]]\ntarget = \"bead 40\"\ntime = [0]\nforce = [[1, 0, 0]]"),
            "force_history[0].target",
        ),
        (
            format!("{lead}[[force_history]]\ntarget = \"lead\"\naxes = \"body\"\ntime = [0]\nforce = [[1, 0, 0]]"),
            "force_history[0].axes",
        ),
    ];
    for (extra, key) in cases {
        let e = scenario("si", &extra, Path::new("."))
            .err()
            .unwrap_or_else(|| panic!("accepted: {extra}"));
        let text = e.to_string();
        assert!(text.contains(key), "{extra}: {text}");
    }
}
