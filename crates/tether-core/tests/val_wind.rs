//! Wind against altitude and time (`tether_core::wind`): the force balance
//! of every bead at every sample, m a = T u_next − T u_prev + m g + D, with
//! the line drag D recomputed here from Frost (1999) eqs. 17–20 in the wind
//! W(z, t) of the documented closed forms (power law, log law, table, plus
//! a gust against time); the tensions and accelerations are the run's.

use tether_core::atmosphere::Atmosphere;
use tether_core::config::Deployment;
use tether_core::wind::{GustTable, WindProfile};
use tether_core::{Recorder, RunOptions, Simulation, SystemConfig};

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: V) -> f64 {
    dot(a, a).sqrt()
}

/// A fully deployed 10-bead line flying through constant air, W₀ = (−15, 8, 0) m/s.
fn config(profile: WindProfile, gust: Option<GustTable>) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 10;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([-0.6, 0.0, -0.8]),
    };
    c.initial.lead_position_m = [0.0, 0.0, 400.0];
    c.environment.atmosphere = Atmosphere::Constant {
        density_kg_m3: 1.1,
        speed_of_sound_m_s: 330.0,
    };
    c.environment.wind_m_s = [-15.0, 8.0, 0.0];
    c.environment.wind_profile = profile;
    c.environment.gust = gust;
    c.solver.end_time_s = 1.5;
    c
}

/// W(z, t) by the closed forms of the docs.
fn wind(c: &SystemConfig, z: f64, t: f64) -> V {
    let w0 = c.environment.wind_m_s;
    let mut w = match &c.environment.wind_profile {
        WindProfile::Uniform => w0,
        WindProfile::PowerLaw {
            reference_altitude_m,
            exponent,
        } => {
            let f = if z > 0.0 {
                (z / reference_altitude_m).powf(*exponent)
            } else {
                0.0
            };
            w0.map(|x| x * f)
        }
        WindProfile::Log {
            reference_altitude_m,
            roughness_length_m,
        } => {
            let f = if z > *roughness_length_m {
                (z / roughness_length_m).ln() / (reference_altitude_m / roughness_length_m).ln()
            } else {
                0.0
            };
            w0.map(|x| x * f)
        }
        WindProfile::Table {
            altitude_m,
            wind_m_s,
        } => lerp(altitude_m, wind_m_s, z),
    };
    if let Some(g) = &c.environment.gust {
        let gv = lerp(&g.time_s, &g.wind_m_s, t);
        w = [w[0] + gv[0], w[1] + gv[1], w[2] + gv[2]];
    }
    w
}

fn lerp(xs: &[f64], v: &[V], x: f64) -> V {
    if x <= xs[0] {
        return v[0];
    }
    for i in 0..xs.len() - 1 {
        if x <= xs[i + 1] {
            let f = (x - xs[i]) / (xs[i + 1] - xs[i]);
            return [0, 1, 2].map(|j| v[i][j] + f * (v[i + 1][j] - v[i][j]));
        }
    }
    v[xs.len() - 1]
}

