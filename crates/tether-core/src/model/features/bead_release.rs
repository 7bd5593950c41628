//! Pop-out bead release (thesis §3: the beads leave the reel one by one,
//! from the follower side).
//!
//! The exit element (from the lead to the first airborne bead) grows as line
//! pays out. Event `Release(j)`: the exit element's unstretched length
//! s − (line beyond bead m) reaches the rest length of element j plus the
//! shortest exit length (`solver.exit_min_length_fraction` of an interior
//! element), rising; bead j then leaves the lead
//! ([`release_bead`]: at its place along the exit
//! element, with the velocity interpolated there), and contacts on the exit
//! element beyond it move onto the new element. Watched while the bodies
//! are apart, beads remain on the reel and the reel is not locked.

use super::Feature;
use super::RunState;
use crate::model::{node_name, pos, set_pos, set_vel, vel, EventKind, Method, Params, TetherOde};
use crate::output::{Event, EventName, Observer};
use crate::reel::ReelMode;

/// Pop-out: the next bead leaves the reel.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BeadRelease;

impl Feature for BeadRelease {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        let n = ode.p.chain.elements;
        if !ode.mode.joined
            && ode.p.method == Method::PopOut
            && ode.mode.released < n - 1
            && ode.mode.reel != ReelMode::Locked
        {
            events.push(EventKind::Release(n - 1 - ode.mode.released));
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(kind, EventKind::Release(_))
    }

    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, _t: f64, y: &[f64]) -> f64 {
        let EventKind::Release(j) = kind else {
            unreachable!("not a release: {kind:?}")
        };
        let p = ode.p;
        let (s, _) = ode.line_out_at(y);
        let m = ode.first_airborne();
        let exit = s - p.chain.suffix_length_m[m];
        exit - (p.chain.rest_length_m[j] + p.exit_min_length_m)
    }

    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let EventKind::Release(j) = kind else {
            unreachable!("not a release: {kind:?}")
        };
        let p = ode.p;
        release_bead(p, &mut run.ybuf, j);
        ode.mode.released += 1;
        if !ode.mode.space.contacts.is_empty() {
            ode.split_exit_contacts(j);
        }
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::BeadRelease,
            detail: node_name(j, p.chain.elements),
        });
    }
}

/// Releases bead `j` (pop-out), whose node m = j + 1 is the last released
/// node: sets the bead's position and velocity in `y` as described in the
/// module documentation of `deployment`: on the exit element's chord
/// where the new exit element ends, with the velocity interpolated there plus
/// the pay-out rate along the chord for the line it leaves behind.
pub fn release_bead(p: &Params, y: &mut [f64], j: usize) {
    let m = j + 1;
    let r = p.reel_index();
    let s = y[r];
    let rate = y[r + 1];
    let exit_rest = s - p.chain.suffix_length_m[m];
    let new_exit_rest = exit_rest - p.chain.rest_length_m[j];
    let p0 = pos(y, 0);
    let v0 = vel(y, 0);
    let pm = pos(y, m);
    let vm = vel(y, m);
    let delta = pm - p0;
    let d = delta.norm();
    if exit_rest <= 0.0 || d == 0.0 {
        set_pos(y, j, &p0);
        set_vel(y, j, &v0);
        return;
    }
    let f = (new_exit_rest / exit_rest).clamp(0.0, 1.0);
    let u = delta / d;
    let pb = p0 + delta * f;
    let v_lin = v0 + (vm - v0) * f;
    let vb = v_lin + u * ((1.0 - f) * rate);
    set_pos(y, j, &pb);
    set_vel(y, j, &vb);
}
