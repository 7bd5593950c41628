//! The wind keys of `[environment]`: wind_profile and its parameters,
//! wind_table and gust, read in SI and US units into the engine's
//! configuration, and bad values refused naming the key and the place.

use std::path::Path;

use tether_app::scenario::Scenario;
use tether_core::wind::{GustTable, WindProfile};

const BASE: &str = "
units = \"si\"
[simulation]
end_time = 2
[release]
altitude = 1000
velocity = [50, 0, 0]
[lead]
mass = 100
area = 0.05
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

fn scenario(env: &str) -> Result<Scenario, tether_app::scenario::ScenarioError> {
    Scenario::from_str(
        &format!("{BASE}[environment]\n{env}\n"),
        "t.toml",
        Path::new("."),
    )
}

#[test]
fn wind_laws_tables_and_gusts_are_read() {
    let s = scenario(
        "wind = [10, 0, 0]\nwind_profile = \"power-law\"\nwind_reference_altitude = 10\nwind_exponent = 0.2",
    )
    .unwrap();
    assert_eq!(
        s.config().environment.wind_profile,
        WindProfile::PowerLaw {
            reference_altitude_m: 10.0,
            exponent: 0.2
        }
    );
    let s = scenario("wind = [10, 0, 0]\nwind_profile = \"log\"\nwind_reference_altitude = 10")
        .unwrap();
    assert_eq!(
        s.config().environment.wind_profile,
        WindProfile::Log {
            reference_altitude_m: 10.0,
            roughness_length_m: 0.03
        }
    );
    // Defaults: uniform, no gust (the run of today).
    let s = scenario("wind = [1, 2, 3]").unwrap();
    assert_eq!(s.config().environment.wind_profile, WindProfile::Uniform);
    assert_eq!(s.config().environment.gust, None);
    // US units: feet and feet per second.
    let text = format!(
        "{}[environment]\nwind_profile = \"table\"\nwind_table = [{{ altitude = 0, wind = [0, 0, 0] }}, {{ altitude = 1000, wind = [10, 0, 0] }}]\ngust = [{{ time = 1, wind = [0, 0, 0] }}, {{ time = 2, wind = [0, 20, 0] }}]\n",
        BASE.replace("units = \"si\"", "units = \"us\"")
    );
    let s = Scenario::from_str(&text, "t.toml", Path::new(".")).unwrap();
    let ft = 0.3048;
    assert_eq!(
        s.config().environment.wind_profile,
        WindProfile::Table {
            altitude_m: vec![0.0, 1000.0 * ft],
            wind_m_s: vec![[0.0; 3], [10.0 * ft, 0.0, 0.0]]
        }
    );
    assert_eq!(
        s.config().environment.gust,
        Some(GustTable {
            time_s: vec![1.0, 2.0],
            wind_m_s: vec![[0.0; 3], [0.0, 20.0 * ft, 0.0]]
        })
    );
    // A parameter of another law is ignored with a warning.
    let s = scenario("wind_profile = \"log\"\nwind_reference_altitude = 10\nwind_exponent = 0.2")
        .unwrap();
    assert!(
        s.warnings()
            .iter()
            .any(|w| w.contains("environment.wind_exponent")),
        "{:?}",
        s.warnings()
    );
}

#[test]
fn bad_wind_keys_are_refused_naming_them() {
    let cases: [(&str, &str); 6] = [
        (
            "wind_profile = \"power-law\"",
            "environment.wind_reference_altitude",
        ),
        ("wind_profile = \"table\"", "environment.wind_table"),
        ("wind_profile = \"cubic\"", "environment.wind_profile"),
        (
            "wind_profile = \"log\"\nwind_reference_altitude = 0.01",
            "environment.wind_reference_altitude",
        ),
        (
            "gust = [{ time = 2, wind = [0, 0, 0] }, { time = 1, wind = [1, 0, 0] }]",
            "environment.gust",
        ),
        ("gust = [{ time = 2 }]", "environment.gust[0].wind"),
    ];
    for (env, key) in cases {
        let e = scenario(env)
            .err()
            .unwrap_or_else(|| panic!("accepted: {env}"));
        let text = e.to_string();
        assert!(text.contains(key), "{env}: {text}");
        assert!(e.line.is_some(), "{env}: no line in {text}");
    }
}
