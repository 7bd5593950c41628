//! The electrodynamic tether's own current from a scenario file:
//! `[electrodynamic]`'s circuit and dipole keys parse into the engine's
//! configuration (degrees to radians), bad input is refused naming the key,
//! and the shipped `scenarios/space/edt-drag.toml` run through `tether run`
//! writes the circuit's columns and summary, whose numbers agree with
//! closed forms from the scenario's own numbers: the current is the
//! contactor law's for each row's EMF, the drag power is I²R plus the
//! contacts' power, and the EMF of the vertical line lies between the
//! aligned-dipole values v_rel B₀ cos(i ± θ) L (θ the dipole's tilt).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::Table;
use serde_json::Value;
use tether_app::output::timeseries_csv::{columns, CIRCUIT_COLUMNS};
use tether_app::scenario::{ErrorKind, Scenario, ScenarioError};

const BIN: &str = env!("CARGO_BIN_EXE_tether");

fn shipped() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/space/edt-drag.toml")
}

fn text() -> String {
    std::fs::read_to_string(shipped()).unwrap()
}

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_str(text, "edt.toml", Path::new("."))
}

fn replaced(from: &str, to: &str) -> String {
    let t = text();
    assert!(t.contains(from), "{from}");
    t.replacen(from, to, 1)
}

#[test]
fn electrodynamic_keys_parse_into_the_engine_config() {
    let s = load(&text()).unwrap();
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let ed = s.config().space.electrodynamic.unwrap();
    let c = ed.circuit.unwrap();
    assert_eq!(
        (
            c.resistance_ohm,
            c.contactor_voltage_v,
            c.contactor_resistance_ohm
        ),
        (400.0, 20.0, 50.0)
    );
    let d = ed.dipole.unwrap();
    assert!((d.inclination_rad - 51.6_f64.to_radians()).abs() < 1e-15);
    assert!((d.tilt_rad - 9.41_f64.to_radians()).abs() < 1e-15);
    assert!((d.pole_longitude_rad + 72.68_f64.to_radians()).abs() < 1e-15);
    assert_eq!(d.moment_a_m2, 7.708e22);
    assert!(d.corotating_plasma && d.orbit_radius_m.is_none());
    // A given current in a uniform field: the keys of before.
    let s = load(&replaced(
        "resistance = 400            # ohm, tether and load\ncontactor_voltage = 20      # V, anode and cathode drops together\ncontactor_resistance = 50   # ohm\nfield = \"dipole\"",
        "current = 2\nmagnetic_field = [0, 3e-5, 0]\nfield = \"uniform\"\nplasma_velocity = [-7e3, 0, 0]",
    ))
    .unwrap();
    let ed = s.config().space.electrodynamic.unwrap();
    assert!(ed.circuit.is_none() && ed.dipole.is_none());
    assert_eq!(ed.current_a, 2.0);
    assert_eq!(ed.plasma_velocity_m_s, [-7e3, 0.0, 0.0]);
    // The dipole's keys are then ignored, with a warning each.
    let w = s.warnings().join("\n");
    for k in ["inclination", "ascending_node", "argument_of_latitude"] {
        assert!(w.contains(&format!("electrodynamic.{k} is ignored")), "{w}");
    }
}

fn refused(text: &str, key: &str, kind: ErrorKind, says: &str) {
    let e = load(text).map(|_| ()).unwrap_err();
    let shown = e.to_string();
    assert_eq!(e.key.as_deref(), Some(key), "{shown}");
    assert_eq!(e.kind, kind, "{shown}");
    assert!(shown.contains(says), "`{says}` not in: {shown}");
    assert!(e.line.is_some(), "{shown}");
}

