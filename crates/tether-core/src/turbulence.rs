//! Seeded, reproducible atmospheric turbulence: a frozen random field with
//! the Dryden or von Kármán spectra of MIL-F-8785C, added to the wind.
//!
//! # The field
//! The turbulence is **frozen in the air** (Taylor's hypothesis) and carried
//! with the wind W₀ (`environment.wind`); it varies along one horizontal
//! direction e, the mean path of the system through the air (default: the
//! horizontal part of the lead's initial velocity relative to W₀, or x):
//!
//! ```text
//! ξ = e · (x − W₀ t)                         (m, the distance along the path in the air)
//! u_c(ξ) = Σ_k a_ck cos(Ω_ck ξ + φ_ck),       c = u, v, w
//! T(x, t) = u_u(ξ) e + u_v(ξ) (ẑ × e) + u_w(ξ) ẑ
//! ```
//!
//! — the spectral representation of Shinozuka & Deodatis (1991) with
//! `modes` terms per component: the spatial frequencies Ω (rad/m) cover
//! `[Ω_min, Ω_max]` in log-spaced bins, one mode per bin at a random
//! frequency inside it (uniform in log Ω, which breaks the periodicity of
//! a regular grid) with a random phase; the amplitude of bin `[Ω₀, Ω₁]` is
//! `a = √(2 ∫_{Ω₀}^{Ω₁} Φ_c(Ω) dΩ)`, so the mean power of the mode is the
//! target PSD's in that bin, and the amplitudes are scaled so that
//! `Σ a²/2 = σ_c²` exactly (the spatial mean square of every realisation
//! is σ², whatever the seed; the little power outside `[Ω_min, Ω_max]` is
//! spread over the band). `Ω_min = 10⁻³ / L_max` and
//! `Ω_max = 10³ / L_min`, or `2π / min_wavelength` when that is lower (a
//! line of beads 1 m apart resolves no shorter gust).
//!
//! The field is a **pure, smooth function of (seed, x, t)**: no state, no
//! white noise per step, so the adaptive integrator's dense output and
//! events see a differentiable wind; the same seed gives the same run bit
//! for bit, at any thread count and across checkpoint/restore (nothing to
//! checkpoint). The random numbers are SplitMix64 (Steele, Lea & Flood
//! 2014), the same on every platform.
//!
//! **Choice**: the field varies along e only (it is the same across the
//! path at one ξ). The MIL spectra are those of the gust met along the
//! flight path; nodes of a towed line trail along the path and meet the
//! same gusts later, which this field gives, but two nodes side by side or
//! one above the other see the same gust.
//!
//! # Spectra (one-sided, in spatial frequency Ω, rad/m; ∫₀^∞ Φ dΩ = σ²)
//! MIL-F-8785C's forms (its convention for L_v, L_w; MIL-HDBK-1797 writes
//! the same spectra with its `L_v = L_w` equal to half of these):
//!
//! | | Φ_u | Φ_v (Φ_w with L_w, σ_w) |
//! |---|---|---|
//! | Dryden | `σ_u² (2 L_u/π) / (1 + (L_u Ω)²)` | `σ_v² (L_v/π) (1 + 3 (L_v Ω)²) / (1 + (L_v Ω)²)²` |
//! | von Kármán | `σ_u² (2 L_u/π) / (1 + (a L_u Ω)²)^{5/6}` | `σ_v² (L_v/π) (1 + (8/3)(a L_v Ω)²) / (1 + (a L_v Ω)²)^{11/6}` |
//!
//! with a = 1.339. The integral scale `∫₀^∞ R(ξ) dξ / σ² = π Φ(0) / (2 σ²)`
//! is L_u for u and L_v/2, L_w/2 for v and w.
//!
//! # Scales and intensities ([`TurbulenceScales`])
//! - **low altitude** (MIL-F-8785C, h < 1000 ft; h clamped to 10…1000 ft):
//!   `L_w = h`, `L_u = L_v = h / (0.177 + 0.000823 h)^1.2` (h, L in ft);
//!   `σ_w = 0.1 W₂₀` (W₂₀ the wind speed at 20 ft), `σ_u = σ_v = σ_w /
//!   (0.177 + 0.000823 h)^0.4`;
//! - **medium/high altitude** (h > 2000 ft): `L_u = L_v = L_w` = 1750 ft
//!   (Dryden) or 2500 ft (von Kármán), σ given;
//! - **given**: σ_u, σ_v, σ_w and L_u, L_v, L_w as stated.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::units::FOOT_M;

