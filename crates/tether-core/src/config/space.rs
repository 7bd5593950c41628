//! The space-tether features of the collision Note (System 2): the
//! structure's panels, extra forces on the line, severance, retrieval and an
//! initial skip-rope motion. All are off by default, so a configuration
//! without a `space` section behaves exactly as before.

use serde::{Deserialize, Serialize};

use super::{check, finite_vec, non_negative, positive, Vec3};
pub use crate::contact::{QuadConfig, DEFAULT_QUAD_FRICTION, DEFAULT_QUAD_RESTITUTION};
use crate::error::ConfigError;
pub use crate::reel::RetrievalLaw;

/// Current along the tether in a magnetic field: each element carries the
/// Lorentz force `I ℓ × B`, half on each end node, with ℓ the element's
/// vector from the lead-side node to the follower-side node. The current
/// is given ([`ElectrodynamicConfig::current_a`]) or the line's own, the
/// motional EMF's through a circuit ([`ElectrodynamicConfig::circuit`]);
/// the field is uniform or a tilted dipole along the orbit
/// ([`ElectrodynamicConfig::dipole`]). Scenario files: `[electrodynamic]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ElectrodynamicConfig {
    /// Current I, A, flowing from the lead towards the follower (any sign);
    /// not used when [`ElectrodynamicConfig::circuit`] is set.
    pub current_a: f64,
    /// Magnetic field B in the simulation frame, T (the uniform field; not
    /// used with [`ElectrodynamicConfig::dipole`]).
    pub magnetic_field_t: Vec3,
    /// The uniform field's plasma velocity in the simulation frame, m/s
    /// (default at rest): the EMF uses the line's velocity relative to it.
    #[serde(default)]
    pub plasma_velocity_m_s: Vec3,
    /// The motional-EMF circuit (default none: the given current).
    #[serde(default)]
    pub circuit: Option<CircuitConfig>,
    /// A tilted dipole field along the station's orbit instead of the
    /// uniform field (default none); needs the orbital frame.
    #[serde(default)]
    pub dipole: Option<DipoleConfig>,
}

/// The circuit of a tether carrying its own current: the motional EMF
/// drives `I = sign(EMF) max(|EMF| − V_c, 0) / (R + R_c)`
/// ([`crate::forces::electrodynamic::Circuit`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CircuitConfig {
    /// Circuit resistance R (tether and load), Ω (> 0).
    pub resistance_ohm: f64,
    /// The plasma contactors' voltage drop V_c, V (>= 0; default 0).
    #[serde(default)]
    pub contactor_voltage_v: f64,
    /// The plasma contactors' effective resistance R_c, Ω (>= 0; default 0).
    #[serde(default)]
    pub contactor_resistance_ohm: f64,
}

/// A tilted dipole field along the station's circular orbit
/// ([`crate::forces::geomagnetic`]; the defaults are IGRF-13's, epoch
/// 2020.0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DipoleConfig {
    /// Dipole moment |m|, A·m² (> 0).
    pub moment_a_m2: f64,
    /// Tilt of the dipole axis from the Earth's rotation axis, rad (0 … π).
    pub tilt_rad: f64,
    /// Longitude of the boreal geomagnetic pole, rad east of Greenwich.
    pub pole_longitude_rad: f64,
    /// Orbit inclination, rad (0 … π).
    pub inclination_rad: f64,
    /// Longitude of the ascending node at t = 0 (east of Greenwich, which
    /// is the inertial x axis at t = 0), rad.
    pub ascending_node_rad: f64,
    /// Argument of latitude of the station at t = 0, rad.
    pub argument_of_latitude_rad: f64,
    /// Orbit radius, m (> 0); `None`: from the mean motion,
    /// `(GM / n²)^(1/3)`.
    pub orbit_radius_m: Option<f64>,
    /// The Earth's rotation rate, rad/s (>= 0).
    pub earth_rotation_rad_s: f64,
    /// The plasma co-rotates with the Earth (else it is at rest in the
    /// inertial frame).
    pub corotating_plasma: bool,
}

