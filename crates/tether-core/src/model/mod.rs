//! The equations of motion of the bead chain: the [`OdeSystem`] the
//! integrator advances.
//!
//! # State layout
//! `y = [p_0, v_0, p_1, v_1, …, p_n, v_n, s, s']`: for every node (0 = lead,
//! n = follower) its position (m) and velocity (m/s), then the reel's line out
//! s (m) and rate s' (m/s). Nodes that are not flying (a pop-out bead still on
//! the lead, a node on the ground, a fixed anchor) have zero derivatives.
//!
//! # Right-hand side
//! One right-hand side for every run, O(n) and allocation-free, built from
//! the force models of [`crate::forces`] (the list a configuration switches
//! on is [`Params::forces`]):
//!
//! 1. the fused sweep along the chain (`sweep.rs`): the exit element, then
//!    every released element e (nodes e and e + 1) — its tension, or, when
//!    it carries edge contacts, the contact solver on that element alone;
//!    a cut element carries nothing — and the line forces on its lead-side
//!    node (tension and line drag folded, the electrodynamic halves). In a
//!    uniform field a free bead gets its acceleration F/m + g at once;
//! 2. applied and external forces ([`TetherOde::inputs`]) on the free beads
//!    that had theirs in the sweep, as F/m;
//! 3. the node pass: the end bodies (and, in the orbital frame, every
//!    bead): the field per node, applied and external forces, body drag,
//!    F/m; while the bodies are joined, the rigid motion of everything;
//! 4. the face constraint of the nodes resting on a face;
//! 5. the reel's s'' from the exit element's tension ([`Reel`]; the
//!    resistance overridden by [`RunInputs::reel_resistance_override_n`]
//!    when set).
//!
//! There is no second right-hand side and no whole-run switch: what a model
//! that is off would add is skipped (compiled out in the sweep).

use nalgebra::Vector3;

mod diagnostics;
mod edt;
pub mod rigid_samples;
pub(crate) use diagnostics::NodeStates;
pub(crate) mod features;
pub mod space;
mod stiff;
mod sweep;

use crate::chain::Chain;
use crate::config::{Damping, Deployment, EndMotion, SystemConfig};
use crate::drag_table::DragTable;
use crate::environment::EnvironmentModel;
use crate::forces::applied::AppliedForces;
use crate::forces::edge_contact::{ContactElement, EdgeContacts};
use crate::forces::electrodynamic::{CircuitState, Electrodynamic};
use crate::forces::external::RunInputs;
use crate::forces::face_contact::FaceContacts;
use crate::forces::line_drag::{LineDrag, LineDragCoefficients};
use crate::forces::projectile_drag::BodyDrag;
use crate::forces::tension::Tension;
use crate::forces::ForceModels;
use crate::geometry::ElementGeometry;
use crate::integrator::{Direction, JacobianUnavailable, OdeSystem, WSupport, WUpdate};
use crate::reel::{Reel, ReelMode};
use sweep::{ModelAir, NoAir, Sweep, TableAir};

/// All-out: masses and stiffness use at least this fraction of L as line out,
/// so a run may start with no line out without dividing by zero.
pub const ALL_OUT_LINE_FLOOR_FRACTION: f64 = 1e-3;

/// Which deployment method the model runs (derived from [`Deployment`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Beads released one by one.
    PopOut,
    /// All beads out, scaled with line out.
    AllOut,
    /// Whole line out, no reel.
    FullyDeployed,
}

/// Immutable parameters derived once from a validated [`SystemConfig`].
#[derive(Debug, Clone)]
pub struct Params {
    /// The configuration they come from.
    pub config: SystemConfig,
    /// Discretisation.
    pub chain: Chain,
    /// Reel.
    pub reel: Reel,
    /// Environment.
    pub env: EnvironmentModel,
    /// Deployment method.
    pub method: Method,
    /// Lead drag table (already scaled by its drag ratio).
    pub lead_drag: DragTable,
    /// Follower drag table (already scaled by its drag ratio).
    pub follower_drag: DragTable,
    /// Line drag coefficients.
    pub line_drag: LineDrag,
    /// Shortest exit element (pop-out), m.
    pub exit_min_length_m: f64,
    /// Whether drag is computed at all.
    pub has_air: bool,
    /// Stiffness EA/l of each element at full deployment, N/m.
    pub element_k: Vec<f64>,
    /// Damping coefficient of each element at full deployment, N·s/m.
    pub element_c: Vec<f64>,
    /// Space-tether features (structure, extra forces, severance, retrieval).
    pub space: space::SpaceModel,
    /// Retrieval from a fully deployed line: the line is modelled as pop-out
    /// with every bead released and all line out, so beads can be absorbed.
    pub retrieve_from_full: bool,
    /// The discrete features active for this configuration (their events
    /// and discrete changes: `model::features`).
    pub(crate) features: crate::model::features::FeatureSet,
    /// The force models the configuration switches on.
    pub forces: ForceModels,
    /// The rigid ends (lead, follower); `None`: a point mass. Their
    /// rotational states follow the reel's (see [`crate::rigid`]).
    pub rigid: [Option<crate::rigid::RigidEnd>; 2],
}

/// Kinds of event the model monitors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EventKind {
    /// The bodies separate (time reaches the separation time).
    Separation,
    /// Pop-out: bead `j` leaves the reel.
    Release(usize),
    /// Line out reaches the tether length: the reel locks.
    LineFullyOut,
    /// The reel stops turning (rate falls to zero).
    ReelStall,
    /// A stalled reel starts again (tension exceeds resistance).
    ReelRestart,
    /// Snatch: the first maximum of the lead–follower distance after the line
    /// is fully out.
    Snatch,
    /// Node `i` reaches the ground.
    Ground(usize),
    /// The next switching time of an applied force.
    Mark,
    /// The severance time.
    SeverTime,
    /// A watched element's tension reaches the breaking load.
    SeverLoad,
    /// Retrieval starts.
    RetrievalStart,
    /// Line out falls to the retrieval stop length.
    RetrievalStop,
    /// The exit element shrinks to half the shortest exit length: the
    /// reel absorbs the first airborne bead.
    Absorb,
    /// Piece `piece` of element `element` crosses edge `edge` of quad
    /// `quad` (the triple product changes sign).
    EdgeCross {
        /// Global element index.
        element: usize,
        /// Piece of the element (0 = from its lead-side node).
        piece: usize,
        /// Quad index.
        quad: usize,
        /// Edge index in the quad.
        edge: usize,
    },
    /// The chord over active contact `i` crosses back over its edge.
    ContactRelease(usize),
    /// Node crosses the plane of a quad.
    FacePlane {
        /// Node index.
        node: usize,
        /// Quad index.
        quad: usize,
    },
    /// Node reaches a quad's face (its distance from the plane falls to the
    /// thickness).
    FaceImpact {
        /// Node index.
        node: usize,
        /// Quad index.
        quad: usize,
    },
    /// Node enters a quad's slab through its rim: its projection crosses
    /// an edge's line within the thickness of the plane (the slab depth
    /// rises through 0).
    RimImpact {
        /// Node index.
        node: usize,
        /// Quad index.
        quad: usize,
    },
    /// A piece of the line in the air comes within `severance.proximity`
    /// of a quad (the proximity-triggered severance).
    SeverProximity,
}

/// Discrete state of a run: what changes only at events.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mode {
    /// Before separation: everything moves as one rigid body.
    pub joined: bool,
    /// Pop-out: number of beads released so far (from the follower side).
    pub released: usize,
    /// Reel state.
    pub reel: ReelMode,
    /// Nodes stopped on the ground.
    pub down: Vec<bool>,
    /// After full deployment, until the snatch is found.
    pub snatch_pending: bool,
    /// Contacts, cuts, face sides and the rest of the space state.
    pub space: space::SpaceMode,
}

/// The per-run state of a [`TetherOde`], as a checkpoint stores it.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct OdeSnapshot {
    mode: Mode,
    inputs: RunInputs,
    events: Vec<EventKind>,
    scratch: Scratch,
}

/// Scratch memory of the right-hand side (sized once).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Scratch {
    /// Forces on the nodes that wait for the node pass (the end bodies,
    /// and the beads unless the field is uniform and the bodies apart), N.
    force: Vec<Vector3<f64>>,
    /// Elements handed to the contact solver or cut, by element.
    special: Vec<sweep::Special>,
    /// First airborne node of the last evaluation (tensions of the elements
    /// below it are zero).
    low_element: usize,
    /// Element tensions, N.
    tension: Vec<f64>,
    /// What the last evaluation solved for each contact.
    contacts: Vec<space::ContactTrial>,
    /// Per node: a resting node was pushed into its face (last evaluation).
    pushing: Vec<bool>,
    last_t: f64,
    /// The electrodynamic tether's circuit at the last evaluation
    /// (`model::edt`).
    #[serde(default)]
    ed_state: CircuitState,
}

