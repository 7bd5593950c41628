//! Structures from a mesh file: `[structure] mesh = "station.obj"` (Wavefront
//! OBJ, read by the `tobj` crate; or STL, ASCII or binary, read by
//! `stl_io`), turned into the same flat panels `[[structure.quad]]` gives
//! (`tether_core::config::QuadConfig`), with a thickness, friction and
//! restitution per object (`[[structure.object]]`, defaults in
//! `[structure]`). The engine never reads files: this is the only place a
//! mesh is read. `docs/space.md` (*Structures from a mesh*) says what is
//! accepted and why.
//!
//! Every face is checked (a triangle or a planar convex quad, finite,
//! non-degenerate) and errors name the file, the face, and for OBJ and
//! ASCII STL the line. Coplanar triangles sharing an edge are merged into
//! one quad where the two form a convex quad (`merge_coplanar`, default on).

use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

use tether_core::config::QuadConfig;
use tether_core::contact::Quad;

use super::errors::{io_message, At, ErrorKind, Problem};
use super::read::Tab;
use super::schema;
use super::spans::position;
use super::units::{Quantity as Q, Units};

/// The most faces a mesh file may hold (a station model for contact is a
/// few dozen panels; a CAD export of hundreds of thousands of triangles
/// must be simplified first).
pub(crate) const MAX_MESH_FACES: usize = 100_000;

/// The most panels a mesh may give after merging (each panel adds contact
/// events for every element of the line and every node: thousands make a
/// run crawl).
pub(crate) const MAX_MESH_PANELS: usize = 2_000;

/// Where a face is in its file.
#[derive(Debug, Clone, PartialEq)]
struct FaceAt {
    /// 1-based number of the face (or facet) in the file.
    number: usize,
    /// Byte range of its line in the file's text (OBJ, ASCII STL).
    span: Option<Range<usize>>,
}

/// One face as read: its corners in file order, in the file's length unit.
#[derive(Debug, Clone, PartialEq)]
struct Face {
    corners: Vec<[f64; 3]>,
    at: FaceAt,
}

/// One object (OBJ `o` / `g`; an STL file is one object).
#[derive(Debug, Clone, PartialEq)]
struct Object {
    name: String,
    faces: Vec<Face>,
}

/// A mesh file as read.
#[derive(Debug, Clone, PartialEq)]
struct MeshFile {
    /// The file as resolved (for messages).
    file: String,
    /// Its text, for OBJ and ASCII STL (for positions).
    text: Option<String>,
    /// The objects with faces, in file order.
    objects: Vec<Object>,
    /// Warnings (ignored line elements).
    warnings: Vec<String>,
}

impl MeshFile {
    /// A problem at face `at` of this file, about `key`.
    fn at_face(&self, key: &str, at: &FaceAt, message: String) -> Problem {
        let what = match &self.text {
            Some(_) => format!("mesh '{}', face {}", self.file, at.number),
            None => format!("mesh '{}', triangle {}", self.file, at.number),
        };
        let message = format!("{what}: {message}");
        match (&self.text, &at.span) {
            (Some(text), Some(span)) => Problem::named(
                ErrorKind::Invalid,
                key,
                message,
                At::File {
                    file: self.file.clone(),
                    position: Box::new(position(text, span.clone())),
                },
            ),
            _ => Problem::value(ErrorKind::Invalid, key, message),
        }
    }
}

/// A problem with the file as a whole (no position in it).
fn whole(kind: ErrorKind, key: &str, file: &str, message: impl std::fmt::Display) -> Problem {
    Problem::value(kind, key, format!("mesh '{file}': {message}"))
}

/// A problem at byte range `span` of the file's `text`.
fn in_text(key: &str, file: &str, text: &str, span: Range<usize>, message: String) -> Problem {
    Problem::named(
        ErrorKind::Invalid,
        key,
        format!("mesh '{file}': {message}"),
        At::File {
            file: file.to_string(),
            position: Box::new(position(text, span)),
        },
    )
}

