//! Validation of the space-tether contact model (the "Collision Dynamics for
//! Space Tethers" Note) against independent analytic references, through
//! the public API only (`SystemConfig` with `space.quads`,
//! `Simulation::run_recorded`, the `Recorder` and the `Summary`):
//!
//! * the capstan law T1/T2 <= e^(μθ) over an edge: a line over an edge
//!   holds below the ratio and slips above it with the acceleration of the
//!   belt-friction Atwood machine;
//! * the face impact V_R = V_I − M̂(V_I·M̂)(1 + RC) of a falling node, at the
//!   free-fall time;
//! * energy conservation with a frictionless edge and elastic impacts;
//! * edge-crossing detection by the sign change of the triple product at any
//!   translation speed (no tunnelling), at the analytic crossing time;
//! * release when the tether swings back, after which the line is straight;
//! * a frictionless contact sits at the shortest path over the edge;
//! * the summary's contact metrics;
//! * a node striking a panel's rim (the plate's side within its thickness)
//!   rebounds by eq. 22 with the rim's normal;
//! * a line placed through a panel is reported (`line-through-panel`) with
//!   its geometric depth.
//!
//! Every reference is computed in this file from first principles; none is
//! an earlier output of the engine. Systems are the thesis' nominal case with
//! the relevant fields changed: vacuum, no ground, a fully deployed line of a
//! few beads, fixed or free ends, tight tolerances.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};
use tether_core::atmosphere::Atmosphere;
use tether_core::config::{
    AppliedForceConfig, Damping, Deployment, EndMotion, ForceTarget, QuadConfig, Vec3,
};
use tether_core::{EventName, Recorder, Simulation, Summary, SystemConfig};

type V3 = Vector3<f64>;

// ------------------------------------------------------------------ helpers

const G: f64 = 9.80665;

/// A fully deployed, undamped line in vacuum without ground: lead at
/// `lead_m`, the line straight along `direction`, both ends at rest and
/// free, tolerances 1e-9.
#[allow(clippy::too_many_arguments)]
fn space_line(
    beads: usize,
    length_m: f64,
    density_kg_m: f64,
    ea_n: f64,
    lead_kg: f64,
    follower_kg: f64,
    lead_m: Vec3,
    direction: Vec3,
    gravity: f64,
) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.gravity_m_s2 = gravity;
    c.environment.ground = false;
    c.deployment = Deployment::FullyDeployed {
        direction: Some(direction),
    };
    c.tether.damping = Damping::Ratio { ratio: 0.0 };
    c.tether.beads = beads;
    c.tether.length_m = length_m;
    c.tether.linear_density_kg_m = density_kg_m;
    c.tether.axial_stiffness_n = ea_n;
    c.tether.diameter_m = 0.0;
    c.lead.mass_kg = lead_kg;
    c.follower.mass_kg = follower_kg;
    c.lead.motion = EndMotion::Free;
    c.follower.motion = EndMotion::Free;
    c.initial.lead_position_m = lead_m;
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = None;
    c.solver.rtol = 1e-9;
    c.solver.atol = 1e-9;
    c.solver.max_step_s = None;
    c
}

fn quad(name: &str, corners_m: [Vec3; 4], thickness_m: f64, friction: f64, rc: f64) -> QuadConfig {
    QuadConfig {
        name: name.into(),
        corners_m: corners_m.to_vec(),
        thickness_m,
        friction,
        restitution: rc,
    }
}

/// A 2 m × 1 m vertical plate in the plane x = `x_m`, hanging below its top
/// edge (edge 0, along +y at z = 0); thickness 0.01 m, friction `mu`, RC 0.5.
fn vertical_plate(x_m: f64, mu: f64) -> QuadConfig {
    quad(
        "plate",
        [
            [x_m, -1.0, 0.0],
            [x_m, 1.0, 0.0],
            [x_m, 1.0, -1.0],
            [x_m, -1.0, -1.0],
        ],
        0.01,
        mu,
        0.5,
    )
}

/// Edge `i` of a quad as (start corner, unit direction, length).
fn edge_of(q: &QuadConfig, i: usize) -> (V3, V3, f64) {
    let a = V3::from(q.corners_m[i]);
    let b = V3::from(q.corners_m[(i + 1) % q.corners_m.len()]);
    let d = b - a;
    (a, d / d.norm(), d.norm())
}

fn run(c: &SystemConfig, rate_hz: f64) -> (Summary, Recorder) {
    let sim = Simulation::new(c).unwrap_or_else(|e| panic!("configuration rejected: {e}"));
    sim.run_recorded(rate_hz)
        .unwrap_or_else(|e| panic!("run failed: {e}"))
}

fn event_times(rec: &Recorder, kind: EventName) -> Vec<f64> {
    rec.events
        .iter()
        .filter(|e| e.kind == kind)
        .map(|e| e.time_s)
        .collect()
}

fn event_log(rec: &Recorder) -> String {
    rec.events
        .iter()
        .map(|e| format!("  {:.9} s {} {}", e.time_s, e.kind.as_str(), e.detail))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Positions of all nodes (lead, beads, follower) at sample `k`.
fn nodes_at(rec: &Recorder, k: usize) -> Vec<V3> {
    let nb = rec.beads;
    let mut v = vec![V3::from(rec.lead[k].position_m)];
    for j in 0..nb {
        v.push(V3::from(rec.bead_position_m[k * nb + j]));
    }
    v.push(V3::from(rec.follower[k].position_m));
    v
}

/// The contacts active at sample `k`.
fn contacts_at(rec: &Recorder, k: usize) -> Vec<tether_core::output::ContactSample> {
    rec.contacts
        .iter()
        .filter(|(i, _)| *i == k)
        .map(|(_, c)| *c)
        .collect()
}

/// Index of the sample at time `t` (samples are at multiples of 1/rate).
fn sample_at(rec: &Recorder, t: f64) -> usize {
    rec.time_s
        .iter()
        .position(|&s| s >= t - 1e-12)
        .unwrap_or_else(|| panic!("no sample at or after {t} s (last {:?})", rec.time_s.last()))
}

/// Angle between two vectors, rad.
fn angle(a: &V3, b: &V3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Complete elliptic integral of the first kind K(k), modulus k, by the
/// arithmetic–geometric mean: K = π / (2 AGM(1, √(1 − k²))).
fn ellip_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
        if (a - b).abs() < 1e-16 * a {
            break;
        }
    }
    PI / (2.0 * a)
}

/// Least-squares fit s(t) = s0 + v0 τ + ½ a τ² with τ = t − t_ref; returns a.
fn fit_acceleration(t: &[f64], s: &[f64], t_ref: f64) -> f64 {
    let mut m = Matrix3::<f64>::zeros();
    let mut r = Vector3::<f64>::zeros();
    for (&ti, &si) in t.iter().zip(s) {
        let tau = ti - t_ref;
        let phi = Vector3::new(1.0, tau, 0.5 * tau * tau);
        m += phi * phi.transpose();
        r += phi * si;
    }
    let x = m.lu().solve(&r).expect("well-posed fit");
    x[2]
}

// ------------------------------------------------- 1. capstan hold and slip

/// The capstan run: the timeline and the parameters the checks need.
struct CapstanRun {
    rec: Recorder,
    /// Capstan factor k = e^(μθ).
    k: f64,
    /// Pull on the lead after the ramp, N (the follower's stays `legs.f`).
    f1: f64,
    /// The set-up; the ramp runs from `legs.t2` to `t3`, s.
    legs: EdgeLegs,
    t3: f64,
}

/// The parameters of the line over the plate's edge of the capstan and
/// pulley runs, swung into place (see [`capstan_run`] and [`edge_legs`]).
#[derive(Debug, Clone, Copy)]
struct EdgeLegs {
    /// End mass and bead mass, kg; pull F, N; EA, N; edge to end mass, m.
    m: f64,
    m_b: f64,
    f: f64,
    ea: f64,
    /// End of the bead push, of the swing, and of the rest, s.
    t0: f64,
    t1: f64,
    t2: f64,
    /// Leg directions from the edge point (lead side, follower side).
    u1: V3,
    u2: V3,
}

/// A unit vector in the x–z plane `deg` below the horizontal, towards +x
/// (`outward` = 1) or −x (−1).
fn leg_dir(deg: f64, outward: f64) -> V3 {
    let a = deg.to_radians();
    V3::new(outward * a.cos(), 0.0, -a.sin())
}

fn applied(target: ForceTarget, force: V3, start_s: f64, end_s: f64) -> AppliedForceConfig {
    AppliedForceConfig {
        target,
        force_n: [force.x, force.y, force.z],
        start_s,
        end_s,
    }
}

