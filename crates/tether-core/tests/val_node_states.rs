//! The node states of the samples (bead accelerations, node drag, element
//! strain and strain rate) against independent references: Newton's second
//! law for the whole system (the internal tensions cancel), the closed-form
//! broadside drag of a line, the Voigt law relating tension to strain, and
//! the time derivative of the recorded velocities; and the contract that
//! asking for them does not change the run.

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Damping, Deployment};
use tether_core::{Recorder, RunOptions, Simulation, SystemConfig};

/// A fully deployed line of 10 beads flying in the US 1976 air, with a
/// wind across it.
fn flying() -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 10;
    c.deployment = Deployment::FullyDeployed { direction: None };
    c.environment.wind_m_s = [5.0, -3.0, 2.0];
    c.solver.end_time_s = 2.0;
    c
}

fn record(c: &SystemConfig, rate_hz: f64, nodes: bool) -> (tether_core::Summary, Recorder) {
    let sim = Simulation::new(c).unwrap();
    let mut rec = Recorder {
        node_states: nodes,
        ..Default::default()
    };
    let s = sim
        .run(&RunOptions::with_output_rate(rate_hz).unwrap(), &mut rec)
        .unwrap();
    (s, rec)
}

/// Σ mᵢ aᵢ = Σ Dᵢ + M g: the tensions are internal, so the drag on the
/// nodes and gravity are all that accelerates the system as a whole.
#[test]
fn val_node_drag_and_accelerations_balance_the_momentum() {
    let c = flying();
    let (_, r) = record(&c, 50.0, true);
    let (t, n) = (r.time_s.len(), r.elements);
    assert!(t > 50);
    assert_eq!(r.node_drag_n.len(), t * (n + 1));
    assert_eq!(r.bead_acceleration_m_s2.len(), t * (n - 1));
    let bead_mass = c.tether.linear_density_kg_m * c.tether.length_m / c.tether.beads as f64;
    let total_mass = c.lead.mass_kg + c.follower.mass_kg + bead_mass * (n - 1) as f64;
    let g = c.environment.gravity_m_s2;
    for i in 0..t {
        let drag = &r.node_drag_n[i * (n + 1)..(i + 1) * (n + 1)];
        let acc = &r.bead_acceleration_m_s2[i * (n - 1)..(i + 1) * (n - 1)];
        let mut scale = 0.0;
        for j in 0..3 {
            let mut ma = c.lead.mass_kg * r.lead[i].acceleration_m_s2[j]
                + c.follower.mass_kg * r.follower[i].acceleration_m_s2[j];
            ma += acc.iter().map(|a| bead_mass * a[j]).sum::<f64>();
            let f =
                drag.iter().map(|d| d[j]).sum::<f64>() - if j == 2 { total_mass * g } else { 0.0 };
            scale = drag.iter().map(|d| d[j].abs()).sum::<f64>() + total_mass * g;
            assert!(
                (ma - f).abs() <= 1e-9 * scale,
                "t = {} s, axis {j}: Σ m a = {ma} N, Σ D + M g = {f} N",
                r.time_s[i]
            );
        }
        assert!(scale > 0.0);
    }
}

/// A straight line moving broadside through still air of constant density:
/// every node gets ½ ρ C_fp d (l/2) v² from each element at it (Frost 1999
/// eq. 19), against the motion; no skin friction (no speed along it).
#[test]
fn val_node_drag_of_a_broadside_line() {
    let mut c = flying();
    c.environment.wind_m_s = [0.0; 3];
    c.environment.gravity_m_s2 = 0.0;
    c.environment.atmosphere = Atmosphere::Constant {
        density_kg_m3: 1.1,
        speed_of_sound_m_s: 340.0,
    };
    c.lead.reference_area_m2 = 0.0;
    c.follower.reference_area_m2 = 0.0;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([1.0, 0.0, 0.0]),
    };
    let v = 40.0;
    c.initial.lead_velocity_m_s = [0.0, 0.0, -v];
    c.initial.follower_velocity_m_s = None;
    c.solver.end_time_s = 0.01;
    let (_, r) = record(&c, 100.0, true);
    let n = r.elements;
    let l = c.tether.length_m / c.tether.beads as f64;
    let rho = 1.1;
    let per_half = 0.5 * rho * c.tether.flat_plate_cd * c.tether.diameter_m * (0.5 * l) * v * v;
    // Element lengths: l/2, l, …, l, l/2; node i meets elements i−1 and i.
    let rest = |e: usize| if e == 0 || e == n - 1 { 0.5 } else { 1.0 };
    for i in 0..=n {
        let mut share = 0.0;
        if i > 0 {
            share += rest(i - 1);
        }
        if i < n {
            share += rest(i);
        }
        let want = per_half * share;
        let d = r.node_drag_n[i];
        assert!(
            (d[2] - want).abs() <= 1e-12 * want && d[0].abs() < 1e-12 && d[1].abs() < 1e-12,
            "node {i}: drag {d:?} N, want [0, 0, {want}] N"
        );
    }
}

