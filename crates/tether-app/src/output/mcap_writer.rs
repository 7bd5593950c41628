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
//! | `/scene` | `foxglove.SceneUpdate` | entity `tether` in frame `world`: the line strip lead → released beads → follower, and the two bodies as spheres (a rigid body: a box along its body x axis and a nose arrow, `pose.orientation` = its attitude quaternion); with a structure also the entities `structure` (the quads, outlined and named) and `contacts` (contact points, force arrows, labels) — see [`foxglove`] |
//! | `/log` | `foxglove.Log` | every event once more, for Foxglove's Log panel: `timestamp`, `level` (2 = info; 3 = warning for `line-through-panel`), `message` ("snatch-load (…) at 6.76 s"), `name` = `tether` |
//! | `/tf` | `foxglove.FrameTransform` | two per sample: frames `lead` and `follower` in `world` (translation = the body's position, identity rotation; a rigid body's centre of mass and attitude), so the 3D panel's display frame can follow a body |
//! | `/nodes` (`tether run --nodes` only) | `tether.Nodes` | `time_s`; `position`, `velocity`, `acceleration`, `drag` of node 0 (the lead), the beads 1..n−1 and node n (the follower), `{x, y, z}` or `null` while a bead is on the reel; `strain`, `strain_rate_1_s` of elements 0..n−1 (number, or `null` for one not in the air) — see [`nodes_schema`] |
//! | `/contacts` (structure only) | `tether.Contacts` | `time_s`, `active`, `contact_force_n` (sum of magnitudes), `contacts`: one object per active contact with `id`, `quad`, `quad_name`, `edge`, `element`, `point`, `force` (`{x, y, z}`, of the tether on the structure), `force_n` (magnitude), `sliding` |
//!
//! The schemas of the `foxglove.*` topics are Foxglove's published files,
//! vendored unchanged ([`foxglove`]). Every topic but `/events` and `/log`
//! has one message per sample (`/tf` two). The resolved
//! scenario is stored as the metadata record `scenario`. `/contacts` exists
//! only when the scenario has quads ([`topics`]).

use std::collections::BTreeMap;
use std::io::{self, Seek, Write};

use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use serde::Serialize;
use serde_json::{json, Value};
use tether_core::config::QuadConfig;
use tether_core::{Event, EventName, Sample};

use super::foxglove::{self, SceneEntity, SceneStyle, Xyz};
use super::timeseries_csv::norm3;

/// Message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";
/// Schema encoding of every schema.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// The topics of every run, in channel order.
pub const TOPICS: [&str; 9] = [
    "/lead",
    "/follower",
    "/reel",
    "/tension",
    "/beads",
    "/events",
    "/scene",
    "/log",
    "/tf",
];

/// The topic of the contact list, after [`TOPICS`] when the scenario has a
/// structure.
pub const CONTACTS_TOPIC: &str = "/contacts";
/// Schema name of [`CONTACTS_TOPIC`].
pub const CONTACTS_SCHEMA_NAME: &str = "tether.Contacts";

/// The topic of the node states, added by [`McapRun::add_nodes_topic`]
/// (`tether run --nodes`) after the others.
pub const NODES_TOPIC: &str = "/nodes";
/// Schema name of [`NODES_TOPIC`].
pub const NODES_SCHEMA_NAME: &str = "tether.Nodes";

/// The topics of a run, in channel order: [`TOPICS`], and
/// [`CONTACTS_TOPIC`] when `structure` (the scenario has quads).
pub fn topics(structure: bool) -> Vec<&'static str> {
    let mut t = TOPICS.to_vec();
    if structure {
        t.push(CONTACTS_TOPIC);
    }
    t
}

/// Every event kind, in declaration order (the `enum` of the
/// `tether.Event` schema).
pub const EVENT_KINDS: [EventName; 19] = [
    EventName::Separation,
    EventName::BeadRelease,
    EventName::LineFullyOut,
    EventName::ReelStall,
    EventName::ReelRestart,
    EventName::Snatch,
    EventName::GroundImpact,
    EventName::ContactMade,
    EventName::ContactSlidPastBead,
    EventName::ContactReleased,
    EventName::FaceImpact,
    EventName::Severance,
    EventName::RetrievalStart,
    EventName::RetrievalStop,
    EventName::BeadAbsorbed,
    EventName::ContactTurnedCorner,
    EventName::LineThroughPanel,
    EventName::SnatchLoad,
    EventName::Entangled,
];

