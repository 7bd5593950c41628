//! The seeded turbulence field (`tether_core::turbulence`) against the
//! MIL-F-8785C Dryden and von Kármán target spectra.
//!
//! The field is sampled along a straight path at airspeed V through still
//! air (Taylor's frozen turbulence: the gust met at time t is the field at
//! ξ = V t); its one-sided PSD in spatial frequency, Φ(Ω) = V Φ_t(V Ω), is
//! estimated by averaged periodograms (Welch: Hann window, half overlap)
//! and compared band by band with the closed-form target spectra,
//! integrated over the same half-decade bands. The variance is compared
//! with σ², the integral scale (∫ R dξ / R(0), from the record's
//! autocorrelation up to 10 L) with L_u for u and L/2 for v and w
//! (MIL-F-8785C's convention). Same seed: the same field bit for bit; a
//! different seed: a different one; a run with turbulence is repeatable bit
//! for bit and the gusts reach the line.

use std::f64::consts::PI;

use tether_core::config::{Deployment, EndMotion};
use tether_core::turbulence::{Spectrum, Turbulence, TurbulenceConfig, TurbulenceScales};
use tether_core::{Simulation, SystemConfig};

/// In-place radix-2 FFT of (re, im), length a power of two.
fn fft(re: &mut [f64], im: &mut [f64], inverse: bool) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = if inverse { 2.0 } else { -2.0 } * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (ang * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * c - im[b] * s;
                let ti = re[b] * s + im[b] * c;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

fn config(spectrum: Spectrum, seed: u64) -> TurbulenceConfig {
    TurbulenceConfig {
        spectrum,
        seed,
        sigma_m_s: [1.5, 1.2, 1.0],
        length_scale_m: [300.0, 200.0, 100.0],
        scales: TurbulenceScales::Given,
        direction: None,
        modes: 200,
        min_wavelength_m: None,
    }
}

struct Measured {
    /// (band lower Ω, upper Ω, measured / target power), per component.
    bands: Vec<Vec<(f64, f64, f64)>>,
    variance: [f64; 3],
    integral_scale_m: [f64; 3],
}

/// Samples the field along x at airspeed `v` with time step `dt`,
/// `n` samples, and measures it.
fn measure(c: &TurbulenceConfig, v: f64, dt: f64, n: usize, seg: usize) -> Measured {
    let field = Turbulence::new(c, [1.0, 0.0, 0.0], [0.0; 3]);
    let mut x = vec![[0.0; 3]; n];
    for (i, s) in x.iter_mut().enumerate() {
        let t = i as f64 * dt;
        *s = field.at(&[v * t, 0.0, 0.0], t);
    }
    let dxi = v * dt;
    let mut bands = Vec::new();
    let mut variance = [0.0; 3];
    let mut integral_scale_m = [0.0; 3];
    for comp in 0..3 {
        let u: Vec<f64> = x.iter().map(|s| s[comp]).collect();
        let mean = u.iter().sum::<f64>() / n as f64;
        let var = u.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n as f64;
        variance[comp] = var;
        // Welch: Hann windows of `seg` samples, half overlap; the one-sided
        // PSD in spatial frequency, (m/s)²/(rad/m).
        let w: Vec<f64> = (0..seg)
            .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos())
            .collect();
        let w2 = w.iter().map(|a| a * a).sum::<f64>();
        let mut psd = vec![0.0; seg / 2 + 1];
        let mut count = 0;
        let mut start = 0;
        while start + seg <= n {
            let mut re: Vec<f64> = (0..seg).map(|i| (u[start + i] - mean) * w[i]).collect();
            let mut im = vec![0.0; seg];
            fft(&mut re, &mut im, false);
            for (k, p) in psd.iter_mut().enumerate() {
                // One-sided: double all but DC and Nyquist; per rad/m.
                let f = if k == 0 || k == seg / 2 { 1.0 } else { 2.0 };
                *p += f * (re[k] * re[k] + im[k] * im[k]) * dxi / (w2 * 2.0 * PI);
            }
            count += 1;
            start += seg / 2;
        }
        for p in &mut psd {
            *p /= count as f64;
        }
        let d_omega = 2.0 * PI / (seg as f64 * dxi);
        let l = c.length_scale_m[comp];
        let s = c.sigma_m_s[comp];
        // Half-decade bands from L Ω = 0.1 to 30, within the record's
        // resolution and well below Nyquist.
        let mut rows = Vec::new();
        let mut lo = 0.1 / l;
        while lo * l < 30.0 - 1e-9 {
            let hi = lo * 10f64.sqrt();
            let (mut meas, mut target) = (0.0, 0.0);
            for (k, p) in psd.iter().enumerate() {
                let om = k as f64 * d_omega;
                if om >= lo && om < hi {
                    meas += p * d_omega;
                    target += c.spectrum.psd(comp, s, l, om) * d_omega;
                }
            }
            rows.push((lo, hi, meas / target));
            lo = hi;
        }
        bands.push(rows);
        // Autocorrelation of the whole record (zero-padded FFT), integrated
        // up to 10 L (trapezoid).
        let m = (2 * n).next_power_of_two();
        let mut re = vec![0.0; m];
        let mut im = vec![0.0; m];
        for i in 0..n {
            re[i] = u[i] - mean;
        }
        fft(&mut re, &mut im, false);
        for k in 0..m {
            re[k] = re[k] * re[k] + im[k] * im[k];
            im[k] = 0.0;
        }
        fft(&mut re, &mut im, true);
        let r = |lag: usize| re[lag] / (m as f64 * (n - lag) as f64);
        let lags = (10.0 * l / dxi) as usize;
        let mut integral = 0.5 * (r(0) + r(lags));
        for k in 1..lags {
            integral += r(k);
        }
        integral_scale_m[comp] = integral * dxi / r(0);
    }
    Measured {
        bands,
        variance,
        integral_scale_m,
    }
}

