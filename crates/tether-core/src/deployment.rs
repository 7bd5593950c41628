//! Deployment: the initial geometry of each method and the pop-out bead
//! release.
//!
//! # Pop-out release and the short exit element
//! All beads start on the lead. The *exit element* joins the lead to the last
//! released node m (at first the follower); its unstretched length is the line
//! out s minus the lengths of the elements already released. Releasing a bead
//! the moment the exit line reaches one element length would leave a new exit
//! element of zero length, with stiffness EA/l → ∞, which would collapse the
//! explicit step size. Instead, bead j is released when the exit line reaches
//! its element's length **plus** a minimum length `l_min`
//! (`simulation.exit_min_length_fraction` × the interior element length,
//! default 0.25). So the exit element's length stays within
//! `[l_min, l_int + l_min]` and its stiffness never exceeds EA/l_min. At
//! separation, before the first release, the exit element's stiffness uses
//! `max(l, l_min)` for the same reason.
//!
//! The bead is placed on the straight line from the lead to node m, dividing
//! it in the ratio of the two new unstretched lengths, so both new elements
//! carry exactly the strain — hence the elastic force — of the old exit
//! element. Its velocity keeps the damping force of both: it is the linear
//! interpolation of the end velocities plus `(1 − f) s'` along the line, so
//! each new element's elongation rate relative to its rest length,
//! `d' − l'`, is the old one's in proportion to its length (with viscous
//! damping `c = ηA/l` the damping force is then exactly continuous). The lead
//! loses the bead's mass and keeps its velocity.
//!
//! # Initial state
//! [`initial_state`] places the nodes along [`initial_direction`] from the
//! lead: pop-out with every bead on the lead and the follower on it too (no
//! line out); all-out with the initial line out s0 and fully deployed with the
//! whole line, node i at `a_i s / L` (a_i its rest arc length from the lead).
//! **Velocities**: pop-out beads have the lead's velocity and the follower its
//! own; all-out and fully deployed nodes get the velocity **interpolated
//! linearly in arc length** between the lead's and the follower's,
//! `v_i = v_lead + (v_follower − v_lead) a_i / L`, so that a follower given a
//! different initial velocity (`follower.initial_velocity`) starts the line
//! stretching (or shortening) uniformly, at the same strain rate in every
//! element, rather than with a velocity jump at the follower; with the
//! default follower velocity (the release velocity) every node moves with the
//! lead. A skip rope adds `speed · sin(π a_i / L) · direction`.
//!
//! A fully deployed line reaches `deployment.span` from the lead (default
//! its length L: node i at `a_i span / L`). With `deployment.initial_shape
//! = "equilibrium"` this straight shape is the first guess of
//! [`crate::equilibrium::solve`], whose equilibrium shape (every node moving
//! with the held end) is the initial state instead.

use nalgebra::Vector3;

use crate::config::{Deployment, Vec3};
use crate::error::ConfigError;
use crate::model::{set_pos, set_vel, Params};

/// Unit direction in which the line lies initially from the lead: the given
/// one, or opposite to the lead's initial velocity, or −x.
pub fn initial_direction(p: &Params) -> Vector3<f64> {
    let given = match &p.config.deployment {
        Deployment::AllOut { direction, .. } | Deployment::FullyDeployed { direction } => {
            *direction
        }
        Deployment::PopOut => None,
    };
    if let Some(d) = given {
        return crate::config::unit_vector(&d).unwrap_or(-Vector3::x());
    }
    let v = Vector3::from(p.config.initial.lead_velocity_m_s);
    if v.norm() > 0.0 {
        -v.normalize()
    } else {
        -Vector3::x()
    }
}

/// The initial state vector of a run (see [`crate::model`] for the layout):
/// the straight start ([`straight_state`]) or, with
/// `deployment.initial_shape = "equilibrium"`, the equilibrium found from
/// it ([`equilibrium_start`]).
pub fn initial_state(p: &Params) -> Result<Vec<f64>, ConfigError> {
    match equilibrium_start(p)? {
        Some(e) => Ok(e.state),
        None => straight_state(p),
    }
}

/// The equilibrium start of `p` and its solve's report
/// ([`crate::equilibrium::solve`] from the straight start); `None` when the
/// scenario starts straight.
pub fn equilibrium_start(
    p: &Params,
) -> Result<Option<crate::equilibrium::Equilibrium>, ConfigError> {
    if p.config.initial.shape.is_straight() {
        return Ok(None);
    }
    crate::equilibrium::solve(p, &straight_state(p)?)
}

/// The straight initial state (every deployment method's geometry and
/// velocities as the module docs describe, whatever
/// `deployment.initial_shape`).
pub fn straight_state(p: &Params) -> Result<Vec<f64>, ConfigError> {
    let n = p.chain.elements;
    let l = p.config.tether.length_m;
    let mut y = vec![0.0; p.dim()];
    let p0 = Vector3::from(p.config.initial.lead_position_m);
    let v0 = Vector3::from(p.config.initial.lead_velocity_m_s);
    let vf: Vector3<f64> = p
        .config
        .initial
        .follower_velocity_m_s
        .map(Vector3::from)
        .unwrap_or(v0);
    let line_out = match &p.config.deployment {
        Deployment::PopOut => 0.0,
        Deployment::AllOut {
            initial_line_out_m, ..
        } => *initial_line_out_m,
        Deployment::FullyDeployed { .. } => l,
    };
    // How far the straight line reaches from the lead (fully deployed: the
    // span, by default the length).
    let extent = match &p.config.deployment {
        Deployment::FullyDeployed { .. } => p.config.initial.span_m.unwrap_or(l),
        _ => line_out,
    };
    let dir = initial_direction(p);
    for i in 0..=n {
        let frac = if matches!(p.config.deployment, Deployment::PopOut) {
            if i == n {
                1.0
            } else {
                0.0
            }
        } else {
            p.chain.arc_length_to_node_m(i) / l
        };
        let pi = p0 + dir * (frac * extent);
        let vi = if matches!(p.config.deployment, Deployment::PopOut) {
            if i == n {
                vf
            } else {
                v0
            }
        } else {
            v0 + (vf - v0) * frac
        };
        if p.config.environment.ground && pi.z < 0.0 {
            return Err(ConfigError::new(
                "deployment.direction",
                format!("{:?}", dir.as_slice()),
                format!(
                    "a direction that keeps the line above the ground (node {i} would start at z = {:.3} m)",
                    pi.z
                ),
            ));
        }
        let vi = match p.space.skip_rope {
            Some((speed, d)) if !matches!(p.config.deployment, Deployment::PopOut) => {
                vi + d * (speed * (std::f64::consts::PI * frac).sin())
            }
            _ => vi,
        };
        set_pos(&mut y, i, &pi);
        set_vel(&mut y, i, &vi);
    }
    let r = p.reel_index();
    y[r] = line_out;
    y[r + 1] = 0.0;
    for (body, end) in [&p.config.lead, &p.config.follower].iter().zip(&p.rigid) {
        if let (Some(c), Some(e)) = (&body.rigid, end) {
            e.initial(c, &mut y);
        }
    }
    Ok(y)
}

/// Releases bead `j` (pop-out): see the bead-release feature.
pub use crate::model::features::bead_release::release_bead;

/// A 3-vector from a slice position.
pub(crate) fn to_vec3(v: &Vector3<f64>) -> Vec3 {
    [v.x, v.y, v.z]
}
