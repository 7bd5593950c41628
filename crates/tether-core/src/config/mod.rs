//! The system to simulate, in SI units, with its validation.
//!
//! Every field documents its unit, default (as used by the scenario files)
//! and allowed range. [`SystemConfig::validate`] checks all of them and names
//! the offending parameter by its scenario key path.

use serde::{Deserialize, Serialize};

use crate::atmosphere::Atmosphere;
use crate::drag_table::DragTable;
use crate::error::ConfigError;
use crate::integrator::{
    AnyMethod, Auto, Dopri5, IntegrationError, MethodKind, PiController, Rosenbrock, RosenbrockKind,
};
use crate::reel::ResistanceLaw;
use crate::units::{mass_from_weight_lbf, FOOT_M, POUND_FORCE_N, STANDARD_GRAVITY_M_S2};

pub mod rigid;
pub mod space;
pub use rigid::{BodyAeroConfig, RigidBodyConfig};
pub use space::{
    AppliedForceConfig, CircuitConfig, ContactParameters, DipoleConfig, ElectrodynamicConfig,
    ForceTarget, QuadConfig, RetrievalConfig, RetrievalLaw, SeveranceConfig, SkipRopeConfig,
    SpaceConfig, DEFAULT_ENTANGLED_WRAP_TURNS, DEFAULT_QUAD_FRICTION, DEFAULT_QUAD_RESTITUTION,
};

/// A 3-vector in SI units (x forward, y to the side, z up).
pub type Vec3 = [f64; 3];

/// How an end body moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum EndMotion {
    /// Moves under the forces acting on it (default).
    #[default]
    Free,
    /// Held at its initial position (an anchor).
    Fixed,
    /// Moves at a constant velocity, m/s, whatever the forces (a towing aircraft).
    PrescribedVelocity {
        /// Velocity, m/s.
        velocity_m_s: Vec3,
    },
    /// Follows a time history of positions or velocities whatever the
    /// forces (a manoeuvring tow aircraft; [`crate::history`]).
    Path {
        /// The table.
        path: crate::history::MotionPath,
    },
}

/// The axes a force history is given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ForceAxes {
    /// The simulation frame (default).
    #[default]
    World,
    /// The body axes of a rigid end body (turned with its attitude).
    Body,
}

/// A force against time on one node (`[[force_history]]`,
/// [`crate::history`]): linear between the points, the first / last value held outside, acting at the node (a
/// rigid end: at its attachment point).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceHistoryConfig {
    /// The node it acts on.
    pub target: ForceTarget,
    /// The axes of the force (default the simulation frame).
    #[serde(default)]
    pub axes: ForceAxes,
    /// The force, N, against time, s.
    pub force: crate::history::VectorHistory,
}

/// One end body: the lead (node 0) or the follower (node n).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyConfig {
    /// Mass of the body alone, kg (> 0). For the lead this excludes the
    /// tether line, which is added while it is on the reel.
    pub mass_kg: f64,
    /// Drag reference area S, m² (>= 0).
    pub reference_area_m2: f64,
    /// Drag coefficient against Mach number.
    pub drag: DragTable,
    /// Multiplier on the drag table (> 0; default 1). The thesis scales the
    /// lead's curve by the follower/lead drag-coefficient ratio.
    pub drag_ratio: f64,
    /// How the body moves (default free).
    pub motion: EndMotion,
    /// Rigid-body properties (six degrees of freedom); `None` (default): a
    /// point mass. A fixed or prescribed rigid end holds or moves its
    /// attachment point and turns about it.
    #[serde(default)]
    pub rigid: Option<RigidBodyConfig>,
}

/// Damping of the Voigt tether elements.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Damping {
    /// Element damping ratio ζ (>= 0): `c_i = 2 ζ √(k_i m_b)` with `m_b` the
    /// bead mass. The thesis' "damping constant 0.30" read this way.
    Ratio {
        /// Damping ratio, dimensionless.
        ratio: f64,
    },
    /// Material viscous coefficient ηA, N·s (>= 0): `c_i = ηA / l_i`, the
    /// damping analogue of `k_i = EA / l_i`.
    Viscous {
        /// ηA in N·s.
        coefficient_n_s: f64,
    },
}

/// The tether line and its discretisation into beads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TetherConfig {
    /// Unstretched length L, m (> 0).
    pub length_m: f64,
    /// Mass per unit length, kg/m (> 0).
    pub linear_density_kg_m: f64,
    /// Line diameter, m (>= 0).
    pub diameter_m: f64,
    /// Axial stiffness EA, N (force per unit strain, > 0).
    pub axial_stiffness_n: f64,
    /// Element damping.
    pub damping: Damping,
    /// Skin-friction drag coefficient C_sf along the line (>= 0).
    pub skin_friction_cd: f64,
    /// Flat-plate drag coefficient C_fp normal to the line (>= 0).
    pub flat_plate_cd: f64,
    /// Number of beads n−1 between the two bodies (>= 1); elements = beads + 1.
    pub beads: usize,
    /// The elements' axial law: strain → tension (default linear, `T = EA ε`
    /// plus the damping term; see [`AxialLaw`]).
    #[serde(default, skip_serializing_if = "AxialLaw::is_linear")]
    pub axial_law: AxialLaw,
    /// Bending stiffness EI, N·m² (>= 0; default 0 = no bending; see
    /// [`forces::bending`](crate::forces::bending)). Needs a fully deployed
    /// line.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bending_stiffness_n_m2: f64,
    /// Clamp tangent at the lead (node 0): the direction the line leaves a
    /// fixed lead in (dimensionless, normalised; default none = a free
    /// hinge). Needs `bending_stiffness_n_m2 > 0` and a fixed lead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lead_tangent: Option<Vec3>,
    /// Clamp tangent at the follower (node n), as `lead_tangent`: the
    /// direction the line leaves a fixed follower in, into the line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub follower_tangent: Option<Vec3>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The axial law of the tether elements: the tension `T` of an element of
