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
//! Three passes, all O(n) and allocation-free: (1) air at every flying node;
//! (2) every element: its geometry ([`ElementGeometry`]), its Voigt tension
//! ([`voigt_tension`]) and its line drag on both end nodes; (3) every node:
//! field acceleration, projectile drag on the end bodies, and F/m. The reel's
//! s'' comes from the exit element's tension ([`Reel`]).

use nalgebra::Vector3;

use crate::chain::Chain;
use crate::config::{Damping, Deployment, EndMotion, SystemConfig};
use crate::drag_table::DragTable;
use crate::environment::EnvironmentModel;
use crate::forces::line_drag::LineDrag;
use crate::forces::projectile_drag::projectile_drag;
use crate::geometry::ElementGeometry;
use crate::integrator::{Direction, OdeSystem};
use crate::reel::{Reel, ReelMode};
use crate::tension::voigt_tension;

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
}

/// Kinds of event the model monitors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
}

/// Discrete state of a run: what changes only at events.
#[derive(Debug, Clone, PartialEq)]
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
}

/// Scratch memory of the right-hand side (sized once).
#[derive(Debug, Clone)]
struct Scratch {
    force: Vec<Vector3<f64>>,
    v_air: Vec<Vector3<f64>>,
    density: Vec<f64>,
    sound: Vec<f64>,
    tension: Vec<f64>,
    geometry: Vec<ElementGeometry>,
    last_t: f64,
}

/// The per-run ODE system: parameters (shared), discrete state and scratch.
#[derive(Debug, Clone)]
pub struct TetherOde<'a> {
    /// Shared parameters.
    pub p: &'a Params,
    /// Discrete state.
    pub mode: Mode,
    events: Vec<EventKind>,
    scratch: Scratch,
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

impl Params {
    /// Derives the parameters of a configuration (validated first).
    pub fn new(config: &SystemConfig) -> Result<Self, crate::error::ConfigError> {
        config.validate()?;
        let t = &config.tether;
        let chain = Chain::new(t.length_m, t.linear_density_kg_m, t.beads);
        let method = match config.deployment {
            Deployment::PopOut => Method::PopOut,
            Deployment::AllOut { .. } => Method::AllOut,
            Deployment::FullyDeployed { .. } => Method::FullyDeployed,
        };
        let env = EnvironmentModel::from_config(&config.environment);
        let has_air = env.has_air();
        let element_k: Vec<f64> = chain.rest_length_m.iter().map(|l| t.axial_stiffness_n / l).collect();
        let element_c = element_k
            .iter()
            .zip(&chain.rest_length_m)
            .map(|(k, l)| match t.damping {
                Damping::Ratio { ratio } => 2.0 * ratio * (k * chain.bead_mass_kg).sqrt(),
                Damping::Viscous { coefficient_n_s } => coefficient_n_s / l,
            })
            .collect();
        Ok(Params {
            element_k,
            element_c,
            reel: Reel {
                law: config.reel.resistance.clone(),
                friction_n: config.reel.friction_n,
                spool_mass_kg: config.reel.mass_kg,
                line_density_kg_m: t.linear_density_kg_m,
                length_m: t.length_m,
            },
            lead_drag: config
                .lead
                .drag
                .scaled(config.lead.drag_ratio)
                .map_err(|e| e.within("lead"))?,
            follower_drag: config
                .follower
                .drag
                .scaled(config.follower.drag_ratio)
                .map_err(|e| e.within("follower"))?,
            line_drag: LineDrag {
                diameter_m: t.diameter_m,
                skin_friction_cd: t.skin_friction_cd,
                flat_plate_cd: t.flat_plate_cd,
            },
            exit_min_length_m: config.solver.exit_min_length_fraction * chain.interior_length_m,
            chain,
            env,
            method,
            has_air,
            config: config.clone(),
        })
    }

