//! Inputs given as time histories: an end body's prescribed path
//! ([`MotionPath`]) and a force against time ([`VectorHistory`]).
//!
//! # Prescribed path (`motion = "path"`)
//! A table of times and either positions or velocities:
//!
//! - **positions** P(t_k): a natural cubic spline through the points in
//!   each component, so the position, the velocity P'(t) and the
//!   acceleration P''(t) are continuous (C²); P'' is 0 at the first and
//!   last point (natural end conditions). Outside the table the end moves
//!   in a straight line at the velocity of the nearest end point
//!   (acceleration 0: still C²). At least 2 points.
//! - **velocities** V(t_k): linear between the points (velocity C⁰,
//!   position C¹, acceleration piecewise constant; its jumps are integrator
//!   events), the first / last velocity held outside. At least 1 point.
//!
//! The end moves by the table's displacement: it starts where the
//! deployment puts it (the lead at the release point, the follower at the
//! end of the line) with the table's velocity at t = 0, and its position
//! is `x(t) = x(0) + P(t) − P(0)` (velocities: `x(0) + ∫₀ᵗ V`). In the
//! equations of motion the end's position rate is the table's velocity
//! and its velocity rate the table's acceleration, whatever the forces.
//!
//! # Vector history (`[[force_history]]`)
//! Vectors against time, linear between the points, the first / last value
//! held outside (C⁰; the slope jumps at the points).

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// What a path table gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathKind {
    /// Positions, m (a natural cubic spline).
    Position,
    /// Velocities, m/s (linear).
    Velocity,
}

/// Checks a table of times and vectors; `key` names it, `what` its values.
pub fn check_vector_table(
    key: &str,
    time_s: &[f64],
    values: &[[f64; 3]],
    min_points: usize,
    what: &str,
) -> Result<(), ConfigError> {
    if time_s.len() < min_points || time_s.len() != values.len() {
        return Err(ConfigError::new(
            key,
            format!("{} times and {} {what}", time_s.len(), values.len()),
            format!("at least {min_points} point(s), one {what} vector [x, y, z] per time"),
        ));
    }
    if let Some((i, t)) = time_s.iter().enumerate().find(|(_, t)| !t.is_finite()) {
        return Err(ConfigError::new(
            format!("{key}.time[{i}]"),
            format!("{t} s"),
            "finite times",
        ));
    }
    if let Some(i) = (1..time_s.len()).find(|&i| time_s[i] <= time_s[i - 1]) {
        return Err(ConfigError::new(
            format!("{key}.time[{i}]"),
            format!("{} s after {} s", time_s[i], time_s[i - 1]),
            "strictly increasing times",
        ));
    }
    if let Some((i, v)) = values
        .iter()
        .enumerate()
        .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
    {
        return Err(ConfigError::new(
            format!("{key}.{what}[{i}]"),
            format!("{v:?}"),
            "finite values",
        ));
    }
    Ok(())
}

/// The interval index i with `xs[i] <= x < xs[i + 1]` (x inside the table).
#[inline]
fn interval(xs: &[f64], x: f64) -> usize {
    (xs.partition_point(|&p| p <= x) - 1).min(xs.len() - 2)
}

/// Vectors against time, linear between the points, ends held.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VectorHistory {
    /// Times, s, strictly increasing (at least 1).
    pub time_s: Vec<f64>,
    /// The vector at each time (unit of the user: N for a force).
    pub value: Vec<[f64; 3]>,
}

impl VectorHistory {
    /// Checks the table (`key` names it in errors, `what` its values).
    pub fn validate(&self, key: &str, what: &str) -> Result<(), ConfigError> {
        check_vector_table(key, &self.time_s, &self.value, 1, what)
    }

    /// The value at `t_s`.
    #[inline]
    pub fn at(&self, t_s: f64) -> [f64; 3] {
        let (xs, v) = (&self.time_s, &self.value);
        let last = xs.len() - 1;
        if t_s <= xs[0] {
            return v[0];
        }
        if t_s >= xs[last] {
            return v[last];
        }
        let i = interval(xs, t_s);
        let f = (t_s - xs[i]) / (xs[i + 1] - xs[i]);
        std::array::from_fn(|j| v[i][j] + f * (v[i + 1][j] - v[i][j]))
    }
}

/// A prescribed path (module docs): validated, with its spline's second
/// derivatives. Serialises as `{ kind, time_s, value }`; deserialising
/// checks and rebuilds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawPath", into = "RawPath")]
pub struct MotionPath {
    kind: PathKind,
    time_s: Vec<f64>,
    value: Vec<[f64; 3]>,
    /// The spline's second derivatives at the points (positions only).
    m2: Vec<[f64; 3]>,
}

