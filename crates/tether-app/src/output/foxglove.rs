//! The `foxglove.SceneUpdate` message (JSON encoding) that draws the tether
//! in Foxglove's 3D panel, and its JSON Schema.
//!
//! The message layout follows Foxglove's published `SceneUpdate` message
//! definition (field names, nesting and types: `deletions`, `entities`, each
//! entity with `timestamp`, `frame_id`, `id`, `lifetime`, `frame_locked`,
//! `metadata` and one array per primitive kind). The schemas of
//! `foxglove.SceneUpdate`, `foxglove.Log` ([`LogMessage`], the events in
//! Foxglove's Log panel) and `foxglove.FrameTransform` ([`FrameTransform`],
//! frames `lead` and `follower` in `world`, so the 3D panel can follow a
//! body) are Foxglove's published JSON Schema files, vendored unchanged in
//! `foxglove_schemas/` (source repository, path, commit and MIT licence in
//! its README) and loaded with `include_str!`; the tests validate every
//! message against them.
//!
//! Entities, in frame `"world"` (the simulation frame: x forward, y to the
//! side, z up; the station frame in orbit):
//!
//! - `"tether"` ([`scene_update`]): a `LINE_STRIP` through the lead, every
//!   released bead and the follower, and a sphere at each point-mass body;
//!   a rigid body ([`scene_update_with_bodies`]) is a box long along its
//!   body x axis with an arrow out of its nose, at its centre of mass with
//!   its attitude as `pose.orientation`;
//! - `"structure"` ([`structure_entity`], scenarios with quads only): each
//!   quad as two triangles (both windings, so that it shows from either
//!   side), its outline as a `LINE_LOOP` and its name as a text at its
//!   centre; the metadata maps `quad <index>` to the quad's name;
//! - `"contacts"` ([`contacts_entity`], scenarios with quads only, in every
//!   message so that released contacts disappear): a sphere at each active
//!   contact point (green while sticking, orange while sliding), an arrow
//!   along the force of the tether on the structure with its head at the
//!   point (a fixed length: the direction is drawn, the magnitude is in the
//!   label), and a label `#<id> <force> N`.

use serde::Serialize;
use serde_json::Value;
use tether_core::config::QuadConfig;
use tether_core::output::{ContactSample, RotationSample};

/// Schema name of the scene topic.
pub const SCENE_UPDATE_SCHEMA_NAME: &str = "foxglove.SceneUpdate";
/// Frame of every entity.
pub const FRAME_ID: &str = "world";
/// Id of the tether entity.
pub const ENTITY_ID: &str = "tether";
/// Id of the structure entity (scenarios with quads).
pub const STRUCTURE_ENTITY_ID: &str = "structure";
/// Id of the contacts entity (scenarios with quads).
pub const CONTACTS_ENTITY_ID: &str = "contacts";
/// `foxglove.LineType` value of a line strip.
pub const LINE_STRIP: u8 = 0;
/// `foxglove.LineType` value of a closed polygon.
pub const LINE_LOOP: u8 = 1;

/// `time` / `duration` in JSON encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u64,
    /// Nanoseconds, 0..=999_999_999.
    pub nsec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after zero.
    pub fn from_ns(ns: u64) -> Self {
        Time {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `foxglove.Vector3` / `foxglove.Point3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Xyz {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m.
    pub z: f64,
}

impl From<[f64; 3]> for Xyz {
    fn from(v: [f64; 3]) -> Self {
        Xyz {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
}

/// `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Position, m.
    pub position: Xyz,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// A pose at `p` with the identity orientation.
    pub fn at(p: [f64; 3]) -> Self {
        Pose {
            position: p.into(),
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
        }
    }

    /// A pose at `p` whose +x axis points along the unit vector `d` (the
    /// shortest rotation from +x; a half turn about z for `d` = −x).
    pub fn along(p: [f64; 3], d: [f64; 3]) -> Self {
        // q = (1 + x·d, x × d), normalised: the rotation by the angle
        // between x and d about their common normal.
        let w = 1.0 + d[0];
        let (x, y, z) = (0.0, -d[2], d[1]);
        let n = (w * w + x * x + y * y + z * z).sqrt();
        let orientation = if n < 1e-9 {
            Quaternion {
                x: 0.0,
                y: 0.0,
                z: 1.0,
                w: 0.0,
            }
        } else {
            Quaternion {
                x: x / n,
                y: y / n,
                z: z / n,
                w: w / n,
            }
        };
        Pose {
            position: p.into(),
            orientation,
        }
    }
}

/// `foxglove.Color` (components 0..1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Alpha.
    pub a: f64,
}