/// Reads the mesh file at `path` (OBJ or STL, by its extension).
fn read_file(path: &Path, key: &str) -> Result<MeshFile, Problem> {
    let file = path.display().to_string();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext != "obj" && ext != "stl" {
        return Err(whole(
            ErrorKind::Invalid,
            key,
            &file,
            "expected a Wavefront OBJ (.obj) or STL (.stl) file, by its extension",
        ));
    }
    let bytes = crate::input::read_capped(path, crate::input::TEXT_LIMIT_BYTES).map_err(|e| {
        Problem::value(
            ErrorKind::Io,
            key,
            format!("cannot read mesh '{file}': {}", io_message(&e)),
        )
    })?;
    if ext == "obj" {
        read_obj(&file, bytes, key)
    } else {
        let stem = path
            .file_stem()
            .map_or_else(|| "mesh".to_string(), |s| s.to_string_lossy().into_owned());
        read_stl(&file, bytes, &stem, key)
    }
}

/// The lines of an OBJ file that matter for locating its faces and errors.
#[derive(Default)]
struct ObjScan {
    /// `v` lines.
    v: Vec<Range<usize>>,
    /// `vt` lines (count).
    vt: usize,
    /// `vn` lines (count).
    vn: usize,
    /// `f` and `l` lines, in order: span, whether an `l`, and the counts of
    /// `v`, `vt`, `vn` before it (for relative indices).
    faces: Vec<(Range<usize>, bool, [usize; 3])>,
}

/// Lines as `BufRead::lines` gives them (what `tobj` reads): the byte range
/// of each without its `\n` or `\r\n`.
fn line_spans(text: &str) -> impl Iterator<Item = Range<usize>> + '_ {
    let mut at = 0;
    text.split_inclusive('\n').map(move |l| {
        let start = at;
        at += l.len();
        let body = l.strip_suffix('\n').unwrap_or(l);
        let body = body.strip_suffix('\r').unwrap_or(body);
        start..start + body.len()
    })
}

fn scan_obj(text: &str) -> ObjScan {
    let mut s = ObjScan::default();
    for span in line_spans(text) {
        match text[span.clone()].split_whitespace().next() {
            Some("v") => s.v.push(span),
            Some("vt") => s.vt += 1,
            Some("vn") => s.vn += 1,
            Some(k @ ("f" | "l")) => {
                let counts = [s.v.len(), s.vt, s.vn];
                s.faces.push((span, k == "l", counts));
            }
            _ => {}
        }
    }
    s
}

/// Whether a face token `v`, `v/vt`, `v//vn`, `v/vt/vn` has indices in
/// range (`Some(false)` out of range, `None` unparsable).
fn token_in_range(token: &str, before: [usize; 3], total: [usize; 3]) -> Option<bool> {
    let parts: Vec<&str> = token.split('/').collect();
    if parts.len() > 3 || parts[0].is_empty() {
        return None;
    }
    let mut ok = true;
    for (i, p) in parts.iter().enumerate() {
        if p.is_empty() {
            continue;
        }
        let x: isize = p.parse().ok()?;
        let fine = if x < 0 {
            x.unsigned_abs() <= before[i]
        } else {
            x >= 1 && (x as usize) <= total[i]
        };
        ok &= fine;
    }
    Some(ok)
}

/// Where a `tobj` error is: the first line of the kind it reports that
/// fails the same check, with what was expected there.
fn locate_obj_error(
    e: &tobj::LoadError,
    scan: &ObjScan,
    text: &str,
) -> Option<(Range<usize>, String)> {
    use tobj::LoadError as E;
    let total = [scan.v.len(), scan.vt, scan.vn];
    match e {
        E::PositionParseError | E::ScalingByZeroError | E::ColorParseError => {
            scan.v.iter().find_map(|span| {
                let words: Vec<&str> = text[span.clone()].split_whitespace().skip(1).collect();
                let nums: Vec<Option<f64>> = words.iter().map(|w| w.parse().ok()).collect();
                let ok = matches!(words.len(), 3 | 4 | 6)
                    && nums.iter().take(3).all(Option::is_some)
                    && (words.len() != 4 || nums[3].is_some_and(|w| w != 0.0));
                (!ok).then(|| {
                    (
                        span.clone(),
                        "expected `v x y z` with three numbers (then optionally a non-zero w, or r g b)"
                            .to_string(),
                    )
                })
            })
        }
        E::FaceParseError
        | E::FaceVertexOutOfBounds
        | E::FaceTexCoordOutOfBounds
        | E::FaceNormalOutOfBounds => scan.faces.iter().find_map(|(span, _, before)| {
            let mut words = text[span.clone()].split_whitespace().skip(1);
            words
                .find_map(|w| match token_in_range(w, *before, total) {
                    Some(true) => None,
                    Some(false) => Some(format!(
                        "expected indices of defined vertices (1 to {}, or -1 to -{} counting back), found `{w}`",
                        total[0], before[0]
                    )),
                    None => Some(format!(
                        "expected vertex indices `v`, `v/vt`, `v//vn` or `v/vt/vn`, found `{w}`"
                    )),
                })
                .map(|m| (span.clone(), m))
        }),
        _ => None,
    }
}