/// Checks the balance at every sample and bead; returns the largest
/// |drag| seen (N) and the spread of the wind speeds met (m/s).
fn check(c: &SystemConfig) -> (f64, f64) {
    let sim = Simulation::new(c).unwrap();
    // The bead accelerations are node states.
    let mut rn = Recorder {
        node_states: true,
        ..Default::default()
    };
    sim.run(&RunOptions::with_output_rate(100.0).unwrap(), &mut rn)
        .unwrap();
    let (n, b) = (rn.elements, rn.beads);
    let interior = c.tether.length_m / c.tether.beads as f64;
    let rest = |e: usize| {
        if e == 0 || e == n - 1 {
            0.5 * interior
        } else {
            interior
        }
    };
    let m = c.tether.linear_density_kg_m * interior;
    let g = c.environment.gravity_m_s2;
    let Atmosphere::Constant {
        density_kg_m3: rho, ..
    } = c.environment.atmosphere
    else {
        unreachable!()
    };
    let (d, csf, cfp) = (
        c.tether.diameter_m,
        c.tether.skin_friction_cd,
        c.tether.flat_plate_cd,
    );
    let (mut max_drag, mut w_lo, mut w_hi): (f64, f64, f64) = (0.0, f64::MAX, 0.0);
    for i in 0..rn.time_s.len() {
        let t = rn.time_s[i];
        let node = |j: usize| -> V {
            if j == 0 {
                rn.lead[i].position_m
            } else if j == n {
                rn.follower[i].position_m
            } else {
                rn.bead_position_m[i * b + j - 1]
            }
        };
        for j in 1..n {
            let x = node(j);
            let v = rn.bead_velocity_m_s[i * b + j - 1];
            let a = rn.bead_acceleration_m_s2[i * b + j - 1];
            let wv = wind(c, x[2], t);
            let ws = norm(wv);
            w_lo = w_lo.min(ws);
            w_hi = w_hi.max(ws);
            let vr = sub(v, wv);
            let mut f = [0.0, 0.0, -m * g];
            for (e, other) in [(j - 1, j - 1), (j, j + 1)] {
                let dp = sub(node(other), x);
                let u = dp.map(|c| c / norm(dp));
                // Tension pulls the bead towards its neighbour.
                let tension = rn.tension_n[i * n + e];
                let along = dot(u, vr);
                let vpar = u.map(|c| c * along);
                let vnorm = sub(vr, vpar);
                let q = -0.5 * rho * d * 0.5 * rest(e);
                for k in 0..3 {
                    let drag = q
                        * (std::f64::consts::PI * csf * along.abs() * vpar[k]
                            + cfp * norm(vnorm) * vnorm[k]);
                    max_drag = max_drag.max(drag.abs());
                    f[k] += tension * u[k] + drag;
                }
            }
            for k in 0..3 {
                let scale = (m * a[k]).abs() + f[k].abs() + m * g;
                assert!(
                    (m * a[k] - f[k]).abs() <= 1e-8 * scale,
                    "t = {t} s, bead {j}, axis {k}: m a = {} N, forces {} N",
                    m * a[k],
                    f[k]
                );
            }
        }
    }
    (max_drag, w_hi - w_lo)
}

#[test]
fn val_power_law_wind_acts_at_each_beads_altitude() {
    let c = config(
        WindProfile::PowerLaw {
            reference_altitude_m: 10.0,
            exponent: 0.3,
        },
        None,
    );
    let (drag, spread) = check(&c);
    assert!(
        drag > 0.1 && spread > 1.0,
        "drag {drag} N, wind spread {spread} m/s"
    );
}

#[test]
fn val_log_law_wind_acts_at_each_beads_altitude() {
    let c = config(
        WindProfile::Log {
            reference_altitude_m: 10.0,
            roughness_length_m: 0.5,
        },
        None,
    );
    let (drag, spread) = check(&c);
    assert!(
        drag > 0.1 && spread > 1.0,
        "drag {drag} N, wind spread {spread} m/s"
    );
}

#[test]
fn val_tabulated_wind_and_gust_act_in_altitude_and_time() {
    let c = config(
        WindProfile::Table {
            altitude_m: vec![300.0, 350.0, 420.0],
            wind_m_s: vec![[0.0, 0.0, 0.0], [20.0, -5.0, 1.0], [-10.0, 0.0, 0.0]],
        },
        Some(GustTable {
            time_s: vec![0.2, 0.7, 1.2],
            wind_m_s: vec![[0.0; 3], [0.0, 30.0, -4.0], [0.0; 3]],
        }),
    );
    let (drag, spread) = check(&c);
    assert!(
        drag > 0.1 && spread > 5.0,
        "drag {drag} N, wind spread {spread} m/s"
    );
}