/// `foxglove.SpherePrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpherePrimitive {
    /// Centre.
    pub pose: Pose,
    /// Diameter along each axis, m.
    pub size: Xyz,
    /// Colour.
    pub color: Color,
}

/// `foxglove.LinePrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinePrimitive {
    /// `foxglove.LineType` (0 = LINE_STRIP).
    #[serde(rename = "type")]
    pub kind: u8,
    /// Origin of the points.
    pub pose: Pose,
    /// Thickness (pixels when `scale_invariant`).
    pub thickness: f64,
    /// Whether `thickness` is in screen pixels.
    pub scale_invariant: bool,
    /// Points along the line.
    pub points: Vec<Xyz>,
    /// Colour of the whole line.
    pub color: Color,
    /// Per-point colours (empty: use `color`).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: all in order).
    pub indices: Vec<u32>,
}

/// `foxglove.ArrowPrimitive`: pointing along +x of `pose`, tail at its
/// position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArrowPrimitive {
    /// Tail position and orientation (identity: along +x).
    pub pose: Pose,
    /// Shaft length, m.
    pub shaft_length: f64,
    /// Shaft diameter, m.
    pub shaft_diameter: f64,
    /// Head length, m.
    pub head_length: f64,
    /// Head diameter, m.
    pub head_diameter: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CubePrimitive`: a box centred on its pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CubePrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Edge lengths along the pose's x, y and z axes, m.
    pub size: Xyz,
    /// Colour.
    pub color: Color,
}

/// `foxglove.TriangleListPrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TriangleListPrimitive {
    /// Origin of the points.
    pub pose: Pose,
    /// Vertices, in triples (0-1-2, 3-4-5, …).
    pub points: Vec<Xyz>,
    /// Colour of the whole shape, unless `colors` is non-empty.
    pub color: Color,
    /// Per-vertex colours (empty: use `color`).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: all in order).
    pub indices: Vec<u32>,
}

