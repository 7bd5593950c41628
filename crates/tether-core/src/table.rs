//! One-dimensional lookup tables with linear interpolation.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// A validated table `y(x)`: at least one point, all values finite, `x`
/// strictly increasing.
///
/// [`eval`](Self::eval) interpolates linearly between points and holds the
/// end values constant beyond the first and last `x`.
///
/// It serializes as `{ "x": [...], "y": [...] }`; deserializing checks the
/// table as [`new`](Self::new) does (column names `x` and `y`), so an
/// invalid table never exists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawTable1D")]
pub struct Table1D {
    x: Vec<f64>,
    y: Vec<f64>,
}

/// The unchecked serialized form of a [`Table1D`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable1D {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl TryFrom<RawTable1D> for Table1D {
    type Error = ConfigError;

    fn try_from(raw: RawTable1D) -> Result<Self, ConfigError> {
        Self::new(raw.x, raw.y, "x", "y")
    }
}

impl Table1D {
    /// Builds a table, checking it.
    ///
    /// `x_name` and `y_name` are the scenario keys of the two columns and
    /// name the offending entry in the error: `{x_name}` when the table is
    /// empty, `{y_name}` when the lengths differ, `{x_name}[i]` /
    /// `{y_name}[i]` for the first non-finite value, and `{x_name}[i]` for
    /// the first `x` that is not greater than its predecessor.
    pub fn new(x: Vec<f64>, y: Vec<f64>, x_name: &str, y_name: &str) -> Result<Self, ConfigError> {
        if x.is_empty() {
            return Err(ConfigError::new(
                x_name,
                "[] (0 points)",
                "at least 1 point",
            ));
        }
        if x.len() != y.len() {
            return Err(ConfigError::new(
                y_name,
                format!("{} values", y.len()),
                format!("as many values as {x_name} ({})", x.len()),
            ));
        }
        for (name, values) in [(x_name, &x), (y_name, &y)] {
            if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(ConfigError::new(
                    format!("{name}[{i}]"),
                    v,
                    "a finite number",
                ));
            }
        }
        if let Some(i) = (1..x.len()).find(|&i| x[i] <= x[i - 1]) {
            return Err(ConfigError::new(
                format!("{x_name}[{i}]"),
                x[i],
                format!("strictly increasing (previous value {})", x[i - 1]),
            ));
        }
        Ok(Self { x, y })
    }

    /// `y` at `x`: linear interpolation between the two neighbouring points
    /// (binary search, no allocation), the first / last `y` beyond the ends.
    /// A NaN `x` gives NaN.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.x.len();
        if x >= self.x[n - 1] {
            return self.y[n - 1];
        }
        if x <= self.x[0] {
            return self.y[0];
        }
        if x.is_nan() {
            return f64::NAN;
        }
        // Here x[0] < x < x[n-1], so 1 <= i <= n-1 and x[i-1] <= x < x[i].
        let i = self.x.partition_point(|&xi| xi <= x);
        let (x0, x1) = (self.x[i - 1], self.x[i]);
        let (y0, y1) = (self.y[i - 1], self.y[i]);
        y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
    }

    /// The abscissae, strictly increasing.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The ordinates, one per abscissa.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The same abscissae with `f` applied to every ordinate.
    ///
    /// The result is not re-validated: `f` must keep the values finite (and
    /// within whatever range the caller's own checks require).
    pub fn map_y(&self, f: impl Fn(f64) -> f64) -> Self {
        Self {
            x: self.x.clone(),
            y: self.y.iter().map(|&v| f(v)).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(x: &[f64], y: &[f64]) -> Result<Table1D, ConfigError> {
        Table1D::new(x.to_vec(), y.to_vec(), "mach", "cd")
    }

    #[test]
    fn interpolates_linearly_and_holds_the_ends() {
        let tab = t(&[0.0, 1.0, 3.0], &[1.0, 3.0, -1.0]).unwrap();
        assert_eq!(tab.eval(0.0), 1.0);
        assert_eq!(tab.eval(0.5), 2.0);
        assert_eq!(tab.eval(1.0), 3.0);
        assert_eq!(tab.eval(2.0), 1.0);
        assert_eq!(tab.eval(3.0), -1.0);
        assert_eq!(tab.eval(-10.0), 1.0);
        assert_eq!(tab.eval(1e300), -1.0);
        assert_eq!(tab.eval(f64::INFINITY), -1.0);
        assert_eq!(tab.eval(f64::NEG_INFINITY), 1.0);
        assert!(tab.eval(f64::NAN).is_nan());
    }

    #[test]
    fn single_point_is_constant() {
        let tab = t(&[2.0], &[0.3]).unwrap();
        for x in [-1.0, 2.0, 5.0] {
            assert_eq!(tab.eval(x), 0.3);
        }
        assert!(tab.eval(f64::NAN).is_nan());
    }

    #[test]
    fn many_points_agree_with_a_linear_scan() {
        let x: Vec<f64> = (0..100).map(|i| (i as f64).powf(1.3)).collect();
        let y: Vec<f64> = x.iter().map(|v| (v * 0.1).sin()).collect();
        let tab = Table1D::new(x.clone(), y.clone(), "x", "y").unwrap();
        for k in 0..2000 {
            let q = k as f64 * 0.2 - 5.0;
            let expected = if q <= x[0] {
                y[0]
            } else if q >= x[99] {
                y[99]
            } else {
                let i = x.iter().position(|&v| v > q).unwrap();
                y[i - 1] + (y[i] - y[i - 1]) * (q - x[i - 1]) / (x[i] - x[i - 1])
            };
            assert!((tab.eval(q) - expected).abs() < 1e-12, "{q}");
        }
    }

    #[test]
    fn errors_name_the_offending_entry() {
        let e = t(&[], &[]).unwrap_err();
        assert_eq!(e.key, "mach");
        assert_eq!(e.expected, "at least 1 point");

        let e = t(&[0.0, 1.0], &[0.2]).unwrap_err();
        assert_eq!(e.key, "cd");
        assert_eq!(e.value, "1 values");

        let e = t(&[0.0, f64::NAN], &[0.2, 0.3]).unwrap_err();
        assert_eq!(e.key, "mach[1]");
        let e = t(&[0.0, 1.0], &[0.2, f64::INFINITY]).unwrap_err();
        assert_eq!(e.key, "cd[1]");
        assert_eq!(e.value, "inf");

        let e = t(&[0.0, 1.0, 2.0, 2.0, 1.0], &[0.0; 5]).unwrap_err();
        assert_eq!(e.key, "mach[3]");
        assert_eq!(e.value, "2");
        assert_eq!(e.expected, "strictly increasing (previous value 2)");
        assert_eq!(
            e.to_string(),
            "mach[3] = 2: expected strictly increasing (previous value 2)"
        );
        assert_eq!(e.within("lead.drag").key, "lead.drag.mach[3]");
    }

    #[test]
    fn accessors_and_map_y() {
        let tab = t(&[0.0, 1.0], &[2.0, 4.0]).unwrap();
        assert_eq!(tab.x(), &[0.0, 1.0]);
        assert_eq!(tab.y(), &[2.0, 4.0]);
        let half = tab.map_y(|v| v / 2.0);
        assert_eq!(half.x(), &[0.0, 1.0]);
        assert_eq!(half.y(), &[1.0, 2.0]);
        assert_eq!(half.eval(0.5), 1.5);
        let json = serde_json::to_string(&tab).unwrap();
        assert_eq!(json, r#"{"x":[0.0,1.0],"y":[2.0,4.0]}"#);
    }

    #[test]
    fn deserializing_validates() {
        let tab: Table1D = serde_json::from_str(r#"{"x":[0.0,1.0],"y":[2.0,4.0]}"#).unwrap();
        assert_eq!(tab, t(&[0.0, 1.0], &[2.0, 4.0]).unwrap());
        let e = serde_json::from_str::<Table1D>(r#"{"x":[0.0,0.0],"y":[2.0,4.0]}"#)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("x[1] = 0: expected strictly increasing (previous value 0)"),
            "{e}"
        );
        assert!(serde_json::from_str::<Table1D>(r#"{"x":[],"y":[]}"#).is_err());
        assert!(serde_json::from_str::<Table1D>(r#"{"x":[0.0],"y":[1.0],"z":1}"#).is_err());
    }
}
