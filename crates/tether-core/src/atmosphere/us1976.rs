//! The U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), lower part: the
//! seven geopotential layers from the surface to 84.852 km' (86 km
//! geometric), extended down to -5 km geometric as the standard's tables are.

use crate::error::ConfigError;

use super::AtmosphereState;

/// Effective Earth radius used for the geometric ↔ geopotential conversion, m.
pub(crate) const R0_M: f64 = 6_356_766.0;
/// Standard gravity, m/s².
pub(crate) const G0: f64 = 9.806_65;
/// Sea-level mean molecular weight, kg/mol.
pub(crate) const M0_KG_MOL: f64 = 0.028_964_4;
/// Universal gas constant as adopted by the 1976 standard, J/(mol·K).
pub(crate) const R_STAR: f64 = 8.314_32;
/// Ratio of specific heats of air.
pub(crate) const GAMMA: f64 = 1.4;
/// Sea-level temperature, K.
pub(crate) const T0_K: f64 = 288.15;
/// Sea-level pressure, Pa.
pub(crate) const P0_PA: f64 = 101_325.0;

/// Lowest geometric altitude of the model, m.
pub const MIN_ALTITUDE_M: f64 = -5_000.0;
/// Highest geometric altitude of the model, m (84.852 km geopotential).
pub const MAX_ALTITUDE_M: f64 = 86_000.0;

/// Layer bases in geopotential altitude, m'. The last entry is the top of
/// the last layer (84.852 km', i.e. 86 km geometric).
const LAYER_BASE_H: [f64; 8] = [
    0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0, 84_852.0,
];
/// Molecular-scale temperature gradients of the seven layers, K/m'.
const LAPSE_K_PER_M: [f64; 7] = [-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3];

/// `M/M0` of the 1976 standard (its Table 8) at geometric altitudes
/// 80.0, 80.5, …, 86.0 km. Below 80 km the ratio is exactly 1.
const MW_RATIO_START_M: f64 = 80_000.0;
const MW_RATIO_STEP_M: f64 = 500.0;
const MW_RATIO: [f64; 13] = [
    1.000_000, 0.999_996, 0.999_989, 0.999_971, 0.999_941, 0.999_909, 0.999_870, 0.999_829,
    0.999_786, 0.999_741, 0.999_694, 0.999_641, 0.999_579,
];

/// Geopotential altitude (m') of a geometric altitude (m).
#[inline]
pub(crate) fn geopotential_m(geometric_m: f64) -> f64 {
    R0_M * geometric_m / (R0_M + geometric_m)
}

/// Molecular-scale temperature (K) and pressure (Pa) at geopotential
/// altitude `h` (m'), without range checks: below 0 m' the first layer is
/// continued downwards and above 84.852 km' the last layer is continued
/// upwards (used only to fill table nodes just past the ends).
pub(crate) fn molecular_temperature_and_pressure(h: f64) -> (f64, f64) {
    let hydrostatic = G0 * M0_KG_MOL / R_STAR;
    let mut t_base = T0_K;
    let mut p_base = P0_PA;
    let mut layer = 0;
    // Walk up through the layers below the one holding `h`, carrying the base
    // temperature and pressure (the standard's Table 4 values follow from it).
    while layer < LAPSE_K_PER_M.len() - 1 && h >= LAYER_BASE_H[layer + 1] {
        let dh = LAYER_BASE_H[layer + 1] - LAYER_BASE_H[layer];
        let (t, p) = layer_step(t_base, p_base, LAPSE_K_PER_M[layer], dh, hydrostatic);
        t_base = t;
        p_base = p;
        layer += 1;
    }
    layer_step(
        t_base,
        p_base,
        LAPSE_K_PER_M[layer],
        h - LAYER_BASE_H[layer],
        hydrostatic,
    )
}

/// Temperature and pressure `dh` above a layer base of the given gradient.
fn layer_step(t_base: f64, p_base: f64, lapse: f64, dh: f64, hydrostatic: f64) -> (f64, f64) {
    if lapse == 0.0 {
        (t_base, p_base * (-hydrostatic * dh / t_base).exp())
    } else {
        let t = t_base + lapse * dh;
        (t, p_base * (t_base / t).powf(hydrostatic / lapse))
    }
}

/// `M/M0` at a geometric altitude: 1 below 80 km, linear interpolation in
/// the standard's 0.5 km table from 80 to 86 km.
fn molecular_weight_ratio(geometric_m: f64) -> f64 {
    if geometric_m <= MW_RATIO_START_M {
        return 1.0;
    }
    let t = (geometric_m - MW_RATIO_START_M) / MW_RATIO_STEP_M;
    let i = (t as usize).min(MW_RATIO.len() - 2);
    let f = t - i as f64;
    MW_RATIO[i] + f * (MW_RATIO[i + 1] - MW_RATIO[i])
}

/// Density (kg/m³) and speed of sound (m/s) from molecular-scale temperature
/// and pressure.
#[inline]
pub(crate) fn density_and_sound_speed_from(tm: f64, p: f64) -> (f64, f64) {
    (
        p * M0_KG_MOL / (R_STAR * tm),
        (GAMMA * R_STAR * tm / M0_KG_MOL).sqrt(),
    )
}

