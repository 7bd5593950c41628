//! A precomputed table of the U.S. Standard Atmosphere 1976 for the
//! simulator's inner loop.

use std::sync::OnceLock;

use super::us1976::{
    density_and_sound_speed_from, geopotential_m, molecular_temperature_and_pressure,
    MAX_ALTITUDE_M, MIN_ALTITUDE_M,
};

/// Node spacing of the table in geopotential altitude, m'.
///
/// Linear interpolation of density over a spacing `h` in an atmosphere of
/// scale height `Hs` errs by about `h² / (8 Hs²)` (relative); the smallest
/// scale height below 86 km is about 5.47 km (at 186.9 K), so 25 m' gives
/// ≈ 2.6e-6, well inside the 1e-5 budget (the test suite measures it).
pub const US1976_TABLE_SPACING_M: f64 = 25.0;

/// Geopotential altitude of node 0, m'. A multiple of the spacing below
/// the geopotential altitude of -5 km geometric (-5003.9 m'), so that every
/// layer boundary (0, 11, 20, 32, 47, 51, 71 km') falls exactly on a node.
const H_START_M: f64 = -5_025.0;
/// Geopotential altitude of the last node, m': the first node at or above
/// 84.852 km' (86 km geometric).
const H_END_M: f64 = 84_875.0;

/// The U.S. Standard Atmosphere 1976 density and speed of sound, sampled
/// once and linearly interpolated.
///
/// The grid is uniform in *geopotential* altitude (spacing
/// [`US1976_TABLE_SPACING_M`]) with the layer boundaries on nodes: density
/// and speed of sound have kinks there (the temperature gradient jumps), and
/// a kink inside an interval would cost far more accuracy than the
/// curvature within a layer does. A lookup converts the geometric altitude
/// to geopotential (one division), scales it to a node index and
/// interpolates between two adjacent `(density, speed of sound)` pairs: no
/// branch beyond the clamps, no allocation.
///
/// Get the shared instance with [`us1976_table`].
#[derive(Debug, Clone)]
pub struct Us1976Table {
    /// `[density kg/m³, speed of sound m/s]` at node `k`, geopotential
    /// altitude `H_START_M + k · spacing`.
    nodes: Vec<[f64; 2]>,
}

impl Us1976Table {
    fn build() -> Self {
        let n = ((H_END_M - H_START_M) / US1976_TABLE_SPACING_M).round() as usize + 1;
        let nodes = (0..n)
            .map(|k| {
                let h = H_START_M + k as f64 * US1976_TABLE_SPACING_M;
                let (tm, p) = molecular_temperature_and_pressure(h);
                let (rho, a) = density_and_sound_speed_from(tm, p);
                [rho, a]
            })
            .collect();
        Self { nodes }
    }

    /// Number of nodes of the table.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always `false`: the table has thousands of nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Density (kg/m³) and speed of sound (m/s) at a geometric altitude (m),
    /// linearly interpolated.
    ///
    /// The altitude is clamped to the model's range, [-5 km, 86 km]: above
    /// 86 km the 86 km values are used (and below -5 km the -5 km values).
    /// A NaN altitude gives NaN results (it does not panic). Relative error
    /// against [`us1976`](super::us1976) is below 1e-5 everywhere in range.
    #[inline]
    pub fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64) {
        let (i, f) = self.locate(altitude_m);
        let [r0, a0] = self.nodes[i];
        let [r1, a1] = self.nodes[i + 1];
        (r0 + f * (r1 - r0), a0 + f * (a1 - a0))
    }

    /// Density alone (kg/m³) at a geometric altitude (m): exactly the first
    /// value of [`density_and_sound_speed`](Self::density_and_sound_speed),
    /// for the beads, which need no speed of sound.
    #[inline]
    pub fn density(&self, altitude_m: f64) -> f64 {
        let (i, f) = self.locate(altitude_m);
        let r0 = self.nodes[i][0];
        let r1 = self.nodes[i + 1][0];
        r0 + f * (r1 - r0)
    }

    /// Interval `i` (nodes `i`, `i + 1`) and fraction `f` in it of a
    /// geometric altitude, clamped to the model's range.
    #[inline(always)]
    fn locate(&self, altitude_m: f64) -> (usize, f64) {
        let z = altitude_m.clamp(MIN_ALTITUDE_M, MAX_ALTITUDE_M);
        let t = (geopotential_m(z) - H_START_M) * (1.0 / US1976_TABLE_SPACING_M);
        // With z clamped, 0 < t < len - 1 already (NaN → 0 by the
        // saturating cast); the `min` keeps `i + 1` in bounds whatever
        // rounding does. (A cast to i64 is cheaper than one to usize.)
        let i = ((t as i64) as usize).min(self.nodes.len() - 2);
        (i, t - i as f64)
    }
}

/// The shared [`Us1976Table`], built on first use (≈ 3 600 nodes, well under
/// a millisecond) and kept for the life of the process.
pub fn us1976_table() -> &'static Us1976Table {
    static TABLE: OnceLock<Us1976Table> = OnceLock::new();
    TABLE.get_or_init(Us1976Table::build)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_boundaries_are_nodes() {
        for h in [
            0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0,
        ] {
            let k = (h - H_START_M) / US1976_TABLE_SPACING_M;
            assert_eq!(k, k.round(), "boundary {h} is not on a node");
        }
        assert!(H_START_M <= geopotential_m(MIN_ALTITUDE_M));
        assert!(H_END_M >= geopotential_m(MAX_ALTITUDE_M));
    }

    #[test]
    fn density_alone_is_the_first_value() {
        let t = us1976_table();
        for k in -60..=900 {
            let z = 100.0 * k as f64 + 0.37;
            assert_eq!(t.density(z), t.density_and_sound_speed(z).0, "z = {z}");
        }
    }

    #[test]
    fn clamps_outside_the_range_and_propagates_nan() {
        let t = us1976_table();
        assert_eq!(
            t.density_and_sound_speed(120_000.0),
            t.density_and_sound_speed(MAX_ALTITUDE_M)
        );
        assert_eq!(
            t.density_and_sound_speed(f64::INFINITY),
            t.density_and_sound_speed(MAX_ALTITUDE_M)
        );
        assert_eq!(
            t.density_and_sound_speed(-9_000.0),
            t.density_and_sound_speed(MIN_ALTITUDE_M)
        );
        let (r, a) = t.density_and_sound_speed(f64::NAN);
        assert!(r.is_nan() && a.is_nan());
        assert!(t.density(f64::NAN).is_nan());
        assert!(!t.is_empty());
    }
}
