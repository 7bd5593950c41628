//! The outputs of a run with a structure: `summary.json`'s contact metrics,
//! the contact columns of `timeseries.csv`, `contacts.csv`, the `/contacts`
//! topic and the structure and contact entities of `/scene` in `run.mcap`,
//! and the rows of the printed summary table.
//!
//! The case: a 2 m tether of 4 beads hanging from a fixed lead swings (the
//! follower starts at 5 m/s sideways) up into the edge of a horizontal
//! panel above it, bends round the edge and swings back off it (flat
//! Earth, vacuum, 1.5 s).
//!
//! Each output is checked against the others and against the geometry of
//! the panel, not against an earlier run: the contact points lie on the
//! panel's edge, `contacts.csv` has as many rows at each time as that time's
//! `active_contacts`, `contact_force_n` is the sum of the rows' force
//! magnitudes, the sampled largest force does not exceed the summary's
//! (taken at every step), the first `contact-made` event is at
//! `first_contact_time_s`, the time in contact agrees with the samples in
//! contact, and the MCAP file carries the same contacts.
//!
//! The same checks run on the outputs the `tether` binary writes for the
//! scenario file, on those it writes for an oblique variant (the follower
//! also starts along the edge, so the contact slides and the follower
//! strikes the panel: the along-edge force is held to the friction cone),
//! and on those [`RunOutput`] writes for the case built in code (which
//! needs no scenario parsing).

mod common;

use common::Table;
use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::process::{Command, Output};

use serde_json::{json, Value};
use tether_app::output::foxglove::SceneStyle;
use tether_app::output::mcap_writer::McapInfo;
use tether_app::output::summary_json::summary_document;
use tether_app::output::timeseries_csv::{COLUMNS, CONTACTS_COLUMNS, CONTACT_COLUMNS};
use tether_app::output::RunOutput;
use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Damping, Deployment, EndMotion, QuadConfig};
use tether_core::{RunOptions, Simulation, SystemConfig};

const BIN: &str = env!("CARGO_BIN_EXE_tether");

const OUTPUT_RATE_HZ: f64 = 1000.0;
const END_TIME_S: f64 = 1.5;
const FRICTION: f64 = 0.3;
const QUAD_NAME: &str = "solar panel";
/// The panel: horizontal, 0.6 m below the lead, from x = 0.8 m outwards.
/// Edge 3 runs from corner 3 to corner 0, along y at x = 0.8 m: the edge
/// the swinging line meets.
const CORNERS: [[f64; 3]; 4] = [
    [0.8, -1.0, -0.6],
    [2.0, -1.0, -0.6],
    [2.0, 1.0, -0.6],
    [0.8, 1.0, -0.6],
];
const CONTACT_EDGE: usize = 3;

/// The case as a scenario file.
const SPACE_SCENARIO: &str = r#"
name = "edge-swing"
units = "si"

[simulation]
end_time = 1.5
output_rate = 1000
rtol = 1e-8
atol = 1e-9

[environment]
gravity = 9.81
atmosphere = "vacuum"
ground = false

[release]
altitude = 0

[lead]
mass = 100
area = 0
motion = "fixed"

[follower]
mass = 1
area = 0
velocity = [5, 0, 0]

[tether]
length = 2
linear_density = 0.01
diameter = 0.001
stiffness = 1e4
damping_ratio = 0
beads = 4

[deployment]
method = "fully-deployed"
direction = [0, 0, -1]

[[structure.quad]]
name = "solar panel"
corners = [[0.8, -1, -0.6], [2, -1, -0.6], [2, 1, -0.6], [0.8, 1, -0.6]]
thickness = 0.01
friction = 0.3
restitution = 0.5
"#;