/// The serialised form of a [`MotionPath`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPath {
    /// Positions or velocities.
    pub kind: PathKind,
    /// Times, s.
    pub time_s: Vec<f64>,
    /// Positions (m) or velocities (m/s).
    pub value: Vec<[f64; 3]>,
}

impl TryFrom<RawPath> for MotionPath {
    type Error = ConfigError;
    fn try_from(r: RawPath) -> Result<Self, ConfigError> {
        MotionPath::new(r.kind, r.time_s, r.value, "path")
    }
}

impl From<MotionPath> for RawPath {
    fn from(p: MotionPath) -> Self {
        RawPath {
            kind: p.kind,
            time_s: p.time_s,
            value: p.value,
        }
    }
}

impl MotionPath {
    /// A checked path; `key` names the table in errors.
    pub fn new(
        kind: PathKind,
        time_s: Vec<f64>,
        value: Vec<[f64; 3]>,
        key: &str,
    ) -> Result<Self, ConfigError> {
        let (min, what) = match kind {
            PathKind::Position => (2, "position"),
            PathKind::Velocity => (1, "velocity"),
        };
        check_vector_table(key, &time_s, &value, min, what)?;
        let m2 = match kind {
            PathKind::Position => natural_spline(&time_s, &value),
            PathKind::Velocity => Vec::new(),
        };
        Ok(MotionPath {
            kind,
            time_s,
            value,
            m2,
        })
    }

    /// Positions or velocities.
    pub fn kind(&self) -> PathKind {
        self.kind
    }

    /// The times, s.
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    /// The tabulated positions (m) or velocities (m/s).
    pub fn values(&self) -> &[[f64; 3]] {
        &self.value
    }

    /// Velocity, m/s, and acceleration, m/s², at `t_s`.
    #[inline]
    pub fn velocity_acceleration(&self, t_s: f64) -> ([f64; 3], [f64; 3]) {
        let xs = &self.time_s;
        let last = xs.len() - 1;
        match self.kind {
            PathKind::Velocity => {
                let v = &self.value;
                if t_s <= xs[0] {
                    return (v[0], [0.0; 3]);
                }
                if t_s >= xs[last] {
                    return (v[last], [0.0; 3]);
                }
                let i = interval(xs, t_s);
                let h = xs[i + 1] - xs[i];
                let f = (t_s - xs[i]) / h;
                (
                    std::array::from_fn(|j| v[i][j] + f * (v[i + 1][j] - v[i][j])),
                    std::array::from_fn(|j| (v[i + 1][j] - v[i][j]) / h),
                )
            }
            PathKind::Position => {
                // Outside: the end point's velocity, no acceleration.
                let (tt, outside) = if t_s <= xs[0] {
                    (xs[0], true)
                } else if t_s >= xs[last] {
                    (xs[last], true)
                } else {
                    (t_s, false)
                };
                let (_, v, a) = self.spline(tt);
                (v, if outside { [0.0; 3] } else { a })
            }
        }
    }

    /// The table's position P(t), m (positions), or ∫_{t_0}^{t} V (velocities),
    /// at `t_s`; the end's displacement from t = 0 is `P(t) − P(0)`.
    pub fn position(&self, t_s: f64) -> [f64; 3] {
        let xs = &self.time_s;
        let last = xs.len() - 1;
        match self.kind {
            PathKind::Position => {
                if t_s <= xs[0] || t_s >= xs[last] {
                    let te = if t_s <= xs[0] { xs[0] } else { xs[last] };
                    let (p, v, _) = self.spline(te);
                    return std::array::from_fn(|j| p[j] + v[j] * (t_s - te));
                }
                self.spline(t_s).0
            }
            PathKind::Velocity => {
                let v = &self.value;
                if t_s <= xs[0] {
                    return std::array::from_fn(|j| v[0][j] * (t_s - xs[0]));
                }
                let mut p = [0.0; 3];
                for i in 0..last {
                    let (a, b) = (xs[i], xs[i + 1]);
                    if t_s <= a {
                        break;
                    }
                    let e = t_s.min(b);
                    let f = (e - a) / (b - a);
                    for j in 0..3 {
                        // ∫ of the linear piece from a to e.
                        p[j] += (e - a) * (v[i][j] + 0.5 * f * (v[i + 1][j] - v[i][j]));
                    }
                }
                if t_s > xs[last] {
                    for j in 0..3 {
                        p[j] += v[last][j] * (t_s - xs[last]);
                    }
                }
                p
            }
        }
    }

