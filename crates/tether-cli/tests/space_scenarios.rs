//! The four shipped space-tether scenarios (`scenarios/space/*.toml`, the
//! collision Note's cases) run through `tether run`, and each shows the
//! behaviour it is named for. The expectations are independent of the run:
//! they come from the scenario's own numbers (geometry, masses, stiffness,
//! haul rate) and from elementary mechanics, not from an earlier run.
//!
//! - `solar-panel-swing`: free → contact with the wing's outer edge → the
//!   contact slides along the edge while the follower and beads strike the
//!   face → the tether slides off the end of the edge. The largest contact
//!   force lies between the sling tension `m v²/L` and an energy bound, and
//!   the sub-satellite never gains energy.
//! - `too-fast-retrieval`: line out falls at the haul rate to the stop
//!   length, beads are absorbed at the times the haul rate and the element
//!   length give, the line leans further forward as it shortens, and it
//!   strikes the wing before the end.
//! - `skip-rope-retrieval`: the skipping line strikes the inner edges of both
//!   wings, each strike released as the line swings back, with small forces.
//! - `severance-recoil`: the cut happens at the set time, the cut element
//!   carries nothing, the sub-satellite flies free on a Clohessy–Wiltshire
//!   arc, and the line recoils at the elastic recoil speed into the wing
//!   within the Note's 40 s, with forces below the tension before the cut.
//!
//! All four run in a few seconds together.

mod common;

use common::Table;
use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;
use tether_app::scenario::Scenario;
use tether_core::Simulation;

const BIN: &str = env!("CARGO_BIN_EXE_tether");

/// Mean motion of every scenario, rad/s (checked against the file).
const N: f64 = 0.00113;

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/space")
        .join(format!("{name}.toml"))
}

/// What `tether run` wrote for one scenario.
struct Run {
    summary: Value,
    ts: Table,
    contacts: Table,
    scenario: Scenario,
    _dir: tempfile::TempDir,
}

impl Run {
    fn events(&self) -> Vec<(f64, String, String)> {
        self.summary["events"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                (
                    e["time_s"].as_f64().unwrap(),
                    e["kind"].as_str().unwrap().to_string(),
                    e["detail"].as_str().unwrap().to_string(),
                )
            })
            .collect()
    }
    fn of_kind(&self, kind: &str) -> Vec<(f64, String)> {
        self.events()
            .into_iter()
            .filter(|e| e.1 == kind)
            .map(|e| (e.0, e.2))
            .collect()
    }
    fn num(&self, key: &str) -> f64 {
        self.summary[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} = {}", self.summary[key]))
    }
    fn key(&self, path: &str) -> f64 {
        self.scenario
            .get_f64(path)
            .unwrap_or_else(|| panic!("no {path} in the scenario"))
    }
    /// The magnitudes of the forces in contacts.csv, N.
    fn contact_forces(&self) -> Vec<f64> {
        let (fx, fy, fz) = (
            self.contacts.f64s("force_x_n"),
            self.contacts.f64s("force_y_n"),
            self.contacts.f64s("force_z_n"),
        );
        (0..fx.len())
            .map(|i| (fx[i] * fx[i] + fy[i] * fy[i] + fz[i] * fz[i]).sqrt())
            .collect()
    }
}

