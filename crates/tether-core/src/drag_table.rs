//! Drag coefficient against Mach number.

use serde::ser::{SerializeStruct, Serializer};
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::table::Table1D;

/// A drag-coefficient curve `Cd(M)`: linear interpolation in Mach number,
/// constant beyond the first and last Mach numbers of the table.
///
/// Mach numbers are >= 0 and strictly increasing, drag coefficients >= 0,
/// all finite. It serializes as `{ "mach": [...], "cd": [...] }`, and
/// deserializing that form checks it as [`new`](Self::new) does.
///
/// # Example
///
/// ```
/// use tether_core::drag_table::DragTable;
///
/// let table = DragTable::new(vec![0.0, 0.8, 1.2], vec![0.2, 0.2, 0.4]).unwrap();
/// assert_eq!(table.cd(0.5), 0.2);
/// assert!((table.cd(1.0) - 0.3).abs() < 1e-12);
/// assert_eq!(table.cd(3.0), 0.4); // held constant past the last point
///
/// // The follower's curve: the lead's scaled by the drag-coefficient ratio.
/// let follower = table.scaled(1.5).unwrap();
/// assert!((follower.cd(1.2) - 0.6).abs() < 1e-12);
///
/// let err = DragTable::new(vec![0.0, 1.0], vec![0.2, -0.1]).unwrap_err();
/// assert_eq!(err.key, "cd[1]");
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawDragTable")]
pub struct DragTable(Table1D);

/// The unchecked serialized form of a [`DragTable`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDragTable {
    mach: Vec<f64>,
    cd: Vec<f64>,
}

impl TryFrom<RawDragTable> for DragTable {
    type Error = ConfigError;

    fn try_from(raw: RawDragTable) -> Result<Self, ConfigError> {
        Self::new(raw.mach, raw.cd)
    }
}

impl DragTable {
    /// Builds a drag table from Mach numbers and drag coefficients.
    ///
    /// Errors name the scenario key: `mach` / `cd` (empty, lengths differ),
    /// `mach[i]` (non-finite, negative, or not greater than `mach[i-1]`),
    /// `cd[i]` (non-finite or negative).
    pub fn new(mach: Vec<f64>, cd: Vec<f64>) -> Result<Self, ConfigError> {
        let table = Table1D::new(mach, cd, "mach", "cd")?;
        // Mach numbers are strictly increasing, so only the first can be the
        // lowest.
        if table.x()[0] < 0.0 {
            return Err(ConfigError::new(
                "mach[0]",
                table.x()[0],
                "a Mach number >= 0",
            ));
        }
        if let Some((i, &c)) = table.y().iter().enumerate().find(|(_, &c)| c < 0.0) {
            return Err(ConfigError::new(
                format!("cd[{i}]"),
                c,
                "a drag coefficient >= 0",
            ));
        }
        Ok(Self(table))
    }

    /// The drag coefficient at Mach number `mach` (linear interpolation,
    /// end values held beyond the table; NaN gives NaN). Allocation-free.
    #[inline]
    pub fn cd(&self, mach: f64) -> f64 {
        self.0.eval(mach)
    }

    /// The same curve with every drag coefficient multiplied by `ratio`
    /// (key `drag_ratio`; must be finite and > 0, and small enough that
    /// the scaled coefficients stay finite).
    pub fn scaled(&self, ratio: f64) -> Result<Self, ConfigError> {
        if !(ratio.is_finite() && ratio > 0.0) {
            return Err(ConfigError::new(
                "drag_ratio",
                ratio,
                "a finite drag-coefficient ratio > 0",
            ));
        }
        let scaled = self.0.map_y(|c| c * ratio);
        if scaled.y().iter().any(|c| !c.is_finite()) {
            return Err(ConfigError::new(
                "drag_ratio",
                ratio,
                "a ratio small enough that every scaled cd stays finite",
            ));
        }
        Ok(Self(scaled))
    }

    /// The underlying table (x = Mach number, y = Cd).
    pub fn table(&self) -> &Table1D {
        &self.0
    }