/// The per-run ODE system: parameters (shared), discrete state and scratch.
#[derive(Debug, Clone)]
pub struct TetherOde<'a> {
    /// Shared parameters.
    pub p: &'a Params,
    /// Discrete state.
    pub mode: Mode,
    /// Inputs a host changes between steps (external forces, reel
    /// resistance); zero / none by default.
    pub inputs: RunInputs,
    events: Vec<EventKind>,
    /// The feature (index in `p.features`) of each event in `events`.
    owners: Vec<usize>,
    scratch: Scratch,
    /// The stiff methods' `W` (scratch; see `stiff.rs`).
    w: stiff::ChainW,
    /// Each element's electrodynamic kernel (current and field) of the
    /// current evaluation (`model::edt`; rebuilt by every evaluation).
    ed_now: Vec<Electrodynamic>,
}

#[inline]
pub(crate) fn pos(y: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(y[6 * i], y[6 * i + 1], y[6 * i + 2])
}

#[inline]
pub(crate) fn vel(y: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(y[6 * i + 3], y[6 * i + 4], y[6 * i + 5])
}

#[inline]
pub(crate) fn set_pos(y: &mut [f64], i: usize, p: &Vector3<f64>) {
    y[6 * i..6 * i + 3].copy_from_slice(p.as_slice());
}

#[inline]
pub(crate) fn set_vel(y: &mut [f64], i: usize, v: &Vector3<f64>) {
    y[6 * i + 3..6 * i + 6].copy_from_slice(v.as_slice());
}

/// Element currently in the air, from node `a` to node `b`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ElementSpec {
    pub a: usize,
    pub b: usize,
    pub rest_m: f64,
    pub rest_rate_m_s: f64,
    /// Length used for stiffness and damping, m.
    pub stiffness_length_m: f64,
}

/// The `k`-th element in the air (k = 0 is the exit element from the lead)
/// in discrete state `mode` with line out `s` (m) and rate `rate` (m/s), or
/// None past the last.
#[inline]
pub(crate) fn element_spec(
    p: &Params,
    mode: &Mode,
    k: usize,
    s: f64,
    rate: f64,
) -> Option<ElementSpec> {
    let n = p.chain.elements;
    let m = p.chain.elements - mode.released;
    let rate = if matches!(mode.reel, ReelMode::Running | ReelMode::Retrieving) {
        rate
    } else {
        0.0
    };
    match p.method {
        Method::PopOut => {
            if k == 0 {
                let rest = (s - p.chain.suffix_length_m[m]).max(0.0);
                Some(ElementSpec {
                    a: 0,
                    b: m,
                    rest_m: rest,
                    rest_rate_m_s: rate,
                    stiffness_length_m: rest.max(p.exit_min_length_m),
                })
            } else {
                let e = m + k - 1;
                (e < n).then(|| ElementSpec {
                    a: e,
                    b: e + 1,
                    rest_m: p.chain.rest_length_m[e],
                    rest_rate_m_s: 0.0,
                    stiffness_length_m: p.chain.rest_length_m[e],
                })
            }
        }
        Method::AllOut => (k < n).then(|| {
            let l = p.config.tether.length_m;
            let full = p.chain.rest_length_m[k];
            ElementSpec {
                a: k,
                b: k + 1,
                rest_m: full * s / l,
                rest_rate_m_s: full * rate / l,
                stiffness_length_m: full * s.max(ALL_OUT_LINE_FLOOR_FRACTION * l) / l,
            }
        }),
        Method::FullyDeployed => (k < n).then(|| ElementSpec {
            a: k,
            b: k + 1,
            rest_m: p.chain.rest_length_m[k],
            rest_rate_m_s: 0.0,
            stiffness_length_m: p.chain.rest_length_m[k],
        }),
    }
}

/// Stiffness, N/m, and damping, N·s/m, of element `spec` with beads of mass
/// `bead_mass` (kg).
#[inline]
pub(crate) fn stiffness_and_damping(p: &Params, spec: &ElementSpec, bead_mass: f64) -> (f64, f64) {
    let t = &p.config.tether;
    let k = t.axial_stiffness_n / spec.stiffness_length_m;
    let c = match t.damping {
        Damping::Ratio { ratio } => 2.0 * ratio * (k * bead_mass).sqrt(),
        Damping::Viscous { coefficient_n_s } => coefficient_n_s / spec.stiffness_length_m,
    };
    (k, c)
}

impl Params {
    /// Derives the parameters of a configuration (validated first).
    pub fn new(config: &SystemConfig) -> Result<Self, crate::error::ConfigError> {
        config.validate()?;
        let t = &config.tether;
        let chain = Chain::new(t.length_m, t.linear_density_kg_m, t.beads);
        let method = match config.deployment {
            Deployment::PopOut => Method::PopOut,
            Deployment::AllOut { .. } => Method::AllOut,
            Deployment::FullyDeployed { .. } if config.space.retrieval.is_some() => Method::PopOut,
            Deployment::FullyDeployed { .. } => Method::FullyDeployed,
        };
        let retrieve_from_full = matches!(config.deployment, Deployment::FullyDeployed { .. })
            && config.space.retrieval.is_some();
        let exit_min_length_m = config.solver.exit_min_length_fraction * chain.interior_length_m;
        let mut space = space::SpaceModel::new(&config.space, chain.elements, exit_min_length_m);
        // A prescribed path's acceleration jumps (velocity tables) stop the
        // integrator as the applied forces' switching times do.
        for body in [&config.lead, &config.follower] {
            if let EndMotion::Path { path } = &body.motion {
                let jumps = path.acceleration_jumps();
                if !jumps.is_empty() {
                    space.marks.extend(jumps);
                    space.marks.sort_by(f64::total_cmp);
                    space.marks.dedup();
                }
            }
        }
        let env = EnvironmentModel::from_config_with_lead(
            &config.environment,
            config.initial.lead_velocity_m_s,
        );
        let has_air = env.has_air();
        let element_k: Vec<f64> = chain
            .rest_length_m
            .iter()
            .map(|l| t.axial_stiffness_n / l)
            .collect();
        let element_c = element_k
            .iter()
            .zip(&chain.rest_length_m)
            .map(|(k, l)| match t.damping {
                Damping::Ratio { ratio } => 2.0 * ratio * (k * chain.bead_mass_kg).sqrt(),
                Damping::Viscous { coefficient_n_s } => coefficient_n_s / l,
            })
            .collect();
        let lead_drag = config
            .lead
            .drag
            .scaled(config.lead.drag_ratio)
            .map_err(|e| e.within("lead"))?;
        let follower_drag = config
            .follower
            .drag
            .scaled(config.follower.drag_ratio)
            .map_err(|e| e.within("follower"))?;
        let line_drag = LineDrag {
            diameter_m: t.diameter_m,
            skin_friction_cd: t.skin_friction_cd,
            flat_plate_cd: t.flat_plate_cd,
        };
        let structure = !config.space.quads.is_empty();
        let forces = ForceModels {
            field: env.field(),
            body_drag: has_air.then(|| BodyDrag {
                lead: (lead_drag.clone(), config.lead.reference_area_m2),
                follower: (follower_drag.clone(), config.follower.reference_area_m2),
            }),
            line_drag: has_air.then_some(line_drag),
            tension: Tension {
                axial_stiffness_n: t.axial_stiffness_n,
                law: crate::forces::tension::Law::new(&t.axial_law, t.axial_stiffness_n),
            },
            bending: (t.bending_stiffness_n_m2 > 0.0).then(|| crate::forces::bending::Bending {
                stiffness_n_m2: t.bending_stiffness_n_m2,
                clamp: [&t.lead_tangent, &t.follower_tangent].map(|c| {
                    c.as_ref()
                        .and_then(crate::config::unit_vector)
                        .map(|u| [u.x, u.y, u.z])
                }),
            }),
            ground_contact: config
                .environment
                .ground_contact
                .filter(|_| config.environment.ground)
                .map(|g| crate::forces::ground_contact::GroundContact {
                    omega_rad_s: 2.0 * std::f64::consts::PI * g.frequency_hz,
                    damping_ratio: g.damping_ratio,
                    friction: g.friction,
                    slip_speed_m_s: g.slip_speed_m_s,
                }),
            applied: AppliedForces::new(&config.space.applied_forces, chain.elements)
                .with_histories(&config.force_histories, chain.elements),
            electrodynamic: config
                .space
                .electrodynamic
                .map(|e| edt::model_of(&e, &config.environment.frame)),
            edge_contacts: structure.then_some(EdgeContacts),
            face_contacts: structure.then_some(FaceContacts),
        };
        let rigid_base = 6 * chain.nodes() + 2;
        let lead_rigid = config
            .lead
            .rigid
            .as_ref()
            .map(|r| crate::rigid::RigidEnd::new(r, rigid_base));
        let follower_rigid = config.follower.rigid.as_ref().map(|r| {
            let skip = if lead_rigid.is_some() {
                crate::rigid::RIGID_STATES
            } else {
                0
            };
            crate::rigid::RigidEnd::new(r, rigid_base + skip)
        });
        let mut params = Params {
            rigid: [lead_rigid, follower_rigid],
            features: Default::default(),
            forces,
            element_k,
            element_c,
            space,
            retrieve_from_full,
            reel: Reel {
                law: config.reel.resistance.clone(),
                retrieval: config.space.retrieval.map(|r| r.law),
                radius_m: config.reel.radius_m,
                friction_n: config.reel.friction_n,
                spool_mass_kg: config.reel.mass_kg,
                line_density_kg_m: t.linear_density_kg_m,
                length_m: t.length_m,
            },
            lead_drag,
            follower_drag,
            line_drag,
            exit_min_length_m: config.solver.exit_min_length_fraction * chain.interior_length_m,
            chain,
            env,
            method,
            has_air,
            config: config.clone(),
        };
        params.features = crate::model::features::FeatureSet::for_params(&params);
        Ok(params)
    }