/// strain `ε = k (d − l) / EA` (with `k` the element's stiffness EA/l, so
/// `ε = (d − l)/l` for an element of its full rest length) and strain rate
/// `ε̇`. Every law carries no compression (`T = 0` for `ε <= 0`) and is
/// clamped at zero (the damping term never makes an element push).
///
/// | law | tension |
/// |---|---|
/// | linear (default) | `T = EA ε + c (ḋ − l̇)` (today's Voigt element) |
/// | table | `T = T_tab(ε) + c (ḋ − l̇)`, `T_tab` piecewise linear through the table |
/// | viscoelastic | `T = EA (ε + α ε²/2) + (1 + α ε) c (ḋ − l̇)` |
///
/// `c` is the element's damping coefficient (from `tether.damping_ratio` or
/// `tether.damping_coefficient`, with EA as the reference stiffness).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum AxialLaw {
    /// `T = EA ε` (the tension-only Voigt element; default).
    #[default]
    Linear,
    /// A measured strain–tension curve, piecewise linear between its
    /// points. The strains start at 0 and increase strictly, the tensions
    /// start at 0 and never decrease, and the last segment has a positive
    /// slope; beyond the last point the curve is extended with the slope of
    /// its last segment.
    Table {
        /// Strains, dimensionless (first 0, strictly increasing).
        strain: Vec<f64>,
        /// Tensions at those strains, N (first 0, non-decreasing).
        tension_n: Vec<f64>,
    },
    /// A Kelvin–Voigt element whose stiffness and damping vary with strain
    /// in proportion: tangent stiffness `EA (1 + α ε)`, damping
    /// `(1 + α ε) c`, so `T = EA (ε + α ε²/2) + (1 + α ε) c (ḋ − l̇)`.
    Viscoelastic {
        /// Stiffening coefficient α, dimensionless (> −1, so the tangent
        /// stiffness stays positive up to 100 % strain; 0 = linear Voigt).
        stiffening: f64,
    },
}

impl AxialLaw {
    /// Whether this is the default linear law.
    pub fn is_linear(&self) -> bool {
        matches!(self, AxialLaw::Linear)
    }

    /// Checks the law (the error names `tether.tension_table` or
    /// `tether.stiffening`, the value and what is expected).
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            AxialLaw::Linear => Ok(()),
            AxialLaw::Viscoelastic { stiffening } => check(
                stiffening.is_finite() && *stiffening > -1.0,
                "tether.stiffening",
                *stiffening,
                "",
                "a finite value > -1 (the tangent stiffness EA (1 + stiffening * strain) must \
                 stay positive up to 100 % strain)",
            ),
            AxialLaw::Table { strain, tension_n } => {
                Self::check_table(strain, tension_n).map_err(|e| e.within("tether.tension_table"))
            }
        }
    }

    /// Checks a strain–tension table (strains dimensionless, tensions N);
    /// the error's key is `strain[i]` or `tension[i]` (or empty for the
    /// table as a whole).
    pub fn check_table(strain: &[f64], tension_n: &[f64]) -> Result<(), ConfigError> {
        if strain.len() != tension_n.len() {
            return Err(ConfigError::new(
                "tension",
                format!("{} strains and {} tensions", strain.len(), tension_n.len()),
                "as many tensions as strains",
            ));
        }
        if strain.len() < 2 {
            return Err(ConfigError::new(
                "strain",
                format!("{} point(s)", strain.len()),
                "at least 2 points (strain 0, tension 0 first)",
            ));
        }
        for (i, (&e, &t)) in strain.iter().zip(tension_n).enumerate() {
            check(
                e.is_finite(),
                &format!("strain[{i}]"),
                e,
                "",
                "a finite number",
            )?;
            check(
                t.is_finite(),
                &format!("tension[{i}]"),
                t,
                "N",
                "a finite number",
            )?;
        }
        check(
            strain[0] == 0.0,
            "strain[0]",
            strain[0],
            "",
            "0 (the table starts unstretched)",
        )?;
        check(
            tension_n[0] == 0.0,
            "tension[0]",
            tension_n[0],
            "N",
            "0 (no tension at zero strain)",
        )?;
        for i in 1..strain.len() {
            check(
                strain[i] > strain[i - 1],
                &format!("strain[{i}]"),
                strain[i],
                "",
                &format!(
                    "a strain above the previous one ({}): strains must increase strictly",
                    strain[i - 1]
                ),
            )?;
            check(
                tension_n[i] >= tension_n[i - 1],
                &format!("tension[{i}]"),
                tension_n[i],
                "N",
                &format!(
                    "a tension >= the previous one ({} N): the law must be monotone",
                    tension_n[i - 1]
                ),
            )?;
        }
        let last = strain.len() - 1;
        check(
            tension_n[last] > tension_n[last - 1],
            &format!("tension[{last}]"),
            tension_n[last],
            "N",
            &format!(
                "a tension above the previous one ({} N): the last segment's slope is the \
                 extrapolation beyond the table and must be positive",
                tension_n[last - 1]
            ),
        )
    }

    /// The largest slope dT/dε of a table, N (the default EA of the table
    /// law).
    pub fn table_max_slope_n(strain: &[f64], tension_n: &[f64]) -> f64 {
        strain
            .windows(2)
            .zip(tension_n.windows(2))
            .map(|(e, t)| (t[1] - t[0]) / (e[1] - e[0]))
            .fold(0.0, f64::max)
    }
}

