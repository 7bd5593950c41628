//! Discrete features: everything that changes the run at an event or
//! between steps, one file per feature behind one trait, [`Feature`].
//!
//! A feature
//! - *schedules* its events for the current discrete state
//!   ([`Feature::schedule`], appending [`EventKind`]s),
//! - gives each event function's value and the direction of the sign
//!   change that fires it ([`Feature::value`], [`Feature::direction`]),
//! - *applies* a fired event to the state vector, the mode, the summary
//!   tracker and the observer ([`Feature::apply`]),
//! - and may act at every point the run reaches ([`Feature::at_point`],
//!   measurements) and after it ([`Feature::after_point`], changes such as
//!   committing the contacts' solved state).
//!
//! Features hold only parameters (they are built once per configuration and
//! shared by every run, [`FeatureSet::for_params`]); a run's discrete state
//! lives in plain sets in [`crate::model::Mode`], so a checkpoint stores it
//! as it is. The run loop (`sim::run`) and the event plumbing of the model
//! (`TetherOde::rebuild_events`, `event_value`, `event_direction`) are
//! generic loops over the [`FeatureSet`]; adding a feature is adding a file
//! here and registering it in [`FeatureSet::for_params`] (and, as the
//! checkpoints store event identities, its variants of [`EventKind`]).
//!
//! # Order
//! The integrator reports simultaneous roots in the order of the event
//! list, so the features are registered in the order their events have
//! always had: separation, bead release, reel, snatch, ground, marks,
//! severance, retrieval, edge contacts, faces.
//!
//! | feature | file | events |
//! |---|---|---|
//! | separation of the bodies | [`separation`] | `Separation` |
//! | pop-out bead release | [`bead_release`] | `Release` |
//! | reel lock, stall and restart | [`reel`] | `LineFullyOut`, `ReelStall`, `ReelRestart` |
//! | snatch detection | [`snatch`] | `Snatch` |
//! | ground impact | [`ground`] | `Ground` |
//! | applied-force switching times | [`marks`] | `Mark` |
//! | severance | [`severance`] | `SeverTime`, `SeverLoad`, `SeverProximity` |
//! | retrieval and bead absorption | [`retrieval`] | `RetrievalStart`, `RetrievalStop`, `Absorb` |
//! | edge contacts | [`edge_contacts`] | `EdgeCross`, `ContactRelease` |
//! | faces and rims | [`faces`] | `FacePlane`, `FaceImpact`, `RimImpact` |

use std::sync::Arc;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::integrator::{Direction, StepOutcome};
use crate::model::{EventKind, Method, Params, TetherOde};
use crate::output::{Observer, Sample};
use crate::summary::Tracker;

pub(crate) mod bead_release;
pub(crate) mod edge_contacts;
pub(crate) mod faces;
pub(crate) mod ground;
pub(crate) mod marks;
pub(crate) mod reel;
pub(crate) mod retrieval;
pub(crate) mod separation;
pub(crate) mod severance;
pub(crate) mod snatch;

