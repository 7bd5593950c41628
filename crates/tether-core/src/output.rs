//! What a run reports while it goes: samples at the output rate, events and
//! accepted steps, delivered to an [`Observer`]. The library does no I/O: a
//! caller that wants files writes them from an observer.

use serde::{Deserialize, Serialize};

/// Position, velocity and acceleration of an end body (SI).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BodyState {
    /// Position, m.
    pub position_m: [f64; 3],
    /// Velocity, m/s.
    pub velocity_m_s: [f64; 3],
    /// Acceleration, m/s².
    pub acceleration_m_s2: [f64; 3],
}

/// The state of the system at one output time, taken from the dense output.
///
/// One `Sample` is reused by the driver for every output time (no allocation
/// per sample); an observer copies what it keeps.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    /// Time, s.
    pub time_s: f64,
    /// Lead body.
    pub lead: BodyState,
    /// Follower body.
    pub follower: BodyState,
    /// Line out s, m.
    pub line_out_m: f64,
    /// Line-out rate s', m/s.
    pub line_out_rate_m_s: f64,
    /// Reel resistance (law + friction) acting now, N (0 when the reel is
    /// locked or stalled).
    pub reel_resistance_n: f64,
    /// Tension of every element, N, indexed along the full chain from the
    /// lead (element 0 is the exit element); 0 for elements not yet in the air.
    pub tension_n: Vec<f64>,
    /// Position of every bead 1..n−1, m (`bead_position_m[j-1]` is bead j);
    /// NaN for a bead not yet released.
    pub bead_position_m: Vec<[f64; 3]>,
    /// Velocity of every bead, m/s, laid out like `bead_position_m`.
    pub bead_velocity_m_s: Vec<[f64; 3]>,
    /// Acceleration of every bead, m/s², laid out like `bead_position_m`
    /// (NaN for a bead not yet released). Node states: empty unless the
    /// observer asks for them ([`Observer::wants_node_states`]).
    #[serde(default)]
    pub bead_acceleration_m_s2: Vec<[f64; 3]>,
    /// Air drag on every node, N: n + 1 triples, node 0 the lead, node j
    /// bead j, node n the follower; the line drag of the elements meeting
    /// there, plus the body drag on the two end bodies (definition in
    /// `model::diagnostics`); NaN for a bead not yet released, 0 in vacuum.
    /// A node state (empty unless asked for).
    #[serde(default)]
    pub node_drag_n: Vec<[f64; 3]>,
    /// Engineering strain (d − l)/l of every element against its current
    /// rest length l, indexed like `tension_n` (negative when slack); NaN
    /// for an element not in the air or cut. A node state (empty unless
    /// asked for).
    #[serde(default)]
    pub strain: Vec<f64>,
    /// Strain rate dε/dt of every element, 1/s, laid out like `strain`. A
    /// node state (empty unless asked for).
    #[serde(default)]
    pub strain_rate_1_s: Vec<f64>,
    /// Largest element tension, N.
    pub max_tension_n: f64,
    /// Index of the element carrying it.
    pub max_tension_element: usize,
    /// Tension of the element attached to the lead (the exit element), N.
    pub tension_lead_end_n: f64,
    /// Tension of the element attached to the follower, N (the exit element
    /// while no bead is released).
    pub tension_follower_end_n: f64,
    /// Contacts of the tether with the structure's edges at this time (empty
    /// without a structure).
    pub contacts: Vec<ContactSample>,
    /// Sum of the magnitudes of the contact forces, N (0 without contact).
    pub contact_force_n: f64,
    /// The lead's rotation, when it is a rigid body.
    #[serde(default)]
    pub lead_rotation: Option<RotationSample>,
    /// The follower's rotation, when it is a rigid body.
    #[serde(default)]
    pub follower_rotation: Option<RotationSample>,
    /// The electrodynamic tether's circuit, when `[electrodynamic]` is on.
    #[serde(default)]
    pub electrodynamic: Option<CircuitSample>,
}

/// The electrodynamic tether's circuit at one output time
/// ([`crate::forces::electrodynamic`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CircuitSample {
    /// The motional EMF Σ (v_rel × B)·ℓ along the line, V.
    pub emf_v: f64,
    /// The current, A (lead → follower).
    pub current_a: f64,
    /// Ohmic power I² R in the circuit, W (0 with a given current).
    pub ohmic_power_w: f64,
    /// Power into the plasma contacts, W (0 with a given current).
    pub contact_power_w: f64,
    /// The drag power I · EMF = −Σ F·v_rel, W.
    pub drag_power_w: f64,
}

