//! Severance: the tether is cut (`[severance]`; the collision Note's
//! severed-tether case).
//!
//! Events, watched once the bodies are apart and until the cut:
//! - `SeverTime`: g = t − t_cut rising (a set time; at 0, applied before
//!   the first step);
//! - `SeverLoad`: the largest tension among the watched elements (the set
//!   element, or every element in the air) reaches the breaking load,
//!   g = max T − T_break rising. An element carrying contacts is solved
//!   with its contacts (its largest piece tension).
//!
//! - `SeverProximity`: a piece of the line in the air comes within
//!   `severance.proximity` of a quad, g = proximity − the smallest gap
//!   ([`segment_quad_gap_m`](crate::contact::segment_quad_gap_m)) rising;
//!   watched until a cut is triggered.
//!
//! The first edge contact (with `severance.on_contact`) or the proximity
//! event triggers a cut of the set element after the cutter's delay
//! (`severance.delay`): at once for no delay, else `SeverTime` fires at the
//! trigger time plus the delay (`SpaceMode::sever_pending`) unless the set
//! time comes first.
//!
//! The cut element (the set one, or the most loaded element in the air)
//! carries no force from then on (`SpaceMode::cut`); its contacts are
//! released. The time goes to the summary (`severance_time_s`).

use nalgebra::Vector3;

use super::Feature;
use super::RunState;
use crate::contact::wrap::MAX_CONTACTS_PER_ELEMENT;
use crate::forces::edge_contact::solve_element;
use crate::model::space::ContactTrial;
use crate::model::{EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};

/// The tether is cut at a time or at a breaking load.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Severance;

impl Feature for Severance {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        if ode.mode.joined || ode.mode.space.severed {
            return;
        }
        if let Some(sv) = &ode.p.space.severance {
            if sv.time_s.is_some() || ode.mode.space.sever_pending.is_some() {
                events.push(EventKind::SeverTime);
            }
            if sv.breaking_load_n.is_some() {
                events.push(EventKind::SeverLoad);
            }
            if sv.proximity_m.is_some()
                && ode.mode.space.sever_pending.is_none()
                && !ode.p.space.quads.is_empty()
            {
                events.push(EventKind::SeverProximity);
            }
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(
            kind,
            EventKind::SeverTime | EventKind::SeverLoad | EventKind::SeverProximity
        )
    }

    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, t: f64, y: &[f64]) -> f64 {
        let sv = ode.p.space.severance;
        match kind {
            EventKind::SeverTime => t - ode.cut_time_s(),
            EventKind::SeverLoad => {
                ode.watched_tension(y) - sv.and_then(|s| s.breaking_load_n).unwrap_or(f64::INFINITY)
            }
            EventKind::SeverProximity => {
                sv.and_then(|s| s.proximity_m).unwrap_or(f64::NEG_INFINITY)
                    - ode.line_structure_gap(y).0
            }
            _ => unreachable!("not a severance event: {kind:?}"),
        }
    }

    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let sv = ode
            .p
            .space
            .severance
            .expect("severance event without severance");
        if kind == EventKind::SeverProximity {
            let (_, q) = ode.line_structure_gap(&run.ybuf);
            let why = format!(
                "proximity (the line within {} m of {} at {t:.6} s)",
                sv.proximity_m.unwrap_or(0.0),
                ode.p.space.quad_name(q)
            );
            run.trigger_severance(ode, t, why, obs);
            return;
        }
        let e = match sv.element {
            Some(e) => e - 1,
            None => {
                // The most loaded element in the air.
                let (mut best, mut at) = (f64::NEG_INFINITY, 0);
                for (i, &tt) in ode.tensions().iter().enumerate() {
                    if ode.element_in_air(i) && tt > best {
                        best = tt;
                        at = i;
                    }
                }
                at
            }
        };
        let pending = ode.mode.space.sever_pending.take();
        let why = match (kind, pending) {
            (EventKind::SeverTime, Some((at, why))) if sv.time_s.is_none_or(|ts| at <= ts) => {
                format!("element {} cut {} s after {why}", e + 1, sv.delay_s)
            }
            (EventKind::SeverTime, _) => format!("element {} cut at the set time", e + 1),
            _ => format!("element {} broke at the breaking load", e + 1),
        };
        run.sever(ode, e, t, why, obs);
    }

    /// A cut at time 0 happens before the first step.
    fn due_at_start(&self, ode: &mut TetherOde<'_>, due: &mut Vec<EventKind>) {
        if ode
            .p
            .space
            .severance
            .is_some_and(|s| s.time_s.is_some_and(|t| t <= 0.0))
        {
            due.push(EventKind::SeverTime);
        }
    }
}

