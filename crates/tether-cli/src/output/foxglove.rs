//! The `foxglove.SceneUpdate` message (JSON encoding) that draws the tether
//! in Foxglove's 3D panel, and its JSON Schema.
//!
//! The message layout follows Foxglove's published `SceneUpdate` message
//! definition (field names, nesting and types: `deletions`, `entities`, each
//! entity with `timestamp`, `frame_id`, `id`, `lifetime`, `frame_locked`,
//! `metadata` and one array per primitive kind). The schema in
//! [`scene_update_schema`] is written for this project from that
//! definition: it describes every field of `SceneUpdate`, `SceneEntity`,
//! `SceneEntityDeletion`, `SpherePrimitive` and `LinePrimitive` with its type,
//! and the primitive kinds that `tether` never emits (arrows, cubes,
//! cylinders, triangles, texts, models) as arrays of objects.
//!
//! One entity, `"tether"`, in frame `"world"` (the simulation frame: x
//! forward, y to the side, z up): a `LINE_STRIP` through the lead, every
//! released bead and the follower, and a sphere at each body.

use serde::Serialize;
use serde_json::{json, Value};

/// Schema name of the scene topic.
pub const SCENE_UPDATE_SCHEMA_NAME: &str = "foxglove.SceneUpdate";
/// Frame of every entity.
pub const FRAME_ID: &str = "world";
/// Id of the tether entity.
pub const ENTITY_ID: &str = "tether";
/// `foxglove.LineType` value of a line strip.
pub const LINE_STRIP: u8 = 0;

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

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.SceneEntity` (only spheres and lines are used).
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
    /// Arrows (unused).
    pub arrows: Vec<Value>,
    /// Cubes (unused).
    pub cubes: Vec<Value>,
    /// Spheres.
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinders (unused).
    pub cylinders: Vec<Value>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Triangles (unused).
    pub triangles: Vec<Value>,
    /// Texts (unused).
    pub texts: Vec<Value>,
    /// Models (unused).
    pub models: Vec<Value>,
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
}

impl SceneStyle {
    /// Spheres of the bodies' drag-area diameter `2 sqrt(S/π)`, but at least
    /// 1 % of the tether length so that they stay visible next to the line.
    pub fn for_bodies(lead_area_m2: f64, follower_area_m2: f64, tether_length_m: f64) -> Self {
        let d =
            |s: f64| (2.0 * (s.max(0.0) / std::f64::consts::PI).sqrt()).max(0.01 * tether_length_m);
        SceneStyle {
            lead_diameter_m: d(lead_area_m2),
            follower_diameter_m: d(follower_area_m2),
            line_thickness_px: 2.0,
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
const LINE_COLOR: Color = Color {
    r: 0.95,
    g: 0.85,
    b: 0.30,
    a: 1.0,
};

/// The scene at `time_ns`: the line strip through `line_points` (lead first,
/// follower last) and the two body spheres.
pub fn scene_update(time_ns: u64, line_points: &[[f64; 3]], style: &SceneStyle) -> SceneUpdate {
    let sphere = |p: [f64; 3], d: f64, color: Color| SpherePrimitive {
        pose: Pose::at(p),
        size: Xyz { x: d, y: d, z: d },
        color,
    };
    let mut spheres = Vec::with_capacity(2);
    if let (Some(&lead), Some(&follower)) = (line_points.first(), line_points.last()) {
        spheres.push(sphere(lead, style.lead_diameter_m, LEAD_COLOR));
        spheres.push(sphere(follower, style.follower_diameter_m, FOLLOWER_COLOR));
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Time::from_ns(time_ns),
            frame_id: FRAME_ID.into(),
            id: ENTITY_ID.into(),
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres,
            cylinders: Vec::new(),
            lines: vec![LinePrimitive {
                kind: LINE_STRIP,
                pose: Pose::at([0.0; 3]),
                thickness: style.line_thickness_px,
                scale_invariant: true,
                points: line_points.iter().map(|&p| p.into()).collect(),
                color: LINE_COLOR,
                colors: Vec::new(),
                indices: Vec::new(),
            }],
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }],
    }
}

fn number(description: &str) -> Value {
    json!({"type": "number", "description": description})
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn array_of(items: Value, description: &str) -> Value {
    json!({"type": "array", "items": items, "description": description})
}

fn time_schema(title: &str, description: &str, signed_sec: bool) -> Value {
    let sec = if signed_sec {
        json!({"type": "integer"})
    } else {
        json!({"type": "integer", "minimum": 0})
    };
    json!({
        "type": "object",
        "title": title,
        "description": description,
        "properties": {
            "sec": sec,
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
    })
}

fn vector3(title: &str, description: &str) -> Value {
    object(
        title,
        description,
        json!({
            "x": number("x coordinate"),
            "y": number("y coordinate"),
            "z": number("z coordinate"),
        }),
    )
}

fn color(description: &str) -> Value {
    object(
        "foxglove.Color",
        description,
        json!({
            "r": number("Red value between 0 and 1"),
            "g": number("Green value between 0 and 1"),
            "b": number("Blue value between 0 and 1"),
            "a": number("Alpha value between 0 and 1"),
        }),
    )
}

fn pose(description: &str) -> Value {
    object(
        "foxglove.Pose",
        description,
        json!({
            "position": vector3("foxglove.Vector3", "Position in 3D space"),
            "orientation": object(
                "foxglove.Quaternion",
                "Orientation as a quaternion",
                json!({
                    "x": number("x value"),
                    "y": number("y value"),
                    "z": number("z value"),
                    "w": number("w value"),
                }),
            ),
        }),
    )
}

fn unused_primitives(title: &str, description: &str) -> Value {
    array_of(json!({"title": title, "type": "object"}), description)
}

/// The JSON Schema of [`SceneUpdate`], schema name
/// [`SCENE_UPDATE_SCHEMA_NAME`], encoding `jsonschema`.
pub fn scene_update_schema() -> Value {
    let sphere = object(
        "foxglove.SpherePrimitive",
        "A sphere or ellipsoid",
        json!({
            "pose": pose("Centre and orientation of the sphere"),
            "size": vector3("foxglove.Vector3", "Diameter of the sphere along each axis"),
            "color": color("Colour of the sphere"),
        }),
    );
    let line = object(
        "foxglove.LinePrimitive",
        "Points connected by lines",
        json!({
            "type": {
                "title": "foxglove.LineType",
                "description": "How the points are connected",
                "oneOf": [
                    {"title": "LINE_STRIP", "const": 0, "description": "Segments 0-1, 1-2, ..., (n-1)-n"},
                    {"title": "LINE_LOOP", "const": 1, "description": "A closed polygon"},
                    {"title": "LINE_LIST", "const": 2, "description": "Segments 0-1, 2-3, ..."},
                ],
            },
            "pose": pose("Origin of the points relative to the frame"),
            "thickness": number("Line thickness"),
            "scale_invariant": {"type": "boolean", "description": "Whether thickness is in screen pixels (true) or in world units (false)"},
            "points": array_of(vector3("foxglove.Point3", "A point in 3D space"), "Points along the line"),
            "color": color("Colour of the whole line, unless `colors` is non-empty"),
            "colors": array_of(color("A colour"), "Per-point colours (empty, or as many as the points)"),
            "indices": array_of(json!({"type": "integer", "minimum": 0}), "Indices into `points` (empty: all points in order)"),
        }),
    );
    let entity = object(
        "foxglove.SceneEntity",
        "A visual element of a 3D scene; its primitives share one frame of reference",
        json!({
            "timestamp": time_schema("time", "Timestamp of the entity", false),
            "frame_id": {"type": "string", "description": "Frame of reference"},
            "id": {"type": "string", "description": "Identifier: replaces any earlier entity with the same id on the topic"},
            "lifetime": time_schema("duration", "Time after `timestamp` at which the entity is removed (zero: never)", true),
            "frame_locked": {"type": "boolean", "description": "Whether the entity follows `frame_id` as it moves (true) or stays in the fixed frame (false)"},
            "metadata": array_of(
                object("foxglove.KeyValuePair", "A key and its value", json!({
                    "key": {"type": "string", "description": "Key"},
                    "value": {"type": "string", "description": "Value"},
                })),
                "User metadata (unique keys)",
            ),
            "arrows": unused_primitives("foxglove.ArrowPrimitive", "Arrow primitives"),
            "cubes": unused_primitives("foxglove.CubePrimitive", "Cube primitives"),
            "spheres": array_of(sphere, "Sphere primitives"),
            "cylinders": unused_primitives("foxglove.CylinderPrimitive", "Cylinder primitives"),
            "lines": array_of(line, "Line primitives"),
            "triangles": unused_primitives("foxglove.TriangleListPrimitive", "Triangle list primitives"),
            "texts": unused_primitives("foxglove.TextPrimitive", "Text primitives"),
            "models": unused_primitives("foxglove.ModelPrimitive", "Model primitives"),
        }),
    );
    let deletion = json!({
        "title": "foxglove.SceneEntityDeletion",
        "description": "Removes previously published entities",
        "type": "object",
        "properties": {
            "timestamp": time_schema("time", "Only matching entities older than this are deleted", false),
            "type": {
                "title": "foxglove.SceneEntityDeletionType",
                "description": "What to delete",
                "oneOf": [
                    {"title": "MATCHING_ID", "const": 0, "description": "The entity with the given id"},
                    {"title": "ALL", "const": 1, "description": "Every entity on the topic"},
                ],
            },
            "id": {"type": "string", "description": "Id to match when type is MATCHING_ID"},
        },
        "required": ["timestamp", "type", "id"],
    });
    let mut schema = object(
        SCENE_UPDATE_SCHEMA_NAME,
        "An update to the entities displayed in a 3D scene",
        json!({
            "deletions": array_of(deletion, "Entities to delete"),
            "entities": array_of(entity, "Entities to add or replace"),
        }),
    );
    schema["$comment"] =
        json!("Written for tether from Foxglove's published SceneUpdate message definition");
    schema
}

#[cfg(test)]
mod tests {
    use super::*;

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

        // Every field the message has is declared in the schema, and every
        // required field is present.
        fn check(v: &Value, s: &Value, path: &str) {
            match v {
                Value::Object(m) => {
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
                    for x in a {
                        check(x, &s["items"], &format!("{path}[]"));
                    }
                }
                _ => {}
            }
        }
        let schema = scene_update_schema();
        assert_eq!(schema["title"], SCENE_UPDATE_SCHEMA_NAME);
        check(&msg, &schema, "");
    }
}