/// The reel on the lead body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReelConfig {
    /// Spool radius r, m (> 0).
    pub radius_m: f64,
    /// Spool mass without line, kg (>= 0). Spool inertia is
    /// `I_r = (m_reel + m_l (L − s)) r² / 2`.
    pub mass_kg: f64,
    /// Resistance law F_r(s, s').
    pub resistance: ResistanceLaw,
    /// Constant friction added to the law while the reel turns, N (>= 0;
    /// the "+ 1" term of eqs. 23–24, default 0).
    pub friction_n: f64,
}

/// How the line gets into the air.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case")]
pub enum Deployment {
    /// Beads start on the lead and are released one by one as line pays out.
    PopOut,
    /// Every bead is in the air from the start; element lengths, bead masses,
    /// stiffness and damping scale with line out s.
    AllOut {
        /// Line already out at the start, m (0 <= s0 < L).
        initial_line_out_m: f64,
        /// Direction in which the initial line lies from the lead (unit
        /// vector; `None`: opposite to the lead's initial velocity, or −x).
        direction: Option<Vec3>,
    },
    /// The whole line is out from the start, straight and unstretched, and
    /// there is no reel.
    FullyDeployed {
        /// Direction from the lead to the follower (`None`: opposite to the
        /// lead's initial velocity, or −x when it is zero).
        direction: Option<Vec3>,
    },
}

/// Initial state and separation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InitialConditions {
    /// Lead position at t = 0, m (z is the altitude above the ground).
    pub lead_position_m: Vec3,
    /// Lead velocity at t = 0, m/s.
    pub lead_velocity_m_s: Vec3,
    /// Follower velocity at t = 0, m/s (`None`: the lead's).
    pub follower_velocity_m_s: Option<Vec3>,
    /// Separation time, s (>= 0): before it the whole system moves as one
    /// rigid body and the reel is locked.
    pub separation_time_s: f64,
    /// The shape a fully deployed line starts in (`deployment.initial_shape`;
    /// default straight and unstretched; see [`InitialShape`]).
    #[serde(default, skip_serializing_if = "InitialShape::is_straight")]
    pub shape: InitialShape,
    /// Fully deployed: the distance from the lead to the follower at the
    /// start along the line's direction, m (`deployment.span`; `None`: the
    /// tether length). A straight line shorter than its span starts
    /// stretched, a longer one slack (the nodes evenly spread on the
    /// chord); with a fixed follower it is where the follower is held.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub span_m: Option<f64>,
}

/// The initial shape of a fully deployed line
/// (`deployment.initial_shape`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum InitialShape {
    /// Straight along the deployment direction, every node moving with the
    /// velocity interpolated between the ends' (default).
    #[default]
    Straight,
    /// The static equilibrium under the initial conditions (hanging, or
    /// towed at the held end's constant velocity), found by Newton's method
    /// ([`crate::equilibrium`]); every node starts with the held end's
    /// velocity.
    Equilibrium {
        /// Convergence tolerance, dimensionless (`deployment.equilibrium_tolerance`,
        /// default 1e-9, in (0, 0.01]): the full Newton correction is below
        /// this × the tether length at every node.
        tolerance: f64,
        /// Most Newton iterations (`deployment.equilibrium_max_iterations`,
        /// default 500, >= 1).
        max_iterations: u32,
    },
}

impl InitialShape {
    /// The default tolerance of the equilibrium solve, dimensionless.
    pub const DEFAULT_TOLERANCE: f64 = 1e-9;
    /// The default iteration budget of the equilibrium solve.
    pub const DEFAULT_MAX_ITERATIONS: u32 = 500;

    /// The equilibrium start with the default solver settings.
    pub fn equilibrium() -> Self {
        InitialShape::Equilibrium {
            tolerance: Self::DEFAULT_TOLERANCE,
            max_iterations: Self::DEFAULT_MAX_ITERATIONS,
        }
    }

    /// Whether this is the default straight start.
    pub fn is_straight(&self) -> bool {
        matches!(self, InitialShape::Straight)
    }
}

/// The reference frame the system moves in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Frame {
    /// Flat, non-rotating Earth: x forward, y to the side, z up, uniform
    /// gravity −g ẑ, the atmosphere by altitude z (default).
    #[default]
    FlatEarth,
    /// A frame moving with a station on a circular orbit (Hill /
    /// Clohessy–Wiltshire): origin at the station, x along-track (direction
    /// of motion), y cross-track (along the orbit normal × …, completing a
    /// right-handed set), z radial (away from the Earth). Every mass feels
    /// the gravity gradient and Coriolis terms
    /// `a = (−2n ż, −n² y, 3n² z + 2n ẋ)`. `gravity_m_s2` is not used.
    Orbital {
        /// Orbit mean motion n, rad/s (> 0; ≈ 1.13e-3 for a 400 km orbit).
        mean_motion_rad_s: f64,
    },
}

/// Gravity, air and wind: flat Earth (z up, ground at z = 0) or an orbital
/// frame ([`Frame`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Environment {
    /// Reference frame (default flat Earth).
    #[serde(default)]
    pub frame: Frame,
    /// Gravitational acceleration, m/s² (>= 0; default 9.80665).
    pub gravity_m_s2: f64,
    /// Atmosphere model (default US 1976).
    pub atmosphere: Atmosphere,
    /// Wind velocity W₀, m/s (default zero): the wind everywhere with the
    /// uniform profile, the wind at the reference altitude with a power or
    /// log law ([`crate::wind`]).
    pub wind_m_s: Vec3,
    /// How the wind varies with altitude (default uniform: `wind_m_s`
    /// everywhere).
    #[serde(default)]
    pub wind_profile: crate::wind::WindProfile,
    /// A gust added to the wind, against time (default none).
    #[serde(default)]
    pub gust: Option<crate::wind::GustTable>,
    /// Seeded turbulence added to the wind (default none;
    /// [`crate::turbulence`]). Flat Earth only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turbulence: Option<crate::turbulence::TurbulenceConfig>,
    /// Whether the ground plane z = 0 stops bodies and beads (default true).
    pub ground: bool,
    /// How the ground acts (`environment.ground_contact`): `None` (default)
    /// = a node that reaches it stops there for good (an event); `Some` = a
    /// penalty contact with friction and lift-off
    /// ([`forces::ground_contact`](crate::forces::ground_contact)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_contact: Option<GroundContactConfig>,
}

