//! Reads a run back from its `run.mcap` (the topics of
//! [`tether_app::output::mcap_writer`]): one record per sample of the bodies,
//! the reel, the tensions and the beads, the events, and the scenario
//! metadata.

use std::path::Path;

use serde::Deserialize;
use serde_json::Value;

/// A point `{x, y, z}` as written in the messages.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}

impl From<Xyz> for [f64; 3] {
    fn from(p: Xyz) -> Self {
        [p.x, p.y, p.z]
    }
}

#[derive(Deserialize)]
struct BodyMsg {
    time_s: f64,
    position: Xyz,
    speed: f64,
}

#[derive(Deserialize)]
struct ReelMsg {
    time_s: f64,
    line_out_m: f64,
    line_out_rate_m_s: f64,
}

#[derive(Deserialize)]
struct TensionMsg {
    time_s: f64,
    tension_n: Vec<f64>,
    max_tension_n: f64,
    max_tension_element: usize,
    tension_lead_end_n: f64,
    tension_follower_end_n: f64,
}

#[derive(Deserialize)]
struct BeadsMsg {
    time_s: f64,
    positions: Vec<Option<Xyz>>,
}

#[derive(Deserialize)]
struct EventMsg {
    time_s: f64,
    kind: String,
    detail: String,
}

/// A body's track.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BodyTrack {
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Positions, m.
    pub position_m: Vec<[f64; 3]>,
    /// Speeds, m/s.
    pub speed_m_s: Vec<f64>,
}

/// The tension of one sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TensionSample {
    /// Time, s.
    pub time_s: f64,
    /// Every element's tension, N (from the lead).
    pub tension_n: Vec<f64>,
    /// Largest tension, N.
    pub max_tension_n: f64,
    /// Its element.
    pub max_tension_element: usize,
    /// Element 0's tension (at the lead), N.
    pub lead_end_n: f64,
    /// The last element's tension (at the follower), N.
    pub follower_end_n: f64,
}

/// An event.
#[derive(Debug, Clone, PartialEq)]
pub struct RunEvent {
    /// Time, s.
    pub time_s: f64,
    /// Kind (`snatch`, `line-fully-out`, …).
    pub kind: String,
    /// Detail.
    pub detail: String,
}

/// Everything the figures of a run need.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunRecord {
    /// The lead.
    pub lead: BodyTrack,
    /// The follower.
    pub follower: BodyTrack,
    /// Reel: times, line out (m) and rate (m/s).
    pub reel: Vec<(f64, f64, f64)>,
    /// Tensions per sample.
    pub tension: Vec<TensionSample>,
    /// Bead positions per sample (`None`: still on the reel).
    pub beads: Vec<(f64, Vec<Option<[f64; 3]>>)>,
    /// Events in time order.
    pub events: Vec<RunEvent>,
    /// The scenario name (metadata).
    pub scenario_name: Option<String>,
    /// The resolved scenario (metadata).
    pub scenario: Option<Value>,
    /// The `/contacts` topic (scenarios with a structure): per sample the
    /// time, the contact-force sum (N) and each active contact's quad, edge
    /// and point (m).
    pub contacts: Vec<ContactsSample>,
}

/// One `/contacts` message.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactsSample {
    /// Time, s.
    pub time_s: f64,
    /// Sum of the contact-force magnitudes, N.
    pub contact_force_n: f64,
    /// (quad, edge, point m) of each active contact.
    pub contacts: Vec<(usize, usize, [f64; 3])>,
}

#[derive(Deserialize)]
struct ContactMsgIn {
    quad: usize,
    edge: usize,
    point: Xyz,
}

#[derive(Deserialize)]
struct ContactsMsgIn {
    time_s: f64,
    contact_force_n: f64,
    contacts: Vec<ContactMsgIn>,
}

impl RunRecord {
    /// The first event of a kind.
    pub fn event(&self, kind: &str) -> Option<f64> {
        self.events
            .iter()
            .find(|e| e.kind == kind)
            .map(|e| e.time_s)
    }

    /// The scenario's `units` ("us" or "si", default "si").
    pub fn units(&self) -> &str {
        self.scenario
            .as_ref()
            .and_then(|s| s.get("units"))
            .and_then(|u| u.as_str())
            .unwrap_or("si")
    }

    /// Whether the run is a space-tether run (its scenario has a structure
    /// or the orbital frame): the figures are then the space ones.
    pub fn is_space(&self) -> bool {
        self.scenario.as_ref().is_some_and(|s| {
            s.get("structure").is_some()
                || s.pointer("/environment/frame").and_then(|f| f.as_str()) == Some("orbital")
        })
    }

