//! `timeseries.csv`: one row per output sample, SI units named in every
//! column header, numbers in shortest round-trip form (full f64 precision).
//!
//! Columns, in order: see [`COLUMNS`], followed by [`CONTACT_COLUMNS`] when
//! the scenario has a structure (quads), then [`CIRCUIT_COLUMNS`] when it
//! has an `[electrodynamic]` table. Positions are in the world frame
//! (x forward, y to the side, z up, ground at z = 0; the station frame in
//! orbit); tensions are of the element attached to the lead (element 0, the
//! line leaving the reel) and of the element attached to the follower (the
//! last element, or the exit element while no bead has been released).
//!
//! With a structure, `contacts.csv` ([`ContactsCsv`]) has one row per
//! active edge contact per sample ([`CONTACTS_COLUMNS`]), so that its rows
//! at a time are as many as that time's `active_contacts`.

use std::io::{self, Write};

use serde::Serialize;
use tether_core::output::ContactSample;
use tether_core::Sample;

/// The column headers of `timeseries.csv`, in order.
pub const COLUMNS: [&str; 16] = [
    "time_s",
    "lead_x_m",
    "lead_y_m",
    "lead_z_m",
    "lead_speed_m_s",
    "follower_x_m",
    "follower_y_m",
    "follower_z_m",
    "follower_speed_m_s",
    "line_out_m",
    "line_out_rate_m_s",
    "reel_resistance_n",
    "tension_lead_end_n",
    "tension_follower_end_n",
    "max_tension_n",
    "max_tension_element",
];

/// The columns added to [`COLUMNS`] when the scenario has a structure:
/// the sum of the contact-force magnitudes (N) and the number of active
/// edge contacts.
pub const CONTACT_COLUMNS: [&str; 2] = ["contact_force_n", "active_contacts"];

/// The columns added last when the scenario has an `[electrodynamic]`
/// table: the tether's circuit (`tether_core::output::CircuitSample`): the
/// motional EMF (V), the current (A, lead → follower), the ohmic power
/// I² R (W), the power into the plasma contacts (W) and the drag power
/// I · EMF (W).
pub const CIRCUIT_COLUMNS: [&str; 5] = [
    "edt_emf_v",
    "edt_current_a",
    "edt_ohmic_power_w",
    "edt_contact_power_w",
    "edt_drag_power_w",
];

/// The columns of `timeseries.csv`: [`COLUMNS`], and [`CONTACT_COLUMNS`]
/// when `structure` (the scenario has quads).
pub fn columns(structure: bool) -> Vec<&'static str> {
    columns_with(structure, false)
}

/// [`columns`], then [`CIRCUIT_COLUMNS`] when `circuit` (the scenario has
/// an `[electrodynamic]` table).
pub fn columns_with(structure: bool, circuit: bool) -> Vec<&'static str> {
    let mut c = COLUMNS.to_vec();
    if structure {
        c.extend(CONTACT_COLUMNS);
    }
    if circuit {
        c.extend(CIRCUIT_COLUMNS);
    }
    c
}

/// One row; field order is [`COLUMNS`], then [`CONTACT_COLUMNS`] when they
/// are set.
#[derive(Debug, Clone, Copy, Serialize)]
struct Row {
    time_s: f64,
    lead_x_m: f64,
    lead_y_m: f64,
    lead_z_m: f64,
    lead_speed_m_s: f64,
    follower_x_m: f64,
    follower_y_m: f64,
    follower_z_m: f64,
    follower_speed_m_s: f64,
    line_out_m: f64,
    line_out_rate_m_s: f64,
    reel_resistance_n: f64,
    tension_lead_end_n: f64,
    tension_follower_end_n: f64,
    max_tension_n: f64,
    max_tension_element: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    contact_force_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    active_contacts: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    edt_emf_v: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    edt_current_a: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    edt_ohmic_power_w: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    edt_contact_power_w: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    edt_drag_power_w: Option<f64>,
}