/// The ground as a stiff damped contact with regularised Coulomb friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundContactConfig {
    /// Natural frequency f of a node on the contact, Hz (> 0; default 50):
    /// stiffness m (2π f)² per node of mass m.
    pub frequency_hz: f64,
    /// Damping ratio ζ of the normal contact (>= 0; default 1).
    pub damping_ratio: f64,
    /// Coulomb friction coefficient μ (>= 0; default 0.5).
    pub friction: f64,
    /// Slip speed v_ε of the friction's regularisation, m/s (> 0; default
    /// 0.01).
    pub slip_speed_m_s: f64,
}

impl Default for GroundContactConfig {
    fn default() -> Self {
        GroundContactConfig {
            frequency_hz: 50.0,
            damping_ratio: 1.0,
            friction: 0.5,
            slip_speed_m_s: 0.01,
        }
    }
}

/// Integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverConfig {
    /// Simulated end time, s (> 0; the run starts at 0).
    pub end_time_s: f64,
    /// Relative tolerance (default 1e-6, > 0).
    pub rtol: f64,
    /// Absolute tolerance, in the state's SI units (default 1e-6, > 0).
    pub atol: f64,
    /// Largest step, s (`None`: unbounded).
    pub max_step_s: Option<f64>,
    /// Pop-out: the shortest exit element, as a fraction of the interior
    /// element length (0 < f < 0.5, default 0.25). A bead is released when
    /// the exit line reaches its element's length plus this, so the new exit
    /// element is never shorter (see `deployment`).
    pub exit_min_length_fraction: f64,
    /// Largest number of steps before the run fails (default 10⁷).
    pub max_steps: u64,
    /// Integration method (`simulation.integrator`: `"auto"`,
    /// `"dopri5"` or `"rosenbrock"`; default `"auto"`; see
    /// [`MethodKind`]).
    #[serde(default)]
    pub method: MethodKind,
    /// Weight β of the previous step's error in the PI step-size
    /// controller (`simulation.controller_beta`), dimensionless, in
    /// `[0, 0.2]`; default 0.04 (Hairer's DOPRI5). 0 gives the classical I
    /// controller. The exponent of the current error is `α = 0.2 − 0.75 β`
    /// (see [`PiController`]).
    #[serde(default = "default_controller_beta")]
    pub controller_beta: f64,
}

fn default_controller_beta() -> f64 {
    PiController::default().beta
}

impl SolverConfig {
    /// The integration method these settings describe (tolerances, largest
    /// step, step budget, controller), after the checks of
    /// [`SystemConfig::validate`]; the error names the scenario key.
    pub fn build_method(&self) -> Result<AnyMethod, ConfigError> {
        self.validate()?;
        let map = |e: IntegrationError| {
            let key = match &e {
                IntegrationError::InvalidParameter { name, .. } => match *name {
                    "h_max" => "simulation.max_step",
                    "beta" => "simulation.controller_beta",
                    "rtol" => "simulation.rtol",
                    "atol" => "simulation.atol",
                    "max_steps" => "simulation.max_steps",
                    _ => "simulation",
                },
                _ => "simulation",
            };
            ConfigError::new(key, e.to_string(), "valid integrator settings")
        };
        let controller = PiController {
            beta: self.controller_beta,
            ..PiController::default()
        };
        match self.method {
            MethodKind::Dopri5 => {
                let mut m = Dopri5::new(self.rtol, self.atol)
                    .and_then(|m| m.with_max_steps(self.max_steps))
                    .and_then(|m| m.with_controller(controller))
                    .map_err(map)?;
                if let Some(h) = self.max_step_s {
                    m = m.with_h_max(h).map_err(map)?;
                }
                Ok(AnyMethod::Dopri5(m))
            }
            MethodKind::Rosenbrock | MethodKind::Rodas4p => {
                let kind = if self.method == MethodKind::Rodas4p {
                    RosenbrockKind::Rodas4p
                } else {
                    RosenbrockKind::Ros34pw2
                };
                let mut m = Rosenbrock::new(self.rtol, self.atol)
                    .map(|m| m.with_kind(kind))
                    .and_then(|m| m.with_max_steps(self.max_steps))
                    .map_err(map)?;
                if let Some(h) = self.max_step_s {
                    m = m.with_h_max(h).map_err(map)?;
                }
                Ok(AnyMethod::Rosenbrock(m))
            }
            MethodKind::Auto => {
                let mut a = Auto::new(self.rtol, self.atol).map_err(map)?;
                a.dopri5 = a
                    .dopri5
                    .with_max_steps(self.max_steps)
                    .and_then(|m| m.with_controller(controller))
                    .map_err(map)?;
                a.rosenbrock = a.rosenbrock.with_max_steps(self.max_steps).map_err(map)?;
                if let Some(h) = self.max_step_s {
                    a.dopri5 = a.dopri5.with_h_max(h).map_err(map)?;
                    a.rosenbrock = a.rosenbrock.with_h_max(h).map_err(map)?;
                }
                Ok(AnyMethod::Auto(Box::new(a)))
            }
        }
    }