/// The spectrum's form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Spectrum {
    /// Dryden (rational spectra).
    Dryden,
    /// von Kármán (−5/3 inertial range).
    VonKarman,
}

/// The von Kármán constant a = 1.339 of MIL-F-8785C.
pub const VON_KARMAN_A: f64 = 1.339;

impl Spectrum {
    /// The one-sided PSD Φ(Ω), (m/s)² / (rad/m), of component `c` (0 = u,
    /// 1 = v, 2 = w) with σ `sigma_m_s` and scale `l_m` at spatial
    /// frequency `omega_rad_m` (MIL-F-8785C forms, module docs).
    pub fn psd(self, c: usize, sigma_m_s: f64, l_m: f64, omega_rad_m: f64) -> f64 {
        let s2 = sigma_m_s * sigma_m_s;
        let pi = std::f64::consts::PI;
        match (self, c) {
            (Spectrum::Dryden, 0) => {
                let x = l_m * omega_rad_m;
                s2 * 2.0 * l_m / pi / (1.0 + x * x)
            }
            (Spectrum::Dryden, _) => {
                let x2 = (l_m * omega_rad_m).powi(2);
                s2 * l_m / pi * (1.0 + 3.0 * x2) / ((1.0 + x2) * (1.0 + x2))
            }
            (Spectrum::VonKarman, 0) => {
                let x = VON_KARMAN_A * l_m * omega_rad_m;
                s2 * 2.0 * l_m / pi / (1.0 + x * x).powf(5.0 / 6.0)
            }
            (Spectrum::VonKarman, _) => {
                let x2 = (VON_KARMAN_A * l_m * omega_rad_m).powi(2);
                s2 * l_m / pi * (1.0 + 8.0 / 3.0 * x2) / (1.0 + x2).powf(11.0 / 6.0)
            }
        }
    }

    /// The medium/high-altitude scale of MIL-F-8785C, m: 1750 ft (Dryden)
    /// or 2500 ft (von Kármán), for all three components.
    pub fn medium_high_altitude_scale_m(self) -> f64 {
        match self {
            Spectrum::Dryden => 1750.0 * FOOT_M,
            Spectrum::VonKarman => 2500.0 * FOOT_M,
        }
    }
}

/// The low-altitude scales and intensities of MIL-F-8785C at altitude
/// `altitude_m` (clamped to 10…1000 ft) with the wind `w20_m_s` at 20 ft:
/// `(σ [u, v, w] m/s, L [u, v, w] m)`.
pub fn low_altitude(altitude_m: f64, w20_m_s: f64) -> ([f64; 3], [f64; 3]) {
    let h = (altitude_m / FOOT_M).clamp(10.0, 1000.0);
    let d = 0.177 + 0.000823 * h;
    let lu = h / d.powf(1.2) * FOOT_M;
    let lw = h * FOOT_M;
    let sw = 0.1 * w20_m_s;
    let su = sw / d.powf(0.4);
    ([su, su, sw], [lu, lu, lw])
}

/// How σ and L were chosen (recorded for the output; the engine uses the
/// resolved values of [`TurbulenceConfig`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TurbulenceScales {
    /// σ and L given by the user (the default).
    #[default]
    Given,
    /// MIL-F-8785C low altitude (from altitude and W₂₀).
    LowAltitude,
    /// MIL-F-8785C medium/high altitude (L fixed, σ given).
    MediumHighAltitude,
}