/// Reads an OBJ file with `tobj`: polygons kept as they are (no
/// triangulation), materials not loaded, `l` line elements ignored (with a
/// warning).
fn read_obj(file: &str, bytes: Vec<u8>, key: &str) -> Result<MeshFile, Problem> {
    let text = crate::input::utf8_text(bytes).map_err(|f| {
        Problem::named(
            ErrorKind::Invalid,
            key,
            format!("mesh '{file}': {}", f.message()),
            At::File {
                file: file.to_string(),
                position: Box::new(super::spans::Position {
                    line: f.line,
                    column: f.column,
                    width: 1,
                    source_line: f.source_line.clone(),
                }),
            },
        )
    })?;
    let scan = scan_obj(&text);
    if scan.faces.len() > MAX_MESH_FACES {
        return Err(whole(
            ErrorKind::Invalid,
            key,
            file,
            format!(
                "{} faces: expected at most {MAX_MESH_FACES} (simplify the model: the contact \
                 model needs a few panels, not a rendering mesh)",
                scan.faces.len()
            ),
        ));
    }
    // NaN and infinite coordinates (which `tobj` accepts).
    for (i, span) in scan.v.iter().enumerate() {
        let words: Vec<&str> = text[span.clone()]
            .split_whitespace()
            .skip(1)
            .take(3)
            .collect();
        if let Some(w) = words
            .iter()
            .find(|w| w.parse::<f64>().is_ok_and(|x| !x.is_finite()))
        {
            return Err(in_text(
                key,
                file,
                &text,
                span.clone(),
                format!("vertex {}: expected finite coordinates, found `{w}`", i + 1),
            ));
        }
    }
    let options = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ignore_points: false,
        ignore_lines: false,
    };
    let loaded = tobj::load_obj_buf(&mut std::io::Cursor::new(text.as_bytes()), &options, |_| {
        Ok(Default::default())
    });
    let models = match loaded {
        Ok((models, _)) => models,
        Err(e) => {
            return Err(match locate_obj_error(&e, &scan, &text) {
                Some((span, m)) => in_text(key, file, &text, span, format!("{e}: {m}")),
                None => whole(ErrorKind::Invalid, key, file, format!("invalid OBJ: {e}")),
            })
        }
    };
    let mut objects: Vec<Object> = Vec::new();
    let mut next = 0; // index into scan.faces
    let mut lines_ignored = 0;
    for m in &models {
        let mesh = &m.mesh;
        let arities: Vec<usize> = if mesh.face_arities.is_empty() {
            vec![3; mesh.indices.len() / 3]
        } else {
            mesh.face_arities.iter().map(|&a| a as usize).collect()
        };
        let mut start = 0;
        let mut faces = Vec::new();
        for arity in arities {
            let idx = &mesh.indices[start..start + arity];
            start += arity;
            let (span, is_line, _) = scan
                .faces
                .get(next)
                .cloned()
                .unwrap_or((0..0, false, [0; 3]));
            next += 1;
            if is_line {
                lines_ignored += 1;
                continue;
            }
            let corners = idx
                .iter()
                .map(|&i| {
                    let p = &mesh.positions[3 * i as usize..3 * i as usize + 3];
                    [p[0], p[1], p[2]]
                })
                .collect();
            faces.push(Face {
                corners,
                at: FaceAt {
                    number: next,
                    span: Some(span),
                },
            });
        }
        if faces.is_empty() {
            continue;
        }
        match objects.iter_mut().find(|o| o.name == m.name) {
            Some(o) => o.faces.extend(faces),
            None => objects.push(Object {
                name: m.name.clone(),
                faces,
            }),
        }
    }
    let mut warnings = Vec::new();
    if lines_ignored > 0 {
        warnings.push(format!(
            "mesh '{file}': {lines_ignored} line element(s) (`l`) ignored: only faces are panels"
        ));
    }
    Ok(MeshFile {
        file: file.to_string(),
        text: Some(text),
        objects,
        warnings,
    })
}