    /// Checks every field against its documented range; the error names
    /// the scenario key (`simulation.*`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = self;
        positive("simulation.end_time", s.end_time_s, "s")?;
        check(
            s.rtol.is_finite() && s.rtol >= 1e-14 && s.rtol <= 1.0,
            "simulation.rtol",
            s.rtol,
            "",
            "a relative tolerance from 1e-14 to 1",
        )?;
        positive("simulation.atol", s.atol, "")?;
        if let Some(h) = s.max_step_s {
            positive("simulation.max_step", h, "s")?;
        }
        check(
            s.exit_min_length_fraction.is_finite()
                && s.exit_min_length_fraction > 0.0
                && s.exit_min_length_fraction < 0.5,
            "simulation.exit_min_length_fraction",
            s.exit_min_length_fraction,
            "",
            "a fraction of the element length in (0, 0.5)",
        )?;
        check(
            s.max_steps >= 1,
            "simulation.max_steps",
            s.max_steps as f64,
            "",
            "at least 1",
        )?;
        check(
            (0.0..=0.2).contains(&s.controller_beta),
            "simulation.controller_beta",
            s.controller_beta,
            "",
            "a PI step-size controller weight from 0 to 0.2 (0: the plain I controller; default 0.04)",
        )
    }
}

/// Definition of steady state after the line is fully out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyStateConfig {
    /// Band on the follower–lead speed difference `| |v_f| − |v_l| |`, m/s
    /// (> 0, default 0.6096 = 2 ft/s). Time to steady state is the last time
    /// after full deployment at which the speed difference is outside this
    /// band (see [`crate::summary`]).
    pub relative_speed_band_m_s: f64,
}

/// Everything that defines a run, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SystemConfig {
    /// Lead body (node 0), carrying the reel.
    pub lead: BodyConfig,
    /// Follower body (node n).
    pub follower: BodyConfig,
    /// The line.
    pub tether: TetherConfig,
    /// The reel.
    pub reel: ReelConfig,
    /// Deployment method.
    pub deployment: Deployment,
    /// Initial conditions.
    pub initial: InitialConditions,
    /// Environment.
    pub environment: Environment,
    /// Integration settings.
    pub solver: SolverConfig,
    /// Steady-state definition.
    pub steady_state: SteadyStateConfig,
    /// Space-tether features: structure quads and contact, extra forces,
    /// severance, retrieval (default none; see [`space`]).
    #[serde(default)]
    pub space: SpaceConfig,
    /// Forces against time on nodes (default none; [`crate::history`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub force_histories: Vec<ForceHistoryConfig>,
}

pub(crate) fn check(
    ok: bool,
    key: &str,
    value: f64,
    unit: &str,
    expected: &str,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        let v = if unit.is_empty() {
            format!("{value}")
        } else {
            format!("{value} {unit}")
        };
        Err(ConfigError::new(key, v, expected))
    }
}

pub(crate) fn positive(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    check(v.is_finite() && v > 0.0, key, v, unit, "a finite value > 0")
}

pub(crate) fn non_negative(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    check(
        v.is_finite() && v >= 0.0,
        key,
        v,
        unit,
        "a finite value >= 0",
    )
}

pub(crate) fn finite_vec(key: &str, v: &Vec3, unit: &str) -> Result<(), ConfigError> {
    for (i, c) in v.iter().enumerate() {
        check(
            c.is_finite(),
            &format!("{key}[{i}]"),
            *c,
            unit,
            "a finite number",
        )?;
    }
    Ok(())
}

/// The unit vector along `v`, computed without overflow or underflow (the
/// components are scaled by the largest first); `None` for a zero vector.
pub fn unit_vector(v: &Vec3) -> Option<nalgebra::Vector3<f64>> {
    let big = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if !(big > 0.0 && big.is_finite()) {
        return None;
    }
    let s = nalgebra::Vector3::new(v[0] / big, v[1] / big, v[2] / big);
    Some(s / s.norm())
}

fn direction(key: &str, v: &Option<Vec3>) -> Result<(), ConfigError> {
    if let Some(d) = v {
        finite_vec(key, d, "")?;
        if unit_vector(d).is_none() {
            return Err(ConfigError::new(
                key,
                format!("{d:?}"),
                "a non-zero direction vector",
            ));
        }
    }
    Ok(())
}

impl BodyConfig {
    fn validate(&self, key: &str) -> Result<(), ConfigError> {
        positive(&format!("{key}.mass"), self.mass_kg, "kg")?;
        non_negative(&format!("{key}.area"), self.reference_area_m2, "m^2")?;
        positive(&format!("{key}.drag_ratio"), self.drag_ratio, "")?;
        if let EndMotion::PrescribedVelocity { velocity_m_s } = &self.motion {
            finite_vec(&format!("{key}.velocity"), velocity_m_s, "m/s")?;
        }
        if let Some(r) = &self.rigid {
            r.validate(&format!("{key}.rigid"))?;
        }
        Ok(())
    }
}