/// The same case built in code.
fn space_config() -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.ground = false;
    c.environment.gravity_m_s2 = 9.81;
    c.lead.motion = EndMotion::Fixed;
    c.lead.mass_kg = 100.0;
    c.lead.reference_area_m2 = 0.0;
    c.follower.reference_area_m2 = 0.0;
    c.initial.lead_position_m = [0.0; 3];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = Some([5.0, 0.0, 0.0]);
    c.deployment = Deployment::FullyDeployed {
        direction: Some([0.0, 0.0, -1.0]),
    };
    c.follower.mass_kg = 1.0;
    c.tether.length_m = 2.0;
    c.tether.linear_density_kg_m = 0.01;
    c.tether.diameter_m = 0.001;
    c.tether.axial_stiffness_n = 1e4;
    c.tether.beads = 4;
    c.tether.damping = Damping::Ratio { ratio: 0.0 };
    c.solver.end_time_s = END_TIME_S;
    c.solver.rtol = 1e-8;
    c.solver.atol = 1e-9;
    c.space.quads.push(QuadConfig {
        name: QUAD_NAME.into(),
        corners_m: CORNERS.to_vec(),
        thickness_m: 0.01,
        friction: FRICTION,
        restitution: 0.5,
    });
    c
}

fn tether(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run tether")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Distance of `p` from the segment `a`–`b`.
fn distance_to_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let len2 = ab.iter().map(|x| x * x).sum::<f64>();
    let s = (ap.iter().zip(&ab).map(|(x, y)| x * y).sum::<f64>() / len2).clamp(0.0, 1.0);
    norm([ap[0] - s * ab[0], ap[1] - s * ab[1], ap[2] - s * ab[2]])
}

/// Equal to within a few ulps.
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} = {}", v[key]))
}