#[test]
fn bad_electrodynamic_input_names_the_key() {
    refused(
        &replaced("resistance = 400 ", "current = 1\nresistance = 400 "),
        "electrodynamic.resistance",
        ErrorKind::Conflict,
        "give either `current` or `resistance`",
    );
    refused(
        &replaced("resistance = 400 ", "resistanse = 400 "),
        "electrodynamic.resistanse",
        ErrorKind::UnknownKey,
        "`resistance`",
    );
    refused(
        &replaced("resistance = 400 ", "resistance = -4 "),
        "electrodynamic.resistance",
        ErrorKind::Invalid,
        "-4 ohm",
    );
    refused(
        &replaced("contactor_voltage = 20 ", "contactor_voltage = -1 "),
        "electrodynamic.contactor_voltage",
        ErrorKind::Invalid,
        ">= 0",
    );
    refused(
        &replaced("inclination = 51.6 ", "inclination = 200 "),
        "electrodynamic.inclination",
        ErrorKind::Invalid,
        "0 to 180 degrees",
    );
    refused(
        &replaced("inclination = 51.6 ", ""),
        "electrodynamic.inclination",
        ErrorKind::Missing,
        "inclination",
    );
    refused(
        &replaced("field = \"dipole\"", "field = \"dipol\""),
        "electrodynamic.field",
        ErrorKind::Invalid,
        "dipole",
    );
    refused(
        &replaced(
            "frame = \"orbital\"",
            "frame = \"flat-earth\"\nground = false",
        ),
        "electrodynamic.field",
        ErrorKind::Invalid,
        "orbital",
    );
}

#[test]
fn val_edt_drag_scenario_circuit_agrees_with_closed_forms() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(BIN)
        .args(["run", shipped().to_str().unwrap(), "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ts = Table::read(&dir.path().join("timeseries.csv"));
    let mut want: Vec<&str> = columns(false);
    want.extend(CIRCUIT_COLUMNS);
    assert_eq!(ts.header, want);
    let (emf, i) = (ts.f64s("edt_emf_v"), ts.f64s("edt_current_a"));
    let (ohmic, contact, drag) = (
        ts.f64s("edt_ohmic_power_w"),
        ts.f64s("edt_contact_power_w"),
        ts.f64s("edt_drag_power_w"),
    );
    // The orbit: r0 = (GM / n²)^(1/3), v_rel = n r0 − ω_E r0 cos i (a
    // vertical line at the station); the field's orbit-normal component
    // for the tilted dipole lies between B0 cos(i + θ) and B0 cos(i − θ).
    let n = 0.00113_f64;
    let r0 = (3.986004418e14 / (n * n)).cbrt();
    let (inc, tilt) = (51.6_f64.to_radians(), 9.41_f64.to_radians());
    let b0 = 1e-7 * 7.708e22 / r0.powi(3);
    let v_rel = n * r0 - 7.292115e-5 * r0 * inc.cos();
    let l = 2000.0;
    let (lo, hi) = (
        v_rel * b0 * (inc + tilt).cos() * l,
        v_rel * b0 * (inc - tilt).cos() * l,
    );
    let mut worst: f64 = 0.0;
    for k in 0..emf.len() {
        // Negative: the current flows up the line.
        assert!(emf[k] < 0.0 && i[k] < 0.0, "row {k}");
        assert!(
            -emf[k] > 0.97 * lo && -emf[k] < 1.03 * hi,
            "row {k}: {} V not in {lo}..{hi}",
            emf[k]
        );
        let law = (emf[k] + 20.0) / 450.0;
        assert!((i[k] - law).abs() <= 1e-12 * law.abs(), "row {k}");
        assert!((ohmic[k] - i[k] * i[k] * 400.0).abs() <= 1e-9 * ohmic[k]);
        assert!((contact[k] - (i[k] * i[k] * 50.0 - 20.0 * i[k])).abs() <= 1e-9 * contact[k]);
        worst = worst.max((drag[k] - ohmic[k] - contact[k]).abs() / drag[k]);
    }
    eprintln!(
        "EMF {:.1} .. {:.1} V (aligned-dipole bounds {lo:.1} .. {hi:.1} V), \
         worst |I EMF - I^2 R - contact| / (I EMF) = {worst:.1e}",
        emf.iter().cloned().fold(f64::INFINITY, f64::min),
        emf.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    assert!(worst < 1e-12);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let e = &summary["electrodynamic"];
    let f = |k: &str| e[k].as_f64().unwrap_or_else(|| panic!("{k}: {e}"));
    assert!(
        (f("drag_energy_j") - f("ohmic_energy_j") - f("contact_energy_j")).abs()
            <= 1e-9 * f("drag_energy_j")
    );
    // The mean drag power over the run lies within the rows' range.
    let mean = f("drag_energy_j") / 1800.0;
    let (dmin, dmax) = drag
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &d| (a.min(d), b.max(d)));
    assert!(mean >= dmin && mean <= dmax, "{mean} {dmin} {dmax}");
    assert!((f("max_current_a") - i.iter().map(|x| x.abs()).fold(0.0, f64::max)).abs() < 1e-3);
    // No structure: no contact columns, no contacts.csv.
    assert!(!dir.path().join("contacts.csv").exists());
}