    /// The structure's quads from the scenario: name and corners, m.
    pub fn quads(&self) -> Vec<(String, [[f64; 3]; 4])> {
        let us = self.units() == "us";
        let k = if us { tether_core::units::FOOT_M } else { 1.0 };
        let Some(list) = self
            .scenario
            .as_ref()
            .and_then(|s| s.pointer("/structure/quad"))
            .and_then(|q| q.as_array())
        else {
            return Vec::new();
        };
        list.iter()
            .filter_map(|q| {
                let name = q
                    .get("name")
                    .and_then(|n| n.as_str())
                    .unwrap_or("")
                    .to_string();
                let c = q.get("corners")?.as_array()?;
                let mut corners = [[0.0; 3]; 4];
                for (i, p) in c.iter().take(4).enumerate() {
                    let p = p.as_array()?;
                    for (j, c) in corners[i].iter_mut().enumerate() {
                        *c = p.get(j)?.as_f64()? * k;
                    }
                }
                Some((name, corners))
            })
            .collect()
    }

    /// Number of samples present on every per-sample topic.
    pub fn samples(&self) -> usize {
        self.lead
            .time_s
            .len()
            .min(self.follower.time_s.len())
            .min(self.tension.len())
            .min(self.beads.len())
            .min(self.reel.len())
    }
}

fn parse<'a, T: Deserialize<'a>>(topic: &str, data: &'a [u8]) -> Result<T, String> {
    serde_json::from_slice(data).map_err(|e| format!("bad message on {topic}: {e}"))
}

/// Reads `path`.
pub fn read_run(path: &Path) -> Result<RunRecord, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    read_run_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads an MCAP file's bytes.
pub fn read_run_bytes(bytes: &[u8]) -> Result<RunRecord, String> {
    let mut r = RunRecord::default();
    let stream = mcap::MessageStream::new(bytes).map_err(|e| format!("not an MCAP file: {e}"))?;
    for m in stream {
        let m = m.map_err(|e| format!("unreadable MCAP: {e}"))?;
        let topic = m.channel.topic.as_str();
        let data: &[u8] = &m.data;
        match topic {
            "/lead" | "/follower" => {
                let b: BodyMsg = parse(topic, data)?;
                let t = if topic == "/lead" {
                    &mut r.lead
                } else {
                    &mut r.follower
                };
                t.time_s.push(b.time_s);
                t.position_m.push(b.position.into());
                t.speed_m_s.push(b.speed);
            }
            "/reel" => {
                let x: ReelMsg = parse(topic, data)?;
                r.reel.push((x.time_s, x.line_out_m, x.line_out_rate_m_s));
            }
            "/tension" => {
                let x: TensionMsg = parse(topic, data)?;
                r.tension.push(TensionSample {
                    time_s: x.time_s,
                    tension_n: x.tension_n,
                    max_tension_n: x.max_tension_n,
                    max_tension_element: x.max_tension_element,
                    lead_end_n: x.tension_lead_end_n,
                    follower_end_n: x.tension_follower_end_n,
                });
            }
            "/beads" => {
                let x: BeadsMsg = parse(topic, data)?;
                r.beads.push((
                    x.time_s,
                    x.positions.into_iter().map(|p| p.map(Into::into)).collect(),
                ));
            }
            "/contacts" => {
                let x: ContactsMsgIn = parse(topic, data)?;
                r.contacts.push(ContactsSample {
                    time_s: x.time_s,
                    contact_force_n: x.contact_force_n,
                    contacts: x
                        .contacts
                        .into_iter()
                        .map(|c| (c.quad, c.edge, c.point.into()))
                        .collect(),
                });
            }
            "/events" => {
                let x: EventMsg = parse(topic, data)?;
                r.events.push(RunEvent {
                    time_s: x.time_s,
                    kind: x.kind,
                    detail: x.detail,
                });
            }
            _ => {}
        }
    }
    if let Ok(reader) = mcap::read::LinearReader::new(bytes) {
        for rec in reader.flatten() {
            if let mcap::records::Record::Metadata(md) = rec {
                if md.name == "scenario" {
                    r.scenario_name = md.metadata.get("name").cloned();
                    r.scenario = md
                        .metadata
                        .get("json")
                        .and_then(|j| serde_json::from_str(j).ok());
                }
            }
        }
    }
    r.events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    if r.samples() == 0 {
        return Err("no samples on /lead, /follower, /reel, /tension and /beads".into());
    }
    Ok(r)
}