    /// Number of nodes n + 1.
    pub fn nodes(&self) -> usize {
        self.chain.nodes()
    }

    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        6 * self.nodes() + 2 + crate::rigid::RIGID_STATES * self.rigid.iter().flatten().count()
    }

    /// The rigid end at node `i` (0 or n), if that end is rigid.
    #[inline]
    pub fn rigid_end(&self, i: usize) -> Option<&crate::rigid::RigidEnd> {
        if i == 0 {
            self.rigid[0].as_ref()
        } else if i == self.chain.elements {
            self.rigid[1].as_ref()
        } else {
            None
        }
    }

    /// Index of line out s in the state (s' follows it).
    pub fn reel_index(&self) -> usize {
        6 * self.nodes()
    }

    /// Motion of node `i` (only end bodies can be fixed or prescribed).
    pub fn motion(&self, i: usize) -> &EndMotion {
        if i == 0 {
            &self.config.lead.motion
        } else if i == self.chain.elements {
            &self.config.follower.motion
        } else {
            &EndMotion::Free
        }
    }
}

impl<'a> TetherOde<'a> {
    /// A new system in its initial discrete state.
    pub fn new(p: &'a Params) -> Self {
        let nodes = p.nodes();
        let n = p.chain.elements;
        let joined = p.config.initial.separation_time_s > 0.0;
        // With a retrieval the reel is locked until hauling starts
        // (`retrieval.start_time`): a pop-out line does not pay out first.
        let reel = if joined
            || p.method == Method::FullyDeployed
            || p.retrieve_from_full
            || p.space.retrieval.is_some()
        {
            ReelMode::Locked
        } else {
            ReelMode::Running
        };
        let mut ode = TetherOde {
            p,
            mode: Mode {
                joined,
                released: if p.method == Method::PopOut && !p.retrieve_from_full {
                    0
                } else {
                    n - 1
                },
                reel,
                down: vec![false; nodes],
                snatch_pending: false,
                space: space::SpaceMode::new(p, None),
            },
            inputs: RunInputs::default(),
            events: Vec::with_capacity(nodes + 8),
            owners: Vec::with_capacity(nodes + 8),
            scratch: Scratch {
                force: vec![Vector3::zeros(); nodes],
                special: Vec::new(),
                low_element: 1,
                tension: vec![0.0; n],
                contacts: Vec::new(),
                pushing: vec![false; nodes],
                last_t: f64::NAN,
                ed_state: CircuitState::default(),
            },
            w: Default::default(),
            ed_now: Vec::new(),
        };
        ode.rebuild_events();
        ode
    }

    /// Index of the first airborne node after the lead: the last released
    /// bead (pop-out), or 1.
    #[inline]
    pub fn first_airborne(&self) -> usize {
        self.p.chain.elements - self.mode.released
    }

    /// Whether node `i` is integrated (in the air and not stopped).
    #[inline]
    pub fn is_flying(&self, i: usize) -> bool {
        (i == 0 || i >= self.first_airborne()) && !self.mode.down[i]
    }

    /// Whether node `i` is in the air (released), flying or down.
    #[inline]
    pub fn is_released(&self, i: usize) -> bool {
        i == 0 || i >= self.first_airborne()
    }

    /// Line out s, m, clamped to [0, L].
    #[inline]
    fn line_out(&self, y: &[f64]) -> (f64, f64) {
        let r = self.p.reel_index();
        match self.p.method {
            Method::FullyDeployed => (self.p.config.tether.length_m, 0.0),
            _ => (y[r].clamp(0.0, self.p.config.tether.length_m), y[r + 1]),
        }
    }

    /// Mass of node `i`, kg, with line out `s`.
    #[inline]
    pub fn node_mass(&self, i: usize, s: f64) -> f64 {
        let p = self.p;
        let n = p.chain.elements;
        let l = p.config.tether.length_m;
        if i == 0 {
            let on_reel = match p.method {
                Method::PopOut => (n - 1 - self.mode.released) as f64 * p.chain.bead_mass_kg,
                Method::AllOut => p.config.tether.linear_density_kg_m * (l - s).max(0.0),
                Method::FullyDeployed => 0.0,
            };
            p.config.lead.mass_kg + on_reel
        } else if i == n {
            p.config.follower.mass_kg
        } else {
            self.bead_mass(s)
        }
    }

    #[inline]
    fn bead_mass(&self, s: f64) -> f64 {
        match self.p.method {
            Method::AllOut => {
                let l = self.p.config.tether.length_m;
                self.p.chain.bead_mass_kg * s.max(ALL_OUT_LINE_FLOOR_FRACTION * l) / l
            }
            _ => self.p.chain.bead_mass_kg,
        }
    }

    /// The `k`-th element in the air (k = 0 is the exit element from the
    /// lead), or None past the last.
    #[inline]
    pub(crate) fn element(&self, k: usize, s: f64, rate: f64) -> Option<ElementSpec> {
        element_spec(self.p, &self.mode, k, s, rate)
    }

    /// Number of elements in the air now.
    #[inline]
    pub fn elements_in_air(&self) -> usize {
        match self.p.method {
            Method::PopOut => 1 + self.mode.released,
            _ => self.p.chain.elements,
        }
    }

    /// Storage index of the `k`-th element in the air (its index in the full
    /// chain; the exit element is reported as element 0 in pop-out... and as
    /// the element adjacent to the first airborne node otherwise).
    #[inline]
    pub fn element_index(&self, k: usize) -> usize {
        match self.p.method {
            Method::PopOut => {
                if k == 0 {
                    0
                } else {
                    self.first_airborne() + k - 1
                }
            }
            _ => k,
        }
    }

    #[inline]
    pub(crate) fn stiffness_and_damping(&self, spec: &ElementSpec, bead_mass: f64) -> (f64, f64) {
        stiffness_and_damping(self.p, spec, bead_mass)
    }

    /// Tension, N, and geometry of one element spec at state `y`.
    #[inline]
    pub(crate) fn element_tension(
        &self,
        y: &[f64],
        spec: &ElementSpec,
        bead_mass: f64,
    ) -> (f64, ElementGeometry) {
        let g = ElementGeometry::between(
            &pos(y, spec.a),
            &vel(y, spec.a),
            &pos(y, spec.b),
            &vel(y, spec.b),
        );
        let (k, c) = self.stiffness_and_damping(spec, bead_mass);
        let t = self.p.forces.tension.law.tension(
            k,
            c,
            spec.rest_m,
            spec.rest_rate_m_s,
            g.length_m,
            g.length_rate_m_s,
        );
        (t, g)
    }

    /// Tension of the exit element, N.
    pub fn exit_tension(&self, y: &[f64]) -> f64 {
        let (s, rate) = self.line_out(y);
        match self.element(0, s, rate) {
            Some(spec) => self.element_tension(y, &spec, self.bead_mass(s)).0,
            None => 0.0,
        }
    }

    /// The reel's resistance at time `t` (s), line out `s` (m) and rate
    /// `rate` (m/s), N:
    /// the host's override if one is set, else the configured law.
    pub fn reel_resistance_n(&self, t: f64, s: f64, rate: f64) -> f64 {
        match self.inputs.reel_resistance_override_n {
            Some(f) => f,
            None => self.p.reel.resistance_n(t, s, rate),
        }
    }

    /// The complete per-run state of the system (discrete state, inputs,
    /// event list and scratch), for a checkpoint.
    pub(crate) fn snapshot(&self) -> OdeSnapshot {
        OdeSnapshot {
            mode: self.mode.clone(),
            inputs: self.inputs.clone(),
            events: self.events.clone(),
            scratch: self.scratch.clone(),
        }
    }

    /// The system with the per-run state of a checkpoint.
    pub(crate) fn from_snapshot(p: &'a Params, s: OdeSnapshot) -> Self {
        let owners = s.events.iter().map(|&k| p.features.owner(k)).collect();
        TetherOde {
            p,
            mode: s.mode,
            inputs: s.inputs,
            events: s.events,
            owners,
            scratch: s.scratch,
            w: Default::default(),
            ed_now: Vec::new(),
        }
    }

    /// The electrodynamic tether's circuit (EMF, current, powers) as of the
    /// last right-hand-side evaluation; `None` without `[electrodynamic]`.
    pub fn circuit_state(&self) -> Option<CircuitState> {
        self.p
            .forces
            .electrodynamic
            .is_some()
            .then_some(self.scratch.ed_state)
    }

    /// Tensions of the elements, N, indexed as the full chain (elements not in
    /// the air are 0), as of the last right-hand-side evaluation.
    pub fn tensions(&self) -> &[f64] {
        &self.scratch.tension
    }

    /// Time of the last right-hand-side evaluation, s.
    pub fn last_rhs_time(&self) -> f64 {
        self.scratch.last_t
    }

    /// The events being monitored now.
    pub fn active_events(&self) -> &[EventKind] {
        &self.events
    }