/// Reads an STL file with `stl_io`, ASCII or binary: one object, named
/// after the file's stem. A binary file is recognised by its size (84 +
/// 50 n bytes for the n triangles its header counts), even when its header
/// starts with `solid` as an ASCII file does.
fn read_stl(file: &str, bytes: Vec<u8>, stem: &str, key: &str) -> Result<MeshFile, Problem> {
    let count = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64);
    let binary_size = count.is_some_and(|n| 84 + 50 * n == bytes.len() as u64);
    let ascii = !binary_size && bytes.starts_with(b"solid");
    let mut faces = Vec::new();
    let mut text = None;
    if ascii {
        let t = crate::input::utf8_text(bytes).map_err(|f| {
            whole(
                ErrorKind::Invalid,
                key,
                file,
                format!("line {}: {} (an ASCII STL file)", f.line, f.message()),
            )
        })?;
        // `facet` lines, to point at faces; and one solid only.
        let mut facets = Vec::new();
        let mut ended = false;
        for span in line_spans(&t) {
            match t[span.clone()].split_whitespace().next() {
                Some("facet") => facets.push(span),
                Some("endsolid") => ended = true,
                Some("solid") if ended => {
                    return Err(in_text(
                        key,
                        file,
                        &t,
                        span,
                        "a second solid: expected one solid per STL file (export each \
                         object to its own file, or use OBJ with one `o` per object)"
                            .to_string(),
                    ))
                }
                _ => {}
            }
        }
        if facets.len() > MAX_MESH_FACES {
            return Err(whole(
                ErrorKind::Invalid,
                key,
                file,
                format!(
                    "{} facets: expected at most {MAX_MESH_FACES} (simplify the model)",
                    facets.len()
                ),
            ));
        }
        // `stl_io` wants `solid ` with a space (a name may follow).
        let fixed;
        let source = if t.starts_with("solid ") {
            &t
        } else {
            fixed = format!("solid {}", &t[5..]);
            &fixed
        };
        let mut cursor = std::io::Cursor::new(source.as_bytes());
        let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| {
            whole(
                ErrorKind::Invalid,
                key,
                file,
                format!("invalid ASCII STL: {e}"),
            )
        })?;
        for (i, tri) in reader.enumerate() {
            let span = facets.get(i).cloned();
            let tri = tri.map_err(|e| match &span {
                Some(s) => in_text(
                    key,
                    file,
                    &t,
                    s.clone(),
                    format!("facet {}: invalid ASCII STL: {e}", i + 1),
                ),
                None => whole(
                    ErrorKind::Invalid,
                    key,
                    file,
                    format!("invalid ASCII STL after facet {i}: {e}"),
                ),
            })?;
            faces.push(Face {
                corners: tri.vertices.iter().map(|v| v.0.map(f64::from)).collect(),
                at: FaceAt {
                    number: i + 1,
                    span,
                },
            });
        }
        text = Some(t);
    } else {
        let Some(n) = count else {
            return Err(whole(
                ErrorKind::Invalid,
                key,
                file,
                format!(
                    "{} bytes: expected an ASCII STL (starting with `solid`) or a binary STL \
                     (an 80-byte header, a triangle count and 50 bytes per triangle)",
                    bytes.len()
                ),
            ));
        };
        if n as usize > MAX_MESH_FACES {
            return Err(whole(
                ErrorKind::Invalid,
                key,
                file,
                format!("{n} triangles: expected at most {MAX_MESH_FACES} (simplify the model)"),
            ));
        }
        if !binary_size {
            return Err(whole(
                ErrorKind::Invalid,
                key,
                file,
                format!(
                    "{} bytes: a binary STL of {n} triangles (its header's count) has {} bytes",
                    bytes.len(),
                    84 + 50 * n
                ),
            ));
        }
        // The header is free text; `stl_io` takes one starting with `solid `
        // for ASCII, so blank it.
        let mut bytes = bytes;
        bytes[..80].fill(b' ');
        let mut cursor = std::io::Cursor::new(bytes);
        let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| {
            whole(
                ErrorKind::Invalid,
                key,
                file,
                format!("invalid binary STL: {e}"),
            )
        })?;
        for (i, tri) in reader.enumerate() {
            let tri = tri.map_err(|e| {
                whole(
                    ErrorKind::Invalid,
                    key,
                    file,
                    format!("triangle {}: invalid binary STL: {e}", i + 1),
                )
            })?;
            faces.push(Face {
                corners: tri.vertices.iter().map(|v| v.0.map(f64::from)).collect(),
                at: FaceAt {
                    number: i + 1,
                    span: None,
                },
            });
        }
    }
    let objects = if faces.is_empty() {
        Vec::new()
    } else {
        vec![Object {
            name: stem.to_string(),
            faces,
        }]
    };
    Ok(MeshFile {
        file: file.to_string(),
        text,
        objects,
        warnings: Vec::new(),
    })
}