    /// The Mach numbers of the table.
    pub fn mach(&self) -> &[f64] {
        self.0.x()
    }

    /// The drag coefficients of the table, one per Mach number.
    pub fn cd_values(&self) -> &[f64] {
        self.0.y()
    }

    /// A generic drag curve for a low-drag general-purpose bomb shape
    /// (slender ogive nose, cylindrical body, boat tail, fins), referred to
    /// the maximum body cross-section.
    ///
    /// **This is a generic, representative curve, not the thesis' table**
    /// (the thesis does not publish its Cd(M) data) and not measured data of
    /// any particular store. It reproduces the usual shape of such curves:
    /// Cd ≈ 0.20 at low subsonic speed, creeping up to ≈ 0.23 by M 0.8, the
    /// transonic drag rise from M 0.85 to a peak of 0.435 at M 1.1
    /// (0.43 at M 1.05), then a slow supersonic decline to 0.31 at M 2 and
    /// 0.26 at M 3. 19 points from M 0 to M 3; held constant beyond M 3.
    /// Give a scenario its own table when the real curve is known.
    pub fn generic_low_drag_bomb() -> Self {
        const CURVE: [(f64, f64); 19] = [
            (0.00, 0.200),
            (0.30, 0.200),
            (0.50, 0.202),
            (0.60, 0.205),
            (0.70, 0.212),
            (0.80, 0.228),
            (0.85, 0.245),
            (0.90, 0.280),
            (0.95, 0.340),
            (1.00, 0.395),
            (1.05, 0.430),
            (1.10, 0.435),
            (1.20, 0.420),
            (1.40, 0.385),
            (1.60, 0.355),
            (1.80, 0.330),
            (2.00, 0.310),
            (2.50, 0.280),
            (3.00, 0.260),
        ];
        let (mach, cd) = CURVE.iter().copied().unzip();
        Self::new(mach, cd).expect("the built-in curve is valid")
    }
}

impl Serialize for DragTable {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("DragTable", 2)?;
        s.serialize_field("mach", self.mach())?;
        s.serialize_field("cd", self.cd_values())?;
        s.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn simple() -> DragTable {
        DragTable::new(vec![0.0, 1.0, 2.0], vec![0.2, 0.4, 0.3]).unwrap()
    }

    #[test]
    fn interpolation() {
        let t = simple();
        assert_eq!(t.cd(0.0), 0.2);
        assert!((t.cd(0.25) - 0.25).abs() < 1e-12);
        assert_eq!(t.cd(1.0), 0.4);
        assert!((t.cd(1.5) - 0.35).abs() < 1e-12);
        assert_eq!(t.cd(2.0), 0.3);
    }

    #[test]
    fn extrapolation_holds_the_end_values() {
        let t = simple();
        assert_eq!(t.cd(-0.5), 0.2);
        assert_eq!(t.cd(2.0001), 0.3);
        assert_eq!(t.cd(50.0), 0.3);
        assert!(t.cd(f64::NAN).is_nan());
        // A table that starts above M 0 holds its first value down to 0.
        let t = DragTable::new(vec![0.5, 1.0], vec![0.25, 0.5]).unwrap();
        assert_eq!(t.cd(0.0), 0.25);
    }

    #[test]
    fn scaling() {
        let t = simple();
        let s = t.scaled(1.25).unwrap();
        assert_eq!(s.mach(), t.mach());
        for m in [0.0, 0.3, 1.0, 1.7, 2.0, 4.0] {
            assert!((s.cd(m) - 1.25 * t.cd(m)).abs() < 1e-12, "{m}");
        }
        assert_eq!(t.scaled(1.0).unwrap(), t);
    }