#[test]
fn val_turbulence_spectra_variance_and_scale() {
    // V = 50 m/s, 0.1 s steps: 5 m along the path (Nyquist L_w Ω = 63);
    // 2^16 samples (328 km, 1090 L_u), Welch segments of 8192 (137 L_u).
    for spectrum in [Spectrum::Dryden, Spectrum::VonKarman] {
        let c = config(spectrum, 7);
        let m = measure(&c, 50.0, 0.1, 1 << 16, 8192);
        for comp in 0..3 {
            let s2 = c.sigma_m_s[comp].powi(2);
            let vr = m.variance[comp] / s2;
            let expected_scale = if comp == 0 { 1.0 } else { 0.5 } * c.length_scale_m[comp];
            let lr = m.integral_scale_m[comp] / expected_scale;
            let worst = m.bands[comp]
                .iter()
                .map(|b| (b.2 - 1.0).abs())
                .fold(0.0, f64::max);
            println!(
                "{spectrum:?} {}: variance/σ² = {vr:.4}, integral scale / expected = {lr:.4}, \
                 band power ratios {:?}",
                ["u", "v", "w"][comp],
                m.bands[comp]
                    .iter()
                    .map(|b| format!(
                        "LΩ {:.2}-{:.2}: {:.3}",
                        b.0 * c.length_scale_m[comp],
                        b.1 * c.length_scale_m[comp],
                        b.2
                    ))
                    .collect::<Vec<_>>()
            );
            assert!(
                (vr - 1.0).abs() < 0.05,
                "{spectrum:?} {comp}: variance ratio {vr}"
            );
            assert!(
                (lr - 1.0).abs() < 0.15,
                "{spectrum:?} {comp}: scale ratio {lr}"
            );
            assert!(
                worst < 0.25,
                "{spectrum:?} {comp}: band power off by {worst}"
            );
        }
    }
}

#[test]
fn val_turbulence_seed_reproduces_bit_for_bit() {
    let a = Turbulence::new(
        &config(Spectrum::VonKarman, 42),
        [1.0, 0.2, 0.0],
        [3.0, 1.0, 0.0],
    );
    let b = Turbulence::new(
        &config(Spectrum::VonKarman, 42),
        [1.0, 0.2, 0.0],
        [3.0, 1.0, 0.0],
    );
    let c = Turbulence::new(
        &config(Spectrum::VonKarman, 43),
        [1.0, 0.2, 0.0],
        [3.0, 1.0, 0.0],
    );
    let mut differs = 0;
    for i in 0..200 {
        let t = i as f64 * 0.37;
        let p = [50.0 * t, -3.0 * t, 1000.0 + t];
        let (ga, gb, gc) = (a.at(&p, t), b.at(&p, t), c.at(&p, t));
        assert_eq!(ga.map(f64::to_bits), gb.map(f64::to_bits));
        differs += (ga != gc) as usize;
    }
    assert_eq!(differs, 200);
}

/// A short tow through turbulence: repeatable bit for bit, and different
/// from the tow in still air and from another seed.
#[test]
fn val_turbulence_run_is_repeatable() {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 10;
    c.tether.length_m = 100.0;
    c.lead.motion = EndMotion::PrescribedVelocity {
        velocity_m_s: [50.0, 0.0, 0.0],
    };
    c.initial.lead_velocity_m_s = [50.0, 0.0, 0.0];
    c.initial.lead_position_m = [0.0, 0.0, 1000.0];
    c.deployment = Deployment::FullyDeployed { direction: None };
    c.environment.ground = false;
    c.solver.end_time_s = 3.0;
    let run = |c: &SystemConfig| Simulation::new(c).unwrap().run_recorded(10.0).unwrap();
    let (still, _) = run(&c);
    let mut t = config(Spectrum::Dryden, 5);
    t.length_scale_m = [100.0, 50.0, 50.0];
    t.sigma_m_s = [3.0, 3.0, 3.0];
    t.min_wavelength_m = Some(5.0);
    c.environment.turbulence = Some(t.clone());
    let (a, ra) = run(&c);
    let (b, rb) = run(&c);
    assert_eq!(
        serde_json::to_string(&a.max_tension_n).unwrap(),
        serde_json::to_string(&b.max_tension_n).unwrap()
    );
    let bits = |r: &tether_core::Recorder| -> Vec<u64> {
        r.follower
            .iter()
            .flat_map(|b| b.position_m.map(f64::to_bits))
            .collect()
    };
    assert_eq!(bits(&ra), bits(&rb));
    t.seed = 6;
    c.environment.turbulence = Some(t);
    let (d, _) = run(&c);
    println!(
        "max tension: still {} N, seed 5 {} N, seed 6 {} N",
        still.max_tension_n, a.max_tension_n, d.max_tension_n
    );
    assert_ne!(a.max_tension_n, still.max_tension_n);
    assert_ne!(a.max_tension_n, d.max_tension_n);
}