/// A panel: its corners (3 or 4, in order round it), the object and the
/// face it came from.
#[derive(Debug, Clone, PartialEq)]
struct Panel {
    corners: Vec<[f64; 3]>,
    object: usize,
    face: FaceAt,
}

/// Bit pattern of a point, for exact vertex matching (−0 as +0).
fn point_key(p: &[f64; 3]) -> [u64; 3] {
    p.map(|x| if x == 0.0 { 0 } else { x.to_bits() })
}

fn quad_config(name: String, corners: &[[f64; 3]], props: &Props) -> QuadConfig {
    QuadConfig {
        name,
        corners_m: corners.to_vec(),
        thickness_m: props.thickness_m,
        friction: props.friction,
        restitution: props.restitution,
    }
}

/// Merges pairs of coplanar triangles of one object that share an edge
/// (the same two vertices, exactly) into a quad where the four corners
/// make a valid quad (coplanar within 1e-6 of its longest edge, convex:
/// `Quad::new` accepts it). Greedy in face order: each triangle takes the
/// first later one, by its edges in order, that makes a valid quad.
fn merge_coplanar(panels: Vec<Panel>) -> Vec<Panel> {
    let mut edges: HashMap<([u64; 3], [u64; 3]), Vec<usize>> = HashMap::new();
    let edge_key = |a: &[f64; 3], b: &[f64; 3]| {
        let (ka, kb) = (point_key(a), point_key(b));
        if ka <= kb {
            (ka, kb)
        } else {
            (kb, ka)
        }
    };
    for (i, p) in panels.iter().enumerate() {
        if p.corners.len() == 3 {
            for k in 0..3 {
                edges
                    .entry(edge_key(&p.corners[k], &p.corners[(k + 1) % 3]))
                    .or_default()
                    .push(i);
            }
        }
    }
    let mut used = vec![false; panels.len()];
    let mut out = Vec::with_capacity(panels.len());
    let probe = Props {
        thickness_m: 1.0,
        friction: 0.0,
        restitution: 0.0,
    };
    for i in 0..panels.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let p = &panels[i];
        if p.corners.len() != 3 {
            out.push(p.clone());
            continue;
        }
        let mut merged = None;
        'edges: for k in 0..3 {
            let (a, b, c) = (p.corners[k], p.corners[(k + 1) % 3], p.corners[(k + 2) % 3]);
            for &j in &edges[&edge_key(&a, &b)] {
                if j <= i || used[j] || panels[j].object != p.object {
                    continue;
                }
                let (ka, kb) = (point_key(&a), point_key(&b));
                let Some(d) = panels[j]
                    .corners
                    .iter()
                    .find(|q| point_key(q) != ka && point_key(q) != kb)
                else {
                    continue;
                };
                // Round the quad in the triangle's order, from its first
                // corner (corners[k] is a).
                let mut corners = vec![a, *d, b, c];
                corners.rotate_right(k);
                if Quad::new(&quad_config(String::new(), &corners, &probe)).is_ok() {
                    merged = Some((j, corners));
                    break 'edges;
                }
            }
        }
        match merged {
            Some((j, corners)) => {
                used[j] = true;
                out.push(Panel {
                    corners,
                    object: p.object,
                    face: p.face.clone(),
                });
            }
            None => out.push(p.clone()),
        }
    }
    out
}

/// The properties of one object's panels, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Props {
    thickness_m: f64,
    friction: f64,
    restitution: f64,
}