/// `foxglove.TextPrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextPrimitive {
    /// Centre of the text box.
    pub pose: Pose,
    /// Whether the text always faces the camera.
    pub billboard: bool,
    /// Font size (pixels when `scale_invariant`).
    pub font_size: f64,
    /// Whether `font_size` is in screen pixels.
    pub scale_invariant: bool,
    /// Colour.
    pub color: Color,
    /// The text.
    pub text: String,
}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.SceneEntity` (cylinders and models are not used).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntity {
    /// Timestamp.
    pub timestamp: Time,
    /// Frame of reference.
    pub frame_id: String,
    /// Entity id (replaces the previous entity with the same id).
    pub id: String,
    /// Lifetime (zero: until replaced).
    pub lifetime: Time,
    /// Whether it follows `frame_id`.
    pub frame_locked: bool,
    /// Metadata.
    pub metadata: Vec<KeyValuePair>,
    /// Arrows.
    pub arrows: Vec<ArrowPrimitive>,
    /// Cubes (the rigid end bodies).
    pub cubes: Vec<CubePrimitive>,
    /// Spheres.
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinders (unused).
    pub cylinders: Vec<Value>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Triangle lists.
    pub triangles: Vec<TriangleListPrimitive>,
    /// Texts.
    pub texts: Vec<TextPrimitive>,
    /// Models (unused).
    pub models: Vec<Value>,
}

impl SceneEntity {
    /// An entity at `time_ns` in [`FRAME_ID`] without any primitive.
    pub fn empty(time_ns: u64, id: &str) -> Self {
        SceneEntity {
            timestamp: Time::from_ns(time_ns),
            frame_id: FRAME_ID.into(),
            id: id.into(),
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneUpdate {
    /// Deletions (none).
    pub deletions: Vec<Value>,
    /// Entities to add or replace.
    pub entities: Vec<SceneEntity>,
}

/// How the scene is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneStyle {
    /// Drawn diameter of the lead sphere, m.
    pub lead_diameter_m: f64,
    /// Drawn diameter of the follower sphere, m.
    pub follower_diameter_m: f64,
    /// Line thickness, screen pixels.
    pub line_thickness_px: f64,
    /// Drawn diameter of a contact-point sphere, m.
    pub contact_diameter_m: f64,
    /// Drawn length of a contact-force arrow (shaft and head), m.
    pub arrow_length_m: f64,
}

impl SceneStyle {
    /// Spheres of the bodies' drag-area diameter `2 sqrt(S/π)`, but at least
    /// 1 % of the tether length so that they stay visible next to the line;
    /// contact spheres of 2 % and force arrows of 10 % of the tether length.
    pub fn for_bodies(lead_area_m2: f64, follower_area_m2: f64, tether_length_m: f64) -> Self {
        let d =
            |s: f64| (2.0 * (s.max(0.0) / std::f64::consts::PI).sqrt()).max(0.01 * tether_length_m);
        SceneStyle {
            lead_diameter_m: d(lead_area_m2),
            follower_diameter_m: d(follower_area_m2),
            line_thickness_px: 2.0,
            contact_diameter_m: 0.02 * tether_length_m,
            arrow_length_m: 0.1 * tether_length_m,
        }
    }
}

const LEAD_COLOR: Color = Color {
    r: 0.90,
    g: 0.30,
    b: 0.20,
    a: 1.0,
};
const FOLLOWER_COLOR: Color = Color {
    r: 0.20,
    g: 0.50,
    b: 0.95,
    a: 1.0,
};
const NOSE_COLOR: Color = Color {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};
const LINE_COLOR: Color = Color {
    r: 0.95,
    g: 0.85,
    b: 0.30,
    a: 1.0,
};
const PANEL_COLOR: Color = Color {
    r: 0.35,
    g: 0.45,
    b: 0.70,
    a: 0.6,
};
const PANEL_EDGE_COLOR: Color = Color {
    r: 0.75,
    g: 0.80,
    b: 0.90,
    a: 1.0,
};
const LABEL_COLOR: Color = Color {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};
const STICKING_COLOR: Color = Color {
    r: 0.20,
    g: 0.85,
    b: 0.30,
    a: 1.0,
};
const SLIDING_COLOR: Color = Color {
    r: 1.0,
    g: 0.55,
    b: 0.10,
    a: 1.0,
};
const FORCE_COLOR: Color = Color {
    r: 0.95,
    g: 0.25,
    b: 0.60,
    a: 1.0,
};

/// The scene at `time_ns`: the line strip through `line_points` (lead first,
/// follower last) and the two body spheres.
pub fn scene_update(time_ns: u64, line_points: &[[f64; 3]], style: &SceneStyle) -> SceneUpdate {
    scene_update_with_bodies(time_ns, line_points, [None, None], style)
}

/// [`scene_update`] with the rigid end bodies oriented: `rotations` holds the
/// lead's and the follower's [`RotationSample`] when that end is rigid. A
/// rigid body is drawn at its centre of mass as a box of 3 × 1 × 1 body
/// diameters, long along its body x axis, and an arrow from its centre
/// along body +x (the nose) that sticks out one diameter beyond the box,
/// both with `pose.orientation` = its attitude quaternion (body → world, as
/// in `bodies.csv`); a point-mass end is the sphere of [`scene_update`],
/// unchanged.
pub fn scene_update_with_bodies(
    time_ns: u64,
    line_points: &[[f64; 3]],
    rotations: [Option<&RotationSample>; 2],
    style: &SceneStyle,
) -> SceneUpdate {
    let mut entity = SceneEntity::empty(time_ns, ENTITY_ID);
    if let (Some(&lead), Some(&follower)) = (line_points.first(), line_points.last()) {
        let ends = [
            (lead, style.lead_diameter_m, LEAD_COLOR),
            (follower, style.follower_diameter_m, FOLLOWER_COLOR),
        ];
        for ((p, d, color), rotation) in ends.into_iter().zip(rotations) {
            match rotation {
                None => entity.spheres.push(SpherePrimitive {
                    pose: Pose::at(p),
                    size: Xyz { x: d, y: d, z: d },
                    color,
                }),
                Some(r) => {
                    let [w, x, y, z] = r.attitude;
                    let pose = Pose {
                        position: r.centre_of_mass_m.into(),
                        orientation: Quaternion { x, y, z, w },
                    };
                    entity.cubes.push(CubePrimitive {
                        pose,
                        size: Xyz {
                            x: 3.0 * d,
                            y: d,
                            z: d,
                        },
                        color,
                    });
                    entity.arrows.push(ArrowPrimitive {
                        pose,
                        shaft_length: 1.75 * d,
                        shaft_diameter: 0.25 * d,
                        head_length: 0.75 * d,
                        head_diameter: 0.6 * d,
                        color: NOSE_COLOR,
                    });
                }
            }
        }
    }
    entity.lines.push(LinePrimitive {
        kind: LINE_STRIP,
        pose: Pose::at([0.0; 3]),
        thickness: style.line_thickness_px,
        scale_invariant: true,
        points: line_points.iter().map(|&p| p.into()).collect(),
        color: LINE_COLOR,
        colors: Vec::new(),
        indices: Vec::new(),
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![entity],
    }
}

/// The structure at `time_ns`: each panel as a fan of triangles of each winding,
/// its outline as a line loop and its name at its centre; the metadata
/// lists `quad <index>` = name. Entity [`STRUCTURE_ENTITY_ID`].
pub fn structure_entity(time_ns: u64, quads: &[QuadConfig], style: &SceneStyle) -> SceneEntity {
    let mut e = SceneEntity::empty(time_ns, STRUCTURE_ENTITY_ID);
    for (i, q) in quads.iter().enumerate() {
        let c = &q.corners_m;
        let p = |k: &usize| Xyz::from(c[*k]);
        // A fan from corner 0, its triangles in one winding, then in the
        // other.
        let tris = 1..c.len().saturating_sub(1);
        let fan: Vec<usize> = tris
            .clone()
            .flat_map(|k| [0, k, k + 1])
            .chain(tris.flat_map(|k| [0, k + 1, k]))
            .collect();
        e.triangles.push(TriangleListPrimitive {
            pose: Pose::at([0.0; 3]),
            points: fan.iter().map(p).collect(),
            color: PANEL_COLOR,
            colors: Vec::new(),
            indices: Vec::new(),
        });
        e.lines.push(LinePrimitive {
            kind: LINE_LOOP,
            pose: Pose::at([0.0; 3]),
            thickness: style.line_thickness_px,
            scale_invariant: true,
            points: (0..c.len()).map(|k| p(&k)).collect(),
            color: PANEL_EDGE_COLOR,
            colors: Vec::new(),
            indices: Vec::new(),
        });
        let centre: [f64; 3] =
            std::array::from_fn(|k| c.iter().map(|corner| corner[k]).sum::<f64>() / c.len() as f64);
        e.texts.push(TextPrimitive {
            pose: Pose::at(centre),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: LABEL_COLOR,
            text: q.name.clone(),
        });
        e.metadata.push(KeyValuePair {
            key: format!("quad {i}"),
            value: q.name.clone(),
        });
    }
    e
}

/// The active contacts at `time_ns`: a sphere at each point (sticking or
/// sliding colour), an arrow along the force with its head at the point
/// (none for a zero force) and a label `#<id> <force> N`. Entity
/// [`CONTACTS_ENTITY_ID`], empty without contact.
pub fn contacts_entity(
    time_ns: u64,
    contacts: &[ContactSample],
    style: &SceneStyle,
) -> SceneEntity {
    let mut e = SceneEntity::empty(time_ns, CONTACTS_ENTITY_ID);
    let d = style.contact_diameter_m;
    let len = style.arrow_length_m;
    for c in contacts {
        e.spheres.push(SpherePrimitive {
            pose: Pose::at(c.point_m),
            size: Xyz { x: d, y: d, z: d },
            color: if c.sliding {
                SLIDING_COLOR
            } else {
                STICKING_COLOR
            },
        });
        let f = c.force_n;
        let magnitude = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        if magnitude > 0.0 && magnitude.is_finite() && len > 0.0 {
            let u = f.map(|x| x / magnitude);
            let tail: [f64; 3] = std::array::from_fn(|k| c.point_m[k] - len * u[k]);
            e.arrows.push(ArrowPrimitive {
                pose: Pose::along(tail, u),
                shaft_length: 0.75 * len,
                shaft_diameter: 0.04 * len,
                head_length: 0.25 * len,
                head_diameter: 0.10 * len,
                color: FORCE_COLOR,
            });
        }
        let above: [f64; 3] = [c.point_m[0], c.point_m[1], c.point_m[2] + d];
        e.texts.push(TextPrimitive {
            pose: Pose::at(above),
            billboard: true,
            font_size: 12.0,
            scale_invariant: true,
            color: LABEL_COLOR,
            text: format!(
                "#{} {} N",
                c.id,
                crate::format::format_number(Some(magnitude), crate::format::Dim::Force)
            ),
        });
    }
    e.metadata.push(KeyValuePair {
        key: "active".into(),
        value: contacts.len().to_string(),
    });
    e
}