/// The position of `kind` in [`EVENT_KINDS`]. The match has no wildcard,
/// so a new event kind does not compile until it is listed.
const fn event_kind_index(kind: EventName) -> usize {
    match kind {
        EventName::Separation => 0,
        EventName::BeadRelease => 1,
        EventName::LineFullyOut => 2,
        EventName::ReelStall => 3,
        EventName::ReelRestart => 4,
        EventName::Snatch => 5,
        EventName::GroundImpact => 6,
        EventName::ContactMade => 7,
        EventName::ContactSlidPastBead => 8,
        EventName::ContactReleased => 9,
        EventName::FaceImpact => 10,
        EventName::Severance => 11,
        EventName::RetrievalStart => 12,
        EventName::RetrievalStop => 13,
        EventName::BeadAbsorbed => 14,
        EventName::ContactTurnedCorner => 15,
        EventName::LineThroughPanel => 16,
        EventName::SnatchLoad => 17,
        EventName::Entangled => 18,
    }
}

// Every kind is listed once, in its place.
const _: () = {
    let mut i = 0;
    while i < EVENT_KINDS.len() {
        assert!(event_kind_index(EVENT_KINDS[i]) == i);
        i += 1;
    }
};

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
struct NodesMsg {
    time_s: f64,
    position: Vec<Option<Xyz>>,
    velocity: Vec<Option<Xyz>>,
    acceleration: Vec<Option<Xyz>>,
    drag: Vec<Option<Xyz>>,
    strain: Vec<Option<f64>>,
    strain_rate_1_s: Vec<Option<f64>>,
}

#[derive(Serialize)]
struct ContactMsg<'a> {
    id: usize,
    quad: usize,
    quad_name: &'a str,
    edge: usize,
    element: usize,
    point: Xyz,
    force: Xyz,
    force_n: f64,
    sliding: bool,
}

#[derive(Serialize)]
struct ContactsMsg<'a> {
    time_s: f64,
    active: usize,
    contact_force_n: f64,
    contacts: Vec<ContactMsg<'a>>,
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
pub fn topic_schemas() -> [(&'static str, Value); 9] {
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
                    "kind": {"type": "string", "enum": EVENT_KINDS.map(|k| k.as_str()), "description": "What happened"},
                    "detail": {"type": "string", "description": "Which node or element, in words"},
                }),
            ),
        ),
        (
            foxglove::SCENE_UPDATE_SCHEMA_NAME,
            foxglove::scene_update_schema(),
        ),
        (foxglove::LOG_SCHEMA_NAME, foxglove::log_schema()),
        (
            foxglove::FRAME_TRANSFORM_SCHEMA_NAME,
            foxglove::frame_transform_schema(),
        ),
    ]
}

/// The JSON schema of [`CONTACTS_TOPIC`], schema name
/// [`CONTACTS_SCHEMA_NAME`].
pub fn contacts_schema() -> Value {
    let count = |d: &str| json!({"type": "integer", "minimum": 0, "description": d});
    let contact = json!({
        "type": "object",
        "description": "One active contact of the tether with a quad edge",
        "properties": {
            "id": count("Contact number (1, 2, ... in the order made; kept while it slides past beads)"),
            "quad": count("Quad index, 0-based in scenario order"),
            "quad_name": {"type": "string", "description": "Name of the quad"},
            "edge": count("Edge of the quad, 0..3 (edge i runs from corner i to corner i + 1)"),
            "element": count("Element carrying the contact, 1-based from the lead"),
            "point": vec3("Contact point, m"),
            "force": vec3("Force of the tether on the structure at the point, N"),
            "force_n": num("Magnitude of the force, N"),
            "sliding": {"type": "boolean", "description": "Whether the contact slides along the edge (side force at the friction limit)"},
        },
        "required": ["id", "quad", "quad_name", "edge", "element", "point", "force", "force_n", "sliding"],
    });
    schema(
        CONTACTS_SCHEMA_NAME,
        "Edge contacts of the tether with the structure at one sample",
        json!({
            "time_s": num("Simulated time, s"),
            "active": count("Number of active contacts"),
            "contact_force_n": num("Sum of the contact-force magnitudes, N"),
            "contacts": {"type": "array", "items": contact, "description": "The active contacts"},
        }),
    )
}