    /// The feature (index in the parameters' feature set) that owns active
    /// event `i`.
    pub(crate) fn event_owner(&self, i: usize) -> usize {
        self.owners[i]
    }

    /// Rebuilds the list of monitored events from the discrete state (call
    /// after every change of mode): every feature's, in the order of the
    /// feature set (`model::features`).
    pub fn rebuild_events(&mut self) {
        let mut events = std::mem::take(&mut self.events);
        let mut owners = std::mem::take(&mut self.owners);
        events.clear();
        owners.clear();
        for (i, f) in self.p.features.iter().enumerate() {
            f.schedule(self, &mut events);
            owners.resize(events.len(), i);
        }
        self.events = events;
        self.owners = owners;
    }

    /// Value of the event function of `kind` at (t, y).
    pub fn event_value(&self, kind: EventKind, t: f64, y: &[f64]) -> f64 {
        let features = &self.p.features;
        features.get(features.owner(kind)).value(self, kind, t, y)
    }
}

impl OdeSystem for TetherOde<'_> {
    fn dim(&self) -> usize {
        self.p.dim()
    }

    /// The rigid ends' rotational states (the tail of the state, see
    /// [`crate::rigid`]) form the second error-norm group; without rigid
    /// ends there is one group.
    fn error_norm_split(&self) -> usize {
        6 * self.p.nodes() + 2
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let p = self.p;
        let n = p.chain.elements;
        let m = self.first_airborne();
        let (s, rate) = self.line_out(y);
        let bead_mass = self.bead_mass(s);
        let exit = self
            .element(0, s, rate)
            .expect("there is always an exit element");
        let (k_exit, c_exit) = self.stiffness_and_damping(&exit, bead_mass);
        let end_mass = [self.node_mass(0, s), self.node_mass(n, s)];
        // The electrodynamic circuit: EMF, current and each element's
        // Lorentz kernel, before the sweep (`model::edt`).
        let ed = match &p.forces.electrodynamic {
            None => None,
            Some(model) => {
                let first = if p.method == Method::PopOut { m } else { 1 };
                self.scratch.ed_state =
                    edt::circuit_pass(model, p, &self.mode, first, t, y, &mut self.ed_now);
                Some(match model.constant() {
                    Some(k) => edt::EdSource::Constant(k),
                    None => edt::EdSource::PerElement(&self.ed_now),
                })
            }
        };
        let mode = &self.mode;
        let sc = &mut self.scratch;
        let forces = &p.forces;

        // Released elements' stiffness, damping and rest length scale with
        // line out in all-out deployment only.
        let l = p.config.tether.length_m;
        let running = matches!(mode.reel, ReelMode::Running | ReelMode::Retrieving);
        let (first, k_scale, rest_scale, rate_scale) = match p.method {
            Method::PopOut => (m, 1.0, 1.0, 0.0),
            Method::AllOut => (
                1,
                l / s.max(ALL_OUT_LINE_FLOOR_FRACTION * l),
                s / l,
                if running { rate / l } else { 0.0 },
            ),
            Method::FullyDeployed => (1, 1.0, 1.0, 0.0),
        };
        let c_scale = match p.config.tether.damping {
            Damping::Ratio { .. } => 1.0,
            Damping::Viscous { .. } => k_scale,
        };
        if mode.joined {
            dydt.fill(0.0);
        } else if m > 1 {
            // Pop-out beads still on the lead do not move.
            dydt[6..6 * m].fill(0.0);
        }
        // Elements back on the reel (absorbed since the last evaluation)
        // carry nothing.
        if m > sc.low_element {
            sc.tension[sc.low_element.max(1)..m].fill(0.0);
        }
        sc.low_element = m;

        // The field: in a uniform one (flat Earth) free beads get their
        // acceleration in the sweep; a field that varies from node to node
        // (the orbital frame) is added in the node pass below.
        let uniform_field = forces.field.uniform();
        // Bending couples second neighbours: beads then wait for the node
        // pass.
        let fast_beads = !mode.joined
            && uniform_field.is_some()
            && forces.bending.is_none()
            && forces.ground_contact.is_none();
        if !fast_beads && !mode.joined {
            dydt[6 * m..6 * n].fill(0.0);
        }
        let (atmosphere, us1976) = match &p.env {
            EnvironmentModel::FlatEarth {
                atmosphere, us1976, ..
            } => (atmosphere, *us1976),
            EnvironmentModel::Hill { atmosphere, .. } => (atmosphere, None),
        };
        // The wind: W₀ (plus the gust now) at every node, or a profile in
        // altitude evaluated per node (`crate::wind`).
        let (wind_m_s, wind_profile, gust) = p.env.wind_parts();
        let gust_now = gust.map(|g| g.at(t));
        let wind = match gust_now {
            None => [wind_m_s.x, wind_m_s.y, wind_m_s.z],
            Some(g) => [wind_m_s.x + g[0], wind_m_s.y + g[1], wind_m_s.z + g[2]],
        };
        let turbulence = p.env.turbulence();
        let profile =
            (!wind_profile.is_uniform() || turbulence.is_some()).then(|| sweep::WindAtAltitude {
                profile: wind_profile,
                base_m_s: [wind_m_s.x, wind_m_s.y, wind_m_s.z],
                gust_m_s: gust_now.unwrap_or([0.0; 3]),
                turbulence: turbulence.map(|tb| (tb, t)),
            });

        // Node forces of this evaluation: applied forces in their windows
        // and a host's external forces (nothing to do while all are off).
        let applied = forces.applied.any_at(t);
        let external = self.inputs.any_external_force();
        // Elements the sweep hands to the contact solver, or that are cut.
        sc.special.clear();
        let contacts = &mode.space.contacts;
        sc.contacts.clear();
        if !contacts.is_empty() || mode.space.severed {
            sc.contacts
                .resize(contacts.len(), space::ContactTrial::default());
            let mut i = 0;
            while i < contacts.len() {
                let e = contacts[i].element;
                let start = i;
                while i < contacts.len() && contacts[i].element == e {
                    i += 1;
                }
                sc.special.push(sweep::Special {
                    element: e,
                    contacts: (start, i),
                    cut: false,
                });
            }
            for (e, _) in mode.space.cut.iter().enumerate().filter(|(_, c)| **c) {
                match sc.special.iter_mut().find(|sp| sp.element == e) {
                    Some(sp) => sp.cut = true,
                    None => sc.special.push(sweep::Special {
                        element: e,
                        contacts: (0, 0),
                        cut: true,
                    }),
                }
            }
            sc.special
                .retain(|sp| sp.element == 0 || (sp.element >= first && sp.element < n));
            sc.special.sort_by_key(|sp| sp.element);
        }
        let w_scale = match p.method {
            Method::AllOut => s.max(ALL_OUT_LINE_FLOOR_FRACTION * l) / l,
            _ => 1.0,
        };
        let contact_element = |e: usize, y: &[f64]| {
            let k = match p.method {
                Method::PopOut if e > 0 => e + 1 - m,
                _ => e,
            };
            let spec = element_spec(p, mode, k, s, rate)?;
            let (k_n_m, c_n_s_m) = stiffness_and_damping(p, &spec, bead_mass);
            Some(ContactElement {
                pa: pos(y, spec.a),
                va: vel(y, spec.a),
                pb: pos(y, spec.b),
                vb: vel(y, spec.b),
                rest_m: spec.rest_m,
                rest_rate_m_s: spec.rest_rate_m_s,
                k_n_m,
                c_n_s_m,
                w_scale,
                short_piece_fraction: p.space.contact.short_piece_fraction,
                soft_direction_fraction: p.space.contact.soft_direction_fraction,
            })
        };

        let sweep = Sweep {
            wind,
            wind_profile: profile,
            field: uniform_field.unwrap_or([0.0; 3]),
            drag: LineDragCoefficients::new(&p.line_drag),
            k_scale,
            c_scale,
            rest_scale,
            rate_scale,
            inv_bead_mass: 1.0 / bead_mass,
            divide: uniform_field.is_none(),
            ed,
            law: (!forces.tension.law.is_linear()).then_some(&forces.tension.law),
            contact_element: &contact_element,
        };
        let exit_spec = (k_exit, c_exit, exit.rest_m, exit.rest_rate_m_s);
        let exit_tension = match (p.has_air, us1976) {
            (false, _) => {
                sweep.run::<NoAir>(NoAir, p, y, dydt, sc, mode, first, exit_spec, fast_beads)
            }
            (true, Some(table)) => sweep.run(
                TableAir(table),
                p,
                y,
                dydt,
                sc,
                mode,
                first,
                exit_spec,
                fast_beads,
            ),
            (true, None) => sweep.run(
                ModelAir(atmosphere),
                p,
                y,
                dydt,
                sc,
                mode,
                first,
                exit_spec,
                fast_beads,
            ),
        };

        // Bending (a fully deployed line: every node in the air).
        if let Some(b) = &forces.bending {
            b.add_forces(y, &p.chain.rest_length_m, &mut sc.force);
        }

        // Free beads that had their acceleration in the sweep: node forces
        // as F/m.
        if fast_beads && (applied || external) {
            let inv = 1.0 / bead_mass;
            let mut add = |i: usize, f: &[f64; 3]| {
                if i >= m && i < n && !mode.down[i] {
                    for j in 0..3 {
                        dydt[6 * i + 3 + j] += f[j] * inv;
                    }
                }
            };
            for a in forces.applied.forces.iter().filter(|a| a.acts_at(t)) {
                add(a.node, &a.force_n.into());
            }
            for h in forces.applied.histories.iter().filter(|h| !h.body_axes) {
                add(h.node, &h.force.at(t));
            }
            if external {
                for (i, f) in self.inputs.external_force_n.iter().enumerate() {
                    add(i, f);
                }
            }
        }

        // The node pass: the end bodies (and, unless the beads had theirs in
        // the sweep, every bead): field, node forces, body drag,
        // acceleration; while joined, the rigid motion of everything.
        let mut total_force = Vector3::zeros();
        let mut total_mass = 0.0;
        let beads_here = if fast_beads { 0..0 } else { m..n };
        for i in std::iter::once(0)
            .chain(beads_here)
            .chain(std::iter::once(n))
        {
            let is_end = i == 0 || i == n;
            let pi = pos(y, i);
            let vi = vel(y, i);
            let mass = if i == 0 {
                end_mass[0]
            } else if i == n {
                end_mass[1]
            } else {
                bead_mass
            };
            let field_force = forces.field.acceleration(&pi, &vi) * mass;
            let mut f = sc.force[i] + field_force;
            if applied {
                f += forces.applied.on_node(t, i);
            }
            if external {
                f += Vector3::from(self.inputs.external_force_n[i]);
            }
            if let Some(g) = &forces.ground_contact {
                let gc = g.on_node(mass, &[pi.x, pi.y, pi.z], &[vi.x, vi.y, vi.z]);
                f += Vector3::from(gc);
            }
            // A rigid end: its attitude, and the forces at the attachment
            // point (the node) apart from those through the centre of mass.
            let rigid = if is_end { p.rigid_end(i) } else { None };
            let attitude = rigid.map(|r| r.attitude(y));
            if let (true, Some(a)) = (applied, &attitude) {
                if let Some(fb) = forces.applied.body_axes_on_node(t, i) {
                    f += a.r * fb;
                }
            }
            let mut f_centre = field_force;
            let mut aero_moment = Vector3::zeros();
            if let (Some(body), true) = (&forces.body_drag, is_end) {
                if let (Some(rb), Some(a)) = (rigid, &attitude) {
                    let pc = pi - rb.offset_world(a);
                    let air = p.env.air(&pc);
                    let v_air = rb.centre_velocity(a, &vi) - p.env.wind_at(&pc, t);
                    let fa = match &rb.aero {
                        Some(aero) => {
                            let l = aero.loads(
                                air.density_kg_m3,
                                air.speed_of_sound_m_s,
                                &(a.r.transpose() * v_air),
                                &a.omega_b,
                            );
                            aero_moment = l.moment_n_m;
                            a.r * l.force_n
                        }
                        None => {
                            body.on_end(i == n, air.density_kg_m3, air.speed_of_sound_m_s, &v_air)
                        }
                    };
                    f += fa;
                    f_centre += fa;
                } else {
                    let air = p.env.air(&pi);
                    f += body.on_end(
                        i == n,
                        air.density_kg_m3,
                        air.speed_of_sound_m_s,
                        &(vi - p.env.wind_at(&pi, t)),
                    );
                }
            }
            if mode.joined {
                total_force += f;
                total_mass += mass;
                continue;
            }
            if let (Some(rb), Some(a)) = (rigid, &attitude) {
                let (head, tail) = dydt.split_at_mut(rb.offset);
                let dq = &mut tail[..crate::rigid::RIGID_STATES];
                let out = &mut head[6 * i..6 * i + 6];
                if mode.down[i] {
                    out.fill(0.0);
                    dq.fill(0.0);
                    continue;
                }
                match p.motion(i) {
                    EndMotion::Free => {
                        let acc = rb.free(a, mass, &f, &(f - f_centre), &aero_moment, dq);
                        out[..3].copy_from_slice(vi.as_slice());
                        out[3..].copy_from_slice(acc.as_slice());
                    }
                    EndMotion::Fixed => {
                        rb.pivoted(a, mass, &f_centre, &aero_moment, dq);
                        out.fill(0.0);
                    }
                    EndMotion::PrescribedVelocity { .. } => {
                        rb.pivoted(a, mass, &f_centre, &aero_moment, dq);
                        out[..3].copy_from_slice(vi.as_slice());
                        out[3..].fill(0.0);
                    }
                    EndMotion::Path { path } => {
                        // The pivot accelerates: −m A through the centre of
                        // mass (d'Alembert) in the pivot's frame.
                        let (v, acc) = path.velocity_acceleration(t);
                        let inertial = Vector3::from(acc) * mass;
                        rb.pivoted(a, mass, &(f_centre - inertial), &aero_moment, dq);
                        out[..3].copy_from_slice(&v);
                        out[3..].copy_from_slice(&acc);
                    }
                }
                continue;
            }
            let out = &mut dydt[6 * i..6 * i + 6];
            if mode.down[i] {
                out.fill(0.0);
                continue;
            }
            let motion = if is_end {
                p.motion(i)
            } else {
                &EndMotion::Free
            };
            match motion {
                EndMotion::Free => {
                    out[..3].copy_from_slice(vi.as_slice());
                    out[3..].copy_from_slice((f / mass).as_slice());
                }
                EndMotion::Fixed => out.fill(0.0),
                EndMotion::PrescribedVelocity { .. } => {
                    out[..3].copy_from_slice(vi.as_slice());
                    out[3..].fill(0.0);
                }
                EndMotion::Path { path } => {
                    let (v, acc) = path.velocity_acceleration(t);
                    out[..3].copy_from_slice(&v);
                    out[3..].copy_from_slice(&acc);
                }
            }
        }
        if mode.joined {
            // Rigid translation of everything in the air.
            let a = total_force / total_mass;
            for i in std::iter::once(0).chain(m..=n) {
                if mode.down[i] || !matches!(p.motion(i), EndMotion::Free) {
                    continue;
                }
                let vi = vel(y, i);
                dydt[6 * i..6 * i + 3].copy_from_slice(vi.as_slice());
                dydt[6 * i + 3..6 * i + 6].copy_from_slice(a.as_slice());
            }
        } else if let Some(face) = &forces.face_contacts {
            // Nodes resting on a face: the face takes the push into it.
            let nq = p.space.quads.len();
            for (i, q) in mode.space.resting.iter().enumerate() {
                let Some(q) = *q else { continue };
                if mode.down[i] || !self_is_free(p, i, m) {
                    continue;
                }
                let n_out = p.space.quads[q].normal * mode.space.face_side[i * nq + q];
                let a = Vector3::new(dydt[6 * i + 3], dydt[6 * i + 4], dydt[6 * i + 5]);
                let (a, pushing) = face.constrain(a, &n_out);
                sc.pushing[i] = pushing;
                dydt[6 * i + 3..6 * i + 6].copy_from_slice(a.as_slice());
            }
        }

        // Reel.
        let r = p.reel_index();
        if p.method != Method::FullyDeployed {
            dydt[r] = if running { rate } else { 0.0 };
            dydt[r + 1] = p.reel.acceleration_against_m_s2(
                mode.reel,
                t,
                s,
                rate,
                exit_tension,
                self.inputs.reel_resistance_override_n,
            );
        } else {
            dydt[r] = 0.0;
            dydt[r + 1] = 0.0;
        }
        sc.last_t = t;
    }

    fn max_events(&self) -> usize {
        let q = self.p.space.quads.len();
        let max_contacts = self.p.space.contact.max_contacts;
        let pieces = self.p.chain.elements + max_contacts;
        self.p.nodes() + 16 + 4 * q * pieces + 2 * q * self.p.nodes() + max_contacts
    }

    fn n_events(&self) -> usize {
        self.events.len()
    }

    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        let features = &self.p.features;
        for ((gi, &kind), &owner) in g.iter_mut().zip(&self.events).zip(&self.owners) {
            *gi = features.get(owner).value(self, kind, t, y);
        }
    }

    fn event_direction(&self, i: usize) -> Direction {
        self.p
            .features
            .get(self.owners[i])
            .direction(self.events[i])
    }

    fn w_support(&self) -> WSupport {
        WSupport::Own
    }

    fn w_update(&mut self, t: f64, y: &[f64], f: &[f64]) -> Result<WUpdate, JacobianUnavailable> {
        self.chain_w_update(t, y, f)
    }

    fn w_factor(&mut self, sigma: f64) -> Result<(), JacobianUnavailable> {
        self.chain_w_factor(sigma)
    }

    fn w_solve(&mut self, x: &mut [f64]) {
        self.chain_w_solve(x)
    }

    fn stiffness_bound(&mut self, _t: f64, y: &[f64]) -> Option<f64> {
        Some(self.chain_stiffness_bound(y))
    }

    fn component_name(&self, i: usize) -> String {
        let nodes = self.p.nodes();
        for (end, r) in self.p.rigid.iter().enumerate() {
            if let Some(r) = r {
                if (r.offset..r.offset + crate::rigid::RIGID_STATES).contains(&i) {
                    let what = ["q.w", "q.x", "q.y", "q.z", "omega x", "omega y", "omega z"];
                    let body = if end == 0 { "lead" } else { "follower" };
                    return format!("{body} attitude {}", what[i - r.offset]);
                }
            }
        }
        if i >= 6 * nodes {
            return if i == 6 * nodes {
                "reel line out".into()
            } else {
                "reel line-out rate".into()
            };
        }
        let node = i / 6;
        let what = [
            "position x",
            "position y",
            "position z",
            "velocity x",
            "velocity y",
            "velocity z",
        ][i % 6];
        node_name(node, self.p.chain.elements) + " " + what
    }
}

