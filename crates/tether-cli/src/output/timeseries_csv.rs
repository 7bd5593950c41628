//! `timeseries.csv`: one row per output sample, SI units named in every
//! column header, numbers in shortest round-trip form (full f64 precision).
//!
//! Columns, in order: see [`COLUMNS`]. Positions are in the world frame
//! (x forward, y to the side, z up, ground at z = 0); tensions are of the
//! element attached to the lead (element 0, the line leaving the reel) and
//! of the element attached to the follower (the last element, or the exit
//! element while no bead has been released).

use std::io::{self, Write};

use serde::Serialize;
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

/// One row; field order is [`COLUMNS`].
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
}

/// Euclidean norm of a 3-vector.
pub(crate) fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Row {
    fn of(s: &Sample) -> Row {
        let (l, f) = (&s.lead, &s.follower);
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
        }
    }
}

/// Streams samples to a CSV file as they arrive.
pub struct TimeseriesCsv<W: Write> {
    w: csv::Writer<W>,
    rows: u64,
}

fn to_io(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

impl<W: Write> TimeseriesCsv<W> {
    /// Starts the file: writes the header row.
    pub fn new(inner: W) -> io::Result<Self> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(inner);
        w.write_record(COLUMNS).map_err(to_io)?;
        Ok(TimeseriesCsv { w, rows: 0 })
    }

    /// Appends the row of one sample.
    pub fn write_sample(&mut self, s: &Sample) -> io::Result<()> {
        self.w.serialize(Row::of(s)).map_err(to_io)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use tether_core::output::BodyState;

    #[test]
    fn header_and_full_precision() {
        let mut c = TimeseriesCsv::new(Vec::new()).unwrap();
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
}