/// One discrete feature of the model (see the [module documentation](self)).
///
/// Every method but [`Feature::schedule`], [`Feature::owns`],
/// [`Feature::value`] and [`Feature::apply`] has a default that does
/// nothing.
pub(crate) trait Feature: std::fmt::Debug + Send + Sync {
    /// Appends the events this feature watches in the discrete state of
    /// `ode` to `events`.
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>);

    /// Whether `kind` is one of this feature's events.
    fn owns(&self, kind: EventKind) -> bool;

    /// The value of the event function of `kind` at (t, y); the event fires
    /// where it changes sign in [`Feature::direction`].
    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, t: f64, y: &[f64]) -> f64;

    /// The direction of the sign change that fires `kind`.
    fn direction(&self, _kind: EventKind) -> Direction {
        Direction::Rising
    }

    /// Applies the event `kind`, fired at `t`, to the state `run.ybuf`, the
    /// mode of `ode`, the summary tracker and the observer.
    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    );

    /// Sets this feature's part of the initial discrete state from the
    /// initial state `y0`.
    fn start(&self, _ode: &mut TetherOde<'_>, _y0: &[f64]) {}

    /// Adds the events due at t = 0 (before the first step) to `due`; may
    /// skip past ones that need no action.
    fn due_at_start(&self, _ode: &mut TetherOde<'_>, _due: &mut Vec<EventKind>) {}

    /// Measures the point the run just reached (`run.ybuf` at `t`; the
    /// previous point was at `run.last_point_s`), before it is observed.
    fn at_point(
        &self,
        _ode: &TetherOde<'_>,
        _run: &mut RunState,
        _t: f64,
        _obs: &mut dyn Observer,
    ) {
    }

    /// Acts after the point `run.ybuf` at `t` has been observed and sampled
    /// (`outcome`: how the step ended). Returns whether the discrete state
    /// or the state vector changed: the run then rebuilds the event list
    /// and, unless the step ended in an event (applied next), restarts the
    /// integrator there without asking the later features.
    fn after_point(
        &self,
        _ode: &mut TetherOde<'_>,
        _run: &mut RunState,
        _outcome: StepOutcome,
        _t: f64,
        _obs: &mut dyn Observer,
    ) -> bool {
        false
    }

    /// Where this feature acts after a point, relative to the others
    /// (ascending; ties in registration order).
    fn after_point_rank(&self) -> u8 {
        0
    }

    /// Whether the run is over in the discrete state of `ode`.
    fn ends_run(&self, _ode: &TetherOde<'_>) -> bool {
        false
    }

    /// Whether this feature's events may fire together with another event
    /// at one time: after an event the run applies every such event whose
    /// function also changed sign over the step (the restart after the
    /// first would forget the others).
    fn coincident(&self) -> bool {
        false
    }
}

/// The features active for one configuration, in event-list order (built
/// once, shared by every run).
#[derive(Debug, Clone, Default)]
pub(crate) struct FeatureSet {
    list: Vec<Arc<dyn Feature>>,
    /// Indices into `list` in the order they act after a point.
    after_point: Vec<usize>,
    any_coincident: bool,
}

impl FeatureSet {
    /// The features of the parameters `p` (whose `features` field is not
    /// read).
    pub(crate) fn for_params(p: &Params) -> Self {
        let mut set = FeatureSet::default();
        set.add(separation::Separation);
        if p.method == Method::PopOut {
            set.add(bead_release::BeadRelease);
        }
        set.add(reel::ReelLock);
        set.add(snatch::Snatch);
        if p.config.environment.ground && p.forces.ground_contact.is_none() {
            set.add(ground::Ground);
        }
        // Switching times: the applied forces' and a prescribed path's
        // acceleration jumps (empty without either).
        if !p.space.marks.is_empty() {
            set.add(marks::Marks);
        }
        // The space features are watched only while any space feature is on.
        if p.space.active {
            if p.space.severance.is_some() {
                set.add(severance::Severance);
            }
            if p.space.retrieval.is_some() {
                set.add(retrieval::Retrieval);
            }
            if !p.space.quads.is_empty() {
                set.add(edge_contacts::EdgeContacts);
                set.add(faces::Faces);
            }
        }
        set
    }

    /// Registers a feature (after those already there).
    fn add(&mut self, f: impl Feature + 'static) {
        let rank = f.after_point_rank();
        self.any_coincident |= f.coincident();
        self.list.push(Arc::new(f));
        let at = self
            .after_point
            .partition_point(|&i| self.list[i].after_point_rank() <= rank);
        self.after_point.insert(at, self.list.len() - 1);
    }

    /// The features, in event-list order.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &dyn Feature> {
        self.list.iter().map(|f| &**f)
    }

    /// Feature number `i`.
    pub(crate) fn get(&self, i: usize) -> &dyn Feature {
        &*self.list[i]
    }

    /// The index of the feature that owns `kind`.
    pub(crate) fn owner(&self, kind: EventKind) -> usize {
        self.list
            .iter()
            .position(|f| f.owns(kind))
            .unwrap_or_else(|| panic!("no feature owns event {kind:?}"))
    }

    /// The features in the order they act after a point.
    pub(crate) fn after_point_order(&self) -> impl Iterator<Item = &dyn Feature> {
        self.after_point.iter().map(|&i| &*self.list[i])
    }

    /// Whether any feature's events may coincide ([`Feature::coincident`]).
    pub(crate) fn any_coincident(&self) -> bool {
        self.any_coincident
    }

    /// Applies event `kind` at `t` (see [`Feature::apply`]); returns
    /// whether the run is over.
    pub(crate) fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) -> bool {
        self.get(self.owner(kind)).apply(ode, run, kind, t, obs);
        self.ends_run(ode)
    }

    /// Whether any feature ends the run in the discrete state of `ode`.
    pub(crate) fn ends_run(&self, ode: &TetherOde<'_>) -> bool {
        self.iter().any(|f| f.ends_run(ode))
    }
}

/// Per-run bookkeeping of the driver (`sim`), and the state the features
/// act on: the state vector at the current point, the summary tracker, the
/// end bodies' impacts.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct RunState {
    pub(crate) tracker: Tracker,
    pub(crate) sample: Sample,
    /// The state at the current point (events are applied to it).
    pub(crate) ybuf: Vec<f64>,
    /// The state at an output time (dense output), kept apart from `ybuf`.
    pub(crate) sbuf: Vec<f64>,
    pub(crate) dbuf: Vec<f64>,
    pub(crate) next_sample: u64,
    pub(crate) dt_out: Option<f64>,
    /// Impact time and point of the lead and the follower.
    pub(crate) impacts: [Option<(f64, Vector3<f64>)>; 2],
    /// The state at the start of the step that ended in an event.
    pub(crate) pbuf: Vec<f64>,
    /// Time of the last point observed, s.
    pub(crate) last_point_s: f64,
    /// Whether a piece of the line passed through a panel at the last point.
    pub(crate) through_panel: bool,
}