/// The configuration of the line over the plate's edge (friction `mu`)
/// with the applied forces of stages 1–3 up to t2, when the caller takes
/// over both pulls (the follower's stays F along its leg, `u2 * f`), and
/// its parameters.
fn edge_legs(mu: f64) -> (SystemConfig, EdgeLegs) {
    let (m, f, ea) = (1.0, 10.0, 1.0e5);
    let density = 5e-3; // bead mass m_b = ρ L / beads = 0.01 kg
    let (l, beads) = (4.0, 2usize);
    let r = 2.0; // edge to end mass, m
    let m_b = density * l / beads as f64;
    let mut c = space_line(
        beads,
        l,
        density,
        ea,
        m,
        m,
        [-r, 0.0, 1e-6],
        [1.0, 0.0, 0.0],
        0.0,
    );
    c.tether.damping = Damping::Viscous {
        coefficient_n_s: 120.0,
    };
    c.space.quads.push(vertical_plate(0.0, mu));
    let alpha1 = 30.0f64;
    let inertia = m * r * r + m_b * (0.5 * r) * (0.5 * r);
    let t0 = 0.005;
    let t1 = t0 + 2.0 * ellip_k((0.5 * alpha1.to_radians()).sin()) * (inertia / (f * r)).sqrt();
    let t2 = t1 + 0.6;
    let push = V3::new(0.0, 0.0, -0.01);
    let (u1, u2) = (leg_dir(60.0, -1.0), leg_dir(60.0, 1.0));
    c.space.applied_forces = vec![
        applied(ForceTarget::Bead(1), push, 0.0, t0),
        applied(ForceTarget::Bead(2), push, 0.0, t0),
        applied(ForceTarget::Lead, leg_dir(alpha1, -1.0) * f, t0, t1),
        applied(ForceTarget::Follower, leg_dir(alpha1, 1.0) * f, t0, t1),
        applied(ForceTarget::Lead, u1 * f, t1, t2),
        applied(ForceTarget::Follower, u2 * f, t1, t2),
    ];
    (
        c,
        EdgeLegs {
            m,
            m_b,
            f,
            ea,
            t0,
            t1,
            t2,
            u1,
            u2,
        },
    )
}

/// A line over a horizontal edge, in zero gravity, each end mass pulled by
/// a constant applied force ("weight") along a fixed direction in the
/// vertical x–z plane.
///
/// Geometry: the edge is the top edge of a vertical plate in the plane
/// x = 0, along y through the origin; the plate hangs below it. The line
/// (4 m, 2 beads: elements 1, 2, 1 m) starts straight along x, 1 µm above
/// the edge, centred on it, so the edge meets the middle element (element
/// 2) at its middle and each leg is edge –1 m– bead –1 m– end mass.
///
/// In the final state both legs stand at 30° from the vertical (60° below
/// the horizontal, on either side of the plate): lap angle θ = 2π/3. A lap
/// angle of π (both legs vertical) over a single edge is degenerate in the
/// Note's model — both legs would hang on the same vertical line as the
/// plate — hence the applied forces instead of gravity.
///
/// Getting there without slipping: a line starts straight (θ = 0 at the
/// first contact, where e^(μθ) = 1 and any tension difference slips), so
/// the legs are swung into place with equal masses and equal pulls — by
/// symmetry T1 = T2 throughout and nothing slips whatever θ — and then the
/// pull on the lead is raised to `ratio × k` times the follower's.
///
/// 1. [0, t0): 0.01 N down on each bead lays the line on the edge (contact
///    within ~2 ms) without moving the end masses.
/// 2. [t0, t1): each mass is pulled by F along 30° below the horizontal,
///    outward. Each leg is a pendulum about the edge in the field F/m, at
///    rest 30° above the field direction: after exactly half a period it
///    is at rest 30° below it, i.e. at 60° below the horizontal. Half
///    period of a pendulum of amplitude α: T/2 = 2 K(sin(α/2)) √(I/(F r))
///    with I = m r² + m_b (r/2)² (the light bead rides on the straight leg).
/// 3. [t1, ∞): the pulls point along the legs (60° below the horizontal):
///    equilibrium at rest. Viscous element damping (ηA = 120 N·s) removes
///    the radial elastic ringing of the sudden loads by t2 = t1 + 0.6 s.
/// 4. The lead's pull goes to ρF in two equal steps half a radial period
///    apart (t2, t3), which adds no elastic overshoot (the first step's
///    response is at rest at the final stretch exactly when the second is
///    applied), so the tension ratio never exceeds ρ.
fn capstan_run(ratio_of_capstan: f64) -> CapstanRun {
    let mu = 0.5;
    let theta = 2.0 * PI / 3.0;
    let k = (mu * theta).exp();
    let rho = ratio_of_capstan * k;
    // Lowest radial mode of a leg: edge –k_p– bead m_b –k_e– mass m, with
    // k_p = k_e = EA / 1 m (the line sticks on the edge: the leg is on its own).
    let radial_half_period = |m: f64, m_b: f64, ea: f64| {
        let (kp, ke) = (ea / 1.0, ea / 1.0);
        let bq = m_b * ke + m * (kp + ke);
        let disc = (bq * bq - 4.0 * m_b * m * kp * ke).sqrt();
        PI / (2.0 * kp * ke / (bq + disc)).sqrt()
    };
    let extra = if ratio_of_capstan < 1.0 { 1.0 } else { 0.45 };
    let (mut c, legs) = edge_legs(mu);
    let (f, t2, u1) = (legs.f, legs.t2, legs.u1);
    let t3 = t2 + radial_half_period(legs.m, legs.m_b, legs.ea);
    let t_end = t3 + extra;
    let far = t_end + 10.0;
    c.space.applied_forces.extend([
        applied(ForceTarget::Lead, u1 * (0.5 * (1.0 + rho) * f), t2, t3),
        applied(ForceTarget::Lead, u1 * (rho * f), t3, far),
        applied(ForceTarget::Follower, legs.u2 * f, t2, far),
    ]);
    c.solver.end_time_s = t_end;
    let (summary, rec) = run(&c, 1000.0);
    println!(
        "capstan ratio {ratio_of_capstan} k: k = {k:.6}, swing half period {:.6} s, \
         radial half period {:.6} s, {} steps",
        legs.t1 - legs.t0,
        t3 - t2,
        summary.steps_accepted
    );
    CapstanRun {
        rec,
        k,
        f1: rho * f,
        legs,
        t3,
    }
}

/// Checks common to both capstan runs: one contact, made in the first
/// instants on the middle element, never released; after the swing the legs
/// are at rest at the lap angle 2π/3 (the set-up did what it should).
fn capstan_common(cr: &CapstanRun, label: &str) {
    let rec = &cr.rec;
    let made = event_times(rec, EventName::ContactMade);
    assert_eq!(
        made.len(),
        1,
        "{label}: expected exactly one contact-made event (the line laid on the edge), got:\n{}",
        event_log(rec)
    );
    assert!(
        made[0] < 0.005,
        "{label}: the contact should be made while the beads are pushed onto the edge \
         (before 5 ms), made at {} s",
        made[0]
    );
    assert!(
        event_times(rec, EventName::ContactReleased).is_empty(),
        "{label}: the line was released from the edge:\n{}",
        event_log(rec)
    );
    // Just before the ramp: legs at rest at 60° below the horizontal.
    let k2 = sample_at(rec, cr.legs.t2 - 0.002);
    let cs = contacts_at(rec, k2);
    assert_eq!(
        cs.len(),
        1,
        "{label}: one contact expected at {} s, got {cs:?}",
        rec.time_s[k2]
    );
    assert_eq!(cs[0].element, 2, "{label}: contact on the middle element");
    let x = V3::from(cs[0].point_m);
    assert!(
        x.norm() < 1e-6,
        "{label}: the contact point should be at the origin (middle of the edge), is at {x:?}"
    );
    let nodes = nodes_at(rec, k2);
    let lap = angle(&(x - nodes[1]), &(nodes[2] - x));
    assert!(
        (lap - 2.0 * PI / 3.0).abs() < 2e-3,
        "{label}: the swing should leave the legs at a lap angle of 120°, it is {:.4}°",
        lap.to_degrees()
    );
    let v_lead = V3::from(rec.lead[k2].velocity_m_s).norm();
    let v_fol = V3::from(rec.follower[k2].velocity_m_s).norm();
    println!(
        "capstan {label}: contact made at {:.6} s; before the ramp lap angle {:.6}° \
         (error {:.2e} rad), |v| lead {v_lead:.2e} m/s, follower {v_fol:.2e} m/s",
        made[0],
        lap.to_degrees(),
        lap - 2.0 * PI / 3.0
    );
    assert!(
        v_lead < 5e-3 && v_fol < 5e-3,
        "{label}: the end masses should be at rest before the ramp: |v| = {v_lead:.3e}, \
         {v_fol:.3e} m/s"
    );
}

/// Reference 1, the line holds (capstan law, Note eq. 10): over an edge
/// with lap angle θ and friction μ the line sticks while the larger tension
/// is at most k = e^(μθ) times the smaller. Here μ = 0.5, θ = 2π/3,
/// k = e^(π/3) ≈ 2.85; the pulls ("weights") are F1 on the lead and F2 on
/// the follower, on equal masses (set-up in [`capstan_run`]). With
/// F1 = 0.8 k F2 the line is in static equilibrium: each leg carries its
/// pull (T1 = F1, T2 = F2, ratio 0.8 k < k), so the lead moves only by the
/// elastic stretch of its leg under the added pull,
/// Δr = r_u (F1 − F2)/EA with r_u = r(t2)/(1 + F2/EA) its unstretched
/// length (every piece has the line's EA) — 2.6e-4 m here, against 0.1 m
/// that a slip at the Atwood rate would give within 0.25 s. The edge carries
/// the sum of the pulls, R = F1 û1 + F2 û2.
///
/// Reference 2, the line slips (the Atwood machine over a rough edge): with
/// F1 = 1.5 k F2 the line slips over the edge towards the lead's side and
/// the kinetic capstan law holds with equality, T1 = k T2 (T1 the edge-side
/// tension of the lead's leg). Each leg moves along its fixed direction
/// (the pull is along the leg): the lead and its bead outward with
/// acceleration a, the follower and its bead towards the edge with a.
/// Newton along each leg (bead mass m_b, end mass m, inextensible in
/// steady slip):
///
/// ```text
/// lead side:     (m + m_b) a = F1 − T1
/// follower side: (m + m_b) a = T2 − F2
/// T1 = k T2  ⇒   a = (F1 − k F2) / ((m + m_b)(1 + k))
/// ```
///
/// — with gravity and masses m1, m2 hanging vertically this is the familiar
/// a = g (m1 − k m2)/(m1 + k m2). Here a ≈ 3.7 m/s². The lead's distance from
/// the edge is fitted with a parabola over 0.4 s (0.35 m of slip), from
/// 50 ms after the ramp when the elastic transient has decayed; its
/// curvature must match a to 1 %. Residual errors: the swing's leftover
/// motion (< 1e-3 rad of lap angle, 0.3 % of a), elastic ringing (< 1e-5 m
/// against 0.3 m). The edge load is T1 û1 + T2 û2 with T2 = F2 + (m + m_b) a.
///
/// Both cases run; a failure of either fails the test, naming it.
#[test]
fn val_capstan_static_wrap_holds_below_ratio_and_slips_above() {
    let hold = std::panic::catch_unwind(|| capstan_case(0.8));
    let slip = std::panic::catch_unwind(|| capstan_case(1.5));
    let failed: Vec<&str> = [("hold (0.8 e^(μθ))", &hold), ("slip (1.5 e^(μθ))", &slip)]
        .iter()
        .filter(|(_, r)| r.is_err())
        .map(|(name, _)| *name)
        .collect();
    assert!(
        failed.is_empty(),
        "capstan case(s) failed: {failed:?} (messages above)"
    );
}

