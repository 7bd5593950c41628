//! `tether run --nodes`: nodes.csv, elements.csv and the MCAP topic
//! /nodes, checked against the other outputs of the same run (the bead
//! positions of /beads and the end bodies of timeseries.csv, the tensions
//! of /tension) and against the documented schema; and a run without the
//! flag writes exactly what it did before (the same timeseries.csv and
//! summary metrics, no node files), removing node files an earlier run
//! left.

mod common;

use std::fs;
use std::path::Path;
use std::process::Command;

use common::Table;
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_tether");

fn run(dir: &Path, out: &str, extra: &[&str]) {
    let scenario = dir.join("small.toml");
    fs::write(&scenario, common::SMALL_SCENARIO).unwrap();
    let mut args = vec![
        "run".to_string(),
        scenario.display().to_string(),
        "--out".into(),
        dir.join(out).display().to_string(),
        "--quiet".into(),
        "--set".into(),
        "simulation.output_rate=50".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = Command::new(BIN).args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The JSON messages of `topic` in an MCAP file.
fn messages(path: &Path, topic: &str) -> Vec<Value> {
    let bytes = fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect()
}

fn xyz(v: &Value) -> Option<[f64; 3]> {
    v.as_object()
        .map(|o| ["x", "y", "z"].map(|k| o[k].as_f64().unwrap()))
}

#[test]
fn nodes_flag_writes_node_and_element_tables_consistent_with_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    run(dir, "plain", &[]);
    run(dir, "nodes", &["--nodes"]);
    let plain = dir.join("plain");
    let nodes = dir.join("nodes");
    assert!(!plain.join("nodes.csv").exists() && !plain.join("elements.csv").exists());
    assert!(messages(&plain.join("run.mcap"), "/nodes").is_empty());
    // The flag changes no other output.
    assert_eq!(
        fs::read(plain.join("timeseries.csv")).unwrap(),
        fs::read(nodes.join("timeseries.csv")).unwrap()
    );
    let summary = |d: &Path| -> Value {
        let mut v: Value =
            serde_json::from_str(&fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    assert_eq!(summary(&plain), summary(&nodes));

    let ts = Table::read(&nodes.join("timeseries.csv"));
    let samples = ts.rows.len();
    let elements = 11;
    let nt = Table::read(&nodes.join("nodes.csv"));
    let et = Table::read(&nodes.join("elements.csv"));
    assert_eq!(nt.rows.len(), samples * (elements + 1));
    assert_eq!(et.rows.len(), samples * elements);
    // The ends of nodes.csv are the bodies of timeseries.csv.
    let (nx, node) = (nt.f64s("x_m"), nt.usizes("node"));
    let (lead_x, follower_x) = (ts.f64s("lead_x_m"), ts.f64s("follower_x_m"));
    for i in 0..samples {
        assert_eq!(node[i * (elements + 1)], 0);
        assert_eq!(nx[i * (elements + 1)], lead_x[i]);
        assert_eq!(nx[i * (elements + 1) + elements], follower_x[i]);
    }
    // The beads of nodes.csv and of /nodes are those of /beads; the
    // tensions of elements.csv are those of /tension.
    let beads = messages(&nodes.join("run.mcap"), "/beads");
    let tension = messages(&nodes.join("run.mcap"), "/tension");
    let node_msgs = messages(&nodes.join("run.mcap"), "/nodes");
    assert_eq!(node_msgs.len(), samples);
    let et_tension = et.f64s("tension_n");
    let et_strain = et.strs("strain");
    let mut nan_strain = 0;
    for i in 0..samples {
        let b = beads[i]["positions"].as_array().unwrap();
        let m = &node_msgs[i];
        let pos = m["position"].as_array().unwrap();
        assert_eq!(pos.len(), elements + 1);
        for j in 1..elements {
            assert_eq!(xyz(&b[j - 1]), xyz(&pos[j]), "sample {i} bead {j}");
            let row = i * (elements + 1) + j;
            match xyz(&pos[j]) {
                Some(p) => assert_eq!(p[0], nx[row]),
                None => assert!(nx[row].is_nan()),
            }
            // A released bead has a drag and an acceleration; one on the
            // reel has none.
            assert_eq!(xyz(&pos[j]).is_some(), xyz(&m["drag"][j]).is_some());
            assert_eq!(xyz(&pos[j]).is_some(), xyz(&m["acceleration"][j]).is_some());
        }
        let t = tension[i]["tension_n"].as_array().unwrap();
        let strain = m["strain"].as_array().unwrap();
        assert_eq!(strain.len(), elements);
        for e in 0..elements {
            assert_eq!(t[e].as_f64().unwrap(), et_tension[i * elements + e]);
            match strain[e].as_f64() {
                Some(x) => assert_eq!(x, et_strain[i * elements + e].parse::<f64>().unwrap()),
                None => {
                    nan_strain += 1;
                    assert_eq!(et_strain[i * elements + e], "NaN");
                }
            }
        }
    }
    // Pop-out: elements on the reel at the start have no strain.
    assert!(nan_strain > 0);

    // A run without the flag into the same directory removes the node files.
    let scenario = dir.join("small.toml");
    let o = Command::new(BIN)
        .args(["run", &scenario.display().to_string(), "--out"])
        .arg(&nodes)
        .args(["--quiet", "--set", "simulation.output_rate=50"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(!nodes.join("nodes.csv").exists() && !nodes.join("elements.csv").exists());
}

#[test]
fn nodes_schema_is_documented_and_names_every_field() {
    let s = tether_app::output::mcap_writer::nodes_schema();
    let props = s["properties"].as_object().unwrap();
    for k in [
        "time_s",
        "position",
        "velocity",
        "acceleration",
        "drag",
        "strain",
        "strain_rate_1_s",
    ] {
        assert!(props.contains_key(k), "{k}");
        assert!(!props[k]["description"].as_str().unwrap().is_empty(), "{k}");
    }
    let doc = fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/scenario.md"
    ))
    .unwrap();
    for k in ["`nodes.csv`", "`elements.csv`", "`/nodes`", "tether.Nodes"] {
        assert!(doc.contains(k), "docs/scenario.md does not mention {k}");
    }
    for c in tether_app::output::nodes_csv::NODES_COLUMNS
        .iter()
        .chain(&tether_app::output::nodes_csv::ELEMENTS_COLUMNS)
    {
        let stem = c.trim_end_matches("_n").trim_end_matches("_m_s2");
        assert!(
            doc.contains(stem),
            "docs/scenario.md does not name column {c}"
        );
    }
}

#[test]
fn nodes_flag_counts_in_the_output_bound() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("small.toml");
    fs::write(&scenario, common::SMALL_SCENARIO).unwrap();
    // 10 s at 100 kHz: 1e6 samples; about 2.5 KiB each without the node
    // states (fits in 4 GiB), about 11 KiB with them (does not).
    let rate = "simulation.output_rate=100000";
    let o = Command::new(BIN)
        .args(["check", &scenario.display().to_string(), "--set", rate])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(BIN)
        .args([
            "run",
            &scenario.display().to_string(),
            "--nodes",
            "--quiet",
            "--set",
            rate,
        ])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("simulation.output_rate") && e.contains("node states"),
        "{e}"
    );
    assert!(!tmp.path().join("small").exists());
}