/// Whether node `i` is free to move (not fixed or prescribed) and in the
/// air (`m`: the first airborne node after the lead).
#[inline]
fn self_is_free(p: &Params, i: usize, m: usize) -> bool {
    (i == 0 || i >= m) && matches!(p.motion(i), EndMotion::Free)
}

/// Human-readable name of node `i` of a chain with `n` elements.
pub fn node_name(i: usize, n: usize) -> String {
    if i == 0 {
        "lead".into()
    } else if i == n {
        "follower".into()
    } else {
        format!("bead {i}")
    }
}

#[cfg(test)]
mod tests {
    //! The fused right-hand side against a plain composition of the force
    //! laws, written out here without the sweep's kernels: element by
    //! element with [`ElementGeometry::between`], [`voigt_tension`],
    //! [`LineDrag::on_node`], the contact law [`solve_wrap`] on an element
    //! over edge contacts and `I ℓ × B` per piece; node by node with the
    //! field (gravity or the Hill-frame terms, written out), the applied
    //! and external forces and [`projectile_drag`]: the equations the
    //! optimised sweep must reproduce up to floating-point reassociation.
    use super::*;
    use crate::atmosphere::Atmosphere;
    use crate::config::{
        AppliedForceConfig, Damping, Deployment, ElectrodynamicConfig, EndMotion, ForceTarget,
        Frame, QuadConfig,
    };
    use crate::contact::{solve_wrap, WrapContact};
    use crate::deployment::initial_state;
    use crate::forces::projectile_drag::projectile_drag;
    use space::ActiveContact;

