//! `run.mcap`: the run as an MCAP file for Foxglove and other MCAP tools,
//! written while the samples stream in.
//!
//! Every channel uses JSON message encoding with a `jsonschema` schema.
//! Message log and publish times are the **simulated** time in nanoseconds,
//! `round(time_s × 10⁹)`, so a viewer's timeline is simulated time. Topics
//! (schema names in brackets; all SI units, named in the schemas):
//!
//! | topic | schema | fields |
//! | --- | --- | --- |
//! | `/lead`, `/follower` | `tether.Body` | `time_s`, `position`, `velocity`, `acceleration` (each `{x, y, z}`), `speed` |
//! | `/reel` | `tether.Reel` | `time_s`, `line_out_m`, `line_out_rate_m_s`, `resistance_n` |
//! | `/tension` | `tether.Tension` | `time_s`, `tension_n` (one per element, from the lead), `max_tension_n`, `max_tension_element`, `tension_lead_end_n`, `tension_follower_end_n` |
//! | `/beads` | `tether.Beads` | `time_s`, `released`, `positions` (bead 1..n−1, `{x, y, z}` or `null` while on the reel) |
//! | `/events` | `tether.Event` | `time_s`, `kind`, `detail` |
//! | `/scene` | `foxglove.SceneUpdate` | entity `tether` in frame `world`: the line strip lead → released beads → follower, and the two bodies as spheres |
//!
//! Every topic but `/events` has one message per sample. The resolved
//! scenario is stored as the metadata record `scenario`.

use std::collections::BTreeMap;
use std::io::{self, Seek, Write};

use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use serde::Serialize;
use serde_json::{json, Value};
use tether_core::{Event, Sample};

use super::foxglove::{self, SceneStyle, Xyz};
use super::timeseries_csv::norm3;

/// Message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";
/// Schema encoding of every schema.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// The topics, in channel order.
pub const TOPICS: [&str; 7] = [
    "/lead",
    "/follower",
    "/reel",
    "/tension",
    "/beads",
    "/events",
    "/scene",
];

/// The simulated time `time_s` in whole nanoseconds (rounded; negative
/// times and NaN map to 0).
pub fn time_ns(time_s: f64) -> u64 {
    let ns = (time_s * 1e9).round();
    if ns > 0.0 {
        ns as u64
    } else {
        0
    }
}

#[derive(Serialize)]
struct BodyMsg {
    time_s: f64,
    position: Xyz,
    velocity: Xyz,
    acceleration: Xyz,
    speed: f64,
}

#[derive(Serialize)]
struct ReelMsg {
    time_s: f64,
    line_out_m: f64,
    line_out_rate_m_s: f64,
    resistance_n: f64,
}

#[derive(Serialize)]
struct TensionMsg<'a> {
    time_s: f64,
    tension_n: &'a [f64],
    max_tension_n: f64,
    max_tension_element: usize,
    tension_lead_end_n: f64,
    tension_follower_end_n: f64,
}

#[derive(Serialize)]
struct BeadsMsg {
    time_s: f64,
    released: usize,
    positions: Vec<Option<Xyz>>,
}

#[derive(Serialize)]
struct EventMsg<'a> {
    time_s: f64,
    kind: &'a str,
    detail: &'a str,
}

fn num(d: &str) -> Value {
    json!({"type": "number", "description": d})
}

fn vec3(d: &str) -> Value {
    json!({
        "type": "object",
        "description": d,
        "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
        "required": ["x", "y", "z"],
    })
}

