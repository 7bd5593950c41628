//! `nodes.csv` and `elements.csv`: the state of every node and every
//! element at every sample, written by `tether run --nodes` (SI units named
//! in every header; numbers in shortest round-trip form; `NaN` for a bead
//! still on the reel or an element not in the air).
//!
//! `nodes.csv` has one row per node per sample ([`NODES_COLUMNS`]): node 0
//! is the lead, node j (1 ≤ j < n) bead j counted from the lead, node n the
//! follower; position, velocity, acceleration and the air drag on the node
//! (the line drag of the elements meeting there, plus the body drag on the
//! two end bodies: [`tether_core::Sample::node_drag_n`]).
//!
//! `elements.csv` has one row per element per sample
//! ([`ELEMENTS_COLUMNS`]): element e joins node e and node e + 1 (element
//! 0, the exit element, leaves the lead; in pop-out it joins the lead and
//! the first released bead), with its tension, engineering strain against
//! the current rest length and strain rate
//! ([`tether_core::Sample::strain`]).

use std::io::{self, Write};

use serde::Serialize;
use tether_core::Sample;

/// The column headers of `nodes.csv`, in order.
pub const NODES_COLUMNS: [&str; 14] = [
    "time_s", "node", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "ax_m_s2", "ay_m_s2",
    "az_m_s2", "drag_x_n", "drag_y_n", "drag_z_n",
];

/// The column headers of `elements.csv`, in order.
pub const ELEMENTS_COLUMNS: [&str; 5] = [
    "time_s",
    "element",
    "tension_n",
    "strain",
    "strain_rate_1_s",
];

#[derive(Serialize)]
struct NodeRow {
    time_s: f64,
    node: usize,
    x_m: f64,
    y_m: f64,
    z_m: f64,
    vx_m_s: f64,
    vy_m_s: f64,
    vz_m_s: f64,
    ax_m_s2: f64,
    ay_m_s2: f64,
    az_m_s2: f64,
    drag_x_n: f64,
    drag_y_n: f64,
    drag_z_n: f64,
}

#[derive(Serialize)]
struct ElementRow {
    time_s: f64,
    element: usize,
    tension_n: f64,
    strain: f64,
    strain_rate_1_s: f64,
}

fn to_io(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

/// The state of node `i` (0 = lead, n = follower) in `s`:
/// (position, velocity, acceleration, drag).
pub fn node_state(s: &Sample, i: usize) -> [[f64; 3]; 4] {
    let n = s.tension_n.len();
    let drag = s.node_drag_n.get(i).copied().unwrap_or([f64::NAN; 3]);
    let body = if i == 0 {
        Some(&s.lead)
    } else if i == n {
        Some(&s.follower)
    } else {
        None
    };
    match body {
        Some(b) => [b.position_m, b.velocity_m_s, b.acceleration_m_s2, drag],
        None => {
            let get = |v: &[[f64; 3]]| v.get(i - 1).copied().unwrap_or([f64::NAN; 3]);
            [
                get(&s.bead_position_m),
                get(&s.bead_velocity_m_s),
                get(&s.bead_acceleration_m_s2),
                drag,
            ]
        }
    }
}

/// Streams the node rows of every sample to `nodes.csv`.
pub struct NodesCsv<W: Write> {
    w: csv::Writer<W>,
    rows: u64,
}

impl<W: Write> NodesCsv<W> {
    /// Starts the file: writes the header row.
    pub fn new(inner: W) -> io::Result<Self> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(inner);
        w.write_record(NODES_COLUMNS).map_err(to_io)?;
        Ok(NodesCsv { w, rows: 0 })
    }

    /// Appends the n + 1 node rows of `s` (a sample with node states).
    pub fn write_sample(&mut self, s: &Sample) -> io::Result<()> {
        for i in 0..=s.tension_n.len() {
            let [p, v, a, d] = node_state(s, i);
            let row = NodeRow {
                time_s: s.time_s,
                node: i,
                x_m: p[0],
                y_m: p[1],
                z_m: p[2],
                vx_m_s: v[0],
                vy_m_s: v[1],
                vz_m_s: v[2],
                ax_m_s2: a[0],
                ay_m_s2: a[1],
                az_m_s2: a[2],
                drag_x_n: d[0],
                drag_y_n: d[1],
                drag_z_n: d[2],
            };
            self.w.serialize(row).map_err(to_io)?;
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

/// Streams the element rows of every sample to `elements.csv`.
pub struct ElementsCsv<W: Write> {
    w: csv::Writer<W>,
    rows: u64,
}

impl<W: Write> ElementsCsv<W> {
    /// Starts the file: writes the header row.
    pub fn new(inner: W) -> io::Result<Self> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(inner);
        w.write_record(ELEMENTS_COLUMNS).map_err(to_io)?;
        Ok(ElementsCsv { w, rows: 0 })
    }

    /// Appends the n element rows of `s` (a sample with node states).
    pub fn write_sample(&mut self, s: &Sample) -> io::Result<()> {
        let get = |v: &[f64], e: usize| v.get(e).copied().unwrap_or(f64::NAN);
        for (e, &t) in s.tension_n.iter().enumerate() {
            let row = ElementRow {
                time_s: s.time_s,
                element: e,
                tension_n: t,
                strain: get(&s.strain, e),
                strain_rate_1_s: get(&s.strain_rate_1_s, e),
            };
            self.w.serialize(row).map_err(to_io)?;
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

    #[test]
    fn headers_and_one_row_per_node_and_element() {
        let s = Sample {
            time_s: 0.5,
            tension_n: vec![1.0, 2.0],
            bead_position_m: vec![[1.0, 2.0, 3.0]],
            bead_velocity_m_s: vec![[4.0, 5.0, 6.0]],
            bead_acceleration_m_s2: vec![[7.0, 8.0, 9.0]],
            node_drag_n: vec![[0.0; 3], [0.1, 0.2, 0.3], [0.0; 3]],
            strain: vec![1e-3, f64::NAN],
            strain_rate_1_s: vec![2e-3, f64::NAN],
            ..Default::default()
        };
        let mut n = NodesCsv::new(Vec::new()).unwrap();
        n.write_sample(&s).unwrap();
        assert_eq!(n.rows(), 3);
        let text = String::from_utf8(n.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], NODES_COLUMNS.join(","));
        assert_eq!(
            lines[2],
            "0.5,1,1.0,2.0,3.0,4.0,5.0,6.0,7.0,8.0,9.0,0.1,0.2,0.3"
        );
        let mut e = ElementsCsv::new(Vec::new()).unwrap();
        e.write_sample(&s).unwrap();
        let text = String::from_utf8(e.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], ELEMENTS_COLUMNS.join(","));
        assert_eq!(lines[1], "0.5,0,1.0,0.001,0.002");
        assert_eq!(lines[2], "0.5,1,2.0,NaN,NaN");
    }
}