    #[test]
    fn scaling_errors() {
        let t = simple();
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = t.scaled(r).unwrap_err();
            assert_eq!(e.key, "drag_ratio", "{r}");
        }
        let big = DragTable::new(vec![0.0], vec![10.0]).unwrap();
        assert_eq!(big.scaled(f64::MAX).unwrap_err().key, "drag_ratio");
        assert_eq!(
            t.scaled(-2.0).unwrap_err().within("follower").key,
            "follower.drag_ratio"
        );
    }

    #[test]
    fn validation_errors() {
        let key = |m: Vec<f64>, c: Vec<f64>| DragTable::new(m, c).unwrap_err().key;
        assert_eq!(key(vec![], vec![]), "mach");
        assert_eq!(key(vec![0.0, 1.0], vec![0.2]), "cd");
        assert_eq!(key(vec![0.0, f64::NAN], vec![0.2, 0.2]), "mach[1]");
        assert_eq!(key(vec![0.0, 1.0], vec![0.2, f64::NAN]), "cd[1]");
        assert_eq!(key(vec![-0.1, 1.0], vec![0.2, 0.2]), "mach[0]");
        assert_eq!(key(vec![0.0, 1.0, 0.5], vec![0.2, 0.2, 0.2]), "mach[2]");
        assert_eq!(key(vec![0.0, 1.0, 1.0], vec![0.2, 0.2, 0.2]), "mach[2]");
        assert_eq!(key(vec![0.0, 1.0, 2.0], vec![0.2, 0.2, -0.01]), "cd[2]");
        let e = DragTable::new(vec![0.0, 2.0, 1.0], vec![0.2; 3]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "mach[2] = 1: expected strictly increasing (previous value 2)"
        );
        // Zero drag is allowed, so is a single point.
        assert!(DragTable::new(vec![0.0], vec![0.0]).is_ok());
    }

    #[test]
    fn generic_curve_has_the_documented_shape() {
        let t = DragTable::generic_low_drag_bomb();
        let n = t.mach().len();
        assert!((12..=20).contains(&n), "{n} points");
        assert_eq!(t.mach()[0], 0.0);
        assert_eq!(t.mach()[n - 1], 3.0);
        for m in [0.0, 0.3, 0.5, 0.7, 0.8] {
            assert!((0.20..=0.25).contains(&t.cd(m)), "subsonic M {m}");
        }
        let (peak_m, peak_cd) =
            t.mach()
                .iter()
                .zip(t.cd_values())
                .fold(
                    (0.0, 0.0),
                    |acc, (&m, &c)| if c > acc.1 { (m, c) } else { acc },
                );
        assert!((1.05..=1.1).contains(&peak_m), "peak at M {peak_m}");
        assert!((0.40..=0.45).contains(&peak_cd), "peak Cd {peak_cd}");
        assert!((t.cd(2.0) - 0.3).abs() <= 0.02);
        // Monotone rise to the peak, monotone fall after it.
        let c = t.cd_values();
        let ip = c.iter().position(|&v| v == peak_cd).unwrap();
        assert!(c[..=ip].windows(2).all(|w| w[1] >= w[0]));
        assert!(c[ip..].windows(2).all(|w| w[1] <= w[0]));
    }

    #[test]
    fn serializes_as_mach_and_cd() {
        let t = DragTable::new(vec![0.0, 1.0], vec![0.2, 0.4]).unwrap();
        assert_eq!(
            serde_json::to_string(&t).unwrap(),
            r#"{"mach":[0.0,1.0],"cd":[0.2,0.4]}"#
        );
        assert_eq!(t.table().eval(0.5), t.cd(0.5));
    }

    #[test]
    fn deserializing_validates() {
        let t: DragTable = serde_json::from_str(r#"{"mach":[0.0,1.0],"cd":[0.2,0.4]}"#).unwrap();
        assert_eq!(t, DragTable::new(vec![0.0, 1.0], vec![0.2, 0.4]).unwrap());
        let g = DragTable::generic_low_drag_bomb();
        let back: DragTable = serde_json::from_str(&serde_json::to_string(&g).unwrap()).unwrap();
        assert_eq!(back, g);
        let e = serde_json::from_str::<DragTable>(r#"{"mach":[0.0,1.0],"cd":[0.2,-0.4]}"#)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("cd[1] = -0.4: expected a drag coefficient >= 0"),
            "{e}"
        );
        assert!(serde_json::from_str::<DragTable>(r#"{"mach":[-1.0],"cd":[0.2]}"#).is_err());
    }
}