/// The JSON schema of [`NODES_TOPIC`], schema name [`NODES_SCHEMA_NAME`].
pub fn nodes_schema() -> Value {
    let nodes = |d: &str, item: &str| {
        json!({
            "type": "array",
            "description": format!("{d} of node 0 (the lead), beads 1..n-1 from the lead and node n (the follower); null for a bead on the reel"),
            "items": {"anyOf": [vec3(item), {"type": "null"}]},
        })
    };
    let elements = |d: &str| {
        json!({
            "type": "array",
            "description": format!("{d} of element 0 (leaving the lead) to n-1; null for an element not in the air or cut"),
            "items": {"anyOf": [{"type": "number"}, {"type": "null"}]},
        })
    };
    schema(
        NODES_SCHEMA_NAME,
        "State of every node and element at one sample (tether run --nodes)",
        json!({
            "time_s": num("Simulated time, s"),
            "position": nodes("Position, m,", "Position, m"),
            "velocity": nodes("Velocity, m/s,", "Velocity, m/s"),
            "acceleration": nodes("Acceleration, m/s^2,", "Acceleration, m/s^2"),
            "drag": nodes("Air drag on the node, N (line drag of the elements meeting there, plus the body drag at the two ends),", "Drag, N"),
            "strain": elements("Engineering strain (d - l)/l against the current rest length l"),
            "strain_rate_1_s": elements("Strain rate, 1/s,"),
        }),
    )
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
    /// The structure's quads (empty: no structure, no `/contacts` topic and
    /// no structure or contact entities in `/scene`).
    pub quads: Vec<QuadConfig>,
}

/// Index of each channel in [`topics`].
#[derive(Debug, Clone, Copy)]
enum Channel {
    Lead = 0,
    Follower,
    Reel,
    Tension,
    Beads,
    Events,
    Scene,
    Log,
    Tf,
    Contacts,
    Nodes,
}

const CHANNELS: usize = 11;