/// A turbulence field's parameters, SI, resolved (`environment.turbulence`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TurbulenceConfig {
    /// Spectral form.
    pub spectrum: Spectrum,
    /// Seed of the random modes (any integer).
    pub seed: u64,
    /// Intensities σ_u, σ_v, σ_w, m/s (>= 0).
    pub sigma_m_s: [f64; 3],
    /// Scales L_u, L_v, L_w, m (> 0; MIL-F-8785C convention).
    pub length_scale_m: [f64; 3],
    /// How σ and L were chosen (information only).
    #[serde(default)]
    pub scales: TurbulenceScales,
    /// Path direction e (horizontal part used, normalised); `None`: the
    /// horizontal part of the lead's initial velocity relative to the wind
    /// W₀, or x.
    pub direction: Option<[f64; 3]>,
    /// Modes per component (>= 1; default 200).
    pub modes: usize,
    /// Shortest wavelength λ_min of the modes, m (> 0; `None`: the
    /// highest spatial frequency is 10³ / the smallest L; with it,
    /// `Ω_max = min(2π/λ_min, 10³/L_min)`).
    pub min_wavelength_m: Option<f64>,
}

impl TurbulenceConfig {
    /// Checks the parameters (keys as in the scenario file).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let key = "environment.turbulence";
        for (i, s) in self.sigma_m_s.iter().enumerate() {
            if !(s.is_finite() && *s >= 0.0) {
                return Err(ConfigError::new(
                    format!("{key}.sigma[{i}]"),
                    format!("{s} m/s"),
                    "a finite intensity >= 0 m/s",
                ));
            }
        }
        for (i, l) in self.length_scale_m.iter().enumerate() {
            if !(l.is_finite() && *l > 0.0) {
                return Err(ConfigError::new(
                    format!("{key}.length_scale[{i}]"),
                    format!("{l} m"),
                    "a finite length > 0 m",
                ));
            }
        }
        if self.modes == 0 || self.modes > 100_000 {
            return Err(ConfigError::new(
                format!("{key}.modes"),
                self.modes.to_string(),
                "a number of modes from 1 to 100000",
            ));
        }
        if let Some(l) = self.min_wavelength_m {
            let lmax = self.length_scale_m.iter().cloned().fold(0.0, f64::max);
            if !(l.is_finite() && l > 0.0 && std::f64::consts::TAU / l * lmax > 2e-3) {
                return Err(ConfigError::new(
                    format!("{key}.min_wavelength"),
                    format!("{l} m"),
                    format!(
                        "a finite wavelength > 0 m, below π·1000 L_max = {} m",
                        std::f64::consts::PI * 1e3 * lmax
                    ),
                ));
            }
        }
        if let Some(d) = &self.direction {
            if !(d.iter().all(|c| c.is_finite()) && d[0].hypot(d[1]) > 0.0) {
                return Err(ConfigError::new(
                    format!("{key}.direction"),
                    format!("{d:?}"),
                    "a finite direction with a non-zero horizontal part",
                ));
            }
        }
        Ok(())
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, portable generator.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1) (53 bits).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// One component's modes: spatial frequency (rad/m), amplitude (m/s),
/// phase (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Spatial frequencies Ω, rad/m.
    pub omega_rad_m: Vec<f64>,
    /// Amplitudes a, m/s.
    pub amplitude_m_s: Vec<f64>,
    /// Phases φ, rad.
    pub phase_rad: Vec<f64>,
}

impl Modes {
    /// The component's value at ξ, m/s.
    #[inline]
    pub fn at(&self, xi_m: f64) -> f64 {
        let mut s = 0.0;
        for k in 0..self.omega_rad_m.len() {
            s += self.amplitude_m_s[k] * (self.omega_rad_m[k] * xi_m + self.phase_rad[k]).cos();
        }
        s
    }
}

/// A realised turbulence field (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Turbulence {
    /// u, v, w modes.
    pub modes: [Modes; 3],
    /// Unit path direction e (horizontal).
    pub e: [f64; 3],
    /// Lateral direction ẑ × e.
    pub lateral: [f64; 3],
    /// Convection velocity (the wind W₀), m/s.
    pub convection_m_s: [f64; 3],
}

/// ∫_{a}^{b} f by Simpson's rule in log Ω with `n` (even) intervals.
fn integrate_log(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let (la, lb) = (a.ln(), b.ln());
    let h = (lb - la) / n as f64;
    let g = |x: f64| {
        let w = x.exp();
        f(w) * w
    };
    let mut s = g(la) + g(lb);
    for i in 1..n {
        let x = la + i as f64 * h;
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(x);
    }
    s * h / 3.0
}

