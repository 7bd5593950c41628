//! Face and rim contacts: a node that struck a quad's face too slowly to
//! rebound rests on it (the impacts themselves, the rebound and the rim are
//! events, `model::space`). While it rests, the face takes the part of the
//! node's acceleration that pushes into it (a unilateral constraint); the
//! node lifts off when its acceleration points away from the face.

use nalgebra::Vector3;

use super::ForceModel;

/// The face-contact model (on while the structure has quads).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaceContacts;

impl FaceContacts {
    /// The acceleration, m/s², of a node resting on a face whose outward
    /// unit normal (towards the node) is `n_out`, given its free
    /// acceleration `a`; and whether it pushes into the face.
    #[inline]
    pub fn constrain(&self, a: Vector3<f64>, n_out: &Vector3<f64>) -> (Vector3<f64>, bool) {
        let a_n = a.dot(n_out);
        if a_n < 0.0 {
            (a - n_out * a_n, true)
        } else {
            (a, false)
        }
    }
}

impl ForceModel for FaceContacts {
    fn name(&self) -> &'static str {
        "face contacts"
    }
}