fn run(name: &str) -> Run {
    let path = scenario_path(name);
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(BIN)
        .args(["run", path.to_str().unwrap(), "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .expect("run tether");
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let ts = Table::read(&dir.path().join("timeseries.csv"));
    let contacts = Table::read(&dir.path().join("contacts.csv"));
    let scenario = Scenario::from_path(&path).unwrap();
    assert_eq!(scenario.get_f64("environment.mean_motion"), Some(N));
    Run {
        summary,
        ts,
        contacts,
        scenario,
        _dir: dir,
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The interior element length of the scenario's line, m (end elements are
/// half of it).
fn element_length(r: &Run) -> f64 {
    r.key("tether.length") / r.key("tether.beads")
}

/// Beads absorbed while line out falls from `l_m` to `stop_m`: bead k is
/// absorbed when the exit element (first l/2 long, then l once a bead has
/// gone) is down to half the shortest exit length, 0.25 l / 2, i.e. when
/// (k − 0.625) l has come in.
fn beads_for_haul(l_total_m: f64, stop_m: f64, l_m: f64, beads: usize) -> usize {
    (1..=beads)
        .filter(|&k| (k as f64 - 0.625) * l_m < l_total_m - stop_m)
        .count()
}

#[test]
fn solar_panel_swing_free_contact_slide_rebound_slide_off() {
    let r = run("solar-panel-swing");
    let ev = r.events();
    let kinds: Vec<&str> = ev.iter().map(|e| e.1.as_str()).collect();

    // 1) Free, then 2) contact with the wing's edge, at the summary's time.
    let made = r.of_kind("contact-made");
    assert!(!made.is_empty(), "no contact: {kinds:?}");
    let first = r.num("first_contact_time_s");
    assert_eq!(made[0].0, first);
    assert!(first > 10.0, "free swing first, contact at {first} s");
    assert!(
        made[0].1.contains("solar array wing edge 1"),
        "{}",
        made[0].1
    );

    // 3) The follower and beads strike the face after the contact is made
    // and before it is released; 4) the release is a slide off the edge.
    let released = r.of_kind("contact-released");
    assert!(!released.is_empty(), "never released: {kinds:?}");
    let impacts = r.of_kind("face-impact");
    assert!(!impacts.is_empty());
    assert_eq!(r.num("face_impacts") as usize, impacts.len());
    assert!(impacts.iter().all(|i| i.0 > first && i.0 < released[0].0));
    assert!(impacts.iter().any(|i| i.1.starts_with("follower on")));
    assert!(
        released[0].1.contains("slid off"),
        "released by {}",
        released[0].1
    );

    // The contact points lie on the outer edge (x = 15 m, z = 4 m, y within
    // the wing's 2..10 m), slide along it by more than a metre, are marked
    // sliding at some samples, and end at the edge's end y = 2 m.
    let (x, y, z) = (
        r.contacts.f64s("point_x_m"),
        r.contacts.f64s("point_y_m"),
        r.contacts.f64s("point_z_m"),
    );
    assert!(!x.is_empty());
    for i in 0..x.len() {
        assert!((x[i] - 15.0).abs() < 1e-9 && (z[i] - 4.0).abs() < 1e-9);
        assert!((2.0..=10.0).contains(&y[i]), "y = {}", y[i]);
    }
    let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    assert!(hi - lo > 1.0, "slid only {} m", hi - lo);
    assert!(r.contacts.strs("sliding").iter().any(|s| s == "true"));
    assert!(
        *y.last().unwrap() - 2.0 < 0.2,
        "left at y = {}",
        y.last().unwrap()
    );

    // The largest contact force: above the quasi-static sling tension
    // m v0²/L (wrapping shortens the radius and the line snaps taut round
    // the edge), below the energy bound. All the energy there is to start
    // with is the sub-satellite's E0 = m v0²/2 (the beads start at rest;
    // the gravity-gradient potential within 20 m is ~1e-3 of it). A stretch
    // of line of rest length u carrying T stores T² u / (2 EA) <= E0, so
    // T <= v0 sqrt(m EA / u); the shortest stretch is an end element, l/2;
    // the edge carries at most the two tensions beside it.
    let m = r.key("follower.mass");
    let v = r
        .key("follower.velocity[0]")
        .hypot(r.key("follower.velocity[1]"));
    let len = r.key("tether.length");
    let ea = r.key("tether.stiffness");
    let f = r.num("max_contact_force_n");
    let sling = m * v * v / len;
    let bound = 2.0 * v * (m * ea / (0.5 * element_length(&r))).sqrt();
    assert!(f > sling && f < bound, "{sling} < {f} < {bound} N");
    assert!(r.contact_forces().iter().all(|&g| g <= f * (1.0 + 1e-12)));

    // No energy gained: the Jacobi integral |v|²/2 − 3n²z²/2 + n²y²/2 of
    // each mass plus the elastic energy never grows (the Coriolis force does
    // no work, damping and restitution dissipate), so the sub-satellite's
    // speed stays below sqrt(v0² + 3 n² L² (1 + m_line/m)).
    let m_line = r.key("tether.linear_density") * len;
    let vmax = (v * v + 3.0 * N * N * len * len * (1.0 + m_line / m)).sqrt();
    let speeds = r.ts.f64s("follower_speed_m_s");
    assert!((speeds[0] - v).abs() < 1e-9);
    assert!(
        speeds.iter().all(|&s| s <= vmax),
        "follower speed up to {} m/s (bound {vmax})",
        speeds.iter().cloned().fold(0.0, f64::max)
    );
}

#[test]
fn too_fast_retrieval_hauls_in_swings_forward_and_hits_the_wing() {
    let r = run("too-fast-retrieval");
    let (l_total, stop, rate) = (
        r.key("tether.length"),
        r.key("retrieval.stop_line_out"),
        r.key("retrieval.rate"),
    );
    let beads = r.key("tether.beads") as usize;
    let l = element_length(&r);
    assert_eq!(r.key("retrieval.start_time"), 0.0);
    // Too fast: faster than the quasi-static limit 1.5 n L at every length.
    assert!(rate > 1.5 * N * l_total);

    // Line out falls at the haul rate to the stop length and stays there.
    let (t, s) = (r.ts.f64s("time_s"), r.ts.f64s("line_out_m"));
    let t_stop = (l_total - stop) / rate;
    for i in 0..t.len() {
        let want = (l_total - rate * t[i]).max(stop);
        assert!(
            (s[i] - want).abs() < 1e-6,
            "line out {} at {} s",
            s[i],
            t[i]
        );
    }
    assert!(t_stop < *t.last().unwrap());
    assert_eq!(*s.last().unwrap(), stop);
    let stops = r.of_kind("retrieval-stop");
    assert_eq!(stops.len(), 1);
    assert!((stops[0].0 - t_stop).abs() < 1e-6 * t_stop);

    // Beads absorbed for the line hauled in, each when (k − 0.625) l is in.
    let want = beads_for_haul(l_total, stop, l, beads);
    assert_eq!(want, 11);
    let absorbed = r.of_kind("bead-absorbed");
    assert_eq!(absorbed.len(), want);
    assert_eq!(r.num("beads_absorbed") as usize, want);
    for (k, (time, detail)) in absorbed.iter().enumerate() {
        let k = k + 1;
        assert_eq!(detail, &format!("bead {k}"));
        let due = (k as f64 - 0.625) * l / rate;
        assert!(
            (time - due).abs() < 1e-6 * due,
            "bead {k} at {time} s, due {due} s"
        );
    }

    // The line leans forward (+x: the Coriolis force on the line moving
    // down towards the station), more and more as it shortens.
    let (fx, fz) = (r.ts.f64s("follower_x_m"), r.ts.f64s("follower_z_m"));
    let lean = |time: f64| {
        let i = t.iter().position(|&ti| (ti - time).abs() < 1e-9).unwrap();
        fx[i].atan2(fz[i]).to_degrees()
    };
    let leans: Vec<f64> = [50.0, 100.0, 150.0, 200.0].map(lean).to_vec();
    assert!(
        leans[0] > 0.0 && leans.windows(2).all(|w| w[1] > w[0]),
        "{leans:?}"
    );
    assert!(leans[3] > 15.0, "{leans:?}");

    // It strikes the wing before the end, on its edges (z = 10 m).
    let first = r.num("first_contact_time_s");
    assert!(first < *t.last().unwrap());
    assert!(r.of_kind("contact-made")[0].1.contains("solar array wing"));
    assert!(r
        .contacts
        .f64s("point_z_m")
        .iter()
        .all(|z| (z - 10.0).abs() < 1e-9));

    // Contact force below the energy bound of the snap, with the largest
    // speed the sub-satellite reaches (the winch does work on it).
    let m = r.key("follower.mass");
    let ea = r.key("tether.stiffness");
    let vmax =
        r.ts.f64s("follower_speed_m_s")
            .into_iter()
            .fold(0.0, f64::max);
    let bound = 2.0 * vmax * (m * ea / (0.5 * l)).sqrt();
    let f = r.num("max_contact_force_n");
    assert!(f > 0.0 && f < bound, "{f} N, bound {bound} N");
}

#[test]
fn skip_rope_retrieval_strikes_both_wings_with_small_forces() {
    let r = run("skip-rope-retrieval");
    assert_eq!(r.key("tether.damping_ratio"), 0.0);
    assert!(r.key("deployment.skip_rope_speed") > 0.0);
    assert_eq!(r.key("deployment.skip_rope_direction[1]"), 1.0);

    // Strikes on both wings, on their inner edges (y = ±0.8 m, z = 9 m).
    let quads = r.contacts.strs("quad");
    assert!(quads.iter().any(|q| q == "0") && quads.iter().any(|q| q == "1"));
    let (y, z) = (r.contacts.f64s("point_y_m"), r.contacts.f64s("point_z_m"));
    for i in 0..y.len() {
        assert!((y[i].abs() - 0.8).abs() < 1e-9 && (z[i] - 9.0).abs() < 1e-9);
        assert_eq!(quads[i] == "0", y[i] > 0.0);
    }
    // Every strike is made and released as the line swings back, but the
    // last may still be on at the end (then it is in contacts.csv at the
    // final time).
    let made = r.of_kind("contact-made");
    let released = r.of_kind("contact-released");
    assert!(made.len() >= 4, "{} strikes", made.len());
    assert_eq!(made.len(), r.num("contacts") as usize);
    let t_end = *r.ts.f64s("time_s").last().unwrap();
    let still_on = r
        .contacts
        .f64s("time_s")
        .iter()
        .filter(|&&t| t == t_end)
        .count();
    assert!(still_on <= 1, "{still_on} contacts on at the end");
    assert_eq!(released.len() + still_on, made.len());
    assert!(released
        .iter()
        .all(|e| e.1.ends_with("the tether swung back")));
    for (m, rel) in made.iter().zip(&released) {
        assert!(m.0 < rel.0);
    }

    // The haul: line out to the stop length, beads absorbed for it.
    let (l_total, stop) = (r.key("tether.length"), r.key("retrieval.stop_line_out"));
    let want = beads_for_haul(
        l_total,
        stop,
        element_length(&r),
        r.key("tether.beads") as usize,
    );
    assert_eq!(r.num("beads_absorbed") as usize, want);
    assert_eq!(r.of_kind("bead-absorbed").len(), want);
    assert_eq!(*r.ts.f64s("line_out_m").last().unwrap(), stop);

    // Small forces: the edge carries at most the two tensions beside it,
    // and the line's tension is a fraction of a newton.
    let f = r.num("max_contact_force_n");
    assert!(
        f > 0.0 && f <= 2.0 * r.num("max_tension_n") && f < 1.0,
        "{f} N"
    );
}

#[test]
fn severance_recoil_cuts_on_time_flies_free_and_wraps_the_wing() {
    let r = run("severance-recoil");
    let t_cut = r.key("severance.time");
    let element = r.key("severance.element") as usize;
    let beads = r.key("tether.beads") as usize;
    assert_eq!(element, beads + 1, "cut next to the sub-satellite");

    // Severance at the set time.
    assert_eq!(r.num("severance_time_s"), t_cut);
    let cuts = r.of_kind("severance");
    assert_eq!(cuts.len(), 1);
    assert_eq!(cuts[0].0, t_cut);
    assert_eq!(cuts[0].1, format!("element {element} cut at the set time"));

    // Before the cut the gravity-gradient pull 3 n² z m (z = L cos θ the
    // radial depth; the tension along the line is its component, another
    // cos θ) stretches the line from rest; the cut comes at half the axial
    // period, at twice the static tension.
    let (t, tf) = (r.ts.f64s("time_s"), r.ts.f64s("tension_follower_end_n"));
    let (m, len, ea, rho) = (
        r.key("follower.mass"),
        r.key("tether.length"),
        r.key("tether.stiffness"),
        r.key("tether.linear_density"),
    );
    let cos = -r.key("deployment.direction[2]")
        / norm([
            r.key("deployment.direction[0]"),
            r.key("deployment.direction[1]"),
            r.key("deployment.direction[2]"),
        ]);
    let half_period = std::f64::consts::PI * (m * len / ea).sqrt();
    assert!((t_cut - half_period).abs() < 0.01 * half_period);
    let t_peak = 2.0 * 3.0 * N * N * len * cos * cos * m;
    let before = t
        .iter()
        .zip(&tf)
        .filter(|(ti, _)| **ti < t_cut)
        .map(|(_, x)| *x)
        .fold(0.0, f64::max);
    assert!(
        (before - t_peak).abs() < 0.05 * t_peak,
        "{before} N vs {t_peak} N"
    );
    // After it the cut element carries nothing.
    for (ti, x) in t.iter().zip(&tf) {
        if *ti > t_cut {
            assert_eq!(*x, 0.0, "tension {x} N at {ti} s");
        }
    }

    // The line recoils at the elastic recoil speed v = ε c = T/√(EA ρ) and
    // its beads strike the wing's underside at its normal component (the
    // line is tilted by θ from the wing's normal).
    let v_recoil = before / (ea * rho).sqrt() * cos;
    let speeds: Vec<f64> = r
        .of_kind("face-impact")
        .iter()
        .map(|(_, d)| {
            let at = d.find(" at ").unwrap() + 4;
            d[at..].split(' ').next().unwrap().parse().unwrap()
        })
        .collect();
    let fastest = speeds.iter().cloned().fold(0.0, f64::max);
    assert!(
        (fastest - v_recoil).abs() < 0.1 * v_recoil,
        "{fastest} m/s vs {v_recoil} m/s"
    );
    let near = speeds
        .iter()
        .filter(|&&s| (s - v_recoil).abs() < 0.1 * v_recoil)
        .count();
    assert!(near >= 5, "{near} beads at the recoil speed");

    // Entangled within the Note's 40 s, on the wing, with low forces (below
    // the tension before the cut: nothing pulls the line any more).
    let first = r.num("first_contact_time_s");
    assert!(
        first > t_cut && first - t_cut < 40.0,
        "first contact {first} s"
    );
    assert!(r.num("contacts") >= 3.0);
    assert!(r.contacts.strs("quad").iter().all(|q| q == "0"));
    let f = r.num("max_contact_force_n");
    assert!(f > 0.0 && f < before, "{f} N");

    // The sub-satellite flies free after the cut: it follows the
    // Clohessy–Wiltshire solution from its state just after the cut.
    let sim = Simulation::new(r.scenario.config()).unwrap();
    let (_, rec) = sim.run_recorded(10.0).unwrap();
    let k0 = rec.time_s.iter().position(|&ti| ti > t_cut + 0.05).unwrap();
    let (p0, v0) = (rec.follower[k0].position_m, rec.follower[k0].velocity_m_s);
    let mut worst = 0.0f64;
    for k in k0..rec.time_s.len() {
        let want = clohessy_wiltshire(p0, v0, rec.time_s[k] - rec.time_s[k0]);
        let got = rec.follower[k].position_m;
        worst = worst.max(norm([got[0] - want[0], got[1] - want[1], got[2] - want[2]]));
    }
    assert!(worst < 1e-3, "off the free-flight arc by {worst} m");
    assert!(rec.time_s.last().unwrap() - rec.time_s[k0] > 80.0);
}

/// Position after `t` s of free flight in the Hill frame of this crate (x
/// along-track, y cross-track, z radial: ẍ = −2n ż, ÿ = −n² y,
/// z̈ = 3n² z + 2n ẋ), the closed-form Clohessy–Wiltshire solution.
fn clohessy_wiltshire(p: [f64; 3], v: [f64; 3], t: f64) -> [f64; 3] {
    let (s, c) = (N * t).sin_cos();
    let z = (4.0 - 3.0 * c) * p[2] + s / N * v[2] + 2.0 / N * (1.0 - c) * v[0];
    let x = 6.0 * (s - N * t) * p[2] + p[0] - 2.0 / N * (1.0 - c) * v[2]
        + (4.0 * s - 3.0 * N * t) / N * v[0];
    let y = p[1] * c + v[1] / N * s;
    [x, y, z]
}
