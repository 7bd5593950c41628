//! Entanglement and the contact-triggered severance, checked against the
//! record with this file's own geometry:
//!
//! - the wrap of the line around each edge (the line's turn at each of its
//!   contact points on the edge, about the edge's direction from the quad's
//!   corners, summed) computed here from the recorded nodes and contact
//!   points agrees with the run's `max_wrap_rad`, and the run's
//!   `entangled_time_s` lies where the recorded wrap first passes a quarter
//!   turn or the line first touches two edges that share no corner;
//! - the severance-recoil case is entangled within 40 s of the cut (the
//!   Note's "< 40 s");
//! - a cut on the first contact happens the cutter's delay after it, and
//!   the cut element carries no tension from then on;
//! - a cut on proximity happens where the line's gap from a quad (this
//!   file's own segment-to-polygon distance, by sampling) falls to the set
//!   distance;
//! - the prevention question: in the too-fast retrieval a cut next to the
//!   sub-satellite at the first contact (the shipped `cut-on-contact`
//!   case) leaves the line unentangled, while the uncut line entangles.

use std::f64::consts::TAU;
use std::path::PathBuf;

use nalgebra::Vector3;
use tether_app::scenario::{apply_sets, Scenario};
use tether_core::config::QuadConfig;
use tether_core::{EventName, Recorder, Simulation, Summary, SystemConfig};

type V3 = Vector3<f64>;

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/space")
        .join(format!("{name}.toml"))
}

fn load(name: &str, sets: &[&str]) -> SystemConfig {
    let mut s = Scenario::from_path(&scenario_path(name)).unwrap();
    let sets: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    apply_sets(&mut s, &sets).unwrap();
    s.config().clone()
}

fn run(c: &SystemConfig, rate_hz: f64) -> (Summary, Recorder) {
    Simulation::new(c).unwrap().run_recorded(rate_hz).unwrap()
}

/// The nodes of sample `k` (lead, beads, follower; absorbed beads NaN).
fn nodes(rec: &Recorder, k: usize) -> Vec<V3> {
    let nb = rec.beads;
    let mut v = vec![V3::from(rec.lead[k].position_m)];
    v.extend((0..nb).map(|j| V3::from(rec.bead_position_m[k * nb + j])));
    v.push(V3::from(rec.follower[k].position_m));
    v
}

/// Edge `i` of a quad: start and unit vector.
fn edge(q: &QuadConfig, i: usize) -> (V3, V3) {
    let a = V3::from(q.corners_m[i]);
    let b = V3::from(q.corners_m[(i + 1) % q.corners_m.len()]);
    (a, (b - a).normalize())
}

/// Whether two edges share a corner.
fn adjacent(quads: &[QuadConfig], a: (usize, usize), b: (usize, usize)) -> bool {
    let ends = |(q, i): (usize, usize)| {
        [
            V3::from(quads[q].corners_m[i]),
            V3::from(quads[q].corners_m[(i + 1) % quads[q].corners_m.len()]),
        ]
    };
    ends(a)
        .iter()
        .any(|x| ends(b).iter().any(|y| (x - y).norm() < 1e-9))
}

/// The wrap of the line around each edge it touches at one sample:
/// ((quad, edge), wrap in rad).
type SampleWraps = Vec<((usize, usize), f64)>;

/// Per sample: the wrap of the line around each edge it touches, rad
/// ((quad, edge), wrap), or `None` where two contacts share a number (a
/// contact handed past a bead and its predecessor, both on record).
fn wraps(rec: &Recorder, quads: &[QuadConfig]) -> Vec<Option<SampleWraps>> {
    let mut out = Vec::new();
    for k in 0..rec.time_s.len() {
        let cs: Vec<_> = rec
            .contacts
            .iter()
            .filter(|(i, _)| *i == k)
            .map(|(_, c)| *c)
            .collect();
        let mut ids: Vec<usize> = cs.iter().map(|c| c.id).collect();
        ids.sort_unstable();
        ids.dedup();
        if ids.len() < cs.len() {
            out.push(None);
            continue;
        }
        let nd = nodes(rec, k);
        let first = (1..nd.len())
            .find(|&i| nd[i].iter().all(|x| x.is_finite()))
            .unwrap();
        let mut w: SampleWraps = Vec::new();
        let mut elements: Vec<usize> = cs.iter().map(|c| c.element).collect();
        elements.dedup();
        for el in elements {
            let e = el - 1;
            let (a, b) = if e == 0 { (0, first) } else { (e, e + 1) };
            let mut on: Vec<_> = cs.iter().filter(|c| c.element == el).collect();
            on.sort_by(|x, y| {
                (V3::from(x.point_m) - nd[a])
                    .norm()
                    .total_cmp(&(V3::from(y.point_m) - nd[a]).norm())
            });
            let mut pts = vec![nd[a]];
            pts.extend(on.iter().map(|c| V3::from(c.point_m)));
            pts.push(nd[b]);
            for (j, c) in on.iter().enumerate() {
                let (_, u) = edge(&quads[c.quad], c.edge);
                let flat = |d: V3| d - u * u.dot(&d);
                let (din, dout) = (flat(pts[j + 1] - pts[j]), flat(pts[j + 2] - pts[j + 1]));
                let th = u.dot(&din.cross(&dout)).atan2(din.dot(&dout));
                match w.iter_mut().find(|x| x.0 == (c.quad, c.edge)) {
                    Some(x) => x.1 += th,
                    None => w.push(((c.quad, c.edge), th)),
                }
            }
        }
        out.push(Some(w));
    }
    out
}