/// Euclidean norm of a 3-vector.
pub(crate) fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Row {
    fn of(s: &Sample, structure: bool, circuit: bool) -> Row {
        let (l, f) = (&s.lead, &s.follower);
        let c = if circuit {
            Some(s.electrodynamic.unwrap_or_default())
        } else {
            None
        };
        Row {
            time_s: s.time_s,
            lead_x_m: l.position_m[0],
            lead_y_m: l.position_m[1],
            lead_z_m: l.position_m[2],
            lead_speed_m_s: norm3(&l.velocity_m_s),
            follower_x_m: f.position_m[0],
            follower_y_m: f.position_m[1],
            follower_z_m: f.position_m[2],
            follower_speed_m_s: norm3(&f.velocity_m_s),
            line_out_m: s.line_out_m,
            line_out_rate_m_s: s.line_out_rate_m_s,
            reel_resistance_n: s.reel_resistance_n,
            tension_lead_end_n: s.tension_lead_end_n,
            tension_follower_end_n: s.tension_follower_end_n,
            max_tension_n: s.max_tension_n,
            max_tension_element: s.max_tension_element,
            contact_force_n: structure.then_some(s.contact_force_n),
            active_contacts: structure.then_some(s.contacts.len()),
            edt_emf_v: c.map(|c| c.emf_v),
            edt_current_a: c.map(|c| c.current_a),
            edt_ohmic_power_w: c.map(|c| c.ohmic_power_w),
            edt_contact_power_w: c.map(|c| c.contact_power_w),
            edt_drag_power_w: c.map(|c| c.drag_power_w),
        }
    }
}

/// Streams samples to a CSV file as they arrive.
pub struct TimeseriesCsv<W: Write> {
    w: csv::Writer<W>,
    rows: u64,
    structure: bool,
    circuit: bool,
}

fn to_io(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

fn writer<W: Write>(inner: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(inner)
}

impl<W: Write> TimeseriesCsv<W> {
    /// Starts the file: writes the header row ([`columns`]`(structure)`).
    pub fn new(inner: W, structure: bool) -> io::Result<Self> {
        Self::new_with(inner, structure, false)
    }

    /// Starts the file with the circuit's columns too when `circuit`
    /// ([`columns_with`]).
    pub fn new_with(inner: W, structure: bool, circuit: bool) -> io::Result<Self> {
        let mut w = writer(inner);
        w.write_record(columns_with(structure, circuit))
            .map_err(to_io)?;
        Ok(TimeseriesCsv {
            w,
            rows: 0,
            structure,
            circuit,
        })
    }

    /// Appends the row of one sample.
    pub fn write_sample(&mut self, s: &Sample) -> io::Result<()> {
        self.w
            .serialize(Row::of(s, self.structure, self.circuit))
            .map_err(to_io)?;
        self.rows += 1;
        Ok(())
    }

    /// Number of data rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(self) -> io::Result<W> {
        self.w
            .into_inner()
            .map_err(|e| io::Error::other(e.to_string()))
    }
}

/// The column headers of `contacts.csv`, in order: the sample time, the
/// contact's number (kept while it slides past beads), the quad (0-based,
/// scenario order), its edge (0..4, edge i from corner i to corner i + 1),
/// the element carrying the contact (1-based from the lead), the contact
/// point (m), the force of the tether on the structure there (N) and
/// whether the contact is sliding along the edge.
pub const CONTACTS_COLUMNS: [&str; 12] = [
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
];

/// One row of `contacts.csv`; field order is [`CONTACTS_COLUMNS`].
#[derive(Debug, Clone, Copy, Serialize)]
struct ContactRow {
    time_s: f64,
    id: usize,
    quad: usize,
    edge: usize,
    element: usize,
    point_x_m: f64,
    point_y_m: f64,
    point_z_m: f64,
    force_x_n: f64,
    force_y_n: f64,
    force_z_n: f64,
    sliding: bool,
}

impl ContactRow {
    fn of(time_s: f64, c: &ContactSample) -> ContactRow {
        ContactRow {
            time_s,
            id: c.id,
            quad: c.quad,
            edge: c.edge,
            element: c.element,
            point_x_m: c.point_m[0],
            point_y_m: c.point_m[1],
            point_z_m: c.point_m[2],
            force_x_n: c.force_n[0],
            force_y_n: c.force_n[1],
            force_z_n: c.force_n[2],
            sliding: c.sliding,
        }
    }
}

/// Streams the active contacts of every sample to `contacts.csv`.
pub struct ContactsCsv<W: Write> {
    w: csv::Writer<W>,
    rows: u64,
}