    fn unit_or_zero(v: Vector3<f64>) -> Vector3<f64> {
        let n = v.norm();
        if n > 0.0 {
            v / n
        } else {
            Vector3::zeros()
        }
    }

    /// An element over edge contacts `on` (committed state): the contact
    /// law on its pieces, damping on the path's elongation rate. Returns
    /// the path points and the piece tensions, N.
    fn wrapped(
        ode: &TetherOde<'_>,
        y: &[f64],
        spec: &ElementSpec,
        bead_mass: f64,
        on: &[ActiveContact],
        s: f64,
    ) -> (Vec<Vector3<f64>>, Vec<f64>) {
        let p = ode.p;
        let t = &p.config.tether;
        let k = t.axial_stiffness_n / spec.stiffness_length_m;
        let c = match t.damping {
            Damping::Ratio { ratio } => 2.0 * ratio * (k * bead_mass).sqrt(),
            Damping::Viscous { coefficient_n_s } => coefficient_n_s / spec.stiffness_length_m,
        };
        let l = t.length_m;
        let scale = if p.method == Method::AllOut {
            s.max(ALL_OUT_LINE_FLOOR_FRACTION * l) / l
        } else {
            1.0
        };
        let m = on.len();
        let rest = spec.rest_m;
        let floor = 1e-9 * rest.max(1e-9);
        // Unstretched pieces from the committed splits (w from node b).
        let mut ws: Vec<f64> = vec![rest / scale];
        ws.extend(on.iter().map(|c| c.w_m));
        ws.push(0.0);
        let mut ul: Vec<f64> = (0..=m)
            .map(|i| ((ws[i] - ws[i + 1]) * scale).max(floor))
            .collect();
        let mut wc: Vec<WrapContact> = on
            .iter()
            .map(|ct| {
                let q = &p.space.quads[ct.quad];
                WrapContact {
                    edge: q.edges[ct.edge],
                    friction: q.friction,
                    p_m: ct.p_m,
                    off_edge: false,
                    sliding: false,
                    load_n: Vector3::zeros(),
                }
            })
            .collect();
        for i in 0..m {
            if ul[i].min(ul[i + 1])
                < crate::config::ContactParameters::DEFAULT.short_piece_fraction * rest
            {
                wc[i].friction = 0.0;
            }
        }
        let (pa, pb) = (pos(y, spec.a), pos(y, spec.b));
        let mut sl = vec![0.0; m + 1];
        let mut tension = vec![0.0; m + 1];
        solve_wrap(
            k * rest.max(floor),
            &pa,
            &pb,
            &mut wc,
            &mut ul,
            &mut sl,
            &mut tension,
        );
        let mut pts = vec![pa];
        pts.extend(wc.iter().map(|w| w.edge.point(w.p_m)));
        pts.push(pb);
        let rate = unit_or_zero(pb - pts[m]).dot(&vel(y, spec.b))
            - unit_or_zero(pts[1] - pa).dot(&vel(y, spec.a));
        for t in &mut tension {
            *t = (*t + c * (rate - spec.rest_rate_m_s)).max(0.0);
        }
        (pts, tension)
    }

    /// The right-hand side as the straightforward composition.
    fn reference_rhs(ode: &TetherOde<'_>, t_s: f64, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let p = ode.p;
        let n = p.chain.elements;
        let m = ode.first_airborne();
        let (s, rate) = ode.line_out(y);
        let bead_mass = ode.bead_mass(s);
        let nodes = p.nodes();
        let mut force = vec![Vector3::zeros(); nodes];
        let mut tension = vec![0.0; n];
        let air = |i: usize| p.env.air(&pos(y, i));
        let v_air = |i: usize| vel(y, i) - p.env.wind_at(&pos(y, i), t_s);
        let ed = p.config.space.electrodynamic;
        let mut exit_tension = 0.0;
        for k in 0..ode.elements_in_air() {
            let spec = ode.element(k, s, rate).unwrap();
            let idx = ode.element_index(k);
            if ode.mode.space.cut[idx] {
                continue;
            }
            let on: Vec<ActiveContact> = ode
                .mode
                .space
                .contacts
                .iter()
                .filter(|c| c.element == idx)
                .copied()
                .collect();
            let (pts, piece_t) = if on.is_empty() {
                let (t, _) = ode.element_tension(y, &spec, bead_mass);
                (vec![pos(y, spec.a), pos(y, spec.b)], vec![t])
            } else {
                wrapped(ode, y, &spec, bead_mass, &on, s)
            };
            let last = pts.len() - 1;
            let (ua, ub) = (
                unit_or_zero(pts[1] - pts[0]),
                unit_or_zero(pts[last - 1] - pts[last]),
            );
            let (ta, tb) = (piece_t[0], piece_t[last - 1]);
            tension[idx] = piece_t.iter().cloned().fold(0.0, f64::max);
            if k == 0 {
                exit_tension = ta;
            }
            force[spec.a] += ua * ta;
            force[spec.b] += ub * tb;
            if p.has_air {
                for (node, dir) in [(spec.a, ua), (spec.b, ub)] {
                    force[node] += p.line_drag.on_node(
                        air(node).density_kg_m3,
                        spec.rest_m,
                        &dir,
                        &v_air(node),
                    );
                }
            }
            if let Some(e) = ed {
                let b = Vector3::from(e.magnetic_field_t);
                force[spec.a] += (pts[1] - pts[0]).cross(&b) * (0.5 * e.current_a);
                force[spec.b] += (pts[last] - pts[last - 1]).cross(&b) * (0.5 * e.current_a);
            }
        }
        // Node forces: the applied forces in their windows, the external
        // input.
        for f in &p.config.space.applied_forces {
            let node = match f.target {
                ForceTarget::Lead => 0,
                ForceTarget::Follower => n,
                ForceTarget::Bead(i) => i,
            };
            if t_s >= f.start_s && t_s < f.end_s {
                force[node] += Vector3::from(f.force_n);
            }
        }
        for (i, f) in ode.inputs.external_force_n.iter().enumerate() {
            force[i] += Vector3::from(*f);
        }
        let field = |i: usize| match p.config.environment.frame {
            Frame::Orbital {
                mean_motion_rad_s: w,
            } => {
                let (x, v) = (pos(y, i), vel(y, i));
                Vector3::new(
                    -2.0 * w * v.z,
                    -w * w * x.y,
                    3.0 * w * w * x.z + 2.0 * w * v.x,
                )
            }
            _ => Vector3::new(0.0, 0.0, -p.config.environment.gravity_m_s2),
        };
        let mut dydt = vec![0.0; y.len()];
        let mut total_force = Vector3::zeros();
        let mut total_mass = 0.0;
        let airborne: Vec<usize> = std::iter::once(0).chain(m..=n).collect();
        for &i in &airborne {
            let mass = ode.node_mass(i, s);
            let mut f = force[i] + field(i) * mass;
            if p.has_air && (i == 0 || i == n) {
                let (table, body) = if i == 0 {
                    (&p.lead_drag, &p.config.lead)
                } else {
                    (&p.follower_drag, &p.config.follower)
                };
                let a = air(i);
                f += projectile_drag(
                    table,
                    1.0,
                    body.reference_area_m2,
                    a.density_kg_m3,
                    a.speed_of_sound_m_s,
                    &v_air(i),
                );
            }
            if ode.mode.joined {
                total_force += f;
                total_mass += mass;
                continue;
            }
            if ode.mode.down[i] {
                continue;
            }
            match p.motion(i) {
                EndMotion::Free => {
                    set_pos(&mut dydt, i, &vel(y, i));
                    set_vel(&mut dydt, i, &(f / mass));
                }
                EndMotion::Fixed => {}
                EndMotion::PrescribedVelocity { .. } => set_pos(&mut dydt, i, &vel(y, i)),
                EndMotion::Path { path } => {
                    let (v, a) = path.velocity_acceleration(t_s);
                    set_pos(&mut dydt, i, &Vector3::from(v));
                    set_vel(&mut dydt, i, &Vector3::from(a));
                }
            }
        }
        if ode.mode.joined {
            for &i in &airborne {
                if !ode.mode.down[i] && matches!(p.motion(i), EndMotion::Free) {
                    set_pos(&mut dydt, i, &vel(y, i));
                    set_vel(&mut dydt, i, &(total_force / total_mass));
                }
            }
        }
        let r = p.reel_index();
        if p.method != Method::FullyDeployed {
            let running = ode.mode.reel == ReelMode::Running;
            dydt[r] = if running { rate } else { 0.0 };
            dydt[r + 1] = p
                .reel
                .acceleration_m_s2(ode.mode.reel, t_s, s, rate, exit_tension);
        }
        (dydt, tension)
    }