fn capstan_case(ratio_of_capstan: f64) {
    let cr = capstan_run(ratio_of_capstan);
    let label = format!("F1/F2 = {ratio_of_capstan} e^(μθ)");
    capstan_common(&cr, &label);
    let rec = &cr.rec;
    let dist = |k: usize| -> f64 {
        let x = contacts_at(rec, k)
            .first()
            .map(|c| V3::from(c.point_m))
            .unwrap_or_else(V3::zeros);
        (V3::from(rec.lead[k].position_m) - x).norm()
    };
    let k2 = sample_at(rec, cr.legs.t2 - 0.002);
    let r2 = dist(k2);
    if ratio_of_capstan < 1.0 {
        let r_u = r2 / (1.0 + cr.legs.f / cr.legs.ea);
        let stretch = r_u * (cr.f1 - cr.legs.f) / cr.legs.ea;
        let k_last = rec.time_s.len() - 1;
        let moved = dist(k_last) - r2;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in sample_at(rec, cr.t3 + 0.3)..rec.time_s.len() {
            let d = dist(k);
            lo = lo.min(d);
            hi = hi.max(d);
        }
        println!(
            "capstan hold: lead moved {moved:.4e} m over {:.3} s, elastic stretch {stretch:.4e} m, \
             late wobble {:.3e} m",
            rec.time_s[k_last] - cr.legs.t2,
            hi - lo
        );
        assert!(
            ((moved - stretch) / stretch).abs() < 0.05,
            "{label}: the line should hold (lead displacement = elastic stretch {stretch:.4e} m), \
             the lead moved {moved:.4e} m"
        );
        assert!(
            hi - lo < 0.05 * stretch,
            "{label}: the lead should be at rest once the line holds; it ranged over {:.3e} m \
             in the last {:.2} s",
            hi - lo,
            rec.time_s[k_last] - cr.t3 - 0.3
        );
        // Static edge load: the sum of the two pulls.
        let cs = contacts_at(rec, k_last);
        assert_eq!(cs.len(), 1, "{label}: contact at the end: {cs:?}");
        let want = cr.legs.u1 * cr.f1 + cr.legs.u2 * cr.legs.f;
        let got = V3::from(cs[0].force_n);
        assert!(
            (got - want).norm() < 1e-3 * want.norm(),
            "{label}: edge load {got:?} N, static reference {want:?} N"
        );
    } else {
        let a_ref = (cr.f1 - cr.k * cr.legs.f) / ((cr.legs.m + cr.legs.m_b) * (1.0 + cr.k));
        let (t0, t1) = (cr.t3 + 0.05, cr.t3 + 0.45);
        let (mut ts, mut ss) = (Vec::new(), Vec::new());
        for (k, &t) in rec.time_s.iter().enumerate() {
            if t >= t0 - 1e-12 && t <= t1 + 1e-12 {
                ts.push(t);
                ss.push(dist(k));
            }
        }
        assert!(
            ts.len() > 300,
            "{label}: too few samples in the fit window ({})",
            ts.len()
        );
        let a = fit_acceleration(&ts, &ss, t0);
        let slid = ss.last().unwrap() - r2;
        println!(
            "capstan slip: fitted acceleration {a:.5} m/s², Atwood reference {a_ref:.5} m/s² \
             (rel {:.2e}), slipped {slid:.4} m",
            (a - a_ref) / a_ref
        );
        assert!(
            slid > 0.2,
            "{label}: the line should slip towards the lead (it moved {slid:.4e} m)"
        );
        assert!(
            ((a - a_ref) / a_ref).abs() < 1e-2,
            "{label}: slip acceleration {a:.5} m/s², belt-friction Atwood reference {a_ref:.5} m/s²"
        );
        // Edge load while slipping: T1 û1 + T2 û2, T2 = F2 + (m + m_b) a, T1 = k T2.
        let k_mid = sample_at(rec, 0.5 * (t0 + t1));
        let t2_ref = cr.legs.f + (cr.legs.m + cr.legs.m_b) * a_ref;
        let want = cr.legs.u1 * (cr.k * t2_ref) + cr.legs.u2 * t2_ref;
        let cs = contacts_at(rec, k_mid);
        assert_eq!(cs.len(), 1, "{label}: contact while slipping: {cs:?}");
        let got = V3::from(cs[0].force_n);
        assert!(
            (got - want).norm() < 1e-2 * want.norm(),
            "{label}: edge load while slipping {got:?} N, kinetic-capstan reference {want:?} N"
        );
    }
}

// ------------------------------------------------------ 2. face impact

/// A 1 kg follower starting at `start_m` with velocity `v0` under `gravity`
/// (along −z), on a line of one bead and EA = 1e-6 N (a pull below 1e-6 N)
/// from a lead fixed `l_m` straight above it; a horizontal 2 m × 2 m panel
/// in the plane z = 0 (x, y in [−1, 1] m), thickness `h_m`, friction 0.3,
/// restitution `rc`.
fn follower_over_square_panel(
    start_m: V3,
    v0: V3,
    l_m: f64,
    gravity: f64,
    h_m: f64,
    rc: f64,
) -> SystemConfig {
    let mut c = space_line(
        1,
        l_m,
        1e-3,
        1e-6,
        1.0,
        1.0,
        [start_m.x, start_m.y, start_m.z + l_m],
        [0.0, 0.0, -1.0],
        gravity,
    );
    c.lead.motion = EndMotion::Fixed;
    c.initial.follower_velocity_m_s = Some([v0.x, v0.y, v0.z]);
    c.space.quads.push(quad(
        "panel",
        [
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ],
        h_m,
        0.3,
        rc,
    ));
    c
}

/// A 1 kg follower falls under gravity (g = 9.80665) onto a horizontal
/// panel (plane z = 0, thickness h = 0.02 m, RC = 0.6), starting at
/// z0 = 1 m with velocity (0.3, 0.1, −0.5) m/s. The lead is fixed 12 m
/// above on a line of EA = 1e-6 N, so the line force on the follower is
/// below 1e-6 N (1e-7 of its weight): the fall is free.
///
/// References (kinematics and Note eq. 22):
/// * impact when z = h: z0 + v_z0 t − ½ g t² = h,
///   t_i = (v_z0 + √(v_z0² + 2 g (z0 − h)))/g, with v_I = v0 − g t_i ẑ;
/// * rebound V_R = V_I − M̂(V_I·M̂)(1 + RC): v_z → −RC v_z, v_x, v_y kept;
/// * second impact after the free flight 2 RC |v_Iz| / g.
///
/// The velocities just before and after the impact are the sampled ones
/// carried to t_i with the constant acceleration −g ẑ (exact for a free
/// fall). Bound 1e-6 relative: the line's pull changes the velocity by
/// < 1e-6 m/s over the run, the event is located to 1e-12 s.
#[test]
fn val_bead_dropped_onto_panel_rebounds_with_restitution() {
    let (z0, h, rc, l) = (1.0, 0.02, 0.6, 12.0);
    let v0 = V3::new(0.3, 0.1, -0.5);
    let mut c = follower_over_square_panel(V3::new(0.0, 0.0, z0), v0, l, G, h, rc);
    let t_i = (v0.z + (v0.z * v0.z + 2.0 * G * (z0 - h)).sqrt()) / G;
    let v_i = v0 - V3::z() * (G * t_i);
    let t_i2 = t_i + 2.0 * rc * (-v_i.z) / G;
    // The bead (7 m up, moving at half the follower's velocity) reaches the
    // panel only at 1.17 s, after the end.
    c.solver.end_time_s = t_i2 + 0.05;
    let (summary, rec) = run(&c, 1000.0);
    let impacts = event_times(&rec, EventName::FaceImpact);
    println!(
        "face impact: events at {impacts:?}, reference {t_i:.9} s and {t_i2:.9} s; {}",
        summary.steps_accepted
    );
    assert_eq!(
        impacts.len(),
        2,
        "expected two face impacts of the follower (the fall and the bounce), got:\n{}",
        event_log(&rec)
    );
    assert_eq!(summary.face_impacts, 2, "summary face impacts");
    assert!(
        ((impacts[0] - t_i) / t_i).abs() < 1e-6,
        "first impact at {} s, free-fall reference {t_i} s",
        impacts[0]
    );
    let gv = V3::new(0.0, 0.0, -G);
    let kb = rec.time_s.iter().rposition(|&t| t < impacts[0]).unwrap();
    let ka = rec.time_s.iter().position(|&t| t > impacts[0]).unwrap();
    let v_before = V3::from(rec.follower[kb].velocity_m_s) + gv * (impacts[0] - rec.time_s[kb]);
    let v_after = V3::from(rec.follower[ka].velocity_m_s) - gv * (rec.time_s[ka] - impacts[0]);
    let z_at = {
        let dt = impacts[0] - rec.time_s[kb];
        rec.follower[kb].position_m[2] + rec.follower[kb].velocity_m_s[2] * dt - 0.5 * G * dt * dt
    };
    println!(
        "face impact: V_I {v_before:?} (reference {v_i:?}), V_R {v_after:?}, z at impact {z_at:.9}"
    );
    assert!(
        (v_before - v_i).norm() < 1e-6 * v_i.norm(),
        "impact velocity {v_before:?}, free-fall reference {v_i:?}"
    );
    assert!(
        (z_at - h).abs() < 1e-6,
        "the impact should happen at the panel's plane + thickness ({h} m), the follower is at z = {z_at}"
    );
    assert!(
        ((v_after.z + rc * v_before.z) / v_before.z).abs() < 1e-6,
        "normal rebound velocity {} m/s, reference −RC × {} = {} m/s",
        v_after.z,
        v_before.z,
        -rc * v_before.z
    );
    let tangential = ((v_after.x - v_before.x).powi(2) + (v_after.y - v_before.y).powi(2)).sqrt();
    assert!(
        tangential < 1e-6 * v_before.norm(),
        "tangential velocity changed by {tangential:.3e} m/s at the impact \
         ({v_before:?} -> {v_after:?})"
    );
    assert!(
        ((impacts[1] - t_i2) / t_i2).abs() < 1e-6,
        "second impact at {} s, reference t_i + 2 RC |v_Iz|/g = {t_i2} s",
        impacts[1]
    );
}