/// Checks the properties of one object's panels; each error names the
/// key that gave the value (`<table>.thickness`, …, with `tables` the
/// table of each of the three) and shows the value as written (`user_thickness`,
/// in the scenario's length unit `unit`).
fn check_props(
    tables: [&str; 3],
    p: &Props,
    user_thickness: f64,
    unit: &str,
) -> Result<(), Problem> {
    if !(p.thickness_m.is_finite() && p.thickness_m > 0.0) {
        return Err(Problem::value(
            ErrorKind::Invalid,
            &format!("{}.thickness", tables[0]),
            format!("{user_thickness} {unit}: expected a thickness > 0"),
        ));
    }
    if !(p.friction.is_finite() && p.friction >= 0.0) {
        return Err(Problem::value(
            ErrorKind::Invalid,
            &format!("{}.friction", tables[1]),
            format!("{}: expected a friction coefficient >= 0", p.friction),
        ));
    }
    if !(p.restitution.is_finite() && (0.0..=1.0).contains(&p.restitution)) {
        return Err(Problem::value(
            ErrorKind::Invalid,
            &format!("{}.restitution", tables[2]),
            format!(
                "{}: expected a coefficient of restitution from 0 to 1",
                p.restitution
            ),
        ));
    }
    Ok(())
}

/// What [`structure_mesh`] needs of the scenario reader.
pub(crate) struct MeshContext<'a> {
    /// The scenario's units (the mesh's coordinates are in its length unit).
    pub units: Units,
    /// Where the mesh file name is resolved.
    pub base_dir: &'a Path,
    /// Unit labels of the keys read.
    pub labels: &'a mut Vec<(String, &'static str)>,
    /// Warnings.
    pub warnings: &'a mut Vec<String>,
}