/// The Voigt law of a fully deployed element (l̇ = 0): T = EA ε + c l ε̇
/// with c = 2 ζ √(k m_b), k = EA / l, whenever the element is taut.
#[test]
fn val_strain_and_strain_rate_give_the_voigt_tension() {
    let c = flying();
    let (_, r) = record(&c, 50.0, true);
    let (t, n) = (r.time_s.len(), r.elements);
    let ea = c.tether.axial_stiffness_n;
    let Damping::Ratio { ratio } = c.tether.damping else {
        panic!("damping ratio expected")
    };
    let interior = c.tether.length_m / c.tether.beads as f64;
    let bead_mass = c.tether.linear_density_kg_m * interior;
    let mut taut = 0;
    for i in 0..t {
        for e in 0..n {
            let l = if e == 0 || e == n - 1 {
                0.5 * interior
            } else {
                interior
            };
            let k = ea / l;
            let damp = 2.0 * ratio * (k * bead_mass).sqrt();
            let (eps, rate) = (r.strain[i * n + e], r.strain_rate_1_s[i * n + e]);
            let law = (ea * eps + damp * l * rate).max(0.0);
            let tension = r.tension_n[i * n + e];
            if eps > 0.0 {
                taut += 1;
            }
            assert!(
                (law - tension).abs() <= 1e-7 * tension.max(1.0),
                "t = {} s, element {e}: T = {tension} N, EA ε + c l ε̇ = {law} N",
                r.time_s[i]
            );
        }
    }
    assert!(taut > t * n / 2, "{taut} taut of {}", t * n);
}

/// The bead accelerations are the time derivative of the bead velocities:
/// a central difference of the 2 kHz samples of a smooth swing.
#[test]
fn val_bead_accelerations_are_the_rate_of_the_velocities() {
    let mut c = flying();
    // A stiff line rings at high frequency; a soft one swings smoothly.
    c.tether.axial_stiffness_n = 2.0e4;
    c.solver.end_time_s = 1.0;
    c.solver.rtol = 1e-10;
    c.solver.atol = 1e-10;
    let rate = 2000.0;
    let (_, r) = record(&c, rate, true);
    let (t, b) = (r.time_s.len(), r.beads);
    let h = 1.0 / rate;
    // The tension law has kinks (an element going slack), where a
    // difference quotient is poor: compare in the RMS over the run.
    let (mut err2, mut acc2) = (0.0, 0.0);
    for i in 1..t - 1 {
        for j in 0..b {
            let (vm, vp) = (
                r.bead_velocity_m_s[(i - 1) * b + j],
                r.bead_velocity_m_s[(i + 1) * b + j],
            );
            let a = r.bead_acceleration_m_s2[i * b + j];
            for k in 0..3 {
                let fd = (vp[k] - vm[k]) / (2.0 * h);
                err2 += (fd - a[k]).powi(2);
                acc2 += a[k] * a[k];
            }
        }
    }
    let worst = (err2 / acc2).sqrt();
    eprintln!("RMS relative difference {worst:e}");
    assert!(worst < 1e-3, "RMS relative difference {worst}");
}

/// Pop-out: beads on the reel have NaN accelerations, drag and strain;
/// the released ones finite values; and asking for the node states changes
/// nothing else of the run, bit for bit.
#[test]
fn node_states_are_nan_on_the_reel_and_change_nothing_else() {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 8;
    c.solver.end_time_s = 3.0;
    let (s0, r0) = record(&c, 20.0, false);
    let (s1, mut r1) = record(&c, 20.0, true);
    assert!(r0.strain.is_empty() && r0.node_drag_n.is_empty());
    let (t, n) = (r1.time_s.len(), r1.elements);
    assert_eq!(r1.strain.len(), t * n);
    // Sample 1 (0.05 s): pop-out has started; a later sample has every bead.
    let released_at = |i: usize| {
        r1.bead_position_m[i * (n - 1)..(i + 1) * (n - 1)]
            .iter()
            .filter(|p| !p[0].is_nan())
            .count()
    };
    let i = (0..t).find(|&i| released_at(i) > 0 && released_at(i) < n - 1);
    let i = i.expect("a sample with some beads released");
    for j in 1..n {
        let on_reel = r1.bead_position_m[i * (n - 1) + j - 1][0].is_nan();
        let a = r1.bead_acceleration_m_s2[i * (n - 1) + j - 1];
        let d = r1.node_drag_n[i * (n + 1) + j];
        assert_eq!(a[0].is_nan(), on_reel, "bead {j}");
        assert_eq!(d[0].is_nan(), on_reel, "bead {j}");
    }
    // Elements 1..m−1 are on the reel: NaN strain; the exit element and the
    // released ones have one.
    assert!(r1.strain[i * n].is_finite());
    assert!(r1.strain[i * n + n - 1].is_finite());
    let s0 = tether_core::Summary {
        wall_time_s: 0.0,
        ..s0
    };
    let s1 = tether_core::Summary {
        wall_time_s: 0.0,
        ..s1
    };
    assert_eq!(
        serde_json::to_string(&s0).unwrap(),
        serde_json::to_string(&s1).unwrap()
    );
    r1.bead_acceleration_m_s2.clear();
    r1.node_drag_n.clear();
    r1.strain.clear();
    r1.strain_rate_1_s.clear();
    r1.node_states = false;
    let bits = |r: &Recorder| {
        let mut v: Vec<u64> = r.time_s.iter().map(|x| x.to_bits()).collect();
        v.extend(r.tension_n.iter().map(|x| x.to_bits()));
        v.extend(r.bead_position_m.iter().flatten().map(|x| x.to_bits()));
        v.extend(r.bead_velocity_m_s.iter().flatten().map(|x| x.to_bits()));
        v.extend(
            r.lead
                .iter()
                .flat_map(|b| b.acceleration_m_s2)
                .map(|x| x.to_bits()),
        );
        v
    };
    assert_eq!(bits(&r0), bits(&r1));
    assert_eq!(r0.events, r1.events);
}