// ------------------------------------------------------- 3. energy

/// The frictionless-edge pendulum of tests 3 and 6: a 1 kg follower on a
/// 2 m line (1 bead of 1 g: elements 1 m each, EA = 2 kN) from a fixed lead
/// at the origin, hanging straight down and launched at `v0`. A horizontal
/// panel (plane z = −0.4, from x = 0.3 towards +x) has its left edge along
/// y at x = 0.3, 0.5 m from the lead (the middle of element 1) at 36.9°
/// from the vertical: the swinging line catches on it, wraps, slides along
/// it (the motion has a y component), and swings back off it. With
/// v0 = (4, 0.8, 0) m/s an independent point-mass model (massless elastic
/// line over the shortest path) gives: contact at 0.362 s, release at
/// 1.118 s, and — with the wall — a bounce off the wall at 1.690 s.
fn frictionless_pendulum(v0: Vec3, with_wall: bool) -> SystemConfig {
    let mut c = space_line(
        1,
        2.0,
        5e-4,
        2.0e3,
        1.0,
        1.0,
        [0.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        G,
    );
    c.lead.motion = EndMotion::Fixed;
    c.initial.follower_velocity_m_s = Some(v0);
    c.space.quads.push(quad(
        "panel",
        [
            [0.3, -2.0, -0.4],
            [2.5, -2.0, -0.4],
            [2.5, 2.0, -0.4],
            [0.3, 2.0, -0.4],
        ],
        0.01,
        0.0,
        1.0,
    ));
    if with_wall {
        // A vertical wall at x = −0.8 that the follower bounces off (RC = 1).
        c.space.quads.push(quad(
            "wall",
            [
                [-0.8, -2.0, -2.6],
                [-0.8, 2.0, -2.6],
                [-0.8, 2.0, -1.0],
                [-0.8, -2.0, -1.0],
            ],
            0.01,
            0.0,
            1.0,
        ));
    }
    c
}

/// E0 of the frictionless pendulum launched at `v0` (the bead starts at
/// half the follower's velocity).
fn pendulum_e0(c: &SystemConfig, rec: &Recorder, v0: Vec3) -> f64 {
    let m_f = c.follower.mass_kg;
    let m_b = c.tether.linear_density_kg_m * c.tether.length_m / c.tether.beads as f64;
    let v0 = V3::from(v0);
    0.5 * m_f * v0.norm_squared() + rec.beads as f64 * 0.5 * m_b * (0.5 * v0).norm_squared()
}

/// The energy of the frictionless pendulum at sample `k` (see
/// `val_energy_conserved_with_frictionless_edge_and_elastic_impacts`): the
/// kinetic energy, plus gravity's (heights from `z0`), plus the elastic
/// energy over the path through the contact points. Returns (total,
/// elastic), J, and appends the contact points' y to `contact_y`.
fn pendulum_energy(
    c: &SystemConfig,
    rest: &[f64],
    rec: &Recorder,
    k: usize,
    z0: &[f64],
    contact_y: &mut Vec<f64>,
) -> (f64, f64) {
    let ea = c.tether.axial_stiffness_n;
    let m_f = c.follower.mass_kg;
    let m_b = c.tether.linear_density_kg_m * c.tether.length_m / c.tether.beads as f64;
    let nb = rec.beads;
    let nodes = nodes_at(rec, k);
    let cs = contacts_at(rec, k);
    let vf = V3::from(rec.follower[k].velocity_m_s);
    let mut e = 0.5 * m_f * vf.norm_squared();
    for j in 0..nb {
        let vb = V3::from(rec.bead_velocity_m_s[k * nb + j]);
        e += 0.5 * m_b * vb.norm_squared();
    }
    let nn = nodes.len();
    for (i, p) in nodes.iter().enumerate() {
        let mass = if i == 0 {
            0.0
        } else if i == nn - 1 {
            m_f
        } else {
            m_b
        };
        e += mass * G * (p.z - z0[i]);
    }
    let mut el = 0.0;
    for (el_idx, &l0) in rest.iter().enumerate() {
        let on: Vec<_> = cs.iter().filter(|c| c.element == el_idx + 1).collect();
        assert!(
            on.len() <= 1,
            "the test computes one contact per element; element {} has {} at {} s",
            el_idx + 1,
            on.len(),
            rec.time_s[k]
        );
        let (a, b) = (nodes[el_idx], nodes[el_idx + 1]);
        let sl = match on.first() {
            Some(ct) => {
                let x = V3::from(ct.point_m);
                contact_y.push(x.y);
                (x - a).norm() + (b - x).norm()
            }
            None => (b - a).norm(),
        };
        if sl > l0 {
            el += 0.5 * ea / l0 * (sl - l0) * (sl - l0);
        }
    }
    (e + el, el)
}

/// μ = 0, RC = 1, no damping, no air: every force is conservative or does
/// no work (the fixed lead; a frictionless edge, whose contact sits at the
/// shortest path so the line's elastic energy depends on the positions
/// only; an elastic impact, which keeps |v|). So
/// E = Σ ½ m v² + Σ m g z + Σ_elements ½ (EA/l0) (SL − l0)²₊ is constant,
/// where for an element over a frictionless contact the pieces carry equal
/// tensions, T = EA (SL_k/UL_k − 1) for every k ⇒ SL_k/UL_k = SL/l0, and the
/// elastic energy Σ ½ (EA/UL_k)(SL_k − UL_k)² = ½ (EA/l0)(SL − l0)² with
/// SL the path length over the contact points (`Recorder.contacts`).
///
/// The bead's velocity is the sampled state (`Recorder.bead_velocity_m_s`).
/// E0 = ½ m_f v0² + ½ m_b (v0/2)² (the bead starts at half the
/// follower's velocity), heights from the start.
///
/// Bound 1e-4 of E0: integration error at rtol 1e-9 is ~1e-7, and the
/// independent point-mass model conserves E to 1e-8. The test asserts that
/// the elastic share of the energy exceeds 1e-3 (a wrong elastic law or a
/// non-conservative contact shows), that a contact was made, slid along the
/// edge and was released, and that the follower bounced off the wall.
#[test]
fn val_energy_conserved_with_frictionless_edge_and_elastic_impacts() {
    let v0 = [4.0, 0.8, 0.0];
    let mut c = frictionless_pendulum(v0, true);
    c.solver.end_time_s = 2.0;
    let rate = 20_000.0;
    let sim = Simulation::new(&c).unwrap_or_else(|e| panic!("configuration rejected: {e}"));
    let rest = sim.params().chain.rest_length_m.clone();
    let (summary, rec) = sim
        .run_recorded(rate)
        .unwrap_or_else(|e| panic!("run failed: {e}"));
    let z0: Vec<f64> = nodes_at(&rec, 0).iter().map(|p| p.z).collect();
    let e0 = pendulum_e0(&c, &rec, v0);
    let (mut worst, mut max_el, mut worst_k) = (0.0f64, 0.0f64, 0usize);
    let mut contact_y: Vec<f64> = Vec::new();
    let n_samples = rec.time_s.len();
    for k in 1..n_samples - 1 {
        let (e, el) = pendulum_energy(&c, &rest, &rec, k, &z0, &mut contact_y);
        max_el = max_el.max(el / e0);
        let d = (e - e0).abs() / e0;
        if d > worst {
            worst = d;
            worst_k = k;
        }
    }
    let made = event_times(&rec, EventName::ContactMade);
    let released = event_times(&rec, EventName::ContactReleased);
    let impacts = event_times(&rec, EventName::FaceImpact);
    let y_span = contact_y.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - contact_y.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "energy: worst drift {worst:.3e} of E0 = {e0:.6} J at {:.5} s, max elastic share \
         {max_el:.3e}, contacts made {made:?}, released {released:?}, impacts {impacts:?}, \
         contact slid over {y_span:.4} m of edge, {} steps",
        rec.time_s[worst_k], summary.steps_accepted
    );
    assert!(
        !made.is_empty() && !released.is_empty(),
        "the line must catch on the edge and come off it again:\n{}",
        event_log(&rec)
    );
    assert!(
        !impacts.is_empty(),
        "the follower must bounce off the wall (at 1.69 s in the point-mass model):\n{}",
        event_log(&rec)
    );
    assert!(
        y_span > 1e-2,
        "the contact should slide along the edge (it moved {y_span:.3e} m)"
    );
    assert!(max_el > 1e-3, "the line must stretch ({max_el:.3e})");
    assert!(
        worst < 1e-4,
        "energy drift {worst:.3e} of E0 at {:.5} s (μ = 0, RC = 1, no damping):\n{}",
        rec.time_s[worst_k],
        event_log(&rec)
    );
}