/// The rotational state of a rigid end body at one output time (see
/// [`crate::rigid`] for the axes and the attitude convention).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RotationSample {
    /// Attitude, the unit quaternion `(w, x, y, z)` body → world.
    pub attitude: [f64; 4],
    /// Yaw ψ, pitch θ, roll φ, rad (`R = R_z(ψ) R_y(−θ) R_x(φ)`).
    pub yaw_pitch_roll_rad: [f64; 3],
    /// Angular velocity in body axes, rad/s.
    pub angular_velocity_rad_s: [f64; 3],
    /// Position of the centre of mass, m (the body's node is its
    /// attachment point).
    pub centre_of_mass_m: [f64; 3],
    /// Angle of attack α = atan2(−w, u), rad (0 without air speed).
    pub alpha_rad: f64,
    /// Sideslip β = atan2(−v, √(u² + w²)), rad.
    pub beta_rad: f64,
    /// Total angle of attack, rad ∈ [0, π].
    pub total_alpha_rad: f64,
    /// Aerodynamic moment about the centre of mass, body axes, N·m (0
    /// without aerodynamic tables).
    pub aero_moment_n_m: [f64; 3],
}

/// One active edge contact in a [`Sample`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactSample {
    /// Contact number (1, 2, … in the order they were made; a contact that
    /// slides past a bead keeps its number).
    pub id: usize,
    /// Quad index (0-based, scenario order).
    pub quad: usize,
    /// Edge of the quad, 0..4 (edge i runs from corner i to corner i + 1).
    pub edge: usize,
    /// Element carrying it, 1-based from the lead.
    pub element: usize,
    /// Contact point, m.
    pub point_m: [f64; 3],
    /// Force of the tether on the structure there, N (eq. 16).
    pub force_n: [f64; 3],
    /// Whether it is sliding along the edge (side force at the friction limit).
    pub sliding: bool,
}

/// Kinds of reported event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventName {
    /// The bodies separate.
    Separation,
    /// A bead leaves the reel (pop-out).
    BeadRelease,
    /// All line is out; the reel locks.
    LineFullyOut,
    /// The reel stops turning.
    ReelStall,
    /// A stalled reel turns again.
    ReelRestart,
    /// Snatch: the lead–follower distance peaks after full deployment.
    Snatch,
    /// A body or bead reaches the ground.
    GroundImpact,
    /// The tether came into contact with a quad edge.
    ContactMade,
    /// A contact slid past a bead onto the neighbouring element.
    ContactSlidPastBead,
    /// A contact was released (the tether swung back or slid off the edge).
    ContactReleased,
    /// A node hit a quad's face and rebounded.
    FaceImpact,
    /// The tether was cut.
    Severance,
    /// Retrieval started.
    RetrievalStart,
    /// Retrieval stopped (line in to its stop length).
    RetrievalStop,
    /// A bead reached the reel and was absorbed (retrieval).
    BeadAbsorbed,
    /// A contact slid to a corner of its quad and went on along the edge
    /// that meets it there (the line still wraps the quad).
    ContactTurnedCorner,
    /// A piece of the line was found passing through a panel at the end of
    /// a step (a crossing the contact model missed; it should not happen):
    /// reported once when it starts, with the element, quad and depth.
    LineThroughPanel,
    /// A snatch transient is over (the first minimum of the lead–follower
    /// distance after its snatch, or an end body down, or the line cut): its
    /// load, in words, e.g. "8993.4 N at 5.737945 s in element 0 (snatch 1
    /// at 5.754319 s)" (element 0 at the lead; definition in
    /// [`crate::summary`]).
    SnatchLoad,
    /// The line became entangled with the structure (wrapped one edge past
    /// the threshold, or touching two edges that share no corner): the
    /// reason, the edges and the wrap.
    Entangled,
}

impl EventName {
    /// The kebab-case name used in files.
    pub fn as_str(&self) -> &'static str {
        match self {
            EventName::Separation => "separation",
            EventName::BeadRelease => "bead-release",
            EventName::LineFullyOut => "line-fully-out",
            EventName::ReelStall => "reel-stall",
            EventName::ReelRestart => "reel-restart",
            EventName::Snatch => "snatch",
            EventName::GroundImpact => "ground-impact",
            EventName::ContactMade => "contact-made",
            EventName::ContactSlidPastBead => "contact-slid-past-bead",
            EventName::ContactReleased => "contact-released",
            EventName::FaceImpact => "face-impact",
            EventName::Severance => "severance",
            EventName::RetrievalStart => "retrieval-start",
            EventName::RetrievalStop => "retrieval-stop",
            EventName::BeadAbsorbed => "bead-absorbed",
            EventName::ContactTurnedCorner => "contact-turned-corner",
            EventName::LineThroughPanel => "line-through-panel",
            EventName::SnatchLoad => "snatch-load",
            EventName::Entangled => "entangled",
        }
    }
}