impl RunState {
    /// Cuts element `e` (global index) at `t`: it carries no force from
    /// then on and its contacts are released; reports `detail`.
    pub(crate) fn sever(
        &mut self,
        ode: &mut TetherOde<'_>,
        e: usize,
        t: f64,
        detail: String,
        obs: &mut dyn Observer,
    ) {
        ode.mode.space.cut[e] = true;
        ode.mode.space.severed = true;
        ode.mode.space.sever_pending = None;
        self.tracker.s.severance_time_s = Some(t);
        let on: Vec<usize> = ode
            .mode
            .space
            .contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.element == e)
            .map(|(i, _)| i)
            .collect();
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::Severance,
            detail,
        });
        if !on.is_empty() {
            self.release_contacts(ode, &on, t, "its element was cut", obs);
        }
    }

    /// A contact or proximity trigger at `t` (`why` says which): the set
    /// element is cut now, or after the cutter's delay (`severance.delay`,
    /// then the cut is the `SeverTime` event). Only the first trigger
    /// counts.
    pub(crate) fn trigger_severance(
        &mut self,
        ode: &mut TetherOde<'_>,
        t: f64,
        why: String,
        obs: &mut dyn Observer,
    ) {
        let Some(sv) = ode.p.space.severance else {
            return;
        };
        let Some(element) = sv.element else {
            return;
        };
        if ode.mode.joined || ode.mode.space.severed || ode.mode.space.sever_pending.is_some() {
            return;
        }
        if sv.delay_s > 0.0 {
            ode.mode.space.sever_pending = Some((t + sv.delay_s, why));
        } else {
            self.sever(
                ode,
                element - 1,
                t,
                format!("element {element} cut at {why}"),
                obs,
            );
        }
    }
}

impl TetherOde<'_> {
    /// When the set cut happens, s: the set time or a triggered cut's, the
    /// earlier (infinite without either).
    fn cut_time_s(&self) -> f64 {
        let set = self
            .p
            .space
            .severance
            .and_then(|s| s.time_s)
            .unwrap_or(f64::INFINITY);
        self.mode
            .space
            .sever_pending
            .as_ref()
            .map_or(set, |(at, _)| set.min(*at))
    }

    /// The smallest gap between a piece of the line in the air (an uncut
    /// element, node to node) and a quad, m
    /// ([`segment_quad_gap_m`](crate::contact::segment_quad_gap_m)), and
    /// that quad.
    pub(crate) fn line_structure_gap(&self, y: &[f64]) -> (f64, usize) {
        let mut best = (f64::INFINITY, 0);
        for e in 0..self.p.chain.elements {
            if !self.element_in_air(e) || self.mode.space.cut[e] {
                continue;
            }
            let (a, b) = self.element_nodes(e);
            let (a, b) = (crate::model::pos(y, a), crate::model::pos(y, b));
            for (k, q) in self.p.space.quads.iter().enumerate() {
                let g = crate::contact::segment_quad_gap_m(q, &a, &b);
                if g < best.0 {
                    best = (g, k);
                }
            }
        }
        best
    }

    /// The largest tension among the elements the severance watches, N.
    fn watched_tension(&self, y: &[f64]) -> f64 {
        let Some(sv) = &self.p.space.severance else {
            return 0.0;
        };
        let (s, rate) = self.line_out_at(y);
        let bead_mass = self.bead_mass_at(s);
        let mut best = 0.0f64;
        for e in 0..self.p.chain.elements {
            if !self.element_in_air(e) || self.mode.space.cut[e] {
                continue;
            }
            if sv.element.is_some_and(|x| x - 1 != e) {
                continue;
            }
            let Some(spec) = self.global_spec(e, s, rate) else {
                continue;
            };
            let t = if self.mode.space.contacts.iter().any(|c| c.element == e) {
                let (kk, cc) = self.stiffness_and_damping(&spec, bead_mass);
                let start = self
                    .mode
                    .space
                    .contacts
                    .iter()
                    .position(|c| c.element == e)
                    .unwrap();
                let end = start
                    + self.mode.space.contacts[start..]
                        .iter()
                        .take_while(|c| c.element == e)
                        .count();
                let mut tp = [0.0; MAX_CONTACTS_PER_ELEMENT + 1];
                let mut pts = [Vector3::zeros(); MAX_CONTACTS_PER_ELEMENT + 2];
                let mut trials = vec![ContactTrial::default(); end - start];
                let el = self.contact_element(y, &spec, (kk, cc), s);
                let m = solve_element(
                    &self.p.space.quads,
                    &self.mode.space.contacts[start..end],
                    &el,
                    &mut tp,
                    &mut pts,
                    &mut trials,
                );
                tp[..=m].iter().cloned().fold(0.0, f64::max)
            } else {
                self.element_tension(y, &spec, bead_mass).0
            };
            best = best.max(t);
        }
        best
    }
}