// -------------------------------------------- 4. no tunnelling at any speed

/// A straight 1 m line (1 bead: elements 0.5 m each), both ends free, zero
/// gravity, vacuum, translating at speed v straight down (−z) onto the top
/// edge of a vertical plate (plane x = 0.2, edge along y at z = 0), from a
/// height d = 0.1 m. No step-size limit.
///
/// Reference: in pure translation the triple product of an element S0→S1
/// with the edge E0→E1, Dir = [(E1 − S0) × (E0 − S0)]·(S1 − S0), is
/// linear in S0 (the S0 × S0 term vanishes) and S1 − S0 is constant, so Dir
/// is linear in time: exactly one sign change per crossing, at t = d/v,
/// which any step containing it sees whatever its length — there is no
/// speed limit. The crossing lies within the edge and within element 2
/// (x from 0 to 0.5). Checked from 0.01 m/s to 10 km/s: contact-made
/// recorded at d/v to 1e-6 relative (the event is located to 1e-12 s on the
/// dense output, which is exact for a linear motion), on element 2 at
/// (0.2, 0, 0).
#[test]
fn edge_crossing_is_detected_at_any_translation_speed() {
    let d = 0.1;
    for &v in &[0.01, 1.0, 100.0, 1.0e4] {
        let mut c = space_line(
            1,
            1.0,
            1e-2,
            1.0e3,
            1.0,
            1.0,
            [-0.5, 0.0, d],
            [1.0, 0.0, 0.0],
            0.0,
        );
        c.initial.lead_velocity_m_s = [0.0, 0.0, -v];
        c.space.quads.push(vertical_plate(0.2, 0.3));
        let t_ref = d / v;
        c.solver.end_time_s = 1.5 * t_ref;
        let (summary, rec) = run(&c, 20.0 / t_ref);
        let made = event_times(&rec, EventName::ContactMade);
        let steps_before = rec
            .step_times_s
            .iter()
            .filter(|&&t| t < t_ref * (1.0 - 1e-9))
            .count();
        println!(
            "tunnelling: v = {v} m/s, contact at {made:?}, reference {t_ref:.6e} s, \
             {steps_before} steps before the crossing, {} in all",
            summary.steps_accepted
        );
        assert!(
            !made.is_empty(),
            "v = {v} m/s: the crossing of the edge was missed (tunnelling):\n{}",
            event_log(&rec)
        );
        assert!(
            ((made[0] - t_ref) / t_ref).abs() < 1e-6,
            "v = {v} m/s: contact made at {} s, analytic crossing time d/v = {t_ref} s",
            made[0]
        );
        let k = rec
            .time_s
            .iter()
            .position(|&t| t > made[0])
            .expect("a sample after the contact");
        let cs = contacts_at(&rec, k);
        assert_eq!(
            cs.len(),
            1,
            "v = {v} m/s: one contact expected at {} s, got {cs:?}",
            rec.time_s[k]
        );
        assert_eq!(cs[0].element, 2, "v = {v} m/s: contact on element 2");
        let x = V3::from(cs[0].point_m);
        assert!(
            (x - V3::new(0.2, 0.0, 0.0)).norm() < 1e-9,
            "v = {v} m/s: contact point {x:?}, reference (0.2, 0, 0)"
        );
    }
}

// ------------------------------------------------------ 5. release