/// A discrete event of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time, s, located on the dense output.
    pub time_s: f64,
    /// What happened.
    pub kind: EventName,
    /// Which node or element, in words (e.g. "bead 99", "lead").
    pub detail: String,
}

/// Facts about a run, given to [`Observer::on_start`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Number of beads n−1.
    pub beads: usize,
    /// Number of elements n.
    pub elements: usize,
    /// Simulated end time, s.
    pub end_time_s: f64,
}

/// Receives a run's output as it is produced. Every method has an empty
/// default, so an observer implements only what it needs.
pub trait Observer {
    /// Called once before the first sample.
    fn on_start(&mut self, _info: &RunInfo) {}
    /// Called at each output time, in increasing time order.
    fn on_sample(&mut self, _sample: &Sample) {}
    /// Called at each event, after the samples up to its time.
    fn on_event(&mut self, _event: &Event) {}
    /// Called after each accepted step from `t0_s` to `t1_s`.
    fn on_step(&mut self, _t0_s: f64, _t1_s: f64) {}
    /// Asked after each accepted step (after [`Observer::on_step`]) whether
    /// the run should stop there (default: never). Returning true ends
    /// [`Run::step_to`](crate::sim::Run::step_to) (and so
    /// [`Simulation::run`](crate::Simulation::run)) with
    /// [`RunError::Stopped`](crate::sim::RunError::Stopped) at that step:
    /// the caller's door for a Ctrl-C or a cancel button (the engine does
    /// no signal handling itself). Keep it cheap: it runs every step.
    fn should_stop(&mut self) -> bool {
        false
    }
    /// Whether the samples should carry the node states (default: no):
    /// [`Sample::bead_acceleration_m_s2`], [`Sample::node_drag_n`],
    /// [`Sample::strain`] and [`Sample::strain_rate_1_s`]. Asked at every
    /// output time; without them those vectors are empty and the samples
    /// cost what they did before. They do not change the run.
    fn wants_node_states(&self) -> bool {
        false
    }
}

/// A borrowed observer observes for its owner (so a caller can keep its
/// observer and lend it to a [`Run`](crate::sim::Run)).
impl<T: Observer + ?Sized> Observer for &mut T {
    fn on_start(&mut self, info: &RunInfo) {
        (**self).on_start(info)
    }
    fn on_sample(&mut self, sample: &Sample) {
        (**self).on_sample(sample)
    }
    fn on_event(&mut self, event: &Event) {
        (**self).on_event(event)
    }
    fn on_step(&mut self, t0_s: f64, t1_s: f64) {
        (**self).on_step(t0_s, t1_s)
    }
    fn should_stop(&mut self) -> bool {
        (**self).should_stop()
    }
    fn wants_node_states(&self) -> bool {
        (**self).wants_node_states()
    }
}

/// An observer that keeps nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoOutput;

impl Observer for NoOutput {}

/// An observer that records every sample and event into arrays.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Recorder {
    /// Output times, s.
    pub time_s: Vec<f64>,
    /// Lead states, one per output time.
    pub lead: Vec<BodyState>,
    /// Follower states, one per output time.
    pub follower: Vec<BodyState>,
    /// Line out, m.
    pub line_out_m: Vec<f64>,
    /// Line-out rate, m/s.
    pub line_out_rate_m_s: Vec<f64>,
    /// Reel resistance, N.
    pub reel_resistance_n: Vec<f64>,
    /// Element tensions, N: `elements` values per output time, row-major.
    pub tension_n: Vec<f64>,
    /// Bead positions, m: `beads` triples per output time, row-major (NaN
    /// before release).
    pub bead_position_m: Vec<[f64; 3]>,
    /// Velocity of every bead, m/s, laid out like `bead_position_m`.
    pub bead_velocity_m_s: Vec<[f64; 3]>,
    /// Bead accelerations, m/s², laid out like `bead_position_m` (only when
    /// [`Recorder::node_states`]; empty otherwise).
    #[serde(default)]
    pub bead_acceleration_m_s2: Vec<[f64; 3]>,
    /// Drag on every node, N: `beads + 2` triples per output time
    /// (lead, beads, follower), row-major (only when
    /// [`Recorder::node_states`]).
    #[serde(default)]
    pub node_drag_n: Vec<[f64; 3]>,
    /// Element strains: `elements` values per output time, row-major (only
    /// when [`Recorder::node_states`]).
    #[serde(default)]
    pub strain: Vec<f64>,
    /// Element strain rates, 1/s, laid out like `strain`.
    #[serde(default)]
    pub strain_rate_1_s: Vec<f64>,
    /// Whether to ask for and record the node states
    /// ([`Observer::wants_node_states`]; default false).
    #[serde(default)]
    pub node_states: bool,
    /// Largest tension at each output time, N.
    pub max_tension_n: Vec<f64>,
    /// Element carrying it.
    pub max_tension_element: Vec<usize>,
    /// Tension at the lead end, N.
    pub tension_lead_end_n: Vec<f64>,
    /// Tension at the follower end, N.
    pub tension_follower_end_n: Vec<f64>,
    /// Sum of contact-force magnitudes per sample, N.
    pub contact_force_n: Vec<f64>,
    /// Every active contact of every sample, with the sample's index.
    pub contacts: Vec<(usize, ContactSample)>,
    /// The lead's rotation per output time (empty unless it is rigid).
    pub lead_rotation: Vec<RotationSample>,
    /// The follower's rotation per output time (empty unless it is rigid).
    pub follower_rotation: Vec<RotationSample>,
    /// The electrodynamic circuit per output time (empty without
    /// `[electrodynamic]`).
    #[serde(default)]
    pub circuit: Vec<CircuitSample>,
    /// Events in time order.
    pub events: Vec<Event>,
    /// Accepted step end times, s.
    pub step_times_s: Vec<f64>,
    /// Number of elements.
    pub elements: usize,
    /// Number of beads.
    pub beads: usize,
}

