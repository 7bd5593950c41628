//! Contact of the tether with a structure (the collision Note): flat quads,
//! the edge-crossing test and contact point (eqs. 1–9), the capstan share of
//! tension over an edge (eqs. 10–15), sliding along the edge (eqs. 16–19) and
//! the face impact of a node (eqs. 20–22).
//!
//! These are pure geometry and force functions; the state of the contacts
//! and when they are made and released live in the model (`model::space`).

pub mod capstan;
pub mod edge;
pub mod entangle;
pub mod impact;
pub mod proximity;
pub mod quad;
pub mod slide;
pub mod state;
pub mod wrap;

pub use capstan::{capstan_split, piece_tension, wrap_tensions};
pub use edge::{closest, side, within_bounds, Closest};
pub use entangle::{edges_adjacent, turn_angle_rad};
pub use impact::rebound_velocity;
pub use proximity::{segment_quad_gap_m, segment_segment_distance_m};
pub use quad::{Edge, Quad, QuadConfig, DEFAULT_QUAD_FRICTION, DEFAULT_QUAD_RESTITUTION};
pub use slide::{edge_load, slides, EdgeLoad};
pub use wrap::{solve_wrap, WrapContact, WrapResult};