/// Streams a run into an MCAP file.
pub struct McapRun<W: Write + Seek> {
    w: Writer<W>,
    channel_ids: [u16; CHANNELS],
    sequence: [u32; CHANNELS],
    style: SceneStyle,
    buf: Vec<u8>,
    points: Vec<[f64; 3]>,
    /// Quad names, by index.
    quad_names: Vec<String>,
    /// The structure entity (re-sent with each scene), when there are quads.
    structure: Option<SceneEntity>,
    /// Whether [`NODES_TOPIC`] was added.
    nodes: bool,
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
        let structure = !info.quads.is_empty();
        let mut schemas = topic_schemas().to_vec();
        if structure {
            schemas.push((CONTACTS_SCHEMA_NAME, contacts_schema()));
        }
        let mut channel_ids = [0u16; CHANNELS];
        let no_meta = BTreeMap::new();
        for (i, ((name, schema), topic)) in schemas.iter().zip(topics(structure)).enumerate() {
            let data = serde_json::to_vec(schema)?;
            let sid = w.add_schema(name, SCHEMA_ENCODING, &data).map_err(to_io)?;
            channel_ids[i] = w
                .add_channel(sid, topic, MESSAGE_ENCODING, &no_meta)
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
            sequence: [0; CHANNELS],
            style: info.style,
            buf: Vec::with_capacity(4096),
            points: Vec::new(),
            quad_names: info.quads.iter().map(|q| q.name.clone()).collect(),
            structure: structure.then(|| foxglove::structure_entity(0, &info.quads, &info.style)),
            nodes: false,
        })
    }

    /// Adds the channel [`NODES_TOPIC`] (schema [`nodes_schema`]) after the
    /// others: every sample then also writes its node states there. Call it
    /// before the first sample; a second call does nothing.
    pub fn add_nodes_topic(&mut self) -> io::Result<()> {
        if self.nodes {
            return Ok(());
        }
        let data = serde_json::to_vec(&nodes_schema())?;
        let sid = self
            .w
            .add_schema(NODES_SCHEMA_NAME, SCHEMA_ENCODING, &data)
            .map_err(to_io)?;
        self.channel_ids[Channel::Nodes as usize] = self
            .w
            .add_channel(sid, NODES_TOPIC, MESSAGE_ENCODING, &BTreeMap::new())
            .map_err(to_io)?;
        self.nodes = true;
        Ok(())
    }

    fn emit<T: Serialize>(&mut self, ch: Channel, t_ns: u64, msg: &T) -> io::Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg)?;
        self.emit_buf(ch, t_ns)
    }

    /// Writes the message in `self.buf` on `ch`.
    fn emit_buf(&mut self, ch: Channel, t_ns: u64) -> io::Result<()> {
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
        let mut scene = foxglove::scene_update_with_bodies(
            t,
            &points,
            [s.lead_rotation.as_ref(), s.follower_rotation.as_ref()],
            &self.style,
        );
        self.points = points;
        if let Some(structure) = &self.structure {
            let mut e = structure.clone();
            e.timestamp = foxglove::Time::from_ns(t);
            scene.entities.push(e);
            scene
                .entities
                .push(foxglove::contacts_entity(t, &s.contacts, &self.style));
        }
        self.emit(Channel::Scene, t, &scene)?;
        self.emit(
            Channel::Tf,
            t,
            &foxglove::FrameTransform::at(t, foxglove::LEAD_FRAME_ID, s.lead.position_m)
                .oriented(s.lead_rotation.as_ref()),
        )?;
        self.emit(
            Channel::Tf,
            t,
            &foxglove::FrameTransform::at(t, foxglove::FOLLOWER_FRAME_ID, s.follower.position_m)
                .oriented(s.follower_rotation.as_ref()),
        )?;
        if self.structure.is_some() {
            let contacts = s
                .contacts
                .iter()
                .map(|c| ContactMsg {
                    id: c.id,
                    quad: c.quad,
                    quad_name: self.quad_names.get(c.quad).map_or("", String::as_str),
                    edge: c.edge,
                    element: c.element,
                    point: c.point_m.into(),
                    force: c.force_n.into(),
                    force_n: norm3(&c.force_n),
                    sliding: c.sliding,
                })
                .collect();
            let msg = ContactsMsg {
                time_s: s.time_s,
                active: s.contacts.len(),
                contact_force_n: s.contact_force_n,
                contacts,
            };
            // Serialised here: `msg` borrows the quad names from `self`.
            self.buf.clear();
            serde_json::to_writer(&mut self.buf, &msg)?;
            self.emit_buf(Channel::Contacts, t)?;
        }
        if self.nodes {
            let n = s.tension_n.len();
            let xyz = |v: [f64; 3]| v.iter().all(|c| c.is_finite()).then(|| Xyz::from(v));
            let num = |x: f64| x.is_finite().then_some(x);
            let states: Vec<[[f64; 3]; 4]> = (0..=n)
                .map(|i| super::nodes_csv::node_state(s, i))
                .collect();
            let pick = |k: usize| states.iter().map(|st| xyz(st[k])).collect();
            let element = |v: &[f64]| {
                (0..n)
                    .map(|e| num(v.get(e).copied().unwrap_or(f64::NAN)))
                    .collect()
            };
            let msg = NodesMsg {
                time_s: s.time_s,
                position: pick(0),
                velocity: pick(1),
                acceleration: pick(2),
                drag: pick(3),
                strain: element(&s.strain),
                strain_rate_1_s: element(&s.strain_rate_1_s),
            };
            self.emit(Channel::Nodes, t, &msg)?;
        }
        Ok(())
    }

    /// Writes one event on `/events` and on `/log`.
    pub fn write_event(&mut self, e: &Event) -> io::Result<()> {
        let t = time_ns(e.time_s);
        self.emit(
            Channel::Events,
            t,
            &EventMsg {
                time_s: e.time_s,
                kind: e.kind.as_str(),
                detail: &e.detail,
            },
        )?;
        self.emit(Channel::Log, t, &foxglove::LogMessage::of_event(t, e))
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
            quads: Vec::new(),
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
        assert_eq!(stats.message_count, 3 * 8 + 2);
        let topics: Vec<_> = summary.channels.values().map(|c| c.topic.clone()).collect();
        assert_eq!(topics.len(), TOPICS.len());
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
                    let ts = v.get("timestamp").unwrap_or(&v["entities"][0]["timestamp"]);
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
                assert_eq!(v["entities"].as_array().unwrap().len(), 1);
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

    #[test]
    fn event_schema_lists_every_kind() {
        let schemas = topic_schemas();
        let kinds = &schemas[5].1["properties"]["kind"]["enum"];
        assert_eq!(kinds.as_array().unwrap().len(), 19);
        assert_eq!(kinds[17], "snatch-load");
        assert_eq!(kinds[18], "entangled");
        assert_eq!(kinds[0], "separation");
        assert_eq!(kinds[14], "bead-absorbed");
        assert_eq!(kinds[15], "contact-turned-corner");
        assert_eq!(kinds[16], "line-through-panel");
        let e = serde_json::to_value(EventName::ContactSlidPastBead).unwrap();
        assert_eq!(kinds[8], e);
    }

    #[test]
    fn structure_adds_the_contacts_topic_and_scene_entities() {
        let quad = QuadConfig {
            name: "panel".into(),
            corners_m: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            thickness_m: 0.01,
            friction: 0.3,
            restitution: 0.5,
        };
        let info = McapInfo {
            scenario_name: "t".into(),
            scenario: json!({}),
            style: SceneStyle::for_bodies(0.1, 0.1, 10.0),
            quads: vec![quad],
        };
        let mut m = McapRun::new(Cursor::new(Vec::new()), &info).unwrap();
        let mut s = Sample {
            tension_n: vec![1.0, 2.0],
            bead_position_m: vec![[0.5, 0.5, 1.0]],
            ..Default::default()
        };
        let contact = tether_core::output::ContactSample {
            id: 1,
            quad: 0,
            edge: 2,
            element: 2,
            point_m: [0.5, 1.0, 0.0],
            force_n: [0.0, 3.0, -4.0],
            sliding: true,
        };
        for k in 0..4 {
            s.time_s = k as f64 * 0.1;
            s.contacts = vec![contact; k % 3];
            s.contact_force_n = 5.0 * (k % 3) as f64;
            m.write_sample(&s).unwrap();
        }
        let bytes = m.finish().unwrap().into_inner();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let topics: Vec<_> = summary.channels.values().map(|c| c.topic.clone()).collect();
        assert_eq!(topics.len(), TOPICS.len() + 1);
        assert!(topics.contains(&CONTACTS_TOPIC.to_string()));
        assert_eq!(summary.stats.unwrap().message_count, 4 * 9);
        let (mut rows, mut scenes) = (Vec::new(), 0);
        for msg in mcap::MessageStream::new(&bytes).unwrap() {
            let msg = msg.unwrap();
            let v: Value = serde_json::from_slice(&msg.data).unwrap();
            match msg.channel.topic.as_str() {
                CONTACTS_TOPIC => {
                    assert_eq!(msg.channel.schema.as_ref().unwrap().name, "tether.Contacts");
                    assert_eq!(msg.log_time, time_ns(v["time_s"].as_f64().unwrap()));
                    let list = v["contacts"].as_array().unwrap();
                    assert_eq!(v["active"], list.len());
                    for c in list {
                        assert_eq!(c["quad_name"], "panel");
                        assert_eq!(c["force_n"], 5.0);
                        assert_eq!(c["force"], json!({"x": 0.0, "y": 3.0, "z": -4.0}));
                        assert_eq!(c["sliding"], true);
                    }
                    rows.push(list.len());
                }
                "/scene" => {
                    let ids: Vec<&str> = v["entities"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|e| e["id"].as_str().unwrap())
                        .collect();
                    assert_eq!(ids, ["tether", "structure", "contacts"]);
                    assert_eq!(v["entities"][1]["texts"][0]["text"], "panel");
                    let n = v["entities"][2]["spheres"].as_array().unwrap().len();
                    assert_eq!(n, (scenes % 3) as usize);
                    scenes += 1;
                }
                _ => {}
            }
        }
        assert_eq!(rows, [0, 1, 2, 0]);
        assert_eq!(scenes, 4);
    }
}