/// Foxglove's published JSON Schema of `foxglove.SceneUpdate` (vendored
/// unchanged, source and licence in `foxglove_schemas/README.md`).
pub const SCENE_UPDATE_SCHEMA_JSON: &str = include_str!("foxglove_schemas/SceneUpdate.json");
/// Foxglove's published JSON Schema of `foxglove.Log` (vendored).
pub const LOG_SCHEMA_JSON: &str = include_str!("foxglove_schemas/Log.json");
/// Foxglove's published JSON Schema of `foxglove.FrameTransform` (vendored).
pub const FRAME_TRANSFORM_SCHEMA_JSON: &str = include_str!("foxglove_schemas/FrameTransform.json");

/// Schema name of the log topic.
pub const LOG_SCHEMA_NAME: &str = "foxglove.Log";
/// Schema name of the transform topic.
pub const FRAME_TRANSFORM_SCHEMA_NAME: &str = "foxglove.FrameTransform";
/// Child frame of the lead's transform (origin at the lead, axes of
/// [`FRAME_ID`]): a 3D panel whose display frame is `lead` follows it.
pub const LEAD_FRAME_ID: &str = "lead";
/// Child frame of the follower's transform.
pub const FOLLOWER_FRAME_ID: &str = "follower";

fn parse_vendored(text: &str) -> Value {
    // The files are checked by the tests; a bad one cannot be built into a
    // release that passed them.
    serde_json::from_str(text).expect("vendored Foxglove schema is JSON")
}