/// The Earth's rotation rate relative to the stars, rad/s (WGS 84).
pub const EARTH_ROTATION_RAD_S: f64 = 7.292115e-5;
/// Default dipole moment |m|, A·m²: 4π a³ B₀ / μ₀ from IGRF-13 2020.0
/// (`forces::geomagnetic`).
pub const DEFAULT_DIPOLE_MOMENT_A_M2: f64 = 7.708e22;
/// Default tilt of the dipole axis from the rotation axis, degrees
/// (IGRF-13 2020.0).
pub const DEFAULT_DIPOLE_TILT_DEG: f64 = 9.41;
/// Default longitude of the boreal geomagnetic pole, degrees east
/// (IGRF-13 2020.0).
pub const DEFAULT_DIPOLE_LONGITUDE_DEG: f64 = -72.68;

impl Default for DipoleConfig {
    fn default() -> Self {
        DipoleConfig {
            moment_a_m2: DEFAULT_DIPOLE_MOMENT_A_M2,
            tilt_rad: DEFAULT_DIPOLE_TILT_DEG.to_radians(),
            pole_longitude_rad: DEFAULT_DIPOLE_LONGITUDE_DEG.to_radians(),
            inclination_rad: 0.0,
            ascending_node_rad: 0.0,
            argument_of_latitude_rad: 0.0,
            orbit_radius_m: None,
            earth_rotation_rad_s: EARTH_ROTATION_RAD_S,
            corotating_plasma: true,
        }
    }
}

impl ElectrodynamicConfig {
    /// Checks every field; keys are `electrodynamic.<key>`. `orbital`:
    /// the frame is the orbital one (the dipole needs it).
    pub fn validate(&self, orbital: bool) -> Result<(), ConfigError> {
        check(
            self.current_a.is_finite(),
            "electrodynamic.current",
            self.current_a,
            "A",
            "a finite current",
        )?;
        finite_vec("electrodynamic.magnetic_field", &self.magnetic_field_t, "T")?;
        finite_vec(
            "electrodynamic.plasma_velocity",
            &self.plasma_velocity_m_s,
            "m/s",
        )?;
        if let Some(c) = &self.circuit {
            positive("electrodynamic.resistance", c.resistance_ohm, "ohm")?;
            non_negative(
                "electrodynamic.contactor_voltage",
                c.contactor_voltage_v,
                "V",
            )?;
            non_negative(
                "electrodynamic.contactor_resistance",
                c.contactor_resistance_ohm,
                "ohm",
            )?;
        }
        if let Some(d) = &self.dipole {
            if !orbital {
                return Err(ConfigError::new(
                    "electrodynamic.field",
                    "dipole",
                    "environment.frame = \"orbital\" (the dipole is evaluated along the station's orbit), or field = \"uniform\"",
                ));
            }
            positive("electrodynamic.dipole_moment", d.moment_a_m2, "A m^2")?;
            let pi = std::f64::consts::PI;
            for (key, v) in [
                ("electrodynamic.dipole_tilt", d.tilt_rad),
                ("electrodynamic.inclination", d.inclination_rad),
            ] {
                check(
                    v.is_finite() && (0.0..=pi).contains(&v),
                    key,
                    v.to_degrees(),
                    "deg",
                    "an angle from 0 to 180 degrees",
                )?;
            }
            for (key, v) in [
                ("electrodynamic.dipole_longitude", d.pole_longitude_rad),
                ("electrodynamic.ascending_node", d.ascending_node_rad),
                (
                    "electrodynamic.argument_of_latitude",
                    d.argument_of_latitude_rad,
                ),
            ] {
                check(v.is_finite(), key, v.to_degrees(), "deg", "a finite angle")?;
            }
            if let Some(r) = d.orbit_radius_m {
                positive("electrodynamic.orbit_radius", r, "m")?;
            }
            non_negative(
                "electrodynamic.earth_rotation_rate",
                d.earth_rotation_rad_s,
                "rad/s",
            )?;
        }
        Ok(())
    }
}

/// Which node an applied force acts on (scenario files: `target = "lead"`,
/// `"follower"` or `"bead N"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "index", rename_all = "kebab-case")]
pub enum ForceTarget {
    /// The lead body (node 0: the station in orbit).
    Lead,
    /// The follower body (the sub-satellite).
    Follower,
    /// Bead `i`, 1 ..= beads, counted from the lead.
    Bead(usize),
}

/// A constant force on one node over a time window. Scenario files: one
/// `[[applied_force]]` each.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AppliedForceConfig {
    /// The node it acts on.
    pub target: ForceTarget,
    /// Force, N, in the simulation frame.
    pub force_n: Vec3,
    /// Start of the window, s (>= 0).
    pub start_s: f64,
    /// End of the window, s (> start).
    pub end_s: f64,
}