/// Every check of the outputs in `dir` of the edge-swing case.
fn check_space_outputs(dir: &Path) -> Table {
    // The four outputs, no temporaries.
    assert_eq!(
        names_in(dir),
        ["contacts.csv", "run.mcap", "summary.json", "timeseries.csv"]
    );
    let s: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let ts = Table::read(&dir.join("timeseries.csv"));
    let cs = Table::read(&dir.join("contacts.csv"));

    // timeseries.csv: the Frost columns, then the two contact columns.
    let mut want: Vec<&str> = COLUMNS.to_vec();
    want.extend(CONTACT_COLUMNS);
    assert_eq!(ts.header, want);
    assert_eq!(
        &want[want.len() - 2..],
        ["contact_force_n", "active_contacts"]
    );
    assert_eq!(
        cs.header,
        [
            "time_s",
            "id",
            "quad",
            "edge",
            "element",
            "point_x_m",
            "point_y_m",
            "point_z_m",
            "force_x_n",
            "force_y_n",
            "force_z_n",
            "sliding",
        ]
    );
    assert_eq!(cs.header, CONTACTS_COLUMNS);
    let t = ts.f64s("time_s");
    assert_eq!(t.len(), (END_TIME_S * OUTPUT_RATE_HZ).round() as usize + 1);

    // summary.json: the run made contact; every metric is there (nulls for
    // what did not happen).
    let n_contacts = s["contacts"].as_u64().expect("contacts") as usize;
    assert!(n_contacts >= 1, "no contact: {s}");
    let first = num(&s, "first_contact_time_s");
    let max_force = num(&s, "max_contact_force_n");
    let in_contact = num(&s, "time_in_contact_s");
    assert!(max_force > 0.0 && in_contact > 0.0);
    assert!(s["severance_time_s"].is_null());
    assert_eq!(s["beads_absorbed"], 0);

    // Events: the first contact-made is at first_contact_time_s; one
    // contact-made per contact; contacts are released.
    let events = s["events"].as_array().unwrap();
    let made: Vec<f64> = events
        .iter()
        .filter(|e| e["kind"] == "contact-made")
        .map(|e| e["time_s"].as_f64().unwrap())
        .collect();
    assert_eq!(made.len(), n_contacts, "{events:?}");
    assert_eq!(made[0], first);
    assert!(events.iter().any(|e| e["kind"] == "contact-released"));
    let impacts = events.iter().filter(|e| e["kind"] == "face-impact").count();
    assert_eq!(s["face_impacts"].as_u64(), Some(impacts as u64));

    // contacts.csv against timeseries.csv: as many rows at each time as
    // active_contacts there, whose force magnitudes sum to contact_force_n.
    let active = ts.usizes("active_contacts");
    let total = ts.f64s("contact_force_n");
    assert_eq!(cs.rows.len(), active.iter().sum::<usize>());
    assert!(!cs.rows.is_empty());
    let ct = cs.f64s("time_s");
    let fx = cs.f64s("force_x_n");
    let fy = cs.f64s("force_y_n");
    let fz = cs.f64s("force_z_n");
    let px = cs.f64s("point_x_m");
    let py = cs.f64s("point_y_m");
    let pz = cs.f64s("point_z_m");
    let magnitude: Vec<f64> = (0..ct.len()).map(|k| norm([fx[k], fy[k], fz[k]])).collect();
    let mut at: BTreeMap<u64, (usize, f64)> = BTreeMap::new();
    for (k, &time) in ct.iter().enumerate() {
        let e = at.entry(time.to_bits()).or_default();
        e.0 += 1;
        e.1 += magnitude[k];
    }
    assert!(ct.windows(2).all(|w| w[1] >= w[0]), "rows in time order");
    for (i, &time) in t.iter().enumerate() {
        let (n, sum) = at.remove(&time.to_bits()).unwrap_or((0, 0.0));
        assert_eq!(n, active[i], "t = {time}");
        assert!(
            (sum - total[i]).abs() <= 1e-9 * total[i].max(1.0),
            "t = {time}: rows sum to {sum} N, contact_force_n = {}",
            total[i]
        );
    }
    assert!(
        at.is_empty(),
        "contacts.csv rows at times not in timeseries.csv"
    );
    // No contact before the first contact-made event.
    assert!(ct[0] >= first, "{} < {first}", ct[0]);

    // The largest sampled force is the summary's (taken at every step),
    // within the sampling: at 1 kHz it is not exceeded (beyond
    // interpolation) and is nearly reached.
    let sampled = magnitude.iter().copied().fold(0.0, f64::max);
    assert!(
        sampled <= max_force * 1.01,
        "sampled {sampled} N > summary {max_force} N"
    );
    assert!(
        sampled >= max_force * 0.5,
        "sampled {sampled} N << summary {max_force} N"
    );

    // Time in contact: the samples with a contact, within a sample interval
    // at each end of each contact interval.
    let dt = 1.0 / OUTPUT_RATE_HZ;
    let sampled_time = active.iter().filter(|&&n| n > 0).count() as f64 * dt;
    assert!(
        (sampled_time - in_contact).abs() <= 2.0 * dt * n_contacts as f64 + 1e-12,
        "{sampled_time} s of samples in contact, summary {in_contact} s"
    );

    // The geometry: every contact is on quad 0's edge 3 (x = 0.8 m,
    // z = -0.6 m, |y| <= 1 m), carried by an element of the line; the force
    // on the edge is within the friction cone about the plane normal to the
    // edge (its component along the edge at most μ times the rest).
    let (quad, edge, element, id) = (
        cs.usizes("quad"),
        cs.usizes("edge"),
        cs.usizes("element"),
        cs.usizes("id"),
    );
    let sliding: Vec<&str> = {
        let i = cs.col("sliding");
        cs.rows.iter().map(|r| r[i].as_str()).collect()
    };
    let (a, b) = (CORNERS[CONTACT_EDGE], CORNERS[(CONTACT_EDGE + 1) % 4]);
    for k in 0..ct.len() {
        assert_eq!((quad[k], edge[k]), (0, CONTACT_EDGE), "row {k}");
        assert!(
            (1..=5).contains(&element[k]),
            "row {k}: element {}",
            element[k]
        );
        assert!((1..=n_contacts).contains(&id[k]), "row {k}: id {}", id[k]);
        let d = distance_to_segment([px[k], py[k], pz[k]], a, b);
        assert!(d < 1e-6, "row {k}: {d} m off the edge");
        assert!(sliding[k] == "true" || sliding[k] == "false");
        // Edge direction: y. Along-edge (friction) force within μ of the rest.
        let along = fy[k].abs();
        let normal = (fx[k] * fx[k] + fz[k] * fz[k]).sqrt();
        assert!(
            along <= FRICTION * normal * (1.0 + 1e-6) + 1e-9,
            "row {k}: along-edge {along} N, normal {normal} N"
        );
    }

    check_mcap(dir, &t, &active, &cs, n_contacts);
    cs
}