/// The JSON Schema of [`SceneUpdate`], schema name
/// [`SCENE_UPDATE_SCHEMA_NAME`], encoding `jsonschema`: Foxglove's own.
pub fn scene_update_schema() -> Value {
    parse_vendored(SCENE_UPDATE_SCHEMA_JSON)
}

/// The JSON Schema of [`LogMessage`] (`foxglove.Log`): Foxglove's own.
pub fn log_schema() -> Value {
    parse_vendored(LOG_SCHEMA_JSON)
}

/// The JSON Schema of [`FrameTransform`] (`foxglove.FrameTransform`):
/// Foxglove's own.
pub fn frame_transform_schema() -> Value {
    parse_vendored(FRAME_TRANSFORM_SCHEMA_JSON)
}

/// `foxglove.LogLevel` of an informational message.
pub const LOG_INFO: u8 = 2;
/// `foxglove.LogLevel` of a warning.
pub const LOG_WARNING: u8 = 3;

/// A `foxglove.Log` message: one event in Foxglove's Log panel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogMessage {
    /// When (simulated time).
    pub timestamp: Time,
    /// `foxglove.LogLevel`: [`LOG_INFO`], or [`LOG_WARNING`] for an event
    /// that flags a suspect result.
    pub level: u8,
    /// The event in words: `kind (detail) at t s`.
    pub message: String,
    /// Who logged it: `tether`.
    pub name: String,
    /// Source file (empty).
    pub file: String,
    /// Source line (0).
    pub line: u32,
}

impl LogMessage {
    /// The log message of an event.
    pub fn of_event(time_ns: u64, e: &tether_core::Event) -> Self {
        let message = if e.detail.is_empty() {
            format!("{} at {} s", e.kind.as_str(), e.time_s)
        } else {
            format!("{} ({}) at {} s", e.kind.as_str(), e.detail, e.time_s)
        };
        let level = match e.kind {
            tether_core::EventName::LineThroughPanel => LOG_WARNING,
            _ => LOG_INFO,
        };
        LogMessage {
            timestamp: Time::from_ns(time_ns),
            level,
            message,
            name: "tether".into(),
            file: String::new(),
            line: 0,
        }
    }
}