/// The panels of `[structure] mesh`, with the properties of
/// `[[structure.object]]` and the defaults of `[structure]`; none when
/// there is no mesh (then the mesh keys draw a warning if given).
pub(crate) fn structure_mesh(cx: MeshContext, structure: &Tab) -> Result<Vec<QuadConfig>, Problem> {
    let length = Q::Length.to_si(cx.units);
    let unit = Q::Length.unit(cx.units);
    let objects_tabs = structure.tables("object")?;
    for t in &objects_tabs {
        let keys: Vec<&str> = schema::table_keys("structure.object")
            .unwrap_or_default()
            .iter()
            .map(|k| k.name)
            .collect();
        t.check_keys(&keys)?;
    }
    let Some(name) = structure.string("mesh")? else {
        for k in ["thickness", "friction", "restitution", "merge_coplanar"] {
            if structure.has(k) {
                cx.warnings.push(format!(
                    "{} is ignored: only used with structure.mesh",
                    structure.key(k)
                ));
            }
        }
        if !objects_tabs.is_empty() {
            cx.warnings
                .push("structure.object is ignored: only used with structure.mesh".to_string());
        }
        return Ok(Vec::new());
    };
    let key = structure.key("mesh");
    let mesh = read_file(&cx.base_dir.join(name), &key)?;
    cx.warnings.extend(mesh.warnings.iter().cloned());
    if mesh.objects.is_empty() {
        return Err(whole(
            ErrorKind::Invalid,
            &key,
            &mesh.file,
            "no faces: expected at least one triangle or quad",
        ));
    }

    // Defaults, then the objects' own.
    let mut label = |k: String| cx.labels.push((k, unit));
    let default_thickness = structure.number("thickness")?;
    if default_thickness.is_some() {
        label(structure.key("thickness"));
    }
    let default_friction = structure
        .number("friction")?
        .unwrap_or(schema::DEFAULT_QUAD_FRICTION);
    let default_restitution = structure
        .number("restitution")?
        .unwrap_or(schema::DEFAULT_QUAD_RESTITUTION);
    let merge = structure.boolean("merge_coplanar")?.unwrap_or(true);
    let names: Vec<&str> = mesh.objects.iter().map(|o| o.name.as_str()).collect();
    let mut props: Vec<Option<Props>> = vec![None; mesh.objects.len()];
    for t in &objects_tabs {
        let Some(oname) = t.string("name")? else {
            return Err(t.missing(
                "name",
                &format!(" (the mesh's object it is for: one of {})", quoted(&names)),
            ));
        };
        let Some(i) = names.iter().position(|n| *n == oname) else {
            let hint = schema::suggest(oname, names.iter().copied())
                .map(|s| format!(" (did you mean \"{s}\"?)"))
                .unwrap_or_default();
            return Err(Problem::value(
                ErrorKind::Invalid,
                &t.key("name"),
                format!(
                    "\"{oname}\" is not an object of mesh '{}'{hint}: expected one of {}",
                    mesh.file,
                    quoted(&names)
                ),
            ));
        };
        if props[i].is_some() {
            return Err(Problem::value(
                ErrorKind::Conflict,
                &t.key("name"),
                format!("object \"{oname}\" has its properties given twice"),
            ));
        }
        let thickness = t.number("thickness")?;
        if thickness.is_some() {
            label(t.key("thickness"));
        }
        let user = thickness.or(default_thickness);
        let Some(th) = user else {
            return Err(t.missing(
                "thickness",
                &format!(" (object \"{oname}\"; or give a default `thickness` in [structure])"),
            ));
        };
        let p = Props {
            thickness_m: th * length,
            friction: t.number("friction")?.unwrap_or(default_friction),
            restitution: t.number("restitution")?.unwrap_or(default_restitution),
        };
        let from = |k: &str| {
            if t.has(k) {
                t.path.as_str()
            } else {
                structure.path.as_str()
            }
        };
        check_props(
            [from("thickness"), from("friction"), from("restitution")],
            &p,
            th,
            unit,
        )?;
        props[i] = Some(p);
    }
    let mut all = Vec::with_capacity(mesh.objects.len());
    for (i, o) in mesh.objects.iter().enumerate() {
        let p = match &props[i] {
            Some(p) => *p,
            None => {
                let Some(th) = default_thickness else {
                    return Err(structure.missing(
                        "thickness",
                        &format!(
                            " (the thickness of the mesh's panels: object \"{}\" has no \
                             [[structure.object]] with one)",
                            o.name
                        ),
                    ));
                };
                let p = Props {
                    thickness_m: th * length,
                    friction: default_friction,
                    restitution: default_restitution,
                };
                let s = structure.path.as_str();
                check_props([s, s, s], &p, th, unit)?;
                p
            }
        };
        all.push(p);
    }

    // Faces → panels, checked.
    let mut panels = Vec::new();
    for (oi, o) in mesh.objects.iter().enumerate() {
        for f in &o.faces {
            let n = f.corners.len();
            if !(3..=4).contains(&n) {
                return Err(mesh.at_face(
                    &key,
                    &f.at,
                    format!(
                        "{n} corners: expected a triangle or a quad (split larger polygons \
                         into triangles or quads in the modeller)"
                    ),
                ));
            }
            if let Some(c) = f.corners.iter().find(|c| c.iter().any(|x| !x.is_finite())) {
                return Err(mesh.at_face(
                    &key,
                    &f.at,
                    format!("expected finite corners, found {c:?}"),
                ));
            }
            let corners: Vec<[f64; 3]> = f.corners.iter().map(|c| c.map(|x| x * length)).collect();
            if let Err(why) = Quad::new(&quad_config(String::new(), &corners, &all[oi])) {
                let hint = if why.contains("coplanar") {
                    " (a non-planar quad: split it into two triangles in the modeller)"
                } else if why.contains("coincide") {
                    " (a degenerate face)"
                } else if why.contains("non-zero area") {
                    " (a zero-area face: its corners are in a line)"
                } else {
                    ""
                };
                return Err(mesh.at_face(
                    &key,
                    &f.at,
                    format!("object \"{}\": expected {why}{hint}", o.name),
                ));
            }
            panels.push(Panel {
                corners,
                object: oi,
                face: f.at.clone(),
            });
        }
    }
    if merge {
        panels = merge_coplanar(panels);
    }
    if panels.len() > MAX_MESH_PANELS {
        return Err(whole(
            ErrorKind::Invalid,
            &key,
            &mesh.file,
            format!(
                "{} panels: expected at most {MAX_MESH_PANELS} (each panel adds contact events \
                 for every element and node; simplify the model)",
                panels.len()
            ),
        ));
    }
    let mut counts = vec![0usize; mesh.objects.len()];
    let mut out = Vec::with_capacity(panels.len());
    for p in &panels {
        counts[p.object] += 1;
        let name = format!("{} {}", mesh.objects[p.object].name, counts[p.object]);
        out.push(quad_config(name, &p.corners, &all[p.object]));
    }
    Ok(out)
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}