/// Cutting the tether. Scenario files: `[severance]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeveranceConfig {
    /// The element cut, 1 ..= elements counted from the lead (1 is the
    /// element leaving the reel). `None`: whichever element first exceeds the
    /// breaking load (then `breaking_load_n` is required).
    pub element: Option<usize>,
    /// Cut at this time, s (>= 0).
    pub time_s: Option<f64>,
    /// Cut when the element's tension exceeds this, N (> 0).
    pub breaking_load_n: Option<f64>,
    /// Cut on the line's first edge contact with the structure (after
    /// [`SeveranceConfig::delay_s`]); default false.
    #[serde(default)]
    pub on_contact: bool,
    /// Cut when a piece of the line in the air comes within this distance
    /// of a quad (its outline less its thickness,
    /// [`segment_quad_gap_m`](crate::contact::segment_quad_gap_m)), m
    /// (> 0), after [`SeveranceConfig::delay_s`]; default none.
    #[serde(default)]
    pub proximity_m: Option<f64>,
    /// The cutter's response time: a cut triggered by contact or proximity
    /// happens this long after the trigger, s (>= 0; default 0). The set
    /// time and the breaking load cut at once.
    #[serde(default)]
    pub delay_s: f64,
}

impl SeveranceConfig {
    /// Whether a contact or proximity trigger is set.
    pub fn triggered(&self) -> bool {
        self.on_contact || self.proximity_m.is_some()
    }
}

/// Retrieval: the reel hauls line in and absorbs beads as they arrive (the
/// reverse of pop-out deployment). Scenario files: `[retrieval]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RetrievalConfig {
    /// When hauling starts, s (>= 0). Before it the reel is locked, whatever
    /// the deployment: a pop-out line pays nothing out first. Hauling that
    /// starts at or below the stop length stops at once.
    pub start_time_s: f64,
    /// The haul-in law.
    pub law: RetrievalLaw,
    /// Hauling stops (the reel locks) when line out falls to this, m
    /// (>= 0, < tether length; default 0), or to the shortest exit element
    /// length if that is longer.
    pub stop_line_out_m: f64,
}

/// An initial out-of-plane "skip-rope" motion of the line: every node gets
/// the extra velocity `speed · sin(π x/L) · direction`, x its distance along
/// the line from the lead. Scenario files: `skip_rope_speed` and
/// `skip_rope_direction` in `[deployment]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SkipRopeConfig {
    /// Peak speed at mid-line, m/s.
    pub speed_m_s: f64,
    /// Direction of the motion (unit vector; normalised).
    pub direction: Vec3,
}

/// Default of [`SpaceConfig::entangled_wrap_turns`]: a quarter turn (π/2
/// rad): a line turned through more than a right angle at an edge lies
/// back across the panel beyond it (hooked over the edge); a thin plate's
/// edge turns a single contact by at most a half turn, so half a turn
/// would need two laps of one edge.
pub const DEFAULT_ENTANGLED_WRAP_TURNS: f64 = 0.25;

/// All space-tether features (default: none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct SpaceConfig {
    /// The structure's quads (default none: no contact detection at all).
    pub quads: Vec<QuadConfig>,
    /// Electrodynamic force on the line (default none).
    pub electrodynamic: Option<ElectrodynamicConfig>,
    /// Applied forces (default none).
    pub applied_forces: Vec<AppliedForceConfig>,
    /// Severance (default none).
    pub severance: Option<SeveranceConfig>,
    /// Retrieval (default none).
    pub retrieval: Option<RetrievalConfig>,
    /// Initial skip-rope motion (default none).
    pub skip_rope: Option<SkipRopeConfig>,
    /// The line counts as entangled once it wraps one edge by this many
    /// turns (the signed wrap angle over 2π, in absolute value) or touches
    /// two edges that share no corner at once; turns, > 0, default
    /// [`DEFAULT_ENTANGLED_WRAP_TURNS`] (a quarter turn, π/2). Scenario files:
    /// `[structure] entangled_wrap_turns`. Measures only: it changes no
    /// motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entangled_wrap_turns: Option<f64>,
    /// Tolerances of the contact model (default: [`ContactParameters::DEFAULT`];
    /// they are not a feature: changing them alone turns nothing on).
    #[serde(default)]
    pub contact: ContactParameters,
}

