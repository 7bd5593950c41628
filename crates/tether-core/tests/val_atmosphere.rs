//! Validation of the U.S. Standard Atmosphere 1976 implementation.
//!
//! - against values printed in the standard (NOAA-S/T 76-1562, Table I,
//!   geometric altitude): `tests/data/us1976_table1.csv`;
//! - against an independent implementation (the `ussa1976` Python package):
//!   `tests/data/us1976_independent.csv`;
//! - the fast table against the exact function, on a fine grid;
//! - range and NaN errors.

use tether_core::atmosphere::{
    us1976, us1976_table, Atmosphere, AtmosphereState, MAX_ALTITUDE_M, MIN_ALTITUDE_M,
    US1976_TABLE_SPACING_M,
};

const PRINTED: &str = include_str!("data/us1976_table1.csv");
const INDEPENDENT: &str = include_str!("data/us1976_independent.csv");

/// Reference rows `(altitude m, state)` of one of the CSV files.
fn rows(csv: &str) -> Vec<(f64, AtmosphereState)> {
    let mut lines = csv
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("altitude_m,temperature_k,pressure_pa,density_kg_m3,speed_of_sound_m_s")
    );
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|f| f.trim().parse().unwrap()).collect();
            assert_eq!(v.len(), 5, "{l}");
            (
                v[0],
                AtmosphereState {
                    temperature_k: v[1],
                    pressure_pa: v[2],
                    density_kg_m3: v[3],
                    speed_of_sound_m_s: v[4],
                },
            )
        })
        .collect()
}

/// Largest relative deviation of `us1976` from the reference rows, per
/// quantity (T, p, rho, a), each with the altitude where it occurs; fails
/// if any exceeds `tolerance`.
fn compare(csv: &str, name: &str, tolerance: f64) -> [(f64, f64); 4] {
    let mut worst = [(0.0, 0.0); 4];
    let reference = rows(csv);
    for (z, r) in &reference {
        let s = us1976(*z).unwrap();
        let pairs = [
            (s.temperature_k, r.temperature_k),
            (s.pressure_pa, r.pressure_pa),
            (s.density_kg_m3, r.density_kg_m3),
            (s.speed_of_sound_m_s, r.speed_of_sound_m_s),
        ];
        for (k, (got, want)) in pairs.into_iter().enumerate() {
            let dev = (got / want - 1.0).abs();
            assert!(
                dev <= tolerance,
                "{name}: quantity {k} at {z} m: computed {got}, reference {want}, deviation {dev:e}"
            );
            if dev > worst[k].0 {
                worst[k] = (dev, *z);
            }
        }
    }
    println!(
        "{name} ({} rows): max relative deviation T {:.2e} (at {} m), p {:.2e} (at {} m), \
         rho {:.2e} (at {} m), a {:.2e} (at {} m)",
        reference.len(),
        worst[0].0,
        worst[0].1,
        worst[1].0,
        worst[1].1,
        worst[2].0,
        worst[2].1,
        worst[3].0,
        worst[3].1
    );
    worst
}

#[test]
fn val_matches_the_printed_table_within_0_1_percent() {
    let reference = rows(PRINTED);
    assert!(reference.len() >= 12);
    // Every layer of the model is represented (geopotential bases 0, 11, 20,
    // 32, 47, 51, 71 km' are at geometric 0, 11.02, 20.06, 32.16, 47.35,
    // 51.41, 71.80 km), as are both ends of the range.
    for (lo, hi) in [
        (MIN_ALTITUDE_M, 11_019.0),
        (11_019.0, 20_063.0),
        (20_063.0, 32_162.0),
        (32_162.0, 47_350.0),
        (47_350.0, 51_412.0),
        (51_412.0, 71_802.0),
        (71_802.0, MAX_ALTITUDE_M + 1.0),
    ] {
        assert!(
            reference.iter().any(|(z, _)| (lo..hi).contains(z)),
            "no reference row in [{lo}, {hi})"
        );
    }
    assert!(reference.iter().any(|(z, _)| *z == MIN_ALTITUDE_M));
    assert!(reference.iter().any(|(z, _)| *z == MAX_ALTITUDE_M));
    compare(PRINTED, "printed Table I", 1e-3);
}

#[test]
fn val_printed_table_agrees_to_its_printed_digits() {
    // Tighter than the 0.1 % budget: apart from last-digit rounding, the
    // printed values and the computation agree to a few 1e-5.
    let worst = compare(PRINTED, "printed Table I (tight)", 1e-3);
    for (k, (dev, z)) in worst.iter().enumerate() {
        assert!(*dev < 1.5e-4, "quantity {k}: {dev:e} at {z} m");
    }
}