    /// Number of nodes n + 1.
    pub fn nodes(&self) -> usize {
        self.chain.nodes()
    }

    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        6 * self.nodes() + 2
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
        let reel = if joined || p.method == Method::FullyDeployed {
            ReelMode::Locked
        } else {
            ReelMode::Running
        };
        let mut ode = TetherOde {
            p,
            mode: Mode {
                joined,
                released: if p.method == Method::PopOut { 0 } else { n - 1 },
                reel,
                down: vec![false; nodes],
                snatch_pending: false,
            },
            events: Vec::with_capacity(nodes + 8),
            scratch: Scratch {
                force: vec![Vector3::zeros(); nodes],
                v_air: vec![Vector3::zeros(); nodes],
                density: vec![0.0; nodes],
                sound: vec![1.0; nodes],
                tension: vec![0.0; n],
                geometry: vec![
                    ElementGeometry {
                        unit: Vector3::zeros(),
                        length_m: 0.0,
                        length_rate_m_s: 0.0
                    };
                    n
                ],
                last_t: f64::NAN,
            },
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
        let p = self.p;
        let n = p.chain.elements;
        let m = self.first_airborne();
        let rate = if self.mode.reel == ReelMode::Running {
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
    fn stiffness_and_damping(&self, spec: &ElementSpec, bead_mass: f64) -> (f64, f64) {
        let t = &self.p.config.tether;
        let k = t.axial_stiffness_n / spec.stiffness_length_m;
        let c = match t.damping {
            Damping::Ratio { ratio } => 2.0 * ratio * (k * bead_mass).sqrt(),
            Damping::Viscous { coefficient_n_s } => coefficient_n_s / spec.stiffness_length_m,
        };
        (k, c)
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
        let t = voigt_tension(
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

    /// Rebuilds the list of monitored events from the discrete state (call
    /// after every change of mode).
    pub fn rebuild_events(&mut self) {
        self.events.clear();
        let p = self.p;
        let n = p.chain.elements;
        if self.mode.joined {
            self.events.push(EventKind::Separation);
        } else {
            if p.method == Method::PopOut
                && self.mode.released < n - 1
                && self.mode.reel != ReelMode::Locked
            {
                self.events
                    .push(EventKind::Release(n - 1 - self.mode.released));
            }
            match self.mode.reel {
                ReelMode::Running => {
                    self.events.push(EventKind::LineFullyOut);
                    self.events.push(EventKind::ReelStall);
                }
                ReelMode::Stalled => self.events.push(EventKind::ReelRestart),
                ReelMode::Locked => {}
            }
            if self.mode.snatch_pending {
                self.events.push(EventKind::Snatch);
            }
        }
        if p.config.environment.ground {
            for i in 0..=n {
                if self.is_flying(i) && matches!(p.motion(i), EndMotion::Free) {
                    self.events.push(EventKind::Ground(i));
                }
            }
        }
    }

    /// Value of the event function of `kind` at (t, y).
    pub fn event_value(&self, kind: EventKind, t: f64, y: &[f64]) -> f64 {
        let p = self.p;
        match kind {
            EventKind::Separation => t - p.config.initial.separation_time_s,
            EventKind::Release(j) => {
                let (s, _) = self.line_out(y);
                let m = self.first_airborne();
                let exit = s - p.chain.suffix_length_m[m];
                exit - (p.chain.rest_length_m[j] + p.exit_min_length_m)
            }
            EventKind::LineFullyOut => y[p.reel_index()] - p.config.tether.length_m,
            EventKind::ReelStall => y[p.reel_index() + 1],
            EventKind::ReelRestart => {
                let (s, _) = self.line_out(y);
                self.exit_tension(y) - p.reel.resistance_n(s, 0.0)
            }
            EventKind::Snatch => {
                let n = p.chain.elements;
                (pos(y, n) - pos(y, 0)).dot(&(vel(y, n) - vel(y, 0)))
            }
            EventKind::Ground(i) => y[6 * i + 2],
        }
    }
}

impl OdeSystem for TetherOde<'_> {
    fn dim(&self) -> usize {
        self.p.dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let p = self.p;
        let n = p.chain.elements;
        let m = self.first_airborne();
        let (s, rate) = self.line_out(y);
        let bead_mass = self.bead_mass(s);
        let has_air = p.has_air;
        let exit = self.element(0, s, rate).expect("there is always an exit element");
        let (k_exit, c_exit) = self.stiffness_and_damping(&exit, bead_mass);
        let end_mass = [self.node_mass(0, s), self.node_mass(n, s)];
        let mode = &self.mode;
        let sc = &mut self.scratch;
        dydt.fill(0.0);

        // Released elements' stiffness, damping and rest length scale with
        // line out in all-out deployment only.
        let l = p.config.tether.length_m;
        let running = mode.reel == ReelMode::Running;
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
        // Beads that fly freely get their acceleration as soon as both their
        // elements are done; everything else waits for the general pass.
        let fast_beads = !mode.joined;

        // Air at the lead and at the first airborne node.
        air_at(p, sc, y, 0, true);
        air_at(p, sc, y, first, first == n);
        sc.force[0] = Vector3::zeros();
        sc.force[first] = Vector3::zeros();

        // The exit element (its length and stiffness follow the reel).
        let exit_tension = apply_element(p, sc, y, &exit, k_exit, c_exit, 0);

        // Released elements, one sweep: element e joins nodes e and e + 1;
        // after it, node e has all its forces.
        let inv_bead_mass = 1.0 / bead_mass;
        for e in first..n {
            let b = e + 1;
            air_at(p, sc, y, b, b == n);
            sc.force[b] = Vector3::zeros();
            let full = p.chain.rest_length_m[e];
            let spec = ElementSpec {
                a: e,
                b,
                rest_m: full * rest_scale,
                rest_rate_m_s: full * rate_scale,
                stiffness_length_m: full,
            };
            apply_element(p, sc, y, &spec, p.element_k[e] * k_scale, p.element_c[e] * c_scale, e);
            if fast_beads && !mode.down[e] {
                let a = sc.force[e] * inv_bead_mass + p.env.field_acceleration(&pos(y, e), &vel(y, e));
                dydt[6 * e..6 * e + 3].copy_from_slice(&y[6 * e + 3..6 * e + 6]);
                dydt[6 * e + 3..6 * e + 6].copy_from_slice(a.as_slice());
            }
        }

        // The end bodies (and, while joined, everything): field, projectile
        // drag, acceleration.
        let mut total_force = Vector3::zeros();
        let mut total_mass = 0.0;
        for i in std::iter::once(0).chain(m..=n) {
            let is_end = i == 0 || i == n;
            if !is_end && fast_beads {
                continue;
            }
            let pi = pos(y, i);
            let vi = vel(y, i);
            let mass = if i == 0 {
                end_mass[0]
            } else if i == n {
                end_mass[1]
            } else {
                bead_mass
            };
            let mut f = sc.force[i] + p.env.field_acceleration(&pi, &vi) * mass;
            if has_air && is_end {
                let (table, body) = if i == 0 {
                    (&p.lead_drag, &p.config.lead)
                } else {
                    (&p.follower_drag, &p.config.follower)
                };
                f += projectile_drag(table, 1.0, body.reference_area_m2, sc.density[i], sc.sound[i], &sc.v_air[i]);
            }
            if mode.joined {
                total_force += f;
                total_mass += mass;
                continue;
            }
            if mode.down[i] {
                continue;
            }
            let motion = if is_end { p.motion(i) } else { &EndMotion::Free };
            match motion {
                EndMotion::Free => {
                    dydt[6 * i..6 * i + 3].copy_from_slice(vi.as_slice());
                    let a = f / mass;
                    dydt[6 * i + 3..6 * i + 6].copy_from_slice(a.as_slice());
                }
                EndMotion::Fixed => {}
                EndMotion::PrescribedVelocity { .. } => {
                    dydt[6 * i..6 * i + 3].copy_from_slice(vi.as_slice());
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
        }

        // Reel.
        let r = p.reel_index();
        if p.method != Method::FullyDeployed {
            dydt[r] = if running { rate } else { 0.0 };
            dydt[r + 1] = p.reel.acceleration_m_s2(mode.reel, s, rate, exit_tension);
        }
        sc.last_t = t;
    }

    fn max_events(&self) -> usize {
        self.p.nodes() + 8
    }

    fn n_events(&self) -> usize {
        self.events.len()
    }

    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        for (gi, kind) in g.iter_mut().zip(self.events.iter()) {
            *gi = self.event_value(*kind, t, y);
        }
    }

    fn event_direction(&self, i: usize) -> Direction {
        match self.events[i] {
            EventKind::ReelStall | EventKind::Snatch | EventKind::Ground(_) => Direction::Falling,
            _ => Direction::Rising,
        }
    }

    fn component_name(&self, i: usize) -> String {
        let nodes = self.p.nodes();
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

/// Stores the air (density, air-relative velocity, and for end bodies the
/// speed of sound) at node `i`.
#[inline(always)]
fn air_at(p: &Params, sc: &mut Scratch, y: &[f64], i: usize, with_sound: bool) {
    if p.has_air {
        let pi = pos(y, i);
        if with_sound || i == 0 {
            let air = p.env.air(&pi);
            sc.density[i] = air.density_kg_m3;
            sc.sound[i] = air.speed_of_sound_m_s;
        } else {
            sc.density[i] = p.env.air_density(&pi);
        }
        sc.v_air[i] = vel(y, i) - p.env.wind(&pi);
    }
}

/// Adds one element's tension and line drag to the node forces; stores its
/// tension and geometry under index `idx`; returns the tension, N.
#[inline(always)]
fn apply_element(
    p: &Params,
    sc: &mut Scratch,
    y: &[f64],
    spec: &ElementSpec,
    k: f64,
    c: f64,
    idx: usize,
) -> f64 {
    let g = ElementGeometry::between(&pos(y, spec.a), &vel(y, spec.a), &pos(y, spec.b), &vel(y, spec.b));
    let tension = voigt_tension(k, c, spec.rest_m, spec.rest_rate_m_s, g.length_m, g.length_rate_m_s);
    let f = g.unit * tension;
    sc.force[spec.a] += f;
    sc.force[spec.b] -= f;
    if p.has_air {
        for node in [spec.a, spec.b] {
            sc.force[node] += p.line_drag.on_node(sc.density[node], spec.rest_m, &g.unit, &sc.v_air[node]);
        }
    }
    sc.tension[idx] = tension;
    sc.geometry[idx] = g;
    tension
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
