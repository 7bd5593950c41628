//! `bodies.csv`: the rotational state of the rigid end bodies, one row per
//! output sample and rigid body ([`BODIES_COLUMNS`]); written only when a
//! scenario has a rigid end (`[lead.rigid]` / `[follower.rigid]`).

use std::io::{self, Write};

use serde::Serialize;
use tether_core::output::RotationSample;
use tether_core::Sample;

/// The column headers of `bodies.csv`, in order (angles in rad, the
/// angular velocity and the aerodynamic moment in body axes).
pub const BODIES_COLUMNS: [&str; 21] = [
    "time_s",
    "body",
    "qw",
    "qx",
    "qy",
    "qz",
    "yaw_rad",
    "pitch_rad",
    "roll_rad",
    "p_rad_s",
    "q_rad_s",
    "r_rad_s",
    "alpha_rad",
    "beta_rad",
    "total_alpha_rad",
    "cm_x_m",
    "cm_y_m",
    "cm_z_m",
    "moment_x_n_m",
    "moment_y_n_m",
    "moment_z_n_m",
];

/// One row; field order is [`BODIES_COLUMNS`].
#[derive(Debug, Clone, Copy, Serialize)]
struct Row {
    time_s: f64,
    body: &'static str,
    qw: f64,
    qx: f64,
    qy: f64,
    qz: f64,
    yaw_rad: f64,
    pitch_rad: f64,
    roll_rad: f64,
    p_rad_s: f64,
    q_rad_s: f64,
    r_rad_s: f64,
    alpha_rad: f64,
    beta_rad: f64,
    total_alpha_rad: f64,
    cm_x_m: f64,
    cm_y_m: f64,
    cm_z_m: f64,
    moment_x_n_m: f64,
    moment_y_n_m: f64,
    moment_z_n_m: f64,
}

impl Row {
    fn of(time_s: f64, body: &'static str, r: &RotationSample) -> Row {
        let (q, e, w) = (r.attitude, r.yaw_pitch_roll_rad, r.angular_velocity_rad_s);
        let (c, m) = (r.centre_of_mass_m, r.aero_moment_n_m);
        Row {
            time_s,
            body,
            qw: q[0],
            qx: q[1],
            qy: q[2],
            qz: q[3],
            yaw_rad: e[0],
            pitch_rad: e[1],
            roll_rad: e[2],
            p_rad_s: w[0],
            q_rad_s: w[1],
            r_rad_s: w[2],
            alpha_rad: r.alpha_rad,
            beta_rad: r.beta_rad,
            total_alpha_rad: r.total_alpha_rad,
            cm_x_m: c[0],
            cm_y_m: c[1],
            cm_z_m: c[2],
            moment_x_n_m: m[0],
            moment_y_n_m: m[1],
            moment_z_n_m: m[2],
        }
    }
}

/// Streams the rigid bodies' rows of every sample.
pub struct BodiesCsv<W: Write> {
    w: csv::Writer<W>,
    rows: u64,
}

fn to_io(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

impl<W: Write> BodiesCsv<W> {
    /// Starts the file: writes the header row.
    pub fn new(inner: W) -> io::Result<Self> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(inner);
        w.write_record(BODIES_COLUMNS).map_err(to_io)?;
        Ok(BodiesCsv { w, rows: 0 })
    }

    /// Appends one row per rigid body of `s` (lead first).
    pub fn write_sample(&mut self, s: &Sample) -> io::Result<()> {
        for (body, r) in [
            ("lead", &s.lead_rotation),
            ("follower", &s.follower_rotation),
        ] {
            if let Some(r) = r {
                self.w
                    .serialize(Row::of(s.time_s, body, r))
                    .map_err(to_io)?;
                self.rows += 1;
            }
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
    fn header_and_one_row_per_rigid_body() {
        let mut c = BodiesCsv::new(Vec::new()).unwrap();
        let s = Sample {
            time_s: 0.5,
            follower_rotation: Some(RotationSample {
                attitude: [1.0, 0.0, 0.0, 0.0],
                alpha_rad: 0.1,
                ..Default::default()
            }),
            ..Default::default()
        };
        c.write_sample(&s).unwrap();
        c.write_sample(&Sample::default()).unwrap();
        assert_eq!(c.rows(), 1);
        let text = String::from_utf8(c.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], BODIES_COLUMNS.join(","));
        assert!(lines[1].starts_with("0.5,follower,1.0,0.0,0.0,0.0,"));
        assert_eq!(lines.len(), 2);
    }
}