impl SystemConfig {
    /// Checks the time-history inputs: the end bodies' paths (their
    /// initial velocity must be the path's at t = 0) and the force
    /// histories.
    fn validate_histories(&self) -> Result<(), ConfigError> {
        let n = self.tether.beads + 1;
        for (key, body) in [("lead", &self.lead), ("follower", &self.follower)] {
            let EndMotion::Path { path } = &body.motion else {
                continue;
            };
            let (v, _) = path.velocity_acceleration(0.0);
            let start = if key == "lead" {
                self.initial.lead_velocity_m_s
            } else {
                self.initial
                    .follower_velocity_m_s
                    .unwrap_or(self.initial.lead_velocity_m_s)
            };
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
            if !(0..3).all(|i| close(v[i], start[i])) {
                return Err(ConfigError::new(
                    if key == "lead" {
                        "release.velocity"
                    } else {
                        "follower.initial_velocity"
                    },
                    format!("{start:?} m/s"),
                    format!("the {key} path's velocity at t = 0, {v:?} m/s"),
                ));
            }
        }
        for (i, f) in self.force_histories.iter().enumerate() {
            let key = format!("force_history[{i}]");
            let node = match f.target {
                crate::config::ForceTarget::Lead => 0,
                crate::config::ForceTarget::Follower => n,
                crate::config::ForceTarget::Bead(b) => {
                    if b < 1 || b >= n {
                        return Err(ConfigError::new(
                            format!("{key}.target"),
                            format!("bead {b}"),
                            format!("a bead from 1 to {}", n - 1),
                        ));
                    }
                    b
                }
            };
            f.force.validate(&key, "force")?;
            if f.axes == ForceAxes::Body {
                let rigid = (node == 0 && self.lead.rigid.is_some())
                    || (node == n && self.follower.rigid.is_some());
                if !rigid {
                    return Err(ConfigError::new(
                        format!("{key}.axes"),
                        "\"body\"",
                        "\"world\" (body axes need a rigid end body as target)",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks every parameter; the error names the first invalid one by its
    /// scenario key path, its value and what is allowed.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.lead.validate("lead")?;
        self.follower.validate("follower")?;
        let t = &self.tether;
        positive("tether.length", t.length_m, "m")?;
        positive("tether.linear_density", t.linear_density_kg_m, "kg/m")?;
        non_negative("tether.diameter", t.diameter_m, "m")?;
        positive("tether.stiffness", t.axial_stiffness_n, "N")?;
        match t.damping {
            Damping::Ratio { ratio } => non_negative("tether.damping_ratio", ratio, "")?,
            Damping::Viscous { coefficient_n_s } => {
                non_negative("tether.damping_coefficient", coefficient_n_s, "N s")?
            }
        }
        non_negative("tether.skin_friction_coefficient", t.skin_friction_cd, "")?;
        non_negative("tether.flat_plate_coefficient", t.flat_plate_cd, "")?;
        t.axial_law.validate()?;
        non_negative(
            "tether.bending_stiffness",
            t.bending_stiffness_n_m2,
            "N m^2",
        )?;
        if t.bending_stiffness_n_m2 > 0.0
            && (!matches!(self.deployment, Deployment::FullyDeployed { .. })
                || self.space.retrieval.is_some())
        {
            return Err(ConfigError::new(
                "tether.bending_stiffness",
                format!("{} N m^2", t.bending_stiffness_n_m2),
                "0 unless deployment.method = \"fully-deployed\" without retrieval (bending acts \
                 between the elements of a fully deployed line)",
            ));
        }
        for (key, tangent, body) in [
            ("tether.lead_tangent", &t.lead_tangent, &self.lead),
            (
                "tether.follower_tangent",
                &t.follower_tangent,
                &self.follower,
            ),
        ] {
            if let Some(c) = tangent {
                direction(key, tangent)?;
                if t.bending_stiffness_n_m2 <= 0.0 || !matches!(body.motion, EndMotion::Fixed) {
                    return Err(ConfigError::new(
                        key,
                        format!("{c:?}"),
                        "a clamp tangent only at a fixed end (motion = \"fixed\") of a line \
                         with tether.bending_stiffness > 0",
                    ));
                }
            }
        }
        if !t.axial_law.is_linear() && !self.space.quads.is_empty() {
            return Err(ConfigError::new(
                "tether.law",
                "a non-linear law with structure quads",
                "tether.law = \"linear\" when the scenario has [[structure.quad]] (elements over \
                 edge contacts use the linear law)",
            ));
        }
        if t.beads < 1 || t.beads > 100_000 {
            return Err(ConfigError::new(
                "tether.beads",
                t.beads,
                "a whole number of beads from 1 to 100000",
            ));
        }
        positive("reel.radius", self.reel.radius_m, "m")?;
        non_negative("reel.mass", self.reel.mass_kg, "kg")?;
        non_negative("reel.friction", self.reel.friction_n, "N")?;
        self.reel.resistance.validate()?;
        match &self.deployment {
            Deployment::PopOut => {}
            Deployment::AllOut {
                initial_line_out_m,
                direction: d,
            } => {
                check(
                    initial_line_out_m.is_finite()
                        && *initial_line_out_m >= 0.0
                        && *initial_line_out_m < t.length_m,
                    "deployment.initial_line_out",
                    *initial_line_out_m,
                    "m",
                    &format!("0 <= line out < tether.length ({} m)", t.length_m),
                )?;
                direction("deployment.direction", d)?;
            }
            Deployment::FullyDeployed { direction: d } => direction("deployment.direction", d)?,
        }
        let i = &self.initial;
        finite_vec("release.position", &i.lead_position_m, "m")?;
        finite_vec("release.velocity", &i.lead_velocity_m_s, "m/s")?;
        if let Some(v) = &i.follower_velocity_m_s {
            finite_vec("follower.initial_velocity", v, "m/s")?;
        }
        non_negative("release.separation_time", i.separation_time_s, "s")?;
        self.validate_initial_shape()?;
        if let Some(g) = &self.environment.ground_contact {
            check(
                self.environment.ground,
                "environment.ground_contact",
                0.0,
                "",
                "\"stop\" (the default) when environment.ground = false",
            )
            .map_err(|e| ConfigError::new(e.key, "\"contact\"", e.expected))?;
            positive("environment.ground_frequency", g.frequency_hz, "Hz")?;
            non_negative("environment.ground_damping_ratio", g.damping_ratio, "")?;
            non_negative("environment.ground_friction", g.friction, "")?;
            positive("environment.ground_slip_speed", g.slip_speed_m_s, "m/s")?;
        }
        if self.environment.ground {
            check(
                i.lead_position_m[2] >= 0.0,
                "release.altitude",
                i.lead_position_m[2],
                "m",
                "an altitude >= 0 (the ground is at z = 0)",
            )?;
        }
        if matches!(self.environment.atmosphere, Atmosphere::Us1976) {
            // As `tether atmosphere`: the standard ends at -5 km and 86 km.
            use crate::atmosphere::{MAX_ALTITUDE_M, MIN_ALTITUDE_M};
            check(
                (MIN_ALTITUDE_M..=MAX_ALTITUDE_M).contains(&i.lead_position_m[2]),
                "release.altitude",
                i.lead_position_m[2],
                "m",
                "an altitude within [-5000 m, 86000 m], the range of the U.S. Standard \
                 Atmosphere 1976 (atmosphere = \"us1976\"); beyond it use a constant \
                 atmosphere or vacuum",
            )?;
        }
        let e = &self.environment;
        non_negative("environment.gravity", e.gravity_m_s2, "m/s^2")?;
        if let Frame::Orbital { mean_motion_rad_s } = e.frame {
            positive("environment.mean_motion", mean_motion_rad_s, "rad/s")?;
            if matches!(e.atmosphere, Atmosphere::Us1976) {
                return Err(ConfigError::new(
                    "environment.atmosphere",
                    "us1976",
                    "\"vacuum\" or \"constant\" (a residual atmosphere) in the orbital frame, where z is not an altitude",
                ));
            }
            if e.ground {
                return Err(ConfigError::new(
                    "environment.ground",
                    "true",
                    "false in the orbital frame (there is no ground plane)",
                ));
            }
        }
        e.atmosphere.validate()?;
        finite_vec("environment.wind", &e.wind_m_s, "m/s")?;
        e.wind_profile.validate()?;
        if !e.wind_profile.is_uniform() && e.frame != Frame::FlatEarth {
            return Err(ConfigError::new(
                "environment.wind_profile",
                "a profile in the orbital frame",
                "\"uniform\" in the orbital frame (a profile is against the altitude above a flat Earth)",
            ));
        }
        if let Some(g) = &e.gust {
            g.validate()?;
        }
        if let Some(tb) = &e.turbulence {
            tb.validate()?;
            if e.frame != Frame::FlatEarth {
                return Err(ConfigError::new(
                    "environment.turbulence",
                    "turbulence in the orbital frame",
                    "no turbulence in the orbital frame (its spectra are those of the atmosphere over a flat Earth)",
                ));
            }
        }
        self.validate_histories()?;
        self.solver.validate()?;
        positive(
            "steady_state.band",
            self.steady_state.relative_speed_band_m_s,
            "m/s",
        )?;
        self.space.validate(t.beads + 1, t.length_m)?;
        if let Some(ed) = &self.space.electrodynamic {
            ed.validate(matches!(e.frame, Frame::Orbital { .. }))?;
        }
        if self.space.retrieval.is_some() && matches!(self.deployment, Deployment::AllOut { .. }) {
            return Err(ConfigError::new(
                "retrieval",
                "with all-out deployment",
                "pop-out or fully-deployed deployment (beads are absorbed one by one as line comes in)",
            ));
        }
        Ok(())
    }

    /// The thesis' nominal case (Frost 1999, Table 2), converted to SI:
    /// lead 1962 lbf and follower 19.62 lbf, both 1.77 ft², drag ratio 2,
    /// 500 ft/s forward at 25,000 ft, 1000 ft of 0.01 lbf/ft line of
    /// diameter 0.0082 ft and EA 62,500 lbf, damping ratio 0.30,
    /// C_sf 0.007, C_fp 1.1, reel radius 0.25 ft and weight 5 lbf with no
    /// resistance, separation at 0 s, 45 s simulated, 100 beads, pop-out.
    ///
    /// ```
    /// let c = tether_core::SystemConfig::frost1999_nominal();
    /// assert!(c.validate().is_ok());
    /// assert_eq!(c.tether.beads, 100);
    /// ```
    pub fn frost1999_nominal() -> Self {
        let ft2 = FOOT_M * FOOT_M;
        let lead_table = DragTable::generic_low_drag_bomb();
        SystemConfig {
            lead: BodyConfig {
                mass_kg: mass_from_weight_lbf(1962.0),
                reference_area_m2: 1.77 * ft2,
                drag: lead_table.clone(),
                drag_ratio: 1.0,
                motion: EndMotion::Free,
                rigid: None,
            },
            follower: BodyConfig {
                mass_kg: mass_from_weight_lbf(19.62),
                reference_area_m2: 1.77 * ft2,
                drag: lead_table,
                drag_ratio: 2.0,
                motion: EndMotion::Free,
                rigid: None,
            },
            tether: TetherConfig {
                length_m: 1000.0 * FOOT_M,
                linear_density_kg_m: mass_from_weight_lbf(0.01) / FOOT_M,
                diameter_m: 0.0082 * FOOT_M,
                axial_stiffness_n: 62_500.0 * POUND_FORCE_N,
                damping: Damping::Ratio { ratio: 0.30 },
                skin_friction_cd: 0.007,
                flat_plate_cd: 1.1,
                beads: 100,
                axial_law: AxialLaw::Linear,
                bending_stiffness_n_m2: 0.0,
                lead_tangent: None,
                follower_tangent: None,
            },
            reel: ReelConfig {
                radius_m: 0.25 * FOOT_M,
                mass_kg: mass_from_weight_lbf(5.0),
                resistance: ResistanceLaw::None,
                friction_n: 0.0,
            },
            deployment: Deployment::PopOut,
            initial: InitialConditions {
                lead_position_m: [0.0, 0.0, 25_000.0 * FOOT_M],
                lead_velocity_m_s: [500.0 * FOOT_M, 0.0, 0.0],
                follower_velocity_m_s: None,
                separation_time_s: 0.0,
                shape: InitialShape::Straight,
                span_m: None,
            },
            environment: Environment {
                frame: Frame::FlatEarth,
                gravity_m_s2: STANDARD_GRAVITY_M_S2,
                atmosphere: Atmosphere::Us1976,
                wind_m_s: [0.0; 3],
                wind_profile: crate::wind::WindProfile::Uniform,
                gust: None,
                turbulence: None,
                ground: true,
                ground_contact: None,
            },
            solver: SolverConfig::default(),
            steady_state: SteadyStateConfig::default(),
            space: SpaceConfig::default(),
            force_histories: Vec::new(),
        }
    }
}

impl SystemConfig {
    /// Checks `deployment.span`, `deployment.initial_shape` and its solver
    /// settings (the physical preconditions of an equilibrium are checked
    /// by [`crate::equilibrium`]).
    fn validate_initial_shape(&self) -> Result<(), ConfigError> {
        let fully = matches!(self.deployment, Deployment::FullyDeployed { .. });
        let l = self.tether.length_m;
        if let Some(span) = self.initial.span_m {
            check(
                fully,
                "deployment.span",
                span,
                "m",
                "no span unless deployment.method = \"fully-deployed\"",
            )?;
            check(
                span.is_finite() && span > 0.0 && span < 2.0 * l,
                "deployment.span",
                span,
                "m",
                &format!("0 < span < twice tether.length ({} m)", 2.0 * l),
            )?;
        }
        if let InitialShape::Equilibrium {
            tolerance,
            max_iterations,
        } = self.initial.shape
        {
            if !fully {
                return Err(ConfigError::new(
                    "deployment.initial_shape",
                    "\"equilibrium\"",
                    "\"straight\" unless deployment.method = \"fully-deployed\" (the equilibrium \
                     start is for a line that is all out)",
                ));
            }
            check(
                tolerance.is_finite() && tolerance > 0.0 && tolerance <= 0.01,
                "deployment.equilibrium_tolerance",
                tolerance,
                "",
                "a tolerance in (0, 0.01] (a fraction of tether.length)",
            )?;
            check(
                max_iterations >= 1,
                "deployment.equilibrium_max_iterations",
                max_iterations as f64,
                "",
                "at least 1",
            )?;
        }
        Ok(())
    }
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            end_time_s: 45.0,
            rtol: 1e-6,
            atol: 1e-6,
            max_step_s: None,
            exit_min_length_fraction: 0.25,
            max_steps: 10_000_000,
            method: MethodKind::Auto,
            controller_beta: default_controller_beta(),
        }
    }
}

impl Default for SteadyStateConfig {
    fn default() -> Self {
        SteadyStateConfig {
            relative_speed_band_m_s: 2.0 * FOOT_M,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_is_valid() {
        SystemConfig::frost1999_nominal().validate().unwrap();
    }

    #[test]
    fn negative_mass_is_named() {
        let mut c = SystemConfig::frost1999_nominal();
        c.follower.mass_kg = -1.0;
        let e = c.validate().unwrap_err();
        assert_eq!(e.key, "follower.mass");
        assert!(e.to_string().contains("-1 kg"), "{e}");
    }

    #[test]
    fn zero_beads_rejected() {
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = 0;
        assert_eq!(c.validate().unwrap_err().key, "tether.beads");
    }

    #[test]
    fn controller_beta_is_checked_and_reaches_the_method() {
        let mut c = SystemConfig::frost1999_nominal();
        assert_eq!(c.solver.controller_beta, 0.04);
        for bad in [-0.01, 0.25, f64::NAN] {
            c.solver.controller_beta = bad;
            let e = c.validate().unwrap_err();
            assert_eq!(e.key, "simulation.controller_beta");
            assert!(e.expected.contains("from 0 to 0.2"), "{e}");
        }
        c.solver.controller_beta = 0.0;
        c.validate().unwrap();
        c.solver.method = MethodKind::Dopri5;
        let AnyMethod::Dopri5(m) = c.solver.build_method().unwrap() else {
            panic!("simulation.integrator = \"dopri5\" builds DOPRI5");
        };
        assert_eq!(m.controller().beta, 0.0);
        assert_eq!(m.max_steps(), 10_000_000);
        c.solver.method = MethodKind::Auto;
        let AnyMethod::Auto(a) = c.solver.build_method().unwrap() else {
            panic!("the default builds automatic switching");
        };
        assert_eq!(a.dopri5.controller().beta, 0.0);
    }

    #[test]
    fn method_defaults_when_absent_from_serialised_config() {
        let mut v = serde_json::to_value(SolverConfig::default()).unwrap();
        let o = v.as_object_mut().unwrap();
        assert_eq!(o["method"], "auto");
        o.remove("method");
        o.remove("controller_beta");
        let s: SolverConfig = serde_json::from_value(v).unwrap();
        assert_eq!(s, SolverConfig::default());
    }

    #[test]
    fn nan_tolerance_rejected() {
        let mut c = SystemConfig::frost1999_nominal();
        c.solver.rtol = f64::NAN;
        assert_eq!(c.validate().unwrap_err().key, "simulation.rtol");
    }
}