/// The tolerances of the contact model (edge contacts, faces and rims), in
/// one place, as rapier's `IntegrationParameters`: each with its unit (most
/// are fractions of a length of the model, named after it) and its default
/// ([`ContactParameters::DEFAULT`], the values the model was validated with;
/// `docs/space.md` gives the reasons).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ContactParameters {
    /// A contact next to a piece shorter than this fraction of its element's
    /// rest length slips without friction (sticking there would make the
    /// piece's stiffness EA/l unbounded). Dimensionless; default 0.02.
    pub short_piece_fraction: f64,
    /// A contact is released when the chord over it has swung back this
    /// many quad thicknesses beyond the edge (hysteresis: a tether lying on
    /// a face, one thickness above the edge's line, does not flicker on and
    /// off). The price: at release the path over the contact point is longer
    /// than the straight chord by about (1.5 t)² / (2 l) for pieces of
    /// length l, and that elastic energy is lost. Quad thicknesses; default
    /// 1.5.
    pub release_margin_thicknesses: f64,
    /// At a sign change of the triple product the lines must meet: their
    /// gap, relative to the sum of the edge's and the piece's lengths, must
    /// be below this (else they only turned parallel). Dimensionless;
    /// default 1e-6.
    pub crossing_gap_fraction: f64,
    /// Relative tolerance of the bounds test at the ends of a piece and an
    /// edge (fraction of the piece, or of the edge's length). Dimensionless;
    /// default 1e-6.
    pub bounds_tolerance: f64,
    /// The most contacts at a time over the whole tether (a new contact
    /// beyond it is not made). Count; default 64.
    pub max_contacts: usize,
    /// Within this fraction of its element's rest length of a contact point,
    /// a node's pull towards it fades smoothly, as `v / sqrt(|v|² + ε²)`: only
    /// so that a node exactly at the point gets no direction at all (a wider
    /// fade, 1e-3, put 5 % on the line's acceleration after a pass in
    /// `val_space_contact`'s frictionless Atwood machine). Dimensionless;
    /// default 1e-9.
    pub soft_direction_fraction: f64,
    /// Within this fraction of the interior element length of a contact
    /// point, an interior bead at an end of the chord over the contact lowers
    /// the release margin quadratically to zero: a bead the line carries
    /// through the point releases the contact exactly as it passes, and the
    /// contact goes on over the neighbouring element. Dimensionless; default
    /// 0.01.
    pub bead_pass_fraction: f64,
    /// A node closer than this many quad thicknesses to a contact point it is
    /// carried into does not strike the face (a line meeting the face at 12°
    /// or more reaches the thickness within this distance of the edge). Quad
    /// thicknesses; default 5.
    pub carried_reach_thicknesses: f64,
    /// A node whose rebound speed off a face would be below this comes to
    /// rest on the face instead (no endless chatter of ever smaller
    /// bounces); a node creeping into a rim slower than this is not bounced.
    /// m/s; default 1e-3.
    pub rest_speed_m_s: f64,
    /// How far from the edge point a shared bead may be for a new contact on
    /// the neighbouring element to count as the same contact sliding past
    /// it. Fraction of the interior element length (plus the quad's
    /// thickness); default 0.05.
    pub pass_distance_fraction: f64,
    /// A bead within this fraction of the interior element length of the
    /// contact point when the chord over it swings back is passing over the
    /// edge. Dimensionless; default 1e-4.
    pub bead_snap_fraction: f64,
    /// A contact handed over to the element beyond a bead that is not at the
    /// contact point lengthens that element's path by the detour over the
    /// point; beyond this fraction of the interior element length (unless
    /// the straight element would pass through the quad) the contact is
    /// released instead. Dimensionless; default 1e-3.
    pub max_detour_fraction: f64,
    /// The detour allowed is this many times larger when the element beyond
    /// the bead had its own crossing of the edge put off. Dimensionless;
    /// default 10.
    pub deferred_detour_factor: f64,
    /// How far past the contact point a bead passing over the edge is set
    /// (at least). Fraction of the interior element length; default 1e-6.
    pub pass_offset_fraction: f64,
    /// A contact released within this relative time (of max(|t|, 1 s)) of a
    /// new contact on the neighbouring element at the same edge point is
    /// that contact sliding past their shared bead. Dimensionless; default
    /// 1e-6.
    pub release_window_fraction: f64,
}

