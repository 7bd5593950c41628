//! Reads a run back from its `run.mcap` (the topics of
//! [`tether_app::output::mcap_writer`]): one record per sample of the bodies,
//! the reel, the tensions and the beads, the events, and the scenario
//! metadata.
//!
//! A corrupted or truncated file is refused with `unreadable MCAP: …` (exit
//! status 2 from `tether plot`): record lengths are checked against a
//! limit derived from the file's length before anything is allocated, and
//! every chunk's CRC is checked before its records are used
//! ([`read_run_bytes`]).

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
    pub fn quads(&self) -> Vec<(String, Vec<[f64; 3]>)> {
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
                let mut corners = vec![[0.0; 3]; c.len().min(4)];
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
    serde_json::from_slice(data)
        .map_err(|e| format!("unreadable MCAP: bad message on {topic}: {e}"))
}

/// Adds one message on `topic` to the record.
fn add_message(r: &mut RunRecord, topic: &str, data: &[u8]) -> Result<(), String> {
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
    Ok(())
}

/// Reads `path` (at most [`MCAP_LIMIT_BYTES`](tether_app::input::MCAP_LIMIT_BYTES)).
pub fn read_run(path: &Path) -> Result<RunRecord, String> {
    use tether_app::input::{read_capped_with_magic, MCAP_LIMIT_BYTES};
    let bytes = read_capped_with_magic(path, MCAP_LIMIT_BYTES, mcap::MAGIC).map_err(|e| {
        if e.kind() == std::io::ErrorKind::InvalidData && !e.to_string().starts_with("larger") {
            format!(
                "{}: unreadable MCAP: not an MCAP file (no MCAP magic bytes at the start)",
                path.display()
            )
        } else {
            format!("cannot read {}: {e}", path.display())
        }
    })?;
    read_run_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// The most bytes one record of an MCAP file may declare (compressed, or
/// uncompressed for a chunk): 64 times the file's length, at most 1 GiB,
/// at least 1 MiB. tether's chunks are about 1 MiB uncompressed and
/// compress about 5:1; a larger declared length is a corrupt file, refused
/// before anything is allocated for it.
pub fn record_length_limit(file_len: usize) -> usize {
    file_len.saturating_mul(64).clamp(1 << 20, 1 << 30)
}

/// The MCAP records of a file, in order, with chunks decompressed: the
/// mcap crate's sans-I/O linear reader with a record length limit
/// ([`record_length_limit`], which its `MessageStream` does not set) and
/// every chunk's CRC checked before any record of it is used, so a
/// corrupted or truncated file is an error, never an allocation of a
/// corrupt length.
fn for_each_record(
    bytes: &[u8],
    mut f: impl FnMut(mcap::records::Record<'_>) -> Result<(), String>,
) -> Result<(), String> {
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let options = LinearReaderOptions::default()
        .with_record_length_limit(record_length_limit(bytes.len()))
        .with_prevalidate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true);
    let mut reader = LinearReader::new_with_options(options);
    let mut rest = bytes;
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| format!("unreadable MCAP: {e}"))? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { data, opcode } => {
                let rec = mcap::parse_record(opcode, data)
                    .map_err(|e| format!("unreadable MCAP: {e}"))?;
                f(rec)?;
            }
        }
    }
    Ok(())
}

/// Reads an MCAP file's bytes. A corrupted or truncated file is an error
/// `unreadable MCAP: …` (or `not an MCAP file` without the magic bytes).
pub fn read_run_bytes(bytes: &[u8]) -> Result<RunRecord, String> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err("unreadable MCAP: not an MCAP file (no MCAP magic bytes at the start)".into());
    }
    // Anything the checks above miss must not take the process down.
    std::panic::catch_unwind(|| read_records(bytes))
        .unwrap_or_else(|_| Err("unreadable MCAP: the reader failed on this file".into()))
}

fn read_records(bytes: &[u8]) -> Result<RunRecord, String> {
    let mut r = RunRecord::default();
    let mut topics: std::collections::HashMap<u16, String> = Default::default();
    for_each_record(bytes, |rec| {
        use mcap::records::Record;
        match rec {
            Record::Channel(c) => {
                topics.insert(c.id, c.topic.clone());
            }
            Record::Metadata(md) if md.name == "scenario" => {
                r.scenario_name = md.metadata.get("name").cloned();
                r.scenario = md
                    .metadata
                    .get("json")
                    .and_then(|j| serde_json::from_str(j).ok());
            }
            Record::Message { header, data } => {
                let Some(topic) = topics.get(&header.channel_id) else {
                    return Err(format!(
                        "unreadable MCAP: a message on channel {} that was never defined",
                        header.channel_id
                    ));
                };
                add_message(&mut r, topic, &data)?;
            }
            _ => {}
        }
        Ok(())
    })?;
    r.events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    if r.samples() == 0 {
        return Err("no samples on /lead, /follower, /reel, /tension and /beads".into());
    }
    Ok(r)
}