/// The U.S. Standard Atmosphere 1976 at a geometric altitude (m).
///
/// Valid from -5 km to 86 km geometric (inclusive); outside that range, and
/// for NaN, it returns a [`ConfigError`] with key `altitude`.
///
/// Method, as in the standard: the geometric altitude `Z` is converted to
/// geopotential altitude `H = r0 Z / (r0 + Z)` with `r0 = 6 356 766 m`; the
/// molecular-scale temperature `TM` is linear in `H` within each of the seven
/// layers (bases 0, 11, 20, 32, 47, 51, 71 km', gradients -6.5, 0, 1, 2.8, 0,
/// -2.8, -2 K/km'; `TM = 288.15 K` at `H = 0`); pressure follows from the
/// hydrostatic equation with `g0 = 9.80665 m/s²`, `M0 = 0.0289644 kg/mol`,
/// `R* = 8.31432 J/(mol·K)` and `P0 = 101 325 Pa`. Then
/// `ρ = P M0 / (R* TM)` and `a = sqrt(γ R* TM / M0)` with `γ = 1.4`.
///
/// Kinetic temperature: `T = TM · M/M0`. Below 80 km geometric `M/M0 = 1`;
/// from 80 to 86 km the ratio is linearly interpolated in the standard's
/// table of `M/M0` at 0.5 km steps (1.000000 at 80 km, 0.999996 at 80.5 km,
/// …, 0.999579 at 86 km), so that e.g. `T(86 km) = 186.87 K` while
/// `TM(86 km) = 186.946 K`. Only the reported temperature is affected:
/// density and speed of sound depend on `TM` alone (the `M` in the ideal-gas
/// law and in `a` cancels against the `M/M0` in `T`), as in the standard.
///
/// # Example
///
/// ```
/// use tether_core::atmosphere::us1976;
///
/// let sea_level = us1976(0.0).unwrap();
/// assert!((sea_level.density_kg_m3 - 1.225).abs() < 1e-4);
/// assert!((sea_level.speed_of_sound_m_s - 340.294).abs() < 1e-3);
///
/// let tropopause = us1976(11_000.0).unwrap();
/// assert!((tropopause.temperature_k - 216.774).abs() < 1e-3);
///
/// assert!(us1976(90_000.0).is_err());
/// assert!(us1976(f64::NAN).is_err());
/// ```
pub fn us1976(altitude_m: f64) -> Result<AtmosphereState, ConfigError> {
    // Written so that NaN fails the test too.
    if !(MIN_ALTITUDE_M..=MAX_ALTITUDE_M).contains(&altitude_m) {
        return Err(ConfigError::new(
            "altitude",
            format!("{altitude_m} m"),
            format!(
                "a geometric altitude within [{MIN_ALTITUDE_M} m, {MAX_ALTITUDE_M} m] \
                 (the range of the U.S. Standard Atmosphere 1976 model)"
            ),
        ));
    }
    let h = geopotential_m(altitude_m);
    let (tm, p) = molecular_temperature_and_pressure(h);
    let (rho, a) = density_and_sound_speed_from(tm, p);
    Ok(AtmosphereState {
        density_kg_m3: rho,
        pressure_pa: p,
        temperature_k: tm * molecular_weight_ratio(altitude_m),
        speed_of_sound_m_s: a,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn val_layer_base_values_match_the_standard() {
        // Table 4 of the standard: base TM and P of each layer.
        let expected = [
            (0.0, 288.15, 101_325.0),
            (11_000.0, 216.65, 22_632.06),
            (20_000.0, 216.65, 5_474.889),
            (32_000.0, 228.65, 868.0187),
            (47_000.0, 270.65, 110.9063),
            (51_000.0, 270.65, 66.938_87),
            (71_000.0, 214.65, 3.956_420),
            (84_852.0, 186.946, 0.373_383_6),
        ];
        for (h, t, p) in expected {
            let (tm, pc) = molecular_temperature_and_pressure(h);
            assert!((tm - t).abs() < 1e-9 * t.max(1.0) + 1e-9, "TM at {h}: {tm}");
            assert!(((pc - p) / p).abs() < 2e-6, "P at {h}: {pc} vs {p}");
        }
    }

    #[test]
    fn kinetic_temperature_uses_molecular_weight_ratio() {
        let s80 = us1976(80_000.0).unwrap();
        let (tm80, _) = molecular_temperature_and_pressure(geopotential_m(80_000.0));
        assert_eq!(s80.temperature_k, tm80);
        let s86 = us1976(86_000.0).unwrap();
        assert!((s86.temperature_k - 186.8673).abs() < 1e-3);
        // Midway between table entries, linear interpolation.
        let mid = molecular_weight_ratio(80_250.0);
        assert!((mid - 0.999_998).abs() < 1e-12);
        assert_eq!(molecular_weight_ratio(86_000.0), 0.999_579);
    }

    #[test]
    fn val_top_of_range_matches_geopotential_top() {
        let h = geopotential_m(MAX_ALTITUDE_M);
        assert!((h - 84_852.0).abs() < 0.1, "{h}");
    }
}