/// A `foxglove.FrameTransform` message: where a body's frame is in
/// [`FRAME_ID`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransform {
    /// When (simulated time).
    pub timestamp: Time,
    /// [`FRAME_ID`].
    pub parent_frame_id: String,
    /// [`LEAD_FRAME_ID`] or [`FOLLOWER_FRAME_ID`].
    pub child_frame_id: String,
    /// The body's position in the parent frame, m.
    pub translation: Xyz,
    /// Identity for a point-mass body (its frame keeps the world's axes);
    /// a rigid body's attitude (body → world, [`FrameTransform::oriented`]).
    pub rotation: Quaternion,
}

impl FrameTransform {
    /// The transform world → `child` at a body's position `p_m`, m.
    pub fn at(time_ns: u64, child: &str, p_m: [f64; 3]) -> Self {
        FrameTransform {
            timestamp: Time::from_ns(time_ns),
            parent_frame_id: FRAME_ID.into(),
            child_frame_id: child.into(),
            translation: p_m.into(),
            rotation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
        }
    }

    /// For a rigid body (`rotation` given): the frame at its centre of mass
    /// with its attitude; unchanged for a point mass (`None`).
    pub fn oriented(mut self, rotation: Option<&tether_core::output::RotationSample>) -> Self {
        if let Some(r) = rotation {
            let [w, x, y, z] = r.attitude;
            self.translation = r.centre_of_mass_m.into();
            self.rotation = Quaternion { x, y, z, w };
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn message_matches_schema_fields() {
        let style = SceneStyle::for_bodies(0.16, 0.16, 300.0);
        assert_eq!(style.lead_diameter_m, 3.0);
        let msg = serde_json::to_value(scene_update(
            1_500_000_001,
            &[[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]],
            &style,
        ))
        .unwrap();
        let e = &msg["entities"][0];
        assert_eq!(e["timestamp"], json!({"sec": 1, "nsec": 500_000_001}));
        assert_eq!(e["frame_id"], "world");
        assert_eq!(e["id"], "tether");
        assert_eq!(e["lines"][0]["type"], 0);
        assert_eq!(
            e["lines"][0]["points"][0],
            json!({"x": 1.0, "y": 2.0, "z": 3.0})
        );
        assert_eq!(e["spheres"][1]["pose"]["position"]["z"], 0.0);

        let schema = scene_update_schema();
        assert_eq!(schema["title"], SCENE_UPDATE_SCHEMA_NAME);
        check(&msg, &schema, "");
    }

    /// The log and transform messages have exactly the fields of
    /// Foxglove's published schemas, with their types.
    #[test]
    fn log_and_transform_match_foxglove_schemas() {
        let e = tether_core::Event {
            time_s: 6.5,
            kind: tether_core::EventName::SnatchLoad,
            detail: "8993.4 N".into(),
        };
        let log = serde_json::to_value(LogMessage::of_event(6_500_000_000, &e)).unwrap();
        assert_eq!(log["timestamp"], json!({"sec": 6, "nsec": 500_000_000}));
        assert_eq!(log["level"], LOG_INFO);
        assert_eq!(log["message"], "snatch-load (8993.4 N) at 6.5 s");
        let schema = log_schema();
        assert_eq!(schema["title"], LOG_SCHEMA_NAME);
        check(&log, &schema, "");
        let levels: Vec<u64> = schema["properties"]["level"]["oneOf"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["const"].as_u64().unwrap())
            .collect();
        assert!(levels.contains(&u64::from(LOG_INFO)) && levels.contains(&u64::from(LOG_WARNING)));
        let tf =
            serde_json::to_value(FrameTransform::at(1, LEAD_FRAME_ID, [1.0, 2.0, 3.0])).unwrap();
        let schema = frame_transform_schema();
        assert_eq!(schema["title"], FRAME_TRANSFORM_SCHEMA_NAME);
        check(&tf, &schema, "");
        assert_eq!(tf["translation"]["z"], 3.0);
        assert_eq!(tf["rotation"]["w"], 1.0);
        // The vendored files are Foxglove's, not hand-typed: the generator
        // comment is theirs.
        for s in [
            scene_update_schema(),
            log_schema(),
            frame_transform_schema(),
        ] {
            assert_eq!(
                s["$comment"],
                "Generated by https://github.com/foxglove/foxglove-sdk"
            );
        }
    }

    /// Every field the message has is declared in the schema, with its
    /// type, and every required field is present.
    fn check(v: &Value, s: &Value, path: &str) {
        let ty = s["type"].as_str();
        match v {
            Value::Object(m) => {
                assert!(ty.is_none_or(|t| t == "object"), "{path}: {ty:?}");
                let props = s["properties"].as_object();
                if let Some(props) = props {
                    for (k, sub) in m {
                        let ps = props
                            .get(k)
                            .unwrap_or_else(|| panic!("{path}.{k} not in schema"));
                        check(sub, ps, &format!("{path}.{k}"));
                    }
                    if let Some(req) = s["required"].as_array() {
                        for r in req {
                            assert!(m.contains_key(r.as_str().unwrap()), "{path}: missing {r}");
                        }
                    }
                }
            }
            Value::Array(a) => {
                assert!(ty.is_none_or(|t| t == "array"), "{path}: {ty:?}");
                for x in a {
                    check(x, &s["items"], &format!("{path}[]"));
                }
            }
            Value::Number(_) => {
                assert!(
                    ty.is_none_or(|t| t == "number" || t == "integer"),
                    "{path}: {ty:?}"
                );
            }
            Value::Bool(_) => assert!(ty.is_none_or(|t| t == "boolean"), "{path}: {ty:?}"),
            Value::String(_) => assert!(ty.is_none_or(|t| t == "string"), "{path}: {ty:?}"),
            Value::Null => panic!("{path}: null"),
        }
    }

    fn quad(name: &str) -> QuadConfig {
        QuadConfig {
            name: name.into(),
            corners_m: vec![
                [-5.0, -2.0, 97.0],
                [3.0, -2.0, 97.0],
                [3.0, 2.0, 97.0],
                [-5.0, 2.0, 97.0],
            ],
            thickness_m: 0.05,
            friction: 0.3,
            restitution: 0.5,
        }
    }

    #[test]
    fn structure_and_contacts_match_the_schema() {
        let style = SceneStyle::for_bodies(0.01, 0.01, 10.0);
        let quads = [quad("panel A"), quad("panel B")];
        let contacts = [
            ContactSample {
                id: 1,
                quad: 0,
                edge: 1,
                element: 3,
                point_m: [3.0, 0.0, 97.0],
                force_n: [-3.0, 0.0, -4.0],
                sliding: false,
            },
            ContactSample {
                id: 2,
                quad: 1,
                edge: 1,
                element: 4,
                point_m: [3.0, 1.0, 97.0],
                force_n: [0.0; 3],
                sliding: true,
            },
        ];
        let mut update = scene_update(2_000_000_000, &[[0.0; 3], [1.0; 3]], &style);
        update
            .entities
            .push(structure_entity(2_000_000_000, &quads, &style));
        update
            .entities
            .push(contacts_entity(2_000_000_000, &contacts, &style));
        let msg = serde_json::to_value(&update).unwrap();
        check(&msg, &scene_update_schema(), "");

        let s = &msg["entities"][1];
        assert_eq!(s["id"], "structure");
        assert_eq!(s["triangles"].as_array().unwrap().len(), 2);
        assert_eq!(s["triangles"][0]["points"].as_array().unwrap().len(), 12);
        assert_eq!(s["lines"][1]["type"], LINE_LOOP);
        assert_eq!(
            s["lines"][0]["points"][2],
            json!({"x": 3.0, "y": 2.0, "z": 97.0})
        );
        assert_eq!(s["texts"][1]["text"], "panel B");
        assert_eq!(
            s["texts"][0]["pose"]["position"],
            json!({"x": -1.0, "y": 0.0, "z": 97.0})
        );
        assert_eq!(
            s["metadata"][1],
            json!({"key": "quad 1", "value": "panel B"})
        );

        let c = &msg["entities"][2];
        assert_eq!(c["id"], "contacts");
        assert_eq!(c["spheres"].as_array().unwrap().len(), 2);
        assert_eq!(c["spheres"][1]["pose"]["position"]["y"], 1.0);
        assert_ne!(c["spheres"][0]["color"], c["spheres"][1]["color"]);
        // No arrow for the zero force; the other's head is at the point.
        let arrows = c["arrows"].as_array().unwrap();
        assert_eq!(arrows.len(), 1);
        assert_eq!(c["texts"][0]["text"], "#1 5 N");
        assert_eq!(c["texts"][1]["text"], "#2 0 N");
        let a = &arrows[0];
        let len = a["shaft_length"].as_f64().unwrap() + a["head_length"].as_f64().unwrap();
        assert!((len - 1.0).abs() < 1e-12);
        let tail = &a["pose"]["position"];
        let q = &a["pose"]["orientation"];
        let (qx, qy, qz, qw) = (
            q["x"].as_f64().unwrap(),
            q["y"].as_f64().unwrap(),
            q["z"].as_f64().unwrap(),
            q["w"].as_f64().unwrap(),
        );
        // The rotated +x axis: first column of the rotation matrix.
        let dir = [
            1.0 - 2.0 * (qy * qy + qz * qz),
            2.0 * (qx * qy + qw * qz),
            2.0 * (qx * qz - qw * qy),
        ];
        let tip = [
            tail["x"].as_f64().unwrap() + len * dir[0],
            tail["y"].as_f64().unwrap() + len * dir[1],
            tail["z"].as_f64().unwrap() + len * dir[2],
        ];
        for (k, want) in [3.0, 0.0, 97.0].into_iter().enumerate() {
            assert!((tip[k] - want).abs() < 1e-12, "{tip:?}");
        }
        assert!((dir[0] + 0.6).abs() < 1e-12 && (dir[2] + 0.8).abs() < 1e-12);

        // Without contact: an empty entity that clears the markers.
        let none = serde_json::to_value(contacts_entity(0, &[], &style)).unwrap();
        assert_eq!(none["spheres"], json!([]));
        assert_eq!(none["arrows"], json!([]));
    }

    #[test]
    fn arrow_orientations() {
        let rotate_x = |q: &Quaternion| {
            [
                1.0 - 2.0 * (q.y * q.y + q.z * q.z),
                2.0 * (q.x * q.y + q.w * q.z),
                2.0 * (q.x * q.z - q.w * q.y),
            ]
        };
        let s = 0.5f64.sqrt();
        for d in [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, -1.0],
            [s, -s, 0.0],
            [0.6, 0.0, -0.8],
        ] {
            let q = Pose::along([0.0; 3], d).orientation;
            let n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
            assert!((n - 1.0).abs() < 1e-12);
            let r = rotate_x(&q);
            for k in 0..3 {
                assert!((r[k] - d[k]).abs() < 1e-12, "{d:?} -> {r:?}");
            }
        }
    }

    /// A rigid end is drawn as a box and a nose arrow at its centre of mass
    /// with its attitude; the point-mass end keeps its sphere, and a scene
    /// without rigid ends is the one of `scene_update`, field for field.
    #[test]
    fn rigid_bodies_are_oriented_boxes() {
        let style = SceneStyle::for_bodies(0.16, 0.16, 300.0);
        let points = [[1.0, 2.0, 3.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let plain = serde_json::to_value(scene_update(7, &points, &style)).unwrap();
        let same = scene_update_with_bodies(7, &points, [None, None], &style);
        assert_eq!(serde_json::to_value(same).unwrap(), plain);
        let r = RotationSample {
            attitude: [0.5f64.sqrt(), 0.0, -(0.5f64.sqrt()), 0.0],
            centre_of_mass_m: [-0.9, 0.0, 0.1],
            ..RotationSample::default()
        };
        let msg = serde_json::to_value(scene_update_with_bodies(
            7,
            &points,
            [None, Some(&r)],
            &style,
        ))
        .unwrap();
        check(&msg, &scene_update_schema(), "");
        let e = &msg["entities"][0];
        assert_eq!(e["spheres"].as_array().unwrap().len(), 1);
        assert_eq!(e["spheres"][0], plain["entities"][0]["spheres"][0]);
        assert_eq!(e["lines"], plain["entities"][0]["lines"]);
        let q = json!({"x": 0.0, "y": -(0.5f64.sqrt()), "z": 0.0, "w": 0.5f64.sqrt()});
        for shape in [&e["cubes"][0], &e["arrows"][0]] {
            assert_eq!(shape["pose"]["orientation"], q);
            assert_eq!(
                shape["pose"]["position"],
                json!({"x": -0.9, "y": 0.0, "z": 0.1})
            );
        }
        let d = style.follower_diameter_m;
        assert_eq!(e["cubes"][0]["size"], json!({"x": 3.0 * d, "y": d, "z": d}));
    }
}