    /// A small deterministic generator (xorshift), values in [-1, 1).
    struct Noise(u64);
    impl Noise {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Perturbs positions by up to `dp` m and velocities by up to `dv` m/s
    /// so that elements are stretched, slack and skewed.
    fn perturb(y: &mut [f64], nodes: usize, dp: f64, dv: f64, noise: &mut Noise) {
        for i in 0..nodes {
            for j in 0..3 {
                y[6 * i + j] += dp * noise.next();
                y[6 * i + 3 + j] += dv * noise.next();
            }
        }
    }

    fn assert_close(what: &str, got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len());
        let scale = want.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            let tol = 1e-12 * scale.max(1.0) + 1e-12 * w.abs();
            assert!(
                (g - w).abs() <= tol,
                "{what}: component {i}: got {g}, reference {w} (diff {:e})",
                g - w
            );
        }
    }

    fn check(config: &SystemConfig, setup: impl Fn(&mut TetherOde<'_>, &mut [f64]), label: &str) {
        check_then(config, setup, |_| {}, label)
    }

    /// As `check`, with `after` applied to the state after the perturbation.
    fn check_then(
        config: &SystemConfig,
        setup: impl Fn(&mut TetherOde<'_>, &mut [f64]),
        after: impl Fn(&mut [f64]),
        label: &str,
    ) {
        let params = Params::new(config).unwrap();
        let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
        for trial in 0..4 {
            let mut ode = TetherOde::new(&params);
            let mut y = initial_state(&params).unwrap();
            setup(&mut ode, &mut y);
            perturb(&mut y, params.nodes(), 0.5, 20.0, &mut noise);
            after(&mut y);
            let (want, want_t) = reference_rhs(&ode, 0.5, &y);
            let mut got = vec![f64::NAN; y.len()];
            ode.rhs(0.5, &y, &mut got);
            assert_close(&format!("{label} trial {trial} dydt"), &got, &want);
            let released: Vec<usize> = (0..ode.elements_in_air())
                .map(|k| ode.element_index(k))
                .collect();
            let got_t: Vec<f64> = released.iter().map(|&e| ode.tensions()[e]).collect();
            let want_t: Vec<f64> = released.iter().map(|&e| want_t[e]).collect();
            assert_close(&format!("{label} trial {trial} tension"), &got_t, &want_t);
        }
    }

    fn nominal(beads: usize, deployment: Deployment) -> SystemConfig {
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = beads;
        c.deployment = deployment;
        c
    }

    /// Pop-out with some beads released: lays the released part out behind
    /// the lead and pays out enough line.
    fn mid_pop_out(ode: &mut TetherOde<'_>, y: &mut [f64], released: usize) {
        let p = ode.p;
        let n = p.chain.elements;
        ode.mode.released = released;
        let m = ode.first_airborne();
        let s = p.chain.suffix_length_m[m] + 0.6 * p.chain.interior_length_m;
        let p0 = pos(y, 0);
        for i in m..=n {
            let back = s - p.chain.suffix_length_m[i];
            set_pos(y, i, &(p0 - Vector3::x() * back));
        }
        y[p.reel_index()] = s;
        y[p.reel_index() + 1] = 25.0;
    }

    #[test]
    fn sweep_matches_the_plain_composition() {
        let all_out = Deployment::AllOut {
            initial_line_out_m: 40.0,
            direction: None,
        };
        let deployed = Deployment::FullyDeployed { direction: None };
        // Pop-out before any release, mid-way and fully out.
        check(&nominal(12, Deployment::PopOut), |_, _| {}, "pop-out start");
        check(
            &nominal(12, Deployment::PopOut),
            |o, y| mid_pop_out(o, y, 5),
            "pop-out mid",
        );
        check(
            &nominal(12, Deployment::PopOut),
            |o, y| mid_pop_out(o, y, 11),
            "pop-out all released",
        );
        check(&nominal(9, all_out.clone()), |_, _| {}, "all-out");
        check(&nominal(9, deployed.clone()), |_, _| {}, "fully deployed");
        // Joined before separation (rigid motion of everything).
        let mut joined = nominal(7, all_out.clone());
        joined.initial.separation_time_s = 1.0;
        check(&joined, |_, _| {}, "joined");
        // Other atmospheres, wind, viscous damping.
        let mut c = nominal(8, deployed.clone());
        c.environment.atmosphere = Atmosphere::Constant {
            density_kg_m3: 1.1,
            speed_of_sound_m_s: 330.0,
        };
        c.environment.wind_m_s = [5.0, -3.0, 1.0];
        c.tether.damping = Damping::Viscous {
            coefficient_n_s: 2.0e3,
        };
        check(&c, |_, _| {}, "constant air, wind, viscous");
        let mut c = nominal(8, all_out.clone());
        c.environment.atmosphere = Atmosphere::Vacuum;
        check(&c, |_, _| {}, "vacuum all-out");
        // Nodes on the ground, a fixed lead, a prescribed follower.
        let mut c = nominal(8, deployed);
        c.lead.motion = EndMotion::Fixed;
        c.follower.motion = EndMotion::PrescribedVelocity {
            velocity_m_s: [1.0, 0.0, 0.0],
        };
        check(
            &c,
            |o, _| {
                o.mode.down[3] = true;
                o.mode.down[4] = true;
            },
            "fixed, prescribed, down",
        );
        // Coincident nodes (zero-length element): a zero unit vector.
        check_then(
            &nominal(6, Deployment::FullyDeployed { direction: None }),
            |_, _| {},
            |y| {
                let q = pos(y, 2);
                set_pos(y, 3, &q);
            },
            "coincident",
        );
        // Applied forces (one not yet on) and a host's external forces, on
        // beads and both bodies, flat Earth and pop-out mid-way (a force on
        // a bead still on the reel moves nothing).
        let mut c = nominal(8, Deployment::FullyDeployed { direction: None });
        c.space.applied_forces = vec![
            applied(ForceTarget::Bead(3), [40.0, -25.0, 300.0], 0.0, 2.0),
            applied(ForceTarget::Lead, [-500.0, 10.0, 20.0], 0.25, 1.0),
            applied(ForceTarget::Follower, [5.0, 6.0, -7.0], 0.0, 1.0),
            applied(ForceTarget::Bead(5), [1e3, 0.0, 0.0], 1.0, 2.0),
        ];
        check(&c, |_, _| {}, "applied");
        check(&c, with_external, "applied and external");
        check(
            &nominal(12, Deployment::PopOut),
            |o, y| {
                mid_pop_out(o, y, 5);
                with_external(o, y);
            },
            "pop-out mid, external",
        );
        // The electrodynamic force, in air and in vacuum.
        let mut c = nominal(8, Deployment::FullyDeployed { direction: None });
        c.space.electrodynamic = Some(ElectrodynamicConfig {
            current_a: 3.5,
            magnetic_field_t: [2e-5, -1e-5, 4e-5],
            ..Default::default()
        });
        check(&c, |_, _| {}, "electrodynamic, air");
        let mut v = c.clone();
        v.environment.atmosphere = Atmosphere::Vacuum;
        check(&v, |_, _| {}, "electrodynamic, vacuum");
        // The Hill frame, in vacuum and in a residual atmosphere, with
        // applied and electrodynamic forces and a cut element.
        let hill = |atmosphere: Atmosphere| {
            let mut c = nominal(8, Deployment::FullyDeployed { direction: None });
            c.environment.frame = Frame::Orbital {
                mean_motion_rad_s: 0.05,
            };
            c.environment.atmosphere = atmosphere;
            c.environment.ground = false;
            c
        };
        check(&hill(Atmosphere::Vacuum), |_, _| {}, "Hill, vacuum");
        let constant = Atmosphere::Constant {
            density_kg_m3: 0.3,
            speed_of_sound_m_s: 300.0,
        };
        check(&hill(constant.clone()), |_, _| {}, "Hill, air");
        let mut c = hill(Atmosphere::Vacuum);
        c.space.applied_forces = vec![applied(ForceTarget::Bead(2), [3.0, 2.0, 1.0], 0.0, 1.0)];
        c.space.electrodynamic = Some(ElectrodynamicConfig {
            current_a: -2.0,
            magnetic_field_t: [1e-5, 3e-5, -2e-5],
            ..Default::default()
        });
        check(&c, with_external, "Hill, applied, electrodynamic, external");
        check(
            &c,
            |o, _| {
                o.mode.space.cut[2] = true;
                o.mode.space.severed = true;
            },
            "Hill, cut element",
        );
        // Edge contacts: element 3 over one edge, element 5 over two (one
        // frictionless, one with capstan friction), in the Hill frame and in
        // air, with the electrodynamic force on the contact elements' end
        // pieces.
        for (label, mut c) in [
            ("contacts, Hill", hill(Atmosphere::Vacuum)),
            ("contacts, Hill, air", hill(constant.clone())),
            (
                "contacts, flat Earth",
                nominal(8, Deployment::FullyDeployed { direction: None }),
            ),
        ] {
            let base = Params::new(&c).unwrap();
            let y0 = initial_state(&base).unwrap();
            let rest = base.chain.rest_length_m.clone();
            c.space.quads = vec![
                edge_quad(&y0, 3, 0.5, 0.0),
                edge_quad(&y0, 5, 1.0 / 3.0, 0.0),
                edge_quad(&y0, 5, 2.0 / 3.0, 0.3),
            ];
            c.space.electrodynamic = Some(ElectrodynamicConfig {
                current_a: 1.5,
                magnetic_field_t: [0.0, 2e-5, 1e-5],
                ..Default::default()
            });
            let width = |q: &QuadConfig| {
                (Vector3::from(q.corners_m[1]) - Vector3::from(q.corners_m[0])).norm()
            };
            let w = [
                width(&c.space.quads[0]),
                width(&c.space.quads[1]),
                width(&c.space.quads[2]),
            ];
            check(
                &c,
                |o, _| {
                    let contact = |id, quad, element, w_m| ActiveContact {
                        id,
                        quad,
                        edge: 0,
                        element,
                        side: 1.0,
                        p_m: 0.5 * w[quad],
                        w_m,
                        made_s: 0.0,
                        superseded: false,
                    };
                    o.mode.space.contacts = vec![
                        contact(1, 0, 3, 0.5 * rest[3]),
                        contact(2, 1, 5, 2.0 / 3.0 * rest[5]),
                        contact(3, 2, 5, 1.0 / 3.0 * rest[5]),
                    ];
                },
                label,
            );
        }
    }

    fn applied(
        target: ForceTarget,
        force_n: [f64; 3],
        start_s: f64,
        end_s: f64,
    ) -> AppliedForceConfig {
        AppliedForceConfig {
            target,
            force_n,
            start_s,
            end_s,
        }
    }

    /// External forces of a host on bead 2 and the follower.
    fn with_external(o: &mut TetherOde<'_>, _: &mut [f64]) {
        let nodes = o.p.nodes();
        o.inputs.set_external_force(nodes, 2, [120.0, -30.0, 45.0]);
        o.inputs
            .set_external_force(nodes, nodes - 1, [-8.0, 0.0, 3.0]);
    }

    /// A rectangular quad whose edge 0 crosses element `e` (as laid out in
    /// `y0`) at the fraction `at` of its length, 15 % of the element's
    /// length to one side of it, across it: the line over it wraps that
    /// edge.
    fn edge_quad(y0: &[f64], e: usize, at: f64, friction: f64) -> QuadConfig {
        let (a, b) = (pos(y0, e), pos(y0, e + 1));
        let l = (b - a).norm();
        let d = (b - a) / l;
        let side = d
            .cross(&Vector3::z())
            .try_normalize(1e-9)
            .unwrap_or(Vector3::x());
        let across = d.cross(&side);
        let x0 = a + d * (at * l) + side * (0.15 * l);
        let (c0, c1) = (x0 - across * (0.5 * l), x0 + across * (0.5 * l));
        let corners = [c0, c1, c1 + side * l, c0 + side * l]
            .iter()
            .map(|c| [c.x, c.y, c.z])
            .collect();
        QuadConfig {
            name: String::new(),
            corners_m: corners,
            thickness_m: 0.01,
            friction,
            restitution: 0.5,
        }
    }

    /// A slack chain in vacuum (every element shorter than its rest length
    /// carries nothing): each free node's acceleration is the external
    /// force on it over its mass plus gravity, `a = F/m + g`.
    #[test]
    fn val_external_force_on_a_free_body_in_vacuum() {
        let mut c = nominal(6, Deployment::FullyDeployed { direction: None });
        c.environment.atmosphere = Atmosphere::Vacuum;
        let params = Params::new(&c).unwrap();
        let mut ode = TetherOde::new(&params);
        let mut y = initial_state(&params).unwrap();
        let n = params.chain.elements;
        for i in 0..=n {
            let x = Vector3::new(0.3 * params.chain.rest_length_m[1] * i as f64, 0.0, 1e3);
            set_pos(&mut y, i, &x);
            set_vel(&mut y, i, &Vector3::new(1.0, -2.0, 0.5));
        }
        let f_follower = [120.0, -40.0, 900.0];
        let f_bead = [-3.0, 7.0, 0.25];
        ode.inputs.set_external_force(params.nodes(), n, f_follower);
        ode.inputs.set_external_force(params.nodes(), 2, f_bead);
        let mut d = vec![0.0; y.len()];
        ode.rhs(0.0, &y, &mut d);
        let g = c.environment.gravity_m_s2;
        let want = |f: [f64; 3], m: f64| [f[0] / m, f[1] / m, f[2] / m - g];
        let cases = [
            (n, want(f_follower, c.follower.mass_kg)),
            (2, want(f_bead, params.chain.bead_mass_kg)),
            (1, want([0.0; 3], params.chain.bead_mass_kg)),
            (0, want([0.0; 3], c.lead.mass_kg)),
        ];
        for (i, a) in cases {
            for j in 0..3 {
                let got = d[6 * i + 3 + j];
                assert!(
                    (got - a[j]).abs() <= 1e-12 * a[j].abs().max(1.0),
                    "node {i} component {j}: {got}, F/m + g = {}",
                    a[j]
                );
            }
        }
        assert!(ode.tensions().iter().all(|&t| t == 0.0));
    }

    /// The reel-resistance override replaces the law while the reel pays
    /// out: `s'' = (T_exit − R) / (½ (m_spool + m_l (L − s)))`.
    #[test]
    fn val_reel_resistance_override_sets_the_reel_acceleration() {
        let c = nominal(12, Deployment::PopOut);
        let params = Params::new(&c).unwrap();
        let mut ode = TetherOde::new(&params);
        let mut y = initial_state(&params).unwrap();
        mid_pop_out(&mut ode, &mut y, 5);
        ode.mode.reel = ReelMode::Running;
        let r = params.reel_index();
        let mut d = vec![0.0; y.len()];
        for resistance in [0.0, 150.0, 2.5e3] {
            ode.inputs.reel_resistance_override_n = Some(resistance);
            ode.rhs(0.0, &y, &mut d);
            let s = y[r];
            let m_eff =
                0.5 * (c.reel.mass_kg + c.tether.linear_density_kg_m * (c.tether.length_m - s));
            let want = (ode.tensions()[0] - resistance) / m_eff;
            assert!(
                (d[r + 1] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "resistance {resistance} N: s'' = {}, expected {want}",
                d[r + 1]
            );
        }
    }

    /// The list of force models follows the configuration: drag only with
    /// air, contacts only with a structure, applied and electrodynamic
    /// forces only when given.
    #[test]
    fn val_force_models_follow_the_configuration() {
        let names = |c: &SystemConfig| -> Vec<&'static str> {
            let p = Params::new(c).unwrap();
            p.forces.list().iter().map(|m| m.name()).collect()
        };
        let c = nominal(6, Deployment::PopOut);
        assert_eq!(names(&c), ["tension", "line drag", "gravity", "body drag"]);
        let mut v = nominal(6, Deployment::FullyDeployed { direction: None });
        v.environment.atmosphere = Atmosphere::Vacuum;
        v.environment.frame = Frame::Orbital {
            mean_motion_rad_s: 1e-3,
        };
        v.environment.ground = false;
        v.space.applied_forces = vec![applied(ForceTarget::Lead, [0.0; 3], 0.0, 1.0)];
        v.space.electrodynamic = Some(ElectrodynamicConfig {
            current_a: 1.0,
            magnetic_field_t: [0.0, 0.0, 1e-5],
            ..Default::default()
        });
        let y0 = initial_state(&Params::new(&v).unwrap()).unwrap();
        v.space.quads = vec![edge_quad(&y0, 3, 0.5, 0.0)];
        assert_eq!(
            names(&v),
            [
                "tension",
                "edge contacts",
                "electrodynamic",
                "Hill-frame field",
                "applied forces",
                "face contacts"
            ]
        );
    }
}