impl ContactParameters {
    /// The defaults (the values the contact model was validated with).
    pub const DEFAULT: ContactParameters = ContactParameters {
        short_piece_fraction: 0.02,
        release_margin_thicknesses: 1.5,
        crossing_gap_fraction: 1e-6,
        bounds_tolerance: 1e-6,
        max_contacts: 64,
        soft_direction_fraction: 1e-9,
        bead_pass_fraction: 0.01,
        carried_reach_thicknesses: 5.0,
        rest_speed_m_s: 1e-3,
        pass_distance_fraction: 0.05,
        bead_snap_fraction: 1e-4,
        max_detour_fraction: 1e-3,
        deferred_detour_factor: 10.0,
        pass_offset_fraction: 1e-6,
        release_window_fraction: 1e-6,
    };

    /// Checks every tolerance: finite and >= 0, the margin, reach, detour
    /// factor and contact count > 0. Keys are `contact.<field>`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = self;
        for (key, v) in [
            ("contact.short_piece_fraction", c.short_piece_fraction),
            ("contact.crossing_gap_fraction", c.crossing_gap_fraction),
            ("contact.bounds_tolerance", c.bounds_tolerance),
            ("contact.soft_direction_fraction", c.soft_direction_fraction),
            ("contact.bead_pass_fraction", c.bead_pass_fraction),
            ("contact.pass_distance_fraction", c.pass_distance_fraction),
            ("contact.bead_snap_fraction", c.bead_snap_fraction),
            ("contact.max_detour_fraction", c.max_detour_fraction),
            ("contact.pass_offset_fraction", c.pass_offset_fraction),
            ("contact.release_window_fraction", c.release_window_fraction),
        ] {
            non_negative(key, v, "")?;
        }
        positive(
            "contact.release_margin_thicknesses",
            c.release_margin_thicknesses,
            "quad thicknesses",
        )?;
        positive(
            "contact.carried_reach_thicknesses",
            c.carried_reach_thicknesses,
            "quad thicknesses",
        )?;
        non_negative("contact.rest_speed", c.rest_speed_m_s, "m/s")?;
        check(
            c.deferred_detour_factor.is_finite() && c.deferred_detour_factor >= 1.0,
            "contact.deferred_detour_factor",
            c.deferred_detour_factor,
            "",
            "a finite factor >= 1",
        )?;
        check(
            c.max_contacts > 0,
            "contact.max_contacts",
            c.max_contacts as f64,
            "",
            "at least 1 contact",
        )?;
        Ok(())
    }
}

impl Default for ContactParameters {
    fn default() -> Self {
        ContactParameters::DEFAULT
    }
}

impl SpaceConfig {
    /// Whether any feature is on (the contact tolerances and the
    /// entanglement threshold are not one).
    pub fn is_active(&self) -> bool {
        let features = SpaceConfig {
            contact: ContactParameters::DEFAULT,
            entangled_wrap_turns: None,
            ..self.clone()
        };
        features != SpaceConfig::default()
    }