impl<W: Write> ContactsCsv<W> {
    /// Starts the file: writes the header row.
    pub fn new(inner: W) -> io::Result<Self> {
        let mut w = writer(inner);
        w.write_record(CONTACTS_COLUMNS).map_err(to_io)?;
        Ok(ContactsCsv { w, rows: 0 })
    }

    /// Appends one row per active contact of `s` (none without contact).
    pub fn write_sample(&mut self, s: &Sample) -> io::Result<()> {
        for c in &s.contacts {
            self.w
                .serialize(ContactRow::of(s.time_s, c))
                .map_err(to_io)?;
            self.rows += 1;
        }
        Ok(())
    }

    /// Number of data rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(self) -> io::Result<W> {
        self.w
            .into_inner()
            .map_err(|e| io::Error::other(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tether_core::output::BodyState;

    #[test]
    fn header_and_full_precision() {
        let mut c = TimeseriesCsv::new(Vec::new(), false).unwrap();
        let s = Sample {
            time_s: 0.1 + 0.2,
            lead: BodyState {
                position_m: [1.0 / 3.0, 0.0, 7620.0],
                velocity_m_s: [3.0, 4.0, 0.0],
                acceleration_m_s2: [0.0; 3],
            },
            tension_n: vec![10.0, 20.0, 1e-300],
            tension_lead_end_n: 10.0,
            tension_follower_end_n: 1e-300,
            max_tension_n: 20.0,
            max_tension_element: 1,
            ..Default::default()
        };
        c.write_sample(&s).unwrap();
        assert_eq!(c.rows(), 1);
        let text = String::from_utf8(c.finish().unwrap()).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), COLUMNS.join(","));
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(row.len(), COLUMNS.len());
        assert_eq!(row[0].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(row[1].parse::<f64>().unwrap(), 1.0 / 3.0);
        assert_eq!(row[4].parse::<f64>().unwrap(), 5.0);
        assert_eq!(row[12].parse::<f64>().unwrap(), 10.0);
        assert_eq!(row[13].parse::<f64>().unwrap(), 1e-300);
        assert_eq!(row[15], "1");
    }

    fn contact(id: usize, element: usize, sliding: bool) -> ContactSample {
        ContactSample {
            id,
            quad: 1,
            edge: 3,
            element,
            point_m: [0.1, -2.0, 1.0 / 3.0],
            force_n: [3.0, 0.0, -4.0],
            sliding,
        }
    }

    #[test]
    fn contact_columns_with_a_structure() {
        let mut c = TimeseriesCsv::new(Vec::new(), true).unwrap();
        let mut s = Sample {
            time_s: 0.5,
            ..Default::default()
        };
        c.write_sample(&s).unwrap();
        s.contacts = vec![contact(1, 2, false), contact(2, 4, true)];
        s.contact_force_n = 10.0;
        c.write_sample(&s).unwrap();
        let text = String::from_utf8(c.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], columns(true).join(","));
        assert_eq!(columns(true).len(), COLUMNS.len() + 2);
        let row = |i: usize| lines[i].split(',').collect::<Vec<_>>();
        assert_eq!(row(1).len(), COLUMNS.len() + 2);
        assert_eq!(&row(1)[COLUMNS.len()..], ["0.0", "0"]);
        assert_eq!(&row(2)[COLUMNS.len()..], ["10.0", "2"]);
    }

    #[test]
    fn contacts_rows() {
        let mut c = ContactsCsv::new(Vec::new()).unwrap();
        let mut s = Sample {
            time_s: 0.25,
            ..Default::default()
        };
        c.write_sample(&s).unwrap();
        assert_eq!(c.rows(), 0);
        s.contacts = vec![contact(1, 2, false), contact(2, 4, true)];
        c.write_sample(&s).unwrap();
        assert_eq!(c.rows(), 2);
        let text = String::from_utf8(c.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], CONTACTS_COLUMNS.join(","));
        let r: Vec<&str> = lines[2].split(',').collect();
        assert_eq!(r.len(), CONTACTS_COLUMNS.len());
        assert_eq!(&r[..5], ["0.25", "2", "1", "3", "4"]);
        assert_eq!(r[7].parse::<f64>().unwrap(), 1.0 / 3.0);
        assert_eq!(r[10], "-4.0");
        assert_eq!(r[11], "true");
        assert_eq!(lines[1].split(',').nth(11), Some("false"));
    }
}
