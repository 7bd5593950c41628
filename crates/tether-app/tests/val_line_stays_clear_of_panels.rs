//! The line never passes through a panel: in the four shipped space
//! scenarios and in variants that once made it do so (a wing whose corner
//! the line slips off, a bead gliding into a wing's rim, a bead left on the
//! face beside a contact, a line hauled over an edge), no straight piece of
//! the line (between nodes and contact points) meets a quad's plane more
//! than the quad's thickness inside its edges at any output sample.
//!
//! The geometry is checked here, from the recorded node positions and
//! contact points, with this file's own plane and outline arithmetic (the
//! quad's normal from its corner diagonals, the crossing point of each
//! piece, its distance from each edge's line); the run's own report
//! (`time_through_panel_s`, `line-through-panel`) must agree that nothing
//! happened.

use std::path::PathBuf;

use nalgebra::Vector3;
use tether_app::scenario::{apply_sets, Scenario};
use tether_core::config::QuadConfig;
use tether_core::{EventName, Recorder, Simulation};

type V3 = Vector3<f64>;

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/space")
        .join(format!("{name}.toml"))
}

/// How far inside the quad's edges the segment `a → b` meets its plane, m
/// (`None` unless its ends are on opposite sides of the plane).
fn depth_inside(q: &QuadConfig, a: &V3, b: &V3) -> Option<f64> {
    let c: Vec<V3> = q.corners_m.iter().map(|&p| V3::from(p)).collect();
    let k = c.len();
    // The diagonals of a quadrilateral, two edges of a triangle.
    let n = (c[2] - c[0]).cross(&(c[k - 1] - c[1])).normalize();
    let (da, db) = (n.dot(&(a - c[0])), n.dot(&(b - c[0])));
    if da * db >= 0.0 {
        return None;
    }
    let x = a + (b - a) * (da / (da - db));
    // Corners run counter-clockwise about n: the inside of edge i is to the
    // left of its direction, along n × (c[i+1] − c[i]).
    (0..k)
        .map(|i| {
            let e = (c[(i + 1) % k] - c[i]).normalize();
            n.cross(&e).dot(&(x - c[i]))
        })
        .reduce(f64::min)
}

/// The deepest piece through a panel over the whole record:
/// (depth − thickness, m; time, s; element; quad).
fn deepest_piece(
    rec: &Recorder,
    quads: &[QuadConfig],
    cut: Option<(usize, f64)>,
) -> (f64, f64, usize, usize) {
    let nb = rec.beads;
    let mut worst = (f64::NEG_INFINITY, 0.0, 0, 0);
    for (k, &t) in rec.time_s.iter().enumerate() {
        let mut nodes = vec![V3::from(rec.lead[k].position_m)];
        nodes.extend((0..nb).map(|j| V3::from(rec.bead_position_m[k * nb + j])));
        nodes.push(V3::from(rec.follower[k].position_m));
        // Absorbed beads (retrieval) have no position; the first element
        // runs from the lead to the first bead still in the air.
        let first = (1..nodes.len())
            .find(|&i| nodes[i].iter().all(|x| x.is_finite()))
            .unwrap();
        for e in 0..nodes.len() - 1 {
            let (a, b) = if e == 0 { (0, first) } else { (e, e + 1) };
            if e > 0 && e < first {
                continue;
            }
            if cut.is_some_and(|(el, ts)| el == e + 1 && t >= ts) {
                continue;
            }
            let mut on: Vec<V3> = rec
                .contacts
                .iter()
                .filter(|(i, c)| *i == k && c.element == e + 1)
                .map(|(_, c)| V3::from(c.point_m))
                .collect();
            on.sort_by(|x, y| (x - nodes[a]).norm().total_cmp(&(y - nodes[a]).norm()));
            let mut pts = vec![nodes[a]];
            pts.extend(on);
            pts.push(nodes[b]);
            for w in pts.windows(2) {
                for (qi, q) in quads.iter().enumerate() {
                    if let Some(d) = depth_inside(q, &w[0], &w[1]) {
                        let over = d - q.thickness_m;
                        if over > worst.0 {
                            worst = (over, t, e + 1, qi);
                        }
                    }
                }
            }
        }
    }
    worst
}