    /// Checks every field against its range; keys are scenario key paths,
    /// arrays of tables indexed from 0 (`structure.quad[2].friction`,
    /// `applied_force[0].end`, `severance.element`,
    /// `deployment.skip_rope_speed`, …). `elements` is
    /// the tether's element count, `length_m` its length.
    pub fn validate(&self, elements: usize, length_m: f64) -> Result<(), ConfigError> {
        self.contact.validate()?;
        for (i, q) in self.quads.iter().enumerate() {
            let key = format!("structure.quad[{i}]");
            for (c, corner) in q.corners_m.iter().enumerate() {
                finite_vec(&format!("{key}.corners[{c}]"), corner, "m")?;
            }
            positive(&format!("{key}.thickness"), q.thickness_m, "m")?;
            non_negative(&format!("{key}.friction"), q.friction, "")?;
            check(
                q.restitution.is_finite() && (0.0..=1.0).contains(&q.restitution),
                &format!("{key}.restitution"),
                q.restitution,
                "",
                "a coefficient of restitution from 0 to 1",
            )?;
            crate::contact::Quad::new(q).map_err(|why| {
                ConfigError::new(format!("{key}.corners"), format!("{:?}", q.corners_m), why)
            })?;
        }
        for (i, f) in self.applied_forces.iter().enumerate() {
            let key = format!("applied_force[{i}]");
            if let ForceTarget::Bead(b) = f.target {
                if b < 1 || b >= elements {
                    return Err(ConfigError::new(
                        format!("{key}.target"),
                        format!("bead {b}"),
                        format!("a bead from 1 to {}", elements - 1),
                    ));
                }
            }
            finite_vec(&format!("{key}.force"), &f.force_n, "N")?;
            non_negative(&format!("{key}.start"), f.start_s, "s")?;
            check(
                f.end_s.is_finite() && f.end_s > f.start_s,
                &format!("{key}.end"),
                f.end_s,
                "s",
                &format!("a finite time after start ({} s)", f.start_s),
            )?;
        }
        if let Some(w) = self.entangled_wrap_turns {
            positive("structure.entangled_wrap_turns", w, "turns")?;
        }
        if let Some(s) = &self.severance {
            if let Some(e) = s.element {
                if e < 1 || e > elements {
                    return Err(ConfigError::new(
                        "severance.element",
                        e,
                        format!("an element from 1 to {elements}"),
                    ));
                }
            }
            if let Some(t) = s.time_s {
                non_negative("severance.time", t, "s")?;
            }
            if let Some(b) = s.breaking_load_n {
                positive("severance.breaking_load", b, "N")?;
            }
            if let Some(d) = s.proximity_m {
                positive("severance.proximity", d, "m")?;
            }
            non_negative("severance.delay", s.delay_s, "s")?;
            if s.time_s.is_none() && s.breaking_load_n.is_none() && !s.triggered() {
                return Err(ConfigError::new(
                    "severance",
                    "neither time, breaking_load, on_contact nor proximity",
                    "a cut time, a breaking load, on_contact = true or a proximity distance",
                ));
            }
            if s.element.is_none() && s.breaking_load_n.is_none() {
                return Err(ConfigError::new(
                    "severance.element",
                    "missing",
                    "an element to cut at severance.time, on contact or proximity (or a breaking_load, which lets any element break)",
                ));
            }
            if s.element.is_none() && s.triggered() {
                return Err(ConfigError::new(
                    "severance.element",
                    "missing",
                    "the element to cut on contact or proximity",
                ));
            }
        }
        if let Some(r) = &self.retrieval {
            non_negative("retrieval.start_time", r.start_time_s, "s")?;
            match r.law {
                RetrievalLaw::Rate { rate_m_s } => positive("retrieval.rate", rate_m_s, "m/s")?,
                RetrievalLaw::Torque { torque_n_m } => {
                    positive("retrieval.torque", torque_n_m, "N m")?
                }
            }
            check(
                r.stop_line_out_m.is_finite()
                    && r.stop_line_out_m >= 0.0
                    && r.stop_line_out_m < length_m,
                "retrieval.stop_line_out",
                r.stop_line_out_m,
                "m",
                &format!("0 <= line out < tether.length ({length_m} m)"),
            )?;
        }
        if let Some(s) = &self.skip_rope {
            check(
                s.speed_m_s.is_finite(),
                "deployment.skip_rope_speed",
                s.speed_m_s,
                "m/s",
                "a finite speed",
            )?;
            finite_vec("deployment.skip_rope_direction", &s.direction, "")?;
            if super::unit_vector(&s.direction).is_none() {
                return Err(ConfigError::new(
                    "deployment.skip_rope_direction",
                    format!("{:?}", s.direction),
                    "a non-zero direction vector",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The contact tolerances are checked with the key, the value and what
    /// is allowed; changing them turns no space feature on; a configuration
    /// saved without them reads back with the defaults.
    #[test]
    fn contact_parameters_are_checked_and_default() {
        let mut c = SpaceConfig::default();
        assert!(c.validate(4, 100.0).is_ok());
        c.contact.release_margin_thicknesses = -1.0;
        let e = c.validate(4, 100.0).unwrap_err().to_string();
        assert!(
            e.contains("contact.release_margin_thicknesses") && e.contains("-1"),
            "{e}"
        );
        assert!(!c.is_active());
        c.contact = ContactParameters {
            max_contacts: 0,
            ..ContactParameters::DEFAULT
        };
        let e = c.validate(4, 100.0).unwrap_err().to_string();
        assert!(e.contains("contact.max_contacts"), "{e}");
        let json = r#"{"quads":[],"electrodynamic":null,"applied_forces":[],
            "severance":null,"retrieval":null,"skip_rope":null}"#;
        let read: SpaceConfig = serde_json::from_str(json).unwrap();
        assert_eq!(read.contact, ContactParameters::default());
        assert_eq!(read.contact.rest_speed_m_s, 1e-3);
    }
}
