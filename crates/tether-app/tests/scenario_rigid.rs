//! Scenario tables of rigid end bodies (`[follower.rigid]`, `.aero`): the
//! shipped example against its documented values, inline tables, and the
//! errors that name key, value and place.

use std::path::Path;

use tether_app::scenario::Scenario;
use tether_core::units::FOOT_M;

const BASE: &str = "\
name = \"t\"
[release]
altitude = 1000
velocity = [100, 0, 0]
[lead]
mass = 100
area = 0.03
[follower]
mass = 5
area = 0.2
[tether]
length = 100
linear_density = 0.01
diameter = 0.003
stiffness = 50000
beads = 10
[reel]
radius = 0.05
";

fn with(extra: &str) -> Result<Scenario, tether_app::scenario::ScenarioError> {
    Scenario::from_str(&format!("{BASE}{extra}"), "t.toml", Path::new("."))
}

/// The shipped example: the nominal case but for the follower's rigid
/// table, with the documented inertia (slug ft² → kg m²), nose attachment
/// and the CSV grid read whole (8 Mach × 15 angles).
#[test]
fn rigid_follower_example_is_nominal_plus_the_documented_rigid_body() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let s = Scenario::from_path(&root.join("scenarios/frost1999/rigid-follower.toml")).unwrap();
    let mut c = s.config().clone();
    let r = c.follower.rigid.take().expect("a rigid follower");
    let nominal = Scenario::from_path(&root.join("scenarios/frost1999/nominal.toml"))
        .unwrap()
        .config()
        .clone();
    assert_eq!(
        serde_json::to_value(&c).unwrap(),
        serde_json::to_value(&nominal).unwrap()
    );
    let slug_ft2 = 14.593_902_937_206_364 * FOOT_M * FOOT_M;
    assert!((r.inertia_kg_m2[1][1] - 1.916 * slug_ft2).abs() < 1e-12);
    assert_eq!(r.inertia_kg_m2[0][1], 0.0);
    assert!((r.attachment_m[0] - 3.0 * FOOT_M).abs() < 1e-15);
    let a = r.aero.expect("aero tables");
    assert_eq!(a.mach.len(), 8);
    assert_eq!(a.alpha_rad.len(), 15);
    assert!((a.alpha_rad[14] - std::f64::consts::PI).abs() < 1e-15);
    assert_eq!(a.cmq.len(), 8);
    // C_A at zero incidence is the point-mass follower's C_d (twice the
    // lead's curve): Mach 0.9 row, alpha 0.
    assert!((a.ca[3 * 15] - 2.0 * 0.280).abs() < 1e-6);
}

#[test]
fn inline_aero_table_rows_and_yaw_pitch_roll_in_degrees() {
    let s = with(
        "[follower.rigid]
inertia = [0.1, 1, 1]
products = [0.01, 0, 0]
yaw_pitch_roll = [0, 90, 0]
[follower.rigid.aero]
area = 0.2
length = 0.5
mach = [0, 1]
alpha = [0, 10]
ca = [[0.3, 0.3], [0.5, 0.5]]
cn = [0, 1, 0, 2]
cm = [[0, -1], [0, -2]]
cmq = [-50, -60]
",
    )
    .unwrap();
    let r = s.config().follower.rigid.clone().unwrap();
    assert_eq!(r.inertia_kg_m2[1][0], 0.01);
    // Pitch 90°: the nose points up.
    let rot = tether_core::rigid::rotation(&r.attitude);
    assert!((rot[(2, 0)] - 1.0).abs() < 1e-12);
    let a = r.aero.unwrap();
    assert_eq!(a.ca, vec![0.3, 0.3, 0.5, 0.5]);
    assert_eq!(a.cm, vec![0.0, -1.0, 0.0, -2.0]);
    assert!((a.alpha_rad[1] - 10f64.to_radians()).abs() < 1e-15);
    assert!(a.clp.is_empty());
}

#[test]
fn rigid_errors_name_the_key_and_what_was_expected() {
    let cases: [(&str, &str, &str); 6] = [
        ("[follower.rigid]\nattachment = [1, 0, 0]\n", "follower.rigid.inertia", "inertia"),
        ("[follower.rigid]\ninertia = [1, 1, 5]\n", "follower.rigid.inertia", "I_a <= I_b + I_c"),
        ("[follower.rigid]\ninertia = [1, -1, 1]\n", "follower.rigid.inertia", "positive definite"),
        (
            "[follower.rigid]\ninertia = [1, 1, 1]\nattitude = [1, 0, 0, 0]\nyaw_pitch_roll = [0, 0, 0]\n",
            "follower.rigid.yaw_pitch_roll",
            "not both",
        ),
        ("[follower.rigid]\ninertia = [1, 1, 1]\nspin = 3\n", "follower.rigid.spin", "unknown key"),
        (
            "[follower.rigid]\ninertia = [1, 1, 1]\n[follower.rigid.aero]\narea = 1\nlength = 1\nmach = [0, 1]\nalpha = [0]\nca = [0]\ncn = [0, 0]\ncm = [0, 0]\ncmq = [0, 0]\n",
            "follower.rigid.aero.ca",
            "2 numbers",
        ),
    ];
    for (extra, key, expected) in cases {
        let e = match with(extra) {
            Ok(_) => panic!("accepted:\n{extra}"),
            Err(e) => e,
        };
        let text = e.to_string();
        assert!(text.contains(key), "{key}: {text}");
        assert!(text.contains(expected), "{expected}: {text}");
        assert!(e.line.is_some(), "{text}");
    }
}