/// `run.mcap`: the `/contacts` topic carries what `contacts.csv` has; the
/// `/scene` messages draw the named panel and the contacts.
fn check_mcap(dir: &Path, t: &[f64], active: &[usize], cs: &Table, n_contacts: usize) {
    let bytes = fs::read(dir.join("run.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    assert!(topics.contains(&"/contacts"), "{topics:?}");
    assert_eq!(topics.len(), 10, "{topics:?}");
    let mut contacts_msgs = Vec::new();
    let mut scenes = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        match m.channel.topic.as_str() {
            "/contacts" => {
                assert_eq!(m.channel.schema.as_ref().unwrap().name, "tether.Contacts");
                contacts_msgs.push((m.log_time, v));
            }
            "/scene" => scenes.push(v),
            _ => {}
        }
    }
    // One /contacts message per sample, as many contacts in all as CSV rows.
    assert_eq!(contacts_msgs.len(), t.len());
    let in_mcap: usize = contacts_msgs
        .iter()
        .map(|(_, v)| v["contacts"].as_array().unwrap().len())
        .sum();
    assert_eq!(in_mcap, cs.rows.len());
    let (fx, id) = (cs.f64s("force_x_n"), cs.usizes("id"));
    let mut row = 0;
    for (i, (log_time, v)) in contacts_msgs.iter().enumerate() {
        assert_eq!(*log_time, (t[i] * 1e9).round() as u64);
        // (serde_json's default float parsing may be one ulp off.)
        assert!(same(v["time_s"].as_f64().unwrap(), t[i]));
        assert_eq!(v["active"].as_u64().unwrap() as usize, active[i]);
        for c in v["contacts"].as_array().unwrap() {
            assert_eq!(c["quad_name"], QUAD_NAME);
            assert!(same(c["force"]["x"].as_f64().unwrap(), fx[row]));
            assert_eq!(c["id"].as_u64().unwrap() as usize, id[row]);
            row += 1;
        }
    }
    // The scene: the tether, the named panel (every message), the contacts.
    assert_eq!(scenes.len(), t.len());
    let mut max_spheres = 0;
    for (i, v) in scenes.iter().enumerate() {
        let ids: Vec<&str> = v["entities"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["id"].as_str().unwrap())
            .collect();
        assert_eq!(ids, ["tether", "structure", "contacts"]);
        let structure = &v["entities"][1];
        assert_eq!(structure["texts"][0]["text"], QUAD_NAME);
        assert_eq!(
            structure["metadata"][0],
            json!({"key": "quad 0", "value": QUAD_NAME})
        );
        let outline = structure["lines"][0]["points"].as_array().unwrap();
        assert_eq!(outline.len(), 4);
        assert_eq!(outline[3], json!({"x": 0.8, "y": 1.0, "z": -0.6}));
        let spheres = v["entities"][2]["spheres"].as_array().unwrap().len();
        assert_eq!(spheres, active[i]);
        max_spheres = max_spheres.max(spheres);
    }
    assert!(max_spheres >= 1 && n_contacts >= 1);
}

#[test]
fn binary_writes_the_contact_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("edge-swing.toml");
    fs::write(&scenario, SPACE_SCENARIO).unwrap();
    let out = tmp.path().join("out");
    let o = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    check_space_outputs(&out);

    // The printed table has the space rows, with the summary's values.
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    let s: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let value_of = |label: &str| -> String {
        let line = table
            .lines()
            .find(|l| l.starts_with(label) && l[label.len()..].starts_with("  "))
            .unwrap_or_else(|| panic!("no row {label} in\n{table}"));
        line[label.len()..].trim().to_string()
    };
    assert_eq!(value_of("contacts"), s["contacts"].to_string());
    assert_eq!(value_of("face impacts"), "0");
    assert_eq!(value_of("beads absorbed"), "0");
    assert_eq!(value_of("severance time"), "—");
    assert!(value_of("max contact force").ends_with(" N"));
    let first: f64 = value_of("first contact time")
        .trim_end_matches(" s")
        .parse()
        .unwrap();
    assert!((first - num(&s, "first_contact_time_s")).abs() <= 1e-5 * first.max(1.0));
    assert!(table.contains("time in contact"));
    // A missing value is a bare dash.
    assert!(!table.contains("— s") && !table.contains("— N"), "{table}");
    assert!(table.contains("contact-made"), "{table}");
    assert!(table.contains("contacts.csv"), "{table}");
}