/// Checks the run's wrap and entanglement against the record; returns the
/// recorded largest wrap.
fn check_entanglement(name: &str, sets: &[&str]) -> (Summary, f64) {
    let c = load(name, sets);
    let quads = &c.space.quads;
    let (s, rec) = run(&c, 100.0);
    let w = wraps(&rec, quads);
    let largest = |x: &SampleWraps| x.iter().map(|e| e.1.abs()).fold(0.0, f64::max);
    let recorded = w.iter().flatten().map(largest).fold(0.0, f64::max);
    let run_max = s.max_wrap_rad.unwrap_or(0.0);
    println!(
        "{name} {sets:?}: largest wrap {run_max:.6} rad (recorded {recorded:.6}), entangled at \
         {:?} s, first contact {:?} s",
        s.entangled_time_s, s.first_contact_time_s
    );
    // The samples are a subset of the points the run measured, and their
    // contact points the solved ones (the run's: the committed ones).
    assert!(
        recorded <= run_max * (1.0 + 1e-3) + 1e-6,
        "{name}: recorded {recorded} > run's {run_max}"
    );
    assert!(
        recorded >= run_max - 0.05,
        "{name}: recorded {recorded} far below the run's {run_max}"
    );
    // Where the record first shows entanglement (a quarter turn round one
    // edge, or two edges without a common corner touched at once).
    let threshold = 0.25 * TAU;
    let entangled = |x: &SampleWraps| {
        largest(x) >= threshold
            || x.iter()
                .enumerate()
                .any(|(i, a)| x[i + 1..].iter().any(|b| !adjacent(quads, a.0, b.0)))
    };
    let first = w.iter().position(|x| x.as_ref().is_some_and(entangled));
    match (s.entangled_time_s, first) {
        (Some(te), Some(k)) => {
            assert!(
                te <= rec.time_s[k] + 1e-9,
                "{name}: entangled at {te} s, after the sample at {} s that shows it",
                rec.time_s[k]
            );
            assert!(
                k == 0 || te >= rec.time_s[k - 1] - 1e-9,
                "{name}: entangled at {te} s, before the sample at {} s",
                rec.time_s[k - 1]
            );
            let ev: Vec<_> = rec
                .events
                .iter()
                .filter(|e| e.kind == EventName::Entangled)
                .collect();
            assert_eq!(ev.len(), 1, "{name}: one entangled event");
            assert_eq!(ev[0].time_s, te);
        }
        (None, None) => {}
        (run, rec_first) => panic!(
            "{name}: the run says entangled at {run:?} s, the record at sample {rec_first:?}"
        ),
    }
    (s, recorded)
}

#[test]
fn val_wrap_and_entanglement_agree_with_the_recorded_geometry() {
    // Entangled by a wrap round the wing's front edge, within 40 s of the
    // cut (the Note).
    let (s, _) = check_entanglement("severance-recoil", &[]);
    let after = s.entangled_time_s.unwrap() - s.severance_time_s.unwrap();
    assert!(
        after > 0.0 && after < 40.0,
        "entangled {after} s after the cut"
    );
    // Entangled by touching the wing's inner and outer edges at once.
    let (s, _) = check_entanglement("too-fast-retrieval", &[]);
    assert!(s.entangled_time_s.is_some());
    // Strikes and releases: never a quarter turn.
    let (s, _) = check_entanglement("skip-rope-retrieval", &[]);
    assert_eq!(s.entangled_time_s, None);
    assert!(s.max_wrap_rad.unwrap() < 0.25 * TAU);
}

#[test]
fn val_cut_on_first_contact_after_the_delay_prevents_entanglement() {
    // The shipped prevention case: element 16 cut 0.5 s after the first
    // contact.
    let c = load("cut-on-contact", &[]);
    let sv = c.space.severance.unwrap();
    assert!(sv.on_contact && sv.delay_s == 0.5);
    let (s, rec) = run(&c, 20.0);
    let first = s.first_contact_time_s.unwrap();
    let cut = s.severance_time_s.unwrap();
    assert!(
        (cut - (first + 0.5)).abs() <= 1e-9 * cut,
        "cut at {cut} s, first contact at {first} s"
    );
    // The cut element carries nothing from the cut on.
    let e = sv.element.unwrap() - 1;
    for (k, &t) in rec.time_s.iter().enumerate() {
        if t > cut {
            assert_eq!(rec.tension_n[k * rec.elements + e], 0.0, "at {t} s");
        }
    }
    let ev = rec
        .events
        .iter()
        .find(|e| e.kind == EventName::Severance)
        .unwrap();
    assert!(ev.detail.contains("after first contact"), "{}", ev.detail);
    assert_eq!(s.entangled_time_s, None, "cut next to the sub-satellite");
    // Uncut, the same line entangles; cut at the station end, too.
    let (uncut, _) = run(&load("too-fast-retrieval", &[]), 5.0);
    assert!(uncut.entangled_time_s.is_some());
    let (station, _) = run(&load("cut-on-contact", &["severance.element=1"]), 5.0);
    assert_eq!(station.first_contact_time_s, Some(first));
    assert!(station.entangled_time_s.is_some());
    // Without a delay the cut is at the contact itself.
    let (now, _) = run(&load("cut-on-contact", &["severance.delay=0"]), 5.0);
    assert_eq!(now.severance_time_s, Some(first));
}

