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
            if sv.time_s.is_some() {
                events.push(EventKind::SeverTime);
            }
            if sv.breaking_load_n.is_some() {
                events.push(EventKind::SeverLoad);
            }
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(kind, EventKind::SeverTime | EventKind::SeverLoad)
    }

    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, t: f64, y: &[f64]) -> f64 {
        let sv = ode.p.space.severance;
        match kind {
            EventKind::SeverTime => t - sv.and_then(|s| s.time_s).unwrap_or(f64::INFINITY),
            EventKind::SeverLoad => {
                ode.watched_tension(y) - sv.and_then(|s| s.breaking_load_n).unwrap_or(f64::INFINITY)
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
        ode.mode.space.cut[e] = true;
        ode.mode.space.severed = true;
        run.tracker.s.severance_time_s = Some(t);
        let on: Vec<usize> = ode
            .mode
            .space
            .contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.element == e)
            .map(|(i, _)| i)
            .collect();
        let why = if kind == EventKind::SeverTime {
            format!("element {} cut at the set time", e + 1)
        } else {
            format!("element {} broke at the breaking load", e + 1)
        };
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::Severance,
            detail: why,
        });
        if !on.is_empty() {
            run.release_contacts(ode, &on, t, "its element was cut", obs);
        }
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

impl TetherOde<'_> {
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