fn schema(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default();
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

/// The (schema name, JSON schema) of each topic, in [`TOPICS`] order.
pub fn topic_schemas() -> [(&'static str, Value); 7] {
    let body = schema(
        "tether.Body",
        "State of an end body (SI units, world frame: x forward, y to the side, z up)",
        json!({
            "time_s": num("Simulated time, s"),
            "position": vec3("Position, m"),
            "velocity": vec3("Velocity, m/s"),
            "acceleration": vec3("Acceleration, m/s^2"),
            "speed": num("Speed |v|, m/s"),
        }),
    );
    [
        ("tether.Body", body.clone()),
        ("tether.Body", body),
        (
            "tether.Reel",
            schema(
                "tether.Reel",
                "Reel state",
                json!({
                    "time_s": num("Simulated time, s"),
                    "line_out_m": num("Line paid out, m"),
                    "line_out_rate_m_s": num("Line-out rate, m/s"),
                    "resistance_n": num("Reel resistance acting now, N (0 when locked or stalled)"),
                }),
            ),
        ),
        (
            "tether.Tension",
            schema(
                "tether.Tension",
                "Element tensions",
                json!({
                    "time_s": num("Simulated time, s"),
                    "tension_n": {"type": "array", "items": {"type": "number"}, "description": "Tension of every element from the lead (element 0 leaves the reel), N; 0 for elements not yet out"},
                    "max_tension_n": num("Largest element tension, N"),
                    "max_tension_element": {"type": "integer", "minimum": 0, "description": "Element carrying it"},
                    "tension_lead_end_n": num("Tension of element 0 (at the lead), N"),
                    "tension_follower_end_n": num("Tension of the element attached to the follower, N"),
                }),
            ),
        ),
        (
            "tether.Beads",
            schema(
                "tether.Beads",
                "Bead positions",
                json!({
                    "time_s": num("Simulated time, s"),
                    "released": {"type": "integer", "minimum": 0, "description": "Number of beads in the air"},
                    "positions": {
                        "type": "array",
                        "description": "Position of bead 1..n-1 (from the lead), m; null while the bead is on the reel",
                        "items": {"anyOf": [vec3("Bead position, m"), {"type": "null"}]},
                    },
                }),
            ),
        ),
        (
            "tether.Event",
            schema(
                "tether.Event",
                "A discrete event of the run",
                json!({
                    "time_s": num("Simulated time, s"),
                    "kind": {"type": "string", "enum": ["separation", "bead-release", "line-fully-out", "reel-stall", "reel-restart", "snatch", "ground-impact"], "description": "What happened"},
                    "detail": {"type": "string", "description": "Which node or element, in words"},
                }),
            ),
        ),
        (
            foxglove::SCENE_UPDATE_SCHEMA_NAME,
            foxglove::scene_update_schema(),
        ),
    ]
}

/// Facts written into the file besides the messages.
#[derive(Debug, Clone)]
pub struct McapInfo {
    /// Scenario name.
    pub scenario_name: String,
    /// The resolved scenario (stored as JSON text in the `scenario`
    /// metadata record).
    pub scenario: Value,
    /// How `/scene` draws the bodies.
    pub style: SceneStyle,
}

/// Index of each channel in [`TOPICS`].
#[derive(Debug, Clone, Copy)]
enum Channel {
    Lead = 0,
    Follower,
    Reel,
    Tension,
    Beads,
    Events,
    Scene,
}

/// Streams a run into an MCAP file.
pub struct McapRun<W: Write + Seek> {
    w: Writer<W>,
    channel_ids: [u16; 7],
    sequence: [u32; 7],
    style: SceneStyle,
    buf: Vec<u8>,
    points: Vec<[f64; 3]>,
}

fn to_io(e: mcap::McapError) -> io::Error {
    match e {
        mcap::McapError::Io(e) => e,
        other => io::Error::other(other.to_string()),
    }
}

impl<W: Write + Seek> McapRun<W> {
    /// Starts the file: header, schemas, channels and the scenario metadata.
    pub fn new(inner: W, info: &McapInfo) -> io::Result<Self> {
        let opts = WriteOptions::new().library(format!(
            "{}/{}; {}",
            super::summary_json::PROGRAM,
            super::summary_json::VERSION,
            mcap::LIBRARY_IDENTIFIER
        ));
        let mut w = opts.create(inner).map_err(to_io)?;
        let mut channel_ids = [0u16; 7];
        let no_meta = BTreeMap::new();
        for (i, (name, schema)) in topic_schemas().iter().enumerate() {
            let data = serde_json::to_vec(schema)?;
            let sid = w.add_schema(name, SCHEMA_ENCODING, &data).map_err(to_io)?;
            channel_ids[i] = w
                .add_channel(sid, TOPICS[i], MESSAGE_ENCODING, &no_meta)
                .map_err(to_io)?;
        }
        let mut meta = BTreeMap::new();
        meta.insert(
            "program".to_string(),
            super::summary_json::PROGRAM.to_string(),
        );
        meta.insert(
            "version".to_string(),
            super::summary_json::VERSION.to_string(),
        );
        meta.insert("name".to_string(), info.scenario_name.clone());
        meta.insert("json".to_string(), info.scenario.to_string());
        w.write_metadata(&Metadata {
            name: "scenario".into(),
            metadata: meta,
        })
        .map_err(to_io)?;
        Ok(McapRun {
            w,
            channel_ids,
            sequence: [0; 7],
            style: info.style,
            buf: Vec::with_capacity(4096),
            points: Vec::new(),
        })
    }

    fn emit<T: Serialize>(&mut self, ch: Channel, t_ns: u64, msg: &T) -> io::Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg)?;
        let i = ch as usize;
        let header = MessageHeader {
            channel_id: self.channel_ids[i],
            sequence: self.sequence[i],
            log_time: t_ns,
            publish_time: t_ns,
        };
        self.sequence[i] = self.sequence[i].wrapping_add(1);
        self.w
            .write_to_known_channel(&header, &self.buf)
            .map_err(to_io)
    }

    /// Writes the messages of one sample on every topic but `/events`.
    pub fn write_sample(&mut self, s: &Sample) -> io::Result<()> {
        let t = time_ns(s.time_s);
        let body = |b: &tether_core::output::BodyState| BodyMsg {
            time_s: s.time_s,
            position: b.position_m.into(),
            velocity: b.velocity_m_s.into(),
            acceleration: b.acceleration_m_s2.into(),
            speed: norm3(&b.velocity_m_s),
        };
        self.emit(Channel::Lead, t, &body(&s.lead))?;
        self.emit(Channel::Follower, t, &body(&s.follower))?;
        self.emit(
            Channel::Reel,
            t,
            &ReelMsg {
                time_s: s.time_s,
                line_out_m: s.line_out_m,
                line_out_rate_m_s: s.line_out_rate_m_s,
                resistance_n: s.reel_resistance_n,
            },
        )?;
        self.emit(
            Channel::Tension,
            t,
            &TensionMsg {
                time_s: s.time_s,
                tension_n: &s.tension_n,
                max_tension_n: s.max_tension_n,
                max_tension_element: s.max_tension_element,
                tension_lead_end_n: s.tension_lead_end_n,
                tension_follower_end_n: s.tension_follower_end_n,
            },
        )?;
        let released = |p: &[f64; 3]| p.iter().all(|c| c.is_finite());
        let positions: Vec<Option<Xyz>> = s
            .bead_position_m
            .iter()
            .map(|p| released(p).then(|| Xyz::from(*p)))
            .collect();
        let n_released = positions.iter().filter(|p| p.is_some()).count();
        self.emit(
            Channel::Beads,
            t,
            &BeadsMsg {
                time_s: s.time_s,
                released: n_released,
                positions,
            },
        )?;
        let mut points = std::mem::take(&mut self.points);
        points.clear();
        points.push(s.lead.position_m);
        points.extend(s.bead_position_m.iter().filter(|p| released(p)).copied());
        points.push(s.follower.position_m);
        let scene = foxglove::scene_update(t, &points, &self.style);
        self.points = points;
        self.emit(Channel::Scene, t, &scene)
    }

    /// Writes one event on `/events`.
    pub fn write_event(&mut self, e: &Event) -> io::Result<()> {
        self.emit(
            Channel::Events,
            time_ns(e.time_s),
            &EventMsg {
                time_s: e.time_s,
                kind: e.kind.as_str(),
                detail: &e.detail,
            },
        )
    }

    /// Writes the summary section and footer; returns the underlying writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.w.finish().map_err(to_io)?;
        Ok(self.w.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;
    use tether_core::EventName;

    #[test]
    fn times_round_to_ns() {
        assert_eq!(time_ns(0.0), 0);
        assert_eq!(time_ns(0.15000000000000002), 150_000_000);
        assert_eq!(time_ns(45.0), 45_000_000_000);
        assert_eq!(time_ns(-1.0), 0);
        assert_eq!(time_ns(f64::NAN), 0);
    }

    #[test]
    fn writes_a_readable_file() {
        let info = McapInfo {
            scenario_name: "t".into(),
            scenario: json!({"k": 1}),
            style: SceneStyle::for_bodies(0.1, 0.1, 100.0),
        };
        let mut m = McapRun::new(Cursor::new(Vec::new()), &info).unwrap();
        let mut s = Sample {
            tension_n: vec![1.0, 2.0, 3.0],
            bead_position_m: vec![[f64::NAN; 3], [1.0, 2.0, 3.0]],
            ..Default::default()
        };
        for k in 0..3 {
            s.time_s = k as f64 * 0.05;
            m.write_sample(&s).unwrap();
        }
        m.write_event(&Event {
            time_s: 0.07,
            kind: EventName::Snatch,
            detail: String::new(),
        })
        .unwrap();
        let bytes = m.finish().unwrap().into_inner();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let stats = summary.stats.unwrap();
        assert_eq!(stats.message_count, 3 * 6 + 1);
        let topics: Vec<_> = summary.channels.values().map(|c| c.topic.clone()).collect();
        for t in TOPICS {
            assert!(topics.contains(&t.to_string()), "{t}");
        }
        let mut beads = 0;
        for msg in mcap::MessageStream::new(&bytes).unwrap() {
            let msg = msg.unwrap();
            assert_eq!(msg.channel.message_encoding, "json");
            let schema = msg.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "jsonschema");
            let v: Value = serde_json::from_slice(&msg.data).unwrap();
            let t = match v.get("time_s") {
                Some(t) => time_ns(t.as_f64().unwrap()),
                None => {
                    let ts = &v["entities"][0]["timestamp"];
                    ts["sec"].as_u64().unwrap() * 1_000_000_000 + ts["nsec"].as_u64().unwrap()
                }
            };
            assert_eq!(msg.log_time, t);
            assert_eq!(msg.publish_time, t);
            if msg.channel.topic == "/beads" {
                assert!(v["positions"][0].is_null());
                assert_eq!(v["positions"][1]["z"], 3.0);
                assert_eq!(v["released"], 1);
                beads += 1;
            }
            if msg.channel.topic == "/scene" {
                assert_eq!(schema.name, "foxglove.SceneUpdate");
                assert_eq!(
                    v["entities"][0]["lines"][0]["points"]
                        .as_array()
                        .unwrap()
                        .len(),
                    3
                );
            }
        }
        assert_eq!(beads, 3);
    }
}
