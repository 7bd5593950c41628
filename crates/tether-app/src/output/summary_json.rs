//! `summary.json`: every summary metric of a run at the top level, in SI
//! units with snake_case keys (`null` for a metric whose event did not
//! happen), together with the program, its version, the resolved scenario
//! and the run's events. The metrics are the fields of [`Summary`], the
//! space-tether ones (`contacts`, `first_contact_time_s`,
//! `max_contact_force_n`, `time_in_contact_s`, `face_impacts`,
//! `severance_time_s`, `beads_absorbed`) included for every scenario (0 or
//! `null` without a structure).
//!
//! ```json
//! {
//!   "program": "tether",
//!   "version": "0.1.0",
//!   "scenario_name": "nominal",
//!   "scenario": { ... },
//!   "line_fully_out_time_s": 3.1,
//!   "max_tension_n": 1234.5,
//!   "lead_impact_time_s": null,
//!   "contacts": 0,
//!   "first_contact_time_s": null,
//!   ...
//!   "events": [{"time_s": 0.0, "kind": "separation", "detail": ""}, ...]
//! }
//! ```

use std::io::{self, Write};

use serde_json::{Map, Value};
use tether_core::{Event, Summary};

/// Name of the program in output files.
pub const PROGRAM: &str = "tether";
/// Version of the program in output files.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The keys of `summary.json` that are not summary metrics.
pub const NON_METRIC_KEYS: [&str; 5] =
    ["program", "version", "scenario_name", "scenario", "events"];

/// Builds the `summary.json` document.
pub fn summary_document(
    scenario_name: &str,
    scenario: Value,
    summary: &Summary,
    events: &[Event],
) -> Value {
    let mut doc = Map::new();
    doc.insert("program".into(), PROGRAM.into());
    doc.insert("version".into(), VERSION.into());
    doc.insert("scenario_name".into(), scenario_name.into());
    doc.insert("scenario".into(), scenario);
    match serde_json::to_value(summary) {
        Ok(Value::Object(mut metrics)) => {
            // Point-mass ends: no `rigid_bodies` key (the files stay as
            // they were before rigid bodies existed).
            if summary.rigid_bodies.is_none() {
                metrics.remove("rigid_bodies");
            }
            // No `[electrodynamic]`: no `electrodynamic` key either.
            if summary.electrodynamic.is_none() {
                metrics.remove("electrodynamic");
            }
            doc.extend(metrics)
        }
        // A derived Serialize of a struct is always an object.
        other => unreachable!("Summary serialises to an object, got {other:?}"),
    }
    doc.insert(
        "events".into(),
        serde_json::to_value(events).unwrap_or_else(|_| Value::Array(Vec::new())),
    );
    Value::Object(doc)
}

/// Writes `doc` as pretty-printed JSON followed by a newline.
pub fn write_json(mut w: impl Write, doc: &Value) -> io::Result<()> {
    serde_json::to_writer_pretty(&mut w, doc)?;
    w.write_all(b"\n")?;
    w.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use tether_core::EventName;

    #[test]
    fn metrics_at_top_level() {
        let s = Summary {
            max_tension_n: 12.5,
            lead_impact_time_s: None,
            steps_accepted: 7,
            ..Default::default()
        };
        let ev = [Event {
            time_s: 0.0,
            kind: EventName::BeadRelease,
            detail: "bead 3".into(),
        }];
        let doc = summary_document("q", serde_json::json!({"a": 1}), &s, &ev);
        assert_eq!(doc["program"], "tether");
        assert_eq!(doc["version"], VERSION);
        assert_eq!(doc["scenario"]["a"], 1);
        assert_eq!(doc["max_tension_n"], 12.5);
        assert_eq!(doc["steps_accepted"], 7);
        assert!(doc["lead_impact_time_s"].is_null());
        assert_eq!(doc["events"][0]["kind"], "bead-release");
        assert_eq!(doc["events"][0]["detail"], "bead 3");
        for key in [
            "line_fully_out_time_s",
            "snatch_time_s",
            "max_follower_accel_g",
            "wall_time_s",
        ] {
            assert!(doc.get(key).is_some(), "{key}");
        }
        // The space-tether metrics: counts and times as numbers, null when
        // they did not occur.
        assert_eq!(doc["contacts"], 0);
        assert_eq!(doc["face_impacts"], 0);
        assert_eq!(doc["beads_absorbed"], 0);
        assert_eq!(doc["time_in_contact_s"], 0.0);
        for key in [
            "first_contact_time_s",
            "max_contact_force_n",
            "severance_time_s",
        ] {
            assert!(doc[key].is_null(), "{key}");
        }
        let s = Summary {
            contacts: 3,
            first_contact_time_s: Some(0.5),
            max_contact_force_n: Some(7.25),
            severance_time_s: Some(2.0),
            ..Default::default()
        };
        let doc2 = summary_document("q", Value::Null, &s, &[]);
        assert_eq!(doc2["contacts"], 3);
        assert_eq!(doc2["first_contact_time_s"], 0.5);
        assert_eq!(doc2["max_contact_force_n"], 7.25);
        assert_eq!(doc2["severance_time_s"], 2.0);
        let mut buf = Vec::new();
        write_json(&mut buf, &doc).unwrap();
        let back: Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!(back, doc);
    }
}