fn check(name: &str, sets: &[&str]) {
    let mut s = Scenario::from_path(&scenario_path(name)).unwrap();
    let sets: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    apply_sets(&mut s, &sets).unwrap();
    let c = s.config().clone();
    let (summary, rec) = Simulation::new(&c)
        .unwrap()
        .run_recorded(20.0)
        .unwrap_or_else(|e| panic!("{name} {sets:?}: {e}"));
    let cut = c
        .space
        .severance
        .and_then(|sv| sv.element.zip(summary.severance_time_s));
    let (over, t, e, q) = deepest_piece(&rec, &c.space.quads, cut);
    println!(
        "{name} {sets:?}: {} contacts, {} impacts; deepest piece {over:+.3e} m past the thickness \
         (element {e}, quad {q}, {t} s); run's report {} s through",
        summary.contacts, summary.face_impacts, summary.time_through_panel_s
    );
    assert!(
        summary.contacts > 0,
        "{name} {sets:?}: the line should touch the structure"
    );
    assert!(
        over <= 1e-9,
        "{name} {sets:?}: element {e} passes through quad {q} {over:.4e} m deeper than its \
         thickness at {t} s"
    );
    assert_eq!(summary.time_through_panel_s, 0.0, "{name} {sets:?}");
    assert!(
        !rec.events
            .iter()
            .any(|e| e.kind == EventName::LineThroughPanel),
        "{name} {sets:?}: a line-through-panel event"
    );
}

/// The wing of the solar-panel swing made 8 m wide (y = −4 … 4 m) and the
/// radiator moved far away: the line reaches the wing's corner.
const CORNER: [&str; 2] = [
    "structure.quad[0].corners=[[3,-4,4],[15,-4,4],[15,4,4],[3,4,4]]",
    "structure.quad[1].corners=[[-3,-200,0],[3,-200,0],[3,-200,6],[-3,-200,6]]",
];

#[test]
fn val_shipped_space_scenarios_keep_the_line_clear_of_the_panels() {
    for name in [
        "solar-panel-swing",
        "too-fast-retrieval",
        "skip-rope-retrieval",
        "severance-recoil",
    ] {
        check(name, &[]);
    }
}

#[test]
fn val_line_slipping_off_a_wing_corner_stays_clear_of_it() {
    for v in ["[0.6,0.2,0]", "[0.6,0.33,0]"] {
        let vel = format!("follower.velocity={v}");
        check("solar-panel-swing", &[CORNER[0], CORNER[1], vel.as_str()]);
    }
}

#[test]
fn val_beads_at_a_wing_edge_do_not_pass_through_it() {
    // 30 s: bead 1 glides into the wing's rim; 32.5 s: bead 1 is left on
    // the face beside the contact of the element beyond it.
    check("severance-recoil", &["severance.time=30"]);
    check("severance-recoil", &["severance.time=32.5"]);
}

#[test]
fn val_line_hauled_over_an_edge_stays_clear_of_the_wing() {
    check(
        "too-fast-retrieval",
        &["structure.quad[0].corners=[[8,-6,20],[30,-6,20],[30,6,20],[8,6,20]]"],
    );
}

/// The four shipped cases against the example station read from a mesh
/// (`scenarios/space/station-*.toml`, 21 panels from `station.obj`): the
/// severance recoil always (a few seconds); all four with
/// `TETHER_STATION_CASES=all` (about a minute: 21 panels make every step
/// dearer, see docs/space.md).
#[test]
fn val_station_mesh_cases_keep_the_line_clear_of_the_panels() {
    let all = std::env::var("TETHER_STATION_CASES").is_ok_and(|v| v == "all");
    let names: &[&str] = if all {
        &[
            "station-solar-panel-swing",
            "station-too-fast-retrieval",
            "station-skip-rope-retrieval",
            "station-severance-recoil",
        ]
    } else {
        &["station-severance-recoil"]
    };
    for name in names {
        check(name, &[]);
    }
}