#[test]
fn val_matches_the_independent_implementation_within_0_1_percent() {
    let worst = compare(INDEPENDENT, "ussa1976 0.3.4", 1e-3);
    // Pressure, density and speed of sound agree to the csv's rounding; the
    // temperature at 86 km differs by 4.2e-4 because the csv reports the
    // molecular-scale temperature there (see the file's header).
    for (k, (dev, _)) in worst.iter().enumerate().skip(1) {
        assert!(*dev < 2e-5, "quantity {k}: {dev:e}");
    }
    assert!(worst[0].0 < 5e-4);
}

#[test]
fn val_table_matches_the_exact_function_within_1e_5() {
    let table = us1976_table();
    let mut worst_rho = (0.0_f64, 0.0);
    let mut worst_a = (0.0_f64, 0.0);
    // Every 0.37 m over the whole range (not commensurate with the 25 m'
    // nodes), plus both ends.
    let n = ((MAX_ALTITUDE_M - MIN_ALTITUDE_M) / 0.37) as usize;
    let samples = (0..=n)
        .map(|i| MIN_ALTITUDE_M + i as f64 * 0.37)
        .chain([MIN_ALTITUDE_M, MAX_ALTITUDE_M]);
    for z in samples {
        let z = z.min(MAX_ALTITUDE_M);
        let exact = us1976(z).unwrap();
        let (rho, a) = table.density_and_sound_speed(z);
        let dr = (rho / exact.density_kg_m3 - 1.0).abs();
        let da = (a / exact.speed_of_sound_m_s - 1.0).abs();
        if dr > worst_rho.0 {
            worst_rho = (dr, z);
        }
        if da > worst_a.0 {
            worst_a = (da, z);
        }
    }
    println!(
        "table ({} m' spacing, {} nodes): max relative error density {:.3e} (at {:.1} m), \
         speed of sound {:.3e} (at {:.1} m)",
        US1976_TABLE_SPACING_M,
        table.len(),
        worst_rho.0,
        worst_rho.1,
        worst_a.0,
        worst_a.1
    );
    assert!(worst_rho.0 < 1e-5, "density: {worst_rho:?}");
    assert!(worst_a.0 < 1e-5, "speed of sound: {worst_a:?}");
}

#[test]
fn atmosphere_fast_path_uses_the_table() {
    for z in [-5_000.0, 0.0, 11_000.0, 33_333.3, 86_000.0] {
        assert_eq!(
            Atmosphere::Us1976.density_and_sound_speed(z),
            us1976_table().density_and_sound_speed(z)
        );
    }
    // Above 86 km the 86 km values are used.
    assert_eq!(
        Atmosphere::Us1976.density_and_sound_speed(100_000.0),
        Atmosphere::Us1976.density_and_sound_speed(86_000.0)
    );
}

#[test]
fn out_of_range_and_nan_altitudes_are_errors() {
    for z in [
        -5_000.001,
        -10_000.0,
        86_000.001,
        90_000.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ] {
        let e = us1976(z).unwrap_err();
        assert_eq!(e.key, "altitude", "{z}");
        assert!(
            e.expected.contains("-5000 m") && e.expected.contains("86000 m"),
            "{}",
            e.expected
        );
        assert_eq!(e.clone().within("lead").key, "lead.altitude");
    }
    assert_eq!(
        us1976(f64::NAN).unwrap_err().to_string(),
        "altitude = NaN m: expected a geometric altitude within [-5000 m, 86000 m] \
         (the range of the U.S. Standard Atmosphere 1976 model)"
    );
    assert!(us1976(MIN_ALTITUDE_M).is_ok());
    assert!(us1976(MAX_ALTITUDE_M).is_ok());
}

#[test]
fn profile_is_physical() {
    // Pressure and density fall monotonically; everything stays positive.
    let mut previous = us1976(MIN_ALTITUDE_M).unwrap();
    let mut z = MIN_ALTITUDE_M + 100.0;
    while z <= MAX_ALTITUDE_M {
        let s = us1976(z).unwrap();
        assert!(s.pressure_pa < previous.pressure_pa, "{z}");
        assert!(s.density_kg_m3 < previous.density_kg_m3, "{z}");
        assert!(s.temperature_k > 150.0 && s.speed_of_sound_m_s > 250.0);
        previous = s;
        z += 100.0;
    }
}