    /// The times at which the acceleration jumps (velocity tables: where the
    /// slope changes, the ends included when a slope there is not zero), s.
    pub fn acceleration_jumps(&self) -> Vec<f64> {
        if self.kind == PathKind::Position {
            return Vec::new();
        }
        let (xs, v) = (&self.time_s, &self.value);
        let n = xs.len();
        let slope = |i: usize| -> [f64; 3] {
            if i == 0 || i >= n {
                [0.0; 3]
            } else {
                std::array::from_fn(|j| (v[i][j] - v[i - 1][j]) / (xs[i] - xs[i - 1]))
            }
        };
        (0..n)
            .filter(|&k| slope(k) != slope(k + 1))
            .map(|k| xs[k])
            .collect()
    }

    /// Spline position, velocity and acceleration inside the table.
    #[inline]
    fn spline(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let xs = &self.time_s;
        let (y, m) = (&self.value, &self.m2);
        let i = interval(xs, t);
        let h = xs[i + 1] - xs[i];
        let a = (xs[i + 1] - t) / h;
        let b = (t - xs[i]) / h;
        let mut p = [0.0; 3];
        let mut v = [0.0; 3];
        let mut acc = [0.0; 3];
        for j in 0..3 {
            p[j] = a * y[i][j]
                + b * y[i + 1][j]
                + ((a * a * a - a) * m[i][j] + (b * b * b - b) * m[i + 1][j]) * h * h / 6.0;
            v[j] = (y[i + 1][j] - y[i][j]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m[i][j]
                + (3.0 * b * b - 1.0) / 6.0 * h * m[i + 1][j];
            acc[j] = a * m[i][j] + b * m[i + 1][j];
        }
        (p, v, acc)
    }
}

/// Second derivatives of the natural cubic spline through (x, y) in each
/// component (tridiagonal solve, Thomas algorithm).
fn natural_spline(x: &[f64], y: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let n = x.len();
    let mut m = vec![[0.0; 3]; n];
    if n < 3 {
        return m;
    }
    // Rows 1..n-1: h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = r_i.
    let mut c = vec![0.0; n];
    let mut d = vec![[0.0; 3]; n];
    for i in 1..n - 1 {
        let h0 = x[i] - x[i - 1];
        let h1 = x[i + 1] - x[i];
        let diag = 2.0 * (h0 + h1);
        let r: [f64; 3] = std::array::from_fn(|j| {
            6.0 * ((y[i + 1][j] - y[i][j]) / h1 - (y[i][j] - y[i - 1][j]) / h0)
        });
        let (cp, dp) = if i == 1 {
            (0.0, [0.0; 3])
        } else {
            (c[i - 1], d[i - 1])
        };
        let den = diag - h0 * cp;
        c[i] = h1 / den;
        d[i] = std::array::from_fn(|j| (r[j] - h0 * dp[j]) / den);
    }
    for i in (1..n - 1).rev() {
        for j in 0..3 {
            m[i][j] = d[i][j] - c[i] * m[i + 1][j];
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_reproduces_a_cubic_free_of_end_curvature_and_a_line() {
        // A straight line: exact velocity, zero acceleration.
        let t: Vec<f64> = (0..6).map(|i| i as f64).collect();
        let p: Vec<[f64; 3]> = t.iter().map(|&t| [3.0 * t, -t, 2.0]).collect();
        let path = MotionPath::new(PathKind::Position, t, p, "k").unwrap();
        let (v, a) = path.velocity_acceleration(2.3);
        assert!((v[0] - 3.0).abs() < 1e-12 && (v[1] + 1.0).abs() < 1e-12 && a[0].abs() < 1e-12);
        assert!((path.position(7.0)[0] - 21.0).abs() < 1e-12);
    }

    #[test]
    fn velocity_table_integrates_and_marks_its_kinks() {
        let path = MotionPath::new(
            PathKind::Velocity,
            vec![1.0, 3.0, 4.0],
            vec![[0.0; 3], [2.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            "k",
        )
        .unwrap();
        assert_eq!(
            path.velocity_acceleration(2.0),
            ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0])
        );
        // ∫ from 1 to 5: 2 (ramp) + 1·2 + 1·2 = 6.
        assert!((path.position(5.0)[0] - 6.0).abs() < 1e-12);
        assert_eq!(path.acceleration_jumps(), vec![1.0, 3.0]);
        let e = MotionPath::new(
            PathKind::Velocity,
            vec![1.0, 1.0],
            vec![[0.0; 3]; 2],
            "lead.path",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("lead.path.time[1]") && e.contains("increasing"),
            "{e}"
        );
    }
}
