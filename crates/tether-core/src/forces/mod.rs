//! Force models, one file each. Each is a pure function of the local state;
//! the model's right-hand side composes them node by node and element by
//! element.

pub mod line_drag;
pub mod projectile_drag;