/// The pendulum of tests 5 and the summary test: a 1 kg follower on a 2 m
/// line (1 bead: elements 1 m each) from a fixed lead at the origin,
/// hanging straight down, launched at 3 m/s along x, under gravity. A
/// horizontal panel (plane z = −1.5 cos 30°, from x = 0.75 towards +x) has
/// its left edge along y 1.5 m from the lead at 30° from the vertical —
/// the middle of element 2. The follower swings up, the line catches on the
/// edge, the follower swings on around it (rising 0.19 m more), swings back,
/// and the line comes off the edge.
fn swing_back_pendulum() -> SystemConfig {
    let mut c = space_line(
        1,
        2.0,
        1e-3,
        1.0e4,
        1.0,
        1.0,
        [0.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        G,
    );
    c.lead.motion = EndMotion::Fixed;
    c.initial.follower_velocity_m_s = Some([3.0, 0.0, 0.0]);
    let a = 30f64.to_radians();
    let (xe, ze) = (1.5 * a.sin(), -1.5 * a.cos());
    c.space.quads.push(quad(
        "panel",
        [
            [xe, -1.0, ze],
            [2.5, -1.0, ze],
            [2.5, 1.0, ze],
            [xe, 1.0, ze],
        ],
        0.01,
        0.3,
        0.5,
    ));
    c.solver.end_time_s = 2.5;
    c
}

/// Reference: a contact exists while the tether is bent round the edge; when
/// it swings back so that its chord over the contact (bead → follower)
/// crosses the edge again, the contact is released and the element is a
/// straight two-node element again. The force of the tether on the
/// follower is m (a − g) (the only other force is gravity), so:
/// * while in contact it points from the follower to the contact point;
/// * after the release it points along the element's chord (follower →
///   bead) and its magnitude is the element's tension.
///
/// Both are exact properties of the model (1e-9 rad, 1e-9 relative); the
/// contact direction is asserted to differ from the chord by > 1e-2 rad at
/// some sample, so the two cases are distinguishable.
#[test]
fn contact_released_when_tether_swings_back() {
    let c = swing_back_pendulum();
    let (_, rec) = run(&c, 1000.0);
    let made = event_times(&rec, EventName::ContactMade);
    let released = event_times(&rec, EventName::ContactReleased);
    println!("release: made {made:?}, released {released:?}");
    assert!(
        !made.is_empty(),
        "the line must catch on the edge:\n{}",
        event_log(&rec)
    );
    let t_rel = released.iter().cloned().find(|&t| t > made[0]);
    let Some(t_rel) = t_rel else {
        panic!(
            "no contact-released event after the contact made at {} s:\n{}",
            made[0],
            event_log(&rec)
        );
    };
    // Until the next contact (if any) the line is straight.
    let t_next = made
        .iter()
        .cloned()
        .find(|&t| t > t_rel)
        .unwrap_or(f64::INFINITY);
    let m = c.follower.mass_kg;
    let gv = V3::new(0.0, 0.0, -G);
    let pull = |k: usize| (V3::from(rec.follower[k].acceleration_m_s2) - gv) * m;
    let ne = rec.elements;
    let (mut n_during, mut n_after, mut max_bend) = (0usize, 0usize, 0.0f64);
    for (k, &t) in rec.time_s.iter().enumerate() {
        let nodes = nodes_at(&rec, k);
        let f = nodes[nodes.len() - 1];
        let bead = nodes[nodes.len() - 2];
        let cs = contacts_at(&rec, k);
        if t > made[0] && t < t_rel {
            assert_eq!(cs.len(), 1, "in contact at {t} s: {cs:?}");
            let x = V3::from(cs[0].point_m);
            let err = angle(&pull(k), &(x - f));
            assert!(
                err < 1e-9,
                "at {t} s (in contact) the tether pulls the follower {err:.3e} rad off the \
                 direction of the contact point"
            );
            max_bend = max_bend.max(angle(&(x - f), &(bead - f)));
            n_during += 1;
        } else if t > t_rel && t < t_next {
            assert!(
                cs.is_empty(),
                "released at {t_rel} s but contacts remain at {t} s: {cs:?}"
            );
            let chord = bead - f;
            let pf = pull(k);
            let tension = rec.tension_n[k * ne + ne - 1];
            if tension > 0.0 {
                let err = angle(&pf, &chord);
                assert!(
                    err < 1e-9,
                    "at {t} s (released) the tension on the follower is {err:.3e} rad off its \
                     element's chord: the line is not straight"
                );
            }
            assert!(
                (pf.norm() - tension).abs() <= 1e-9 * tension.max(1.0),
                "at {t} s (released) the pull on the follower {} N differs from the element \
                 tension {tension} N",
                pf.norm()
            );
            n_after += 1;
        }
    }
    println!(
        "release: {n_during} samples in contact (largest bend {max_bend:.4} rad), {n_after} after"
    );
    assert!(
        n_during > 50 && n_after > 50,
        "too few samples: {n_during} in contact, {n_after} after the release"
    );
    assert!(
        max_bend > 1e-2,
        "the line should be visibly bent round the edge (largest bend {max_bend:.3e} rad)"
    );
}

// ------------------------------------------------ 6. shortest path (μ = 0)

/// The point X(p) = E0 + p ê of the edge minimising |a − X| + |X − b|.
///
/// With t_a = (a − E0)·ê and d_a = |(a − E0) − t_a ê| (the axial position
/// and the distance of a from the edge's line), likewise for b: unfolding b
/// about the edge's line into the half-plane opposite a makes the shortest
/// path the straight line from a, which meets the edge's line at
/// p* = t_a + (t_b − t_a) d_a/(d_a + d_b) (similar triangles). The length is
/// convex in p, so on the edge segment the minimiser is p* clamped to
/// [0, L_E].
fn shortest_path_point(a: &V3, b: &V3, e0: &V3, e: &V3, len: f64) -> V3 {
    let (ra, rb) = (a - e0, b - e0);
    let (ta, tb) = (ra.dot(e), rb.dot(e));
    let (da, db) = ((ra - e * ta).norm(), (rb - e * tb).norm());
    let p = if da + db > 0.0 {
        ta + (tb - ta) * da / (da + db)
    } else {
        0.5 * (ta + tb)
    };
    e0 + e * p.clamp(0.0, len)
}

/// With μ = 0 a contact has no friction to hold it: it slides along its
/// edge until the side force vanishes, i.e. until the two pieces make
/// equal angles with the edge — the shortest path over the edge (the
/// Note's sliding rule, eqs. 16–19, with μ = 0). At every sample in contact
/// the reported point must be the analytic minimiser of |a − X| + |X − b|
/// over the edge ([`shortest_path_point`]), a and b the contacted element's
/// nodes, to 1e-6 m; and the element's tension must be that of a straight
/// element as long as the path, EA (SL/l0 − 1) (equal piece tensions), to
/// 1e-6 relative. Only a taut element is checked: a slack line has no
/// side force and no defined contact point (the light bead's vibration can
/// slacken it for moments). The pendulum swings with a y component so the
/// contact moves along the edge (asserted: > 1 cm).
#[test]
fn val_contact_slides_along_frictionless_edge_to_shortest_path() {
    let mut c = frictionless_pendulum([4.0, 0.8, 0.0], false);
    c.solver.end_time_s = 1.3;
    let sim = Simulation::new(&c).unwrap_or_else(|e| panic!("configuration rejected: {e}"));
    let rest = sim.params().chain.rest_length_m.clone();
    let (_, rec) = sim
        .run_recorded(500.0)
        .unwrap_or_else(|e| panic!("run failed: {e}"));
    let ea = c.tether.axial_stiffness_n;
    let ne = rec.elements;
    let (mut n, mut n_slack, mut worst, mut worst_t) = (0usize, 0usize, 0.0f64, 0.0f64);
    let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(k, ct) in &rec.contacts {
        let nodes = nodes_at(&rec, k);
        let e = ct.element;
        assert!(
            (1..=ne).contains(&e),
            "contact on element {e} of {ne} at {} s",
            rec.time_s[k]
        );
        assert_eq!(ct.quad, 0, "only the panel exists");
        let (e0, eu, len) = edge_of(&c.space.quads[ct.quad], ct.edge);
        let (a, b) = (nodes[e - 1], nodes[e]);
        let t = rec.tension_n[k * ne + e - 1];
        if t <= 0.0 {
            n_slack += 1;
            continue;
        }
        let want = shortest_path_point(&a, &b, &e0, &eu, len);
        let got = V3::from(ct.point_m);
        let err = (got - want).norm();
        if err > worst {
            worst = err;
            worst_t = rec.time_s[k];
        }
        assert!(
            err < 1e-6,
            "at {} s the frictionless contact is at {got:?}, the shortest path crosses the edge \
             at {want:?} ({err:.3e} m away)",
            rec.time_s[k]
        );
        let sl = (got - a).norm() + (b - got).norm();
        let l0 = rest[e - 1];
        let t_ref = (ea * (sl / l0 - 1.0)).max(0.0);
        assert!(
            (t - t_ref).abs() <= 1e-6 * t_ref.max(1.0),
            "at {} s element {e} carries {t} N, a frictionless wrap of path length {sl} m \
             carries EA (SL/l0 − 1) = {t_ref} N",
            rec.time_s[k]
        );
        y_lo = y_lo.min(got.y);
        y_hi = y_hi.max(got.y);
        n += 1;
    }
    println!(
        "shortest path: {n} taut contact samples ({n_slack} slack), worst distance {worst:.3e} m at {worst_t:.4} s, \
         contact slid over y in [{y_lo:.4}, {y_hi:.4}] m"
    );
    assert!(
        n > 50,
        "too few taut samples in contact ({n}, {n_slack} slack):\n{}",
        event_log(&rec)
    );
    assert!(
        y_hi - y_lo > 1e-2,
        "the contact should slide along the edge (y range {:.3e} m)",
        y_hi - y_lo
    );
}

// ---------------------------------------------------------- summary

/// The summary's contact metrics against the recorded events and samples
/// (their definitions in `summary.rs`): `contacts` is the number of distinct
/// contacts made (>= 1, and the number of contact-made events: sliding past
/// a bead does not count again); `first_contact_time_s` is the time of the
/// first contact-made event; `max_contact_force_n` is the largest single
/// contact load, at least every sampled load — the summary takes extremes
/// at accepted steps and samples come from the dense output between them,
/// so a sample may exceed it by the peak falling between two steps,
/// ½ |F''| (h/2)²; with the steps of rtol 1e-9 that is ~1e-6 of F here
/// (seen: 1.05e-6), allowed 1e-4 — and it is not inflated either: the
/// largest sampled load at 1 kHz is within 1 % of it;
/// `time_in_contact_s` is the total time with a contact: > 0, and the sum
/// of the made → released intervals (to the end for a contact still on).
#[test]
fn summary_reports_contact_count_and_first_time() {
    let c = swing_back_pendulum();
    let (summary, rec) = run(&c, 1000.0);
    let made = event_times(&rec, EventName::ContactMade);
    let released = event_times(&rec, EventName::ContactReleased);
    println!(
        "summary: contacts {}, first {:?}, max force {:?} N, in contact {} s; events made \
         {made:?} released {released:?}",
        summary.contacts,
        summary.first_contact_time_s,
        summary.max_contact_force_n,
        summary.time_in_contact_s
    );
    assert!(
        summary.contacts >= 1,
        "no contact counted:\n{}",
        event_log(&rec)
    );
    assert_eq!(
        summary.contacts,
        made.len(),
        "summary contacts vs contact-made events:\n{}",
        event_log(&rec)
    );
    let first = summary
        .first_contact_time_s
        .expect("first_contact_time_s with a contact");
    assert!(
        (first - made[0]).abs() <= 1e-12 * made[0].max(1.0),
        "first contact time {first} s, first contact-made event at {} s",
        made[0]
    );
    let max_f = summary
        .max_contact_force_n
        .expect("max_contact_force_n with a contact");
    let mut sampled_max = 0.0f64;
    for (k, ct) in &rec.contacts {
        let f = V3::from(ct.force_n).norm();
        sampled_max = sampled_max.max(f);
        assert!(
            f <= max_f * (1.0 + 1e-4),
            "sampled contact force {f} N at {} s exceeds the summary maximum {max_f} N",
            rec.time_s[*k]
        );
    }
    assert!(
        sampled_max >= 0.99 * max_f,
        "largest sampled contact load {sampled_max} N is far below the summary maximum {max_f} N"
    );
    assert!(
        summary.time_in_contact_s > 0.0,
        "time in contact {}",
        summary.time_in_contact_s
    );
    // Intervals: each made followed by its release (one contact at a time
    // here), the last one possibly open until the end.
    let end = summary.end_time_s;
    let mut total = 0.0;
    for (i, &t0) in made.iter().enumerate() {
        let t1 = released.get(i).copied().unwrap_or(end);
        assert!(t1 >= t0, "release at {t1} s before the contact at {t0} s");
        total += t1 - t0;
    }
    assert!(
        (summary.time_in_contact_s - total).abs() <= 1e-9 * end,
        "time in contact {} s, sum of the made → released intervals {total} s",
        summary.time_in_contact_s
    );
}

// ------------------------------------------ 7. a line running over an edge

/// Whether any straight piece of the line at sample `k` (node to contact
/// point to … to node) passes through a quad of `c` (more than a thickness
/// inside its edges).
fn line_passes_through(c: &SystemConfig, rec: &Recorder, k: usize) -> Option<String> {
    let nodes = nodes_at(rec, k);
    let cs = contacts_at(rec, k);
    for (e, w) in nodes.windows(2).enumerate() {
        let mut pts = vec![w[0]];
        let mut on: Vec<_> = cs.iter().filter(|x| x.element == e + 1).collect();
        // Contacts along the element from its first node.
        on.sort_by(|x, y| {
            (V3::from(x.point_m) - w[0])
                .norm()
                .total_cmp(&(V3::from(y.point_m) - w[0]).norm())
        });
        pts.extend(on.iter().map(|x| V3::from(x.point_m)));
        pts.push(w[1]);
        for (qi, qc) in c.space.quads.iter().enumerate() {
            let quad = tether_core::contact::Quad::new(qc).unwrap();
            for s in pts.windows(2) {
                if quad.segment_passes_through(&s[0], &s[1], qc.thickness_m) {
                    return Some(format!(
                        "at {} s a piece of element {} from {:?} to {:?} passes through quad {qi}",
                        rec.time_s[k],
                        e + 1,
                        s[0],
                        s[1]
                    ));
                }
            }
        }
    }
    None
}

/// A frictionless Atwood machine over an edge, run until a bead has been
/// carried over it. Set-up as the capstan runs (a line of 2 beads over the
/// top edge of a vertical plate, legs swung into place at 60° below the
/// horizontal by equal pulls F = 10 N along the legs, radial ringing damped
/// by viscous element damping), μ = 0; then at t2 the lead's pull steps to
/// ρF, ρ = 1.5. With no friction the tension is the same on both sides of
/// the edge and the whole line runs over it as over a frictionless pulley:
/// every mass moves along its leg with the Atwood acceleration
/// a = (ρ − 1) F / (2 m + 2 m_b) (the light beads ride on the line; the
/// line's elastic stretch changes by ~1e-5 of a leg).
///
/// Bead 2 starts 1 m up the follower's leg from the edge: it reaches the
/// edge at t2 + √(2 d_b / a) and must pass over it onto the lead's leg
/// (its velocity turned through the wrap angle, its speed kept), the
/// contact going on over element 3. Checked: the pass event at that time
/// (to 1e-3 relative in the time since t2), the Atwood acceleration fitted
/// to the follower's approach before and after the pass (to 1 %), bead 2 on
/// the lead's leg at the end at the distance the line ran, and no piece of
/// the line through the plate at any sample.
#[test]
fn val_line_runs_over_frictionless_edge_like_a_pulley_as_a_bead_passes() {
    let rho = 1.5;
    let s_end = 1.6;
    let (mut c, legs) = edge_legs(0.0);
    let EdgeLegs {
        m,
        m_b,
        f,
        t2,
        u1,
        u2,
        ..
    } = legs;
    let a_ref = (rho - 1.0) * f / (2.0 * (m + m_b));
    let t_end = t2 + (2.0 * s_end / a_ref).sqrt();
    c.space.applied_forces.extend([
        applied(ForceTarget::Lead, u1 * (rho * f), t2, t_end + 10.0),
        applied(ForceTarget::Follower, u2 * f, t2, t_end + 10.0),
    ]);
    c.solver.end_time_s = t_end;
    let (summary, rec) = run(&c, 1000.0);
    let log = event_log(&rec);
    println!("{log}");
    // The edge point, and where bead 2 and the follower are at t2.
    let k2 = sample_at(&rec, t2);
    let x = contacts_at(&rec, k2)
        .first()
        .map(|ct| V3::from(ct.point_m))
        .unwrap_or_else(|| panic!("no contact at t2:\n{log}"));
    let d_b = (nodes_at(&rec, k2)[2] - x).norm();
    let t_pass_ref = t2 + (2.0 * d_b / a_ref).sqrt();
    let passes: Vec<_> = rec
        .events
        .iter()
        .filter(|e| e.kind == EventName::ContactSlidPastBead)
        .collect();
    assert_eq!(
        passes.len(),
        1,
        "bead 2 should pass over the edge once:\n{log}"
    );
    assert!(
        passes[0].detail.contains("bead 2") && passes[0].detail.contains("onto element 3"),
        "{}",
        passes[0].detail
    );
    let t_pass = passes[0].time_s;
    println!(
        "pulley: bead 2 at {d_b:.6} m from the edge at t2; passes at {t_pass:.6} s, Atwood \
         reference {t_pass_ref:.6} s (rel {:.2e} of the run since t2); {} steps",
        (t_pass - t_pass_ref) / (t_pass_ref - t2),
        summary.steps_accepted
    );
    // The release that hands the contact over fires once the chord is on
    // the free side by the bead-scaled margin 1.5 t (r/r₀)², which the
    // bead reaches a fraction of a millimetre past the point.
    let lag_m = (t_pass - t_pass_ref) * a_ref * (t_pass_ref - t2);
    println!("pulley: the pass lags the Atwood time by {lag_m:.3e} m of line");
    assert!(
        ((t_pass - t_pass_ref) / (t_pass_ref - t2)).abs() < 1e-3,
        "bead 2 passes the edge at {t_pass} s, the frictionless Atwood machine brings it there \
         at {t_pass_ref} s ({lag_m:.3e} m of line late)"
    );
    assert!(
        event_times(&rec, EventName::ContactReleased).is_empty(),
        "the line stays on the edge:\n{log}"
    );
    // Atwood acceleration from the follower's approach, before and after.
    let fit = |from: f64, to: f64| {
        let (mut ts, mut ds) = (Vec::new(), Vec::new());
        for (k, &t) in rec.time_s.iter().enumerate() {
            if t >= from && t <= to {
                ts.push(t);
                ds.push(-(V3::from(rec.follower[k].position_m) - x).norm());
            }
        }
        assert!(ts.len() > 100, "too few samples in [{from}, {to}]");
        fit_acceleration(&ts, &ds, from)
    };
    for (label, from, to) in [
        ("before the pass", t2 + 0.05, t_pass - 0.01),
        ("after the pass", t_pass + 0.01, t_end),
    ] {
        let a = fit(from, to);
        println!(
            "pulley: acceleration {label} {a:.5} m/s², Atwood {a_ref:.5} m/s² (rel {:.2e})",
            (a - a_ref) / a_ref
        );
        assert!(
            ((a - a_ref) / a_ref).abs() < 1e-2,
            "acceleration {label} {a:.5} m/s², frictionless Atwood reference {a_ref:.5} m/s²"
        );
    }
    // At the end bead 2 is on the lead's leg, as far from the edge as the
    // line ran past it.
    let k_end = rec.time_s.len() - 1;
    let nodes = nodes_at(&rec, k_end);
    let ran = 0.5 * a_ref * (rec.time_s[k_end] - t2).powi(2);
    let (b2, lead) = (nodes[2] - x, nodes[0] - x);
    println!(
        "pulley: at the end bead 2 is {:.5} m from the edge (line ran {:.5} m past it), {:.2e} rad \
         off the lead's leg",
        b2.norm(),
        ran - d_b,
        angle(&b2, &lead)
    );
    assert!(
        angle(&b2, &lead) < 1e-2,
        "bead 2 should be on the lead's leg: {:.3e} rad off it",
        angle(&b2, &lead)
    );
    assert!(
        (b2.norm() - (ran - d_b)).abs() < 1e-2 * (ran - d_b),
        "bead 2 is {} m past the edge, the line ran {} m past it",
        b2.norm(),
        ran - d_b
    );
    for k in 0..rec.time_s.len() {
        if let Some(msg) = line_passes_through(&c, &rec, k) {
            panic!("{msg}");
        }
    }
}

// ------------------------------------------------ 8. a contact at a corner

/// The frictionless pendulum of test 3 (no wall) with the panel cut short
/// at y = 0.07 m: its edge 3 (x = 0.3 m, along −y) meets edge 2
/// (y = 0.07 m, along −x) at the corner (0.3, 0.07, −0.4) m. The contact
/// made on edge 3 slides towards +y (the swing has a y component) to that
/// corner and beyond it: the line slips off the corner, like a rope pulled
/// along a table's edge to its corner. It cannot wrap onto edge 2 there:
/// in the plane across the edge, with the ends a distance (dx, dz) from it
/// on either side, the line wraps the edge only if the chord meets the
/// panel's plane on the panel, dx_b/dz_b > dx_a/dz_a, while the shortest
/// path over the edge's line lies beyond the corner (the contact is pulled
/// off its end) only if d_b/dz_b < d_a/dz_a with d² = dx² + dz², i.e.
/// dx_b/dz_b < dx_a/dz_a — so when it is pulled off the end the chord
/// passes outside the panel.
///
/// Checked: the contact slides to the corner and is released there ("slid
/// off the edge", at y = 0.07 m) with no contact piling up at the corner
/// (one contact at a time); while it is on, it sits at the analytic
/// shortest path over its edge (to 1e-6 m, as in test 6); no piece of the
/// line passes through the panel at any sample; later the swinging line
/// strikes edge 2 within the edge (a fresh crossing); and with μ = 0,
/// RC = 1 and no damping the energy is conserved to 1e-4 of E0 up to the
/// slip, drops at the slip by the elastic energy of the line's bend over
/// the corner (to 5 %: the massless element straightens at once) and is
/// never gained.
#[test]
fn contact_slips_off_a_corner_and_the_line_never_passes_through_the_panel() {
    let v0 = [4.0, 0.8, 0.0];
    let mut c = frictionless_pendulum(v0, false);
    let yc = 0.07;
    c.space.quads[0].corners_m = vec![
        [0.3, -2.0, -0.4],
        [2.5, -2.0, -0.4],
        [2.5, yc, -0.4],
        [0.3, yc, -0.4],
    ];
    c.solver.end_time_s = 1.3;
    let sim = Simulation::new(&c).unwrap_or_else(|e| panic!("configuration rejected: {e}"));
    let rest = sim.params().chain.rest_length_m.clone();
    let (summary, rec) = sim
        .run_recorded(5000.0)
        .unwrap_or_else(|e| panic!("run failed: {e}"));
    let log = event_log(&rec);
    let first_release = rec
        .events
        .iter()
        .find(|e| e.kind == EventName::ContactReleased)
        .unwrap_or_else(|| panic!("the contact should come off:\n{log}"));
    assert!(
        first_release.detail.contains("edge 3: slid off the edge"),
        "the first contact should slide off edge 3 at its end:\n{log}"
    );
    let t_off = first_release.time_s;
    let (mut n_taut, mut worst, mut y_last) = (0usize, 0.0f64, f64::NAN);
    for &(k, ct) in &rec.contacts {
        assert_eq!(
            contacts_at(&rec, k).len(),
            1,
            "one contact at a time, at {} s",
            rec.time_s[k]
        );
        if rec.time_s[k] < t_off {
            assert_eq!(ct.edge, 3);
            y_last = ct.point_m[1];
        }
        let nodes = nodes_at(&rec, k);
        let e = ct.element;
        let (e0, eu, len) = edge_of(&c.space.quads[0], ct.edge);
        if rec.tension_n[k * rec.elements + e - 1] <= 0.0 {
            continue;
        }
        let want = shortest_path_point(&nodes[e - 1], &nodes[e], &e0, &eu, len);
        let err = (V3::from(ct.point_m) - want).norm();
        worst = worst.max(err);
        assert!(
            err < 1e-6,
            "at {} s the frictionless contact on edge {} is {err:.3e} m from the shortest path",
            rec.time_s[k],
            ct.edge
        );
        n_taut += 1;
    }
    assert!(
        (y_last - yc).abs() < 1e-3,
        "the contact should reach the corner before it comes off (last y {y_last} m)"
    );
    let later_on_edge_2 = rec.events.iter().any(|e| {
        e.kind == EventName::ContactMade && e.time_s > t_off && e.detail.contains("edge 2")
    });
    assert!(
        later_on_edge_2,
        "the line should strike edge 2 later:\n{log}"
    );
    // Energy: conserved up to the slip; at the slip the massless element
    // straightens at once (the line has no mass at the corner to carry the
    // energy of its bend), losing exactly the elastic energy of the bend,
    // ½ (EA/l0) [(SL_path − l0)² − (SL_chord − l0)²] at that instant; never
    // gained.
    let z0: Vec<f64> = nodes_at(&rec, 0).iter().map(|p| p.z).collect();
    let e0 = pendulum_e0(&c, &rec, v0);
    let (mut drift_before, mut gain) = (0.0f64, 0.0f64);
    let mut ys = Vec::new();
    let k_off = sample_at(&rec, t_off) - 1;
    for k in 0..rec.time_s.len() {
        if let Some(msg) = line_passes_through(&c, &rec, k) {
            panic!("{msg}\n{log}");
        }
        if k > 0 && k + 1 < rec.time_s.len() {
            let (e, _) = pendulum_energy(&c, &rest, &rec, k, &z0, &mut ys);
            gain = gain.max((e - e0) / e0);
            if k <= k_off {
                drift_before = drift_before.max((e - e0).abs() / e0);
            }
        }
    }
    let energy = |k: usize| pendulum_energy(&c, &rest, &rec, k, &z0, &mut Vec::new()).0;
    let loss = energy(k_off) - energy(k_off + 2);
    let bend = {
        let nodes = nodes_at(&rec, k_off);
        let x = V3::from(contacts_at(&rec, k_off)[0].point_m);
        let (a, b) = (nodes[0], nodes[1]);
        let (path, chord) = ((x - a).norm() + (b - x).norm(), (b - a).norm());
        let (ea, l0) = (c.tether.axial_stiffness_n, rest[0]);
        let el = |sl: f64| 0.5 * ea / l0 * (sl - l0).max(0.0).powi(2);
        el(path) - el(chord)
    };
    println!(
        "corner: slid off at {t_off:.6} s at y = {y_last:.6} m; {n_taut} taut contact samples, \
         worst distance from the shortest path {worst:.3e} m; energy drift before the slip \
         {drift_before:.3e} of E0, lost at the slip {:.4e} J against the bend's elastic energy \
         {bend:.4e} J, largest gain {gain:.3e} of E0; {} steps\n{log}",
        loss, summary.steps_accepted
    );
    assert!(
        drift_before < 1e-4,
        "energy drift {drift_before:.3e} of E0 before the slip"
    );
    assert!(
        (loss - bend).abs() < 0.05 * bend + 1e-5 * e0,
        "energy lost at the slip {loss:.4e} J, elastic energy of the bend {bend:.4e} J"
    );
    assert!(gain < 1e-4, "energy gained: {gain:.3e} of E0");
}

// ------------------------------------------------------- 9. the panel's rim

/// A 1 kg follower glides in the plane of a horizontal panel (plane z = 0,
/// x, y in [−1, 1] m, thickness h = 0.02 m, RC = 0.6), 5 mm above the
/// plane (inside the thickness), at v0 = (0.4, 0.05, 0) m/s from
/// x0 = −1.5 m, without gravity. The lead is fixed 12 m above on a line of
/// EA = 1e-6 N (its pull is below 1e-6 N). The follower reaches the
/// panel's rim, the side face x = −1 m of the plate, at
/// t_r = (−1 − x0)/v0x = 1.25 s and rebounds by eq. 22 with the rim's
/// normal −x̂: v_x → −RC v_x, v_y and v_z kept. No face impact happens (it
/// never comes within the thickness over the face), and the line never
/// passes through the panel.
#[test]
fn val_node_striking_a_panel_rim_rebounds_with_restitution() {
    let (h, rc, l, x0, z0) = (0.02, 0.6, 12.0, -1.5, 0.005);
    let v0 = V3::new(0.4, 0.05, 0.0);
    let mut c = follower_over_square_panel(V3::new(x0, 0.0, z0), v0, l, 0.0, h, rc);
    let t_r = (-1.0 - x0) / v0.x;
    c.solver.end_time_s = 2.0 * t_r;
    let (summary, rec) = run(&c, 1000.0);
    let impacts: Vec<_> = rec
        .events
        .iter()
        .filter(|e| e.kind == EventName::FaceImpact)
        .collect();
    println!(
        "rim impact: {:?}, reference {t_r} s",
        impacts.iter().map(|e| e.time_s).collect::<Vec<_>>()
    );
    assert_eq!(
        impacts.len(),
        1,
        "expected one rim impact of the follower, got:\n{}",
        event_log(&rec)
    );
    assert!(
        impacts[0].detail.contains("rim at edge 3"),
        "the impact should be on the rim of edge 3 (x = −1): {}",
        impacts[0].detail
    );
    assert!(
        ((impacts[0].time_s - t_r) / t_r).abs() < 1e-6,
        "rim impact at {} s, reference {t_r} s",
        impacts[0].time_s
    );
    let k = rec
        .time_s
        .iter()
        .position(|&t| t > impacts[0].time_s)
        .unwrap();
    let v_after = V3::from(rec.follower[k].velocity_m_s);
    let want = V3::new(-rc * v0.x, v0.y, v0.z);
    println!("rim impact: V_R {v_after:?}, reference {want:?}");
    assert!(
        (v_after - want).norm() < 1e-6 * v0.norm(),
        "rebound velocity {v_after:?}, eq. 22 with the rim's normal gives {want:?}"
    );
    let x_max = rec
        .follower
        .iter()
        .map(|b| b.position_m[0])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        x_max <= -1.0 + 1e-9,
        "the follower entered the rim: x = {x_max} m"
    );
    assert_eq!(summary.time_through_panel_s, 0.0);
    assert_eq!(summary.first_through_panel_time_s, None);
}