impl Observer for Recorder {
    fn on_start(&mut self, info: &RunInfo) {
        self.elements = info.elements;
        self.beads = info.beads;
    }
    fn on_sample(&mut self, s: &Sample) {
        self.time_s.push(s.time_s);
        self.lead.push(s.lead);
        self.follower.push(s.follower);
        self.line_out_m.push(s.line_out_m);
        self.line_out_rate_m_s.push(s.line_out_rate_m_s);
        self.reel_resistance_n.push(s.reel_resistance_n);
        self.tension_n.extend_from_slice(&s.tension_n);
        self.bead_position_m.extend_from_slice(&s.bead_position_m);
        self.bead_velocity_m_s
            .extend_from_slice(&s.bead_velocity_m_s);
        if self.node_states {
            self.bead_acceleration_m_s2
                .extend_from_slice(&s.bead_acceleration_m_s2);
            self.node_drag_n.extend_from_slice(&s.node_drag_n);
            self.strain.extend_from_slice(&s.strain);
            self.strain_rate_1_s.extend_from_slice(&s.strain_rate_1_s);
        }
        self.max_tension_n.push(s.max_tension_n);
        self.max_tension_element.push(s.max_tension_element);
        self.tension_lead_end_n.push(s.tension_lead_end_n);
        self.tension_follower_end_n.push(s.tension_follower_end_n);
        let index = self.contact_force_n.len();
        self.contact_force_n.push(s.contact_force_n);
        self.contacts.extend(s.contacts.iter().map(|c| (index, *c)));
        self.lead_rotation.extend(s.lead_rotation);
        self.follower_rotation.extend(s.follower_rotation);
        self.circuit.extend(s.electrodynamic);
    }
    fn on_event(&mut self, e: &Event) {
        self.events.push(e.clone());
    }
    fn on_step(&mut self, _t0: f64, t1: f64) {
        self.step_times_s.push(t1);
    }
    fn wants_node_states(&self) -> bool {
        self.node_states
    }
}

/// Forwards everything to two observers in turn.
pub struct Tee<'a, A: Observer + ?Sized, B: Observer + ?Sized>(pub &'a mut A, pub &'a mut B);

impl<A: Observer + ?Sized, B: Observer + ?Sized> Observer for Tee<'_, A, B> {
    fn on_start(&mut self, info: &RunInfo) {
        self.0.on_start(info);
        self.1.on_start(info);
    }
    fn on_sample(&mut self, s: &Sample) {
        self.0.on_sample(s);
        self.1.on_sample(s);
    }
    fn on_event(&mut self, e: &Event) {
        self.0.on_event(e);
        self.1.on_event(e);
    }
    fn on_step(&mut self, t0: f64, t1: f64) {
        self.0.on_step(t0, t1);
        self.1.on_step(t0, t1);
    }
    /// Stops when either asks to.
    fn should_stop(&mut self) -> bool {
        self.0.should_stop() | self.1.should_stop()
    }
    /// When either wants them.
    fn wants_node_states(&self) -> bool {
        self.0.wants_node_states() || self.1.wants_node_states()
    }
}