#[test]
fn oblique_swing_slides_within_the_friction_cone() {
    // A sideways start (2 m/s along the edge as well): the line meets the
    // edge obliquely, slides along it and the follower strikes the panel's
    // underside.
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("edge-swing.toml");
    fs::write(&scenario, SPACE_SCENARIO).unwrap();
    let out = tmp.path().join("out");
    let o = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--set",
            "follower.velocity[1]=2",
            "--quiet",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cs = check_space_outputs(&out);
    // The case does exercise the cone: some rows slide, and the along-edge
    // force comes near its limit μ (check_space_outputs holds it below).
    let i = cs.col("sliding");
    assert!(cs.rows.iter().any(|r| r[i] == "true"), "no sliding contact");
    let (fx, fy, fz) = (
        cs.f64s("force_x_n"),
        cs.f64s("force_y_n"),
        cs.f64s("force_z_n"),
    );
    let ratio = (0..fx.len())
        .map(|k| fy[k].abs() / fx[k].hypot(fz[k]).max(1e-300))
        .fold(0.0, f64::max);
    assert!(ratio > 0.9 * FRICTION, "largest along-edge ratio {ratio}");
    // The contact point moves along the edge.
    let y = cs.f64s("point_y_m");
    assert!(y.iter().any(|&y| y.abs() > 0.1), "{:?}", &y[..5]);
}

#[test]
fn run_output_writes_the_contact_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let config = space_config();
    let sim = Simulation::new(&config).unwrap();
    let info = McapInfo {
        scenario_name: "edge-swing".into(),
        scenario: json!({}),
        style: SceneStyle::for_bodies(0.0, 0.0, config.tether.length_m),
        quads: config.space.quads.clone(),
    };
    let mut output = RunOutput::create(&out, &info).unwrap();
    let opts = RunOptions::with_output_rate(OUTPUT_RATE_HZ).unwrap();
    let summary = sim.run(&opts, &mut output).unwrap();
    let rows = output.contact_rows();
    assert_eq!(output.samples(), 1501);
    let doc = summary_document("edge-swing", json!({}), &summary, output.events());
    let paths = output.finish(&doc).unwrap();
    assert_eq!(paths.len(), 4);
    check_space_outputs(&out);
    assert_eq!(
        Table::read(&out.join("contacts.csv")).rows.len() as u64,
        rows
    );
    // summary.json holds the engine's summary.
    let s: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["contacts"].as_u64().unwrap() as usize, summary.contacts);
    assert_eq!(
        s["max_contact_force_n"].as_f64(),
        summary.max_contact_force_n
    );
    assert_eq!(
        s["time_in_contact_s"].as_f64(),
        Some(summary.time_in_contact_s)
    );
}

#[test]
fn frost_outputs_have_no_contact_parts() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("small.toml");
    fs::write(
        &scenario,
        common::SMALL_SCENARIO.replace("end_time = 10", "end_time = 1"),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = tether(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        names_in(&out),
        ["run.mcap", "summary.json", "timeseries.csv"]
    );
    assert_eq!(Table::read(&out.join("timeseries.csv")).header, COLUMNS);
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    for label in [
        "contacts ",
        "first contact time",
        "max contact force",
        "time in contact",
        "face impacts",
        "severance time",
        "beads absorbed",
    ] {
        assert!(!table.contains(label), "{label} in\n{table}");
    }
    assert!(table.contains('—') && !table.contains("— s"), "{table}");
    // summary.json has the space metrics all the same (0 / null).
    let s: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["contacts"], 0);
    assert!(s["first_contact_time_s"].is_null());
    assert!(s["max_contact_force_n"].is_null());
    assert_eq!(s["time_in_contact_s"], 0.0);
    let bytes = fs::read(out.join("run.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(summary.channels.values().all(|c| c.topic != "/contacts"));
}