// -------------------------------------- 10. a line through a panel reported

/// The penetration report itself can fail: a straight line of 2 beads held
/// between fixed ends at (0, 0, ±1) m, placed through a horizontal panel
/// (plane z = 0, x in [−0.3, 2] m, y in [−1, 1] m) from the start, so
/// that no edge crossing ever happens. Its middle element meets the plane
/// at the origin, 0.3 m inside the nearest edge (x = −0.3 m). The run
/// must report `line-through-panel` at the end of its first step with
/// that depth, and count the whole run (every step ends through the panel)
/// as time through it.
#[test]
fn line_placed_through_a_panel_is_reported_with_its_depth() {
    let mut c = space_line(
        2,
        2.0,
        1e-3,
        100.0,
        1.0,
        1.0,
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        0.0,
    );
    c.lead.motion = EndMotion::Fixed;
    c.follower.motion = EndMotion::Fixed;
    c.space.quads.push(quad(
        "panel",
        [
            [-0.3, -1.0, 0.0],
            [2.0, -1.0, 0.0],
            [2.0, 1.0, 0.0],
            [-0.3, 1.0, 0.0],
        ],
        0.01,
        0.3,
        0.5,
    ));
    c.solver.end_time_s = 1.0;
    let (summary, rec) = run(&c, 100.0);
    let through: Vec<_> = rec
        .events
        .iter()
        .filter(|e| e.kind == EventName::LineThroughPanel)
        .collect();
    println!(
        "line through a panel: {through:?}; time {} s from {:?} s, depth {:?} m",
        summary.time_through_panel_s,
        summary.first_through_panel_time_s,
        summary.max_through_panel_depth_m
    );
    assert_eq!(
        through.len(),
        1,
        "one report, when it starts:\n{}",
        event_log(&rec)
    );
    assert!(
        through[0].detail.contains("element 2") && through[0].detail.contains("0.300000 m"),
        "{}",
        through[0].detail
    );
    let first = summary.first_through_panel_time_s.expect("reported");
    assert!(first > 0.0 && first < 0.1, "first found at {first} s");
    assert!(
        (summary.time_through_panel_s - 1.0).abs() < 1e-12,
        "time through {} s, the whole run (1 s) from its first step",
        summary.time_through_panel_s
    );
    let depth = summary.max_through_panel_depth_m.expect("depth");
    assert!(
        (depth - 0.3).abs() < 1e-9,
        "depth {depth} m, geometry 0.3 m"
    );
}