/// The gap between the segment a → b and the quad's outline less its
/// thickness, m, by sampling the segment (fine enough for a few mm).
fn sampled_gap(q: &QuadConfig, a: &V3, b: &V3) -> f64 {
    let c: Vec<V3> = q.corners_m.iter().map(|&p| V3::from(p)).collect();
    let k = c.len();
    // The diagonals of a quadrilateral, two edges of a triangle.
    let n = (c[2] - c[0]).cross(&(c[k - 1] - c[1])).normalize();
    let point_gap = |x: V3| {
        let h = n.dot(&(x - c[0]));
        let foot = x - n * h;
        let inside = (0..k).all(|i| {
            let e = (c[(i + 1) % k] - c[i]).normalize();
            n.cross(&e).dot(&(foot - c[i])) >= 0.0
        });
        if inside {
            h.abs()
        } else {
            (0..k)
                .map(|i| {
                    let (s, u) = (c[i], c[(i + 1) % k] - c[i]);
                    let t = (u.dot(&(x - s)) / u.norm_squared()).clamp(0.0, 1.0);
                    (x - (s + u * t)).norm()
                })
                .fold(f64::INFINITY, f64::min)
        }
    };
    let m = 500;
    (0..=m)
        .map(|i| point_gap(a + (b - a) * (i as f64 / m as f64)))
        .fold(f64::INFINITY, f64::min)
        - q.thickness_m
}

#[test]
fn val_cut_on_proximity_where_the_gap_reaches_the_distance() {
    let d = 2.0;
    let c = load(
        "too-fast-retrieval",
        &["severance.proximity=2", "severance.element=16"],
    );
    let (s, rec) = run(&c, 50.0);
    let cut = s.severance_time_s.expect("a proximity cut");
    assert!(cut < s.first_contact_time_s.unwrap());
    let gap_at = |k: usize| {
        let nd = nodes(&rec, k);
        let first = (1..nd.len())
            .find(|&i| nd[i].iter().all(|x| x.is_finite()))
            .unwrap();
        let mut g = f64::INFINITY;
        for e in 0..nd.len() - 1 {
            if e > 0 && e < first {
                continue;
            }
            let (a, b) = if e == 0 { (0, first) } else { (e, e + 1) };
            for q in &c.space.quads {
                g = g.min(sampled_gap(q, &nd[a], &nd[b]));
            }
        }
        g
    };
    let k = rec.time_s.partition_point(|&t| t < cut);
    let (before, after) = (gap_at(k - 1), gap_at(k));
    println!(
        "gap {before} m at {} s, {after} m at {} s; cut at {cut} s",
        rec.time_s[k - 1],
        rec.time_s[k]
    );
    assert!(before >= d - 1e-3, "{before}");
    assert!(after <= d + 0.02, "{after}");
    // Every earlier sample is farther off (each of the last 10 s, and one
    // a second before).
    let recent = rec.time_s.partition_point(|&t| t < cut - 10.0);
    for j in (0..recent).step_by(50).chain(recent..k) {
        assert!(gap_at(j) >= d - 1e-3, "at {} s", rec.time_s[j]);
    }
}

#[test]
fn triggered_severance_needs_an_element_and_valid_numbers() {
    let base = std::fs::read_to_string(scenario_path("too-fast-retrieval")).unwrap();
    let with = |extra: &str| format!("{base}\n[severance]\n{extra}\n");
    let err = |text: String| {
        Scenario::from_str(&text, "test.toml", std::path::Path::new("."))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = err(with("on_contact = true"));
    assert!(e.contains("severance.element"), "{e}");
    let e = err(with("element = 1\nproximity = -1"));
    assert!(e.contains("severance.proximity") && e.contains("-1"), "{e}");
    let e = err(with("element = 1\non_contact = true\ndelay = -0.5"));
    assert!(e.contains("severance.delay"), "{e}");
    let e = err(with("element = 1\non_contact = 1"));
    assert!(e.contains("severance.on_contact"), "{e}");
    assert!(Scenario::from_str(
        &with("element = 1\non_contact = true\ndelay = 0.25"),
        "test.toml",
        std::path::Path::new("."),
    )
    .is_ok());
}
