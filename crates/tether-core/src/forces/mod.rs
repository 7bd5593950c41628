//! Force models, one file each.
//!
//! Every force on the nodes of the bead chain comes from one model here:
//!
//! | model | file | acts on |
//! |---|---|---|
//! | field (gravity; the Hill-frame terms) | [`field`] | every mass |
//! | body drag | [`projectile_drag`] | the two end bodies |
//! | body-axis aerodynamics of a rigid end | [`body_aero`] | a rigid end body |
//! | line drag | [`line_drag`] | both nodes of every element |
//! | tension (axial Voigt spring-damper, or a non-linear axial law) | [`tension`] | both nodes of every element |
//! | bending stiffness EI (optional) | [`bending`] | each node and its two neighbours |
//! | ground contact (optional; default: the stop-on-impact event) | [`ground_contact`] | a node below z = 0 |
//! | applied forces | [`applied`] | the nodes named in the scenario |
//! | external force (a host simulator's input) | [`external`] | any node |
//! | electrodynamic force I ℓ × B (given current, or the motional EMF's) | [`electrodynamic`] | both nodes of every element |
//! | the magnetic field and the plasma's motion (uniform, tilted dipole) | [`geomagnetic`] | (the electrodynamic force's field) |
//! | edge contacts | [`edge_contact`] | the element carrying them |
//! | face / rim contacts | [`face_contact`] | a node resting on a face |
//!
//! Each model is a plain parameter struct with `#[inline]` kernels (the force
//! on one node or one element from its local state) and implements
//! [`ForceModel`]. The right-hand side (`model::sweep`) is the one
//! whole-chain pass: it calls these kernels directly (static dispatch, no
//! per-node dynamic call), element by element. [`ForceModels`] is the list
//! of the models a configuration switches on, composed once by
//! [`Params::new`](crate::model::Params::new); a model that is not in the
//! list costs nothing in the sweep.

pub mod applied;
pub mod bending;
pub mod body_aero;
pub mod edge_contact;
pub mod electrodynamic;
pub mod external;
pub mod face_contact;
pub mod field;
pub mod geomagnetic;
pub mod ground_contact;
pub mod line_drag;
pub mod projectile_drag;
pub mod tension;

/// The derivative of the forces an element exerts on its two nodes with
/// respect to the state of those nodes: the element's contribution to a
/// block-tridiagonal Jacobian of the chain.
///
/// With `F_a` the force on the element's first node a and `F_b = −F_a` the
/// force on its second node b, `K = ∂F_a/∂x_b` and `C = ∂F_a/∂v_b`; the
/// other six blocks follow: `∂F_a/∂x_a = −K`, `∂F_b/∂x_b = −K`,
/// `∂F_b/∂x_a = K` (and the same for `C` with velocities).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElementJacobian {
    /// `K = ∂F_a/∂x_b`, N/m, row i = component i of the force.
    pub stiffness_n_m: [[f64; 3]; 3],
    /// `C = ∂F_a/∂v_b`, N·s/m, row i = component i of the force.
    pub damping_n_s_m: [[f64; 3]; 3],
}

/// One force model: something that adds forces on the nodes of the chain.
///
/// The forces themselves are given by each model's own kernels (their
/// arguments differ: a field acts per unit mass, a line force per element,
/// an applied force on one node); the trait gives what every model has in
/// common, so the list of models can be inspected and a stiff integrator can
/// ask each one for its Jacobian.
pub trait ForceModel: std::fmt::Debug {
    /// Short name of the model (diagnostics, docs), e.g. `"tension"`.
    fn name(&self) -> &'static str;

    /// The model's contribution to the Jacobian for an element from node a
    /// (position `pa`, m, velocity `va`, m/s) to node b, given the
    /// element's stiffness `k_n_m` (N/m), damping `c_n_s_m` (N·s/m), rest
    /// length `rest_m` (m) and its rate `rest_rate_m_s` (m/s). `None` (the
    /// default) when the model does not provide one.
    #[allow(clippy::too_many_arguments)]
    fn element_jacobian(
        &self,
        _pa: &[f64; 3],
        _va: &[f64; 3],
        _pb: &[f64; 3],
        _vb: &[f64; 3],
        _k_n_m: f64,
        _c_n_s_m: f64,
        _rest_m: f64,
        _rest_rate_m_s: f64,
    ) -> Option<ElementJacobian> {
        None
    }
}

/// The force models of one configuration: composed once from the
/// configuration, read by the sweep. `None` / empty = the model is off.
#[derive(Debug, Clone)]
pub struct ForceModels {
    /// Gravity, or the Hill-frame terms.
    pub field: field::Field,
    /// Drag of the end bodies (off in vacuum).
    pub body_drag: Option<projectile_drag::BodyDrag>,
    /// Line drag (off in vacuum).
    pub line_drag: Option<line_drag::LineDrag>,
    /// The axial spring-damper of every element.
    pub tension: tension::Tension,
    /// Bending stiffness (off while EI = 0).
    pub bending: Option<bending::Bending>,
    /// The ground as a penalty contact (off: the ground event, or no ground).
    pub ground_contact: Option<ground_contact::GroundContact>,
    /// Applied forces of the scenario.
    pub applied: applied::AppliedForces,
    /// The electrodynamic force (current law and magnetic field).
    pub electrodynamic: Option<electrodynamic::ElectrodynamicModel>,
    /// Edge contacts with the structure's quads (off without quads).
    pub edge_contacts: Option<edge_contact::EdgeContacts>,
    /// Face and rim contacts with the structure's quads (off without quads).
    pub face_contacts: Option<face_contact::FaceContacts>,
}

impl ForceModels {
    /// The models that are on, in the order the sweep adds their forces on a
    /// node (the external force of a host, [`external`], is a per-run input
    /// and always available).
    pub fn list(&self) -> Vec<&dyn ForceModel> {
        let mut v: Vec<&dyn ForceModel> = vec![&self.tension];
        if let Some(m) = &self.bending {
            v.push(m);
        }
        if let Some(m) = &self.edge_contacts {
            v.push(m);
        }
        if let Some(m) = &self.line_drag {
            v.push(m);
        }
        if let Some(m) = &self.electrodynamic {
            v.push(m);
        }
        v.push(&self.field);
        if !self.applied.is_empty() {
            v.push(&self.applied);
        }
        if let Some(m) = &self.body_drag {
            v.push(m);
        }
        if let Some(m) = &self.face_contacts {
            v.push(m);
        }
        if let Some(m) = &self.ground_contact {
            v.push(m);
        }
        v
    }
}