impl Turbulence {
    /// The field of `c`, with path direction `e_m` (its horizontal part is
    /// used; zero: x) and convection velocity `convection_m_s` (the wind
    /// W₀).
    pub fn new(c: &TurbulenceConfig, e_m: [f64; 3], convection_m_s: [f64; 3]) -> Self {
        let h = e_m[0].hypot(e_m[1]);
        let e = if h > 0.0 && h.is_finite() {
            [e_m[0] / h, e_m[1] / h, 0.0]
        } else {
            [1.0, 0.0, 0.0]
        };
        let lateral = [-e[1], e[0], 0.0];
        let lmax = c.length_scale_m.iter().cloned().fold(0.0, f64::max);
        let lmin = c
            .length_scale_m
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let w_min = 1e-3 / lmax;
        let w_max = c
            .min_wavelength_m
            .map_or(1e3 / lmin, |l| (std::f64::consts::TAU / l).min(1e3 / lmin));
        let n = c.modes;
        let mut rng = SplitMix64::new(c.seed);
        let modes = std::array::from_fn(|comp| {
            let (sigma, l) = (c.sigma_m_s[comp], c.length_scale_m[comp]);
            let ratio = (w_max / w_min).ln() / n as f64;
            let mut m = Modes {
                omega_rad_m: Vec::with_capacity(n),
                amplitude_m_s: Vec::with_capacity(n),
                phase_rad: Vec::with_capacity(n),
            };
            let mut power = 0.0;
            for k in 0..n {
                let a = w_min * (ratio * k as f64).exp();
                let b = w_min * (ratio * (k + 1) as f64).exp();
                let p = integrate_log(|w| c.spectrum.psd(comp, sigma, l, w), a, b, 8);
                power += p;
                let u = rng.next_f64();
                m.omega_rad_m.push(a * (u * (b / a).ln()).exp());
                m.amplitude_m_s.push((2.0 * p).sqrt());
                m.phase_rad.push(std::f64::consts::TAU * rng.next_f64());
            }
            if power > 0.0 {
                let f = sigma / power.sqrt();
                for a in &mut m.amplitude_m_s {
                    *a *= f;
                }
            }
            m
        });
        Turbulence {
            modes,
            e,
            lateral,
            convection_m_s,
        }
    }

    /// The distance ξ along the path in the air of the point `p_m` at time
    /// `t_s`, m.
    #[inline]
    pub fn xi(&self, p_m: &[f64; 3], t_s: f64) -> f64 {
        let w = &self.convection_m_s;
        self.e[0] * (p_m[0] - w[0] * t_s) + self.e[1] * (p_m[1] - w[1] * t_s)
    }

    /// The components (u, v, w), m/s, at ξ.
    #[inline]
    pub fn components(&self, xi_m: f64) -> [f64; 3] {
        std::array::from_fn(|c| self.modes[c].at(xi_m))
    }

    /// The turbulent wind T(x, t), m/s, at `p_m` and `t_s`.
    #[inline]
    pub fn at(&self, p_m: &[f64; 3], t_s: f64) -> [f64; 3] {
        let [u, v, w] = self.components(self.xi(p_m, t_s));
        [
            u * self.e[0] + v * self.lateral[0],
            u * self.e[1] + v * self.lateral[1],
            w,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectra_integrate_to_sigma_squared() {
        for s in [Spectrum::Dryden, Spectrum::VonKarman] {
            for c in 0..3 {
                let v = integrate_log(|w| s.psd(c, 2.0, 300.0, w), 1e-9, 1e6, 20_000);
                assert!((v / 4.0 - 1.0).abs() < 2e-3, "{s:?} {c}: {v}");
            }
        }
    }

    #[test]
    fn low_altitude_scales() {
        // h = 1000 ft: d = 1.0, L_u = L_v = 1000 ft, σ_u = σ_w.
        let (s, l) = low_altitude(1000.0 * FOOT_M, 10.0);
        assert!((l[0] / FOOT_M - 1000.0).abs() < 1e-6 && (l[2] / FOOT_M - 1000.0).abs() < 1e-9);
        assert!((s[0] - 1.0).abs() < 1e-9 && (s[2] - 1.0).abs() < 1e-12);
    }
}
