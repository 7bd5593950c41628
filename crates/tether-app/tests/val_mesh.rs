//! Structures from a mesh file (`[structure] mesh`, `scenario/mesh.rs`):
//! checked against the geometry written into the files here (a cube's
//! faces, normals and areas; one quad typed as `[[structure.quad]]`), and
//! against each other (OBJ, ASCII STL and binary STL of the same
//! triangles); and every input error names the file, the line where it has
//! one, the key and what was expected.

use std::path::Path;

use nalgebra::Vector3;
use tether_app::scenario::{ErrorKind, Scenario, ScenarioError};
use tether_core::config::QuadConfig;
use tether_core::contact::Quad;
use tether_core::Simulation;

/// An orbital scenario without a structure (the station a fixed lead, a
/// line hanging 100 m below it); `STRUCTURE` is replaced by the test's.
const ORBITAL: &str = r#"name = "mesh"
units = "UNITS"

[simulation]
end_time = 20

[environment]
frame = "orbital"
mean_motion = 0.00113
atmosphere = "vacuum"

[release]
altitude = 0

[lead]
mass = 400000
area = 0
motion = "fixed"

[follower]
mass = 50
area = 0

[tether]
length = 100
linear_density = 0.01
diameter = 0.002
stiffness = 1e4
beads = 10

[reel]
radius = 0.1

[deployment]
method = "fully-deployed"
direction = [0, 0, -1]

STRUCTURE
"#;

/// Writes `files` (name, bytes) and the scenario `structure` into a fresh
/// directory and reads the scenario from it.
fn read(
    units: &str,
    structure: &str,
    files: &[(&str, &[u8])],
) -> (tempfile::TempDir, Result<Scenario, ScenarioError>) {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let text = ORBITAL
        .replace("UNITS", units)
        .replace("STRUCTURE", structure);
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    let s = Scenario::from_path(&path);
    (dir, s)
}

fn quads(structure: &str, files: &[(&str, &[u8])]) -> Vec<QuadConfig> {
    let (_d, s) = read("si", structure, files);
    s.unwrap_or_else(|e| panic!("{e}"))
        .config()
        .space
        .quads
        .clone()
}

fn error(structure: &str, files: &[(&str, &[u8])]) -> ScenarioError {
    let (_d, s) = read("si", structure, files);
    match s {
        Ok(_) => panic!("expected an error for {structure}"),
        Err(e) => e,
    }
}

/// A cube's face: its corners (indices) and its outward normal.
type CubeFace = ([usize; 4], [f64; 3]);

/// The unit cube [0, 1]³ shifted to `o`: its 8 corners and its 6 faces as
/// quads of corner indices (0-based), counter-clockwise seen from outside,
/// with their outward normals.
fn cube(o: [f64; 3]) -> (Vec<[f64; 3]>, Vec<CubeFace>) {
    let v = (0..8)
        .map(|i| {
            [
                o[0] + (i & 1) as f64,
                o[1] + ((i >> 1) & 1) as f64,
                o[2] + ((i >> 2) & 1) as f64,
            ]
        })
        .collect();
    // Corner i has x = bit 0, y = bit 1, z = bit 2.
    let faces = vec![
        ([0, 2, 3, 1], [0.0, 0.0, -1.0]),
        ([4, 5, 7, 6], [0.0, 0.0, 1.0]),
        ([0, 1, 5, 4], [0.0, -1.0, 0.0]),
        ([2, 6, 7, 3], [0.0, 1.0, 0.0]),
        ([0, 4, 6, 2], [-1.0, 0.0, 0.0]),
        ([1, 3, 7, 5], [1.0, 0.0, 0.0]),
    ];
    (v, faces)
}

/// The cube's 12 triangles (each face split along the diagonal from its
/// first corner), as corner triples.
fn cube_triangles(o: [f64; 3]) -> Vec<[[f64; 3]; 3]> {
    let (v, faces) = cube(o);
    faces
        .iter()
        .flat_map(|(f, _)| [[v[f[0]], v[f[1]], v[f[2]]], [v[f[0]], v[f[2]], v[f[3]]]])
        .collect()
}

fn obj_of_triangles(name: &str, tris: &[[[f64; 3]; 3]]) -> String {
    let mut s = format!("o {name}\n");
    for t in tris {
        for p in t {
            s.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
        }
    }
    for k in 0..tris.len() {
        s.push_str(&format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3));
    }
    s
}

fn ascii_stl(name: &str, tris: &[[[f64; 3]; 3]]) -> String {
    let mut s = format!("solid {name}\n");
    for t in tris {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for p in t {
            s.push_str(&format!("      vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str(&format!("endsolid {name}\n"));
    s
}

/// A binary STL written by hand (80-byte header, count, 50 bytes a
/// triangle: normal, three corners as little-endian f32, attribute).
fn binary_stl(header: &[u8], tris: &[[[f64; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![b' '; 80];
    b[..header.len()].copy_from_slice(header);
    b.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend([0u8; 12]);
        for p in t {
            for x in p {
                b.extend((*x as f32).to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

const MESH: &str = "[structure]\nmesh = \"m.obj\"\nthickness = 0.05\n";

#[test]
fn val_mesh_cube_faces_and_normals_match_the_geometry() {
    let o = [2.0, -3.0, 5.0];
    let (v, faces) = cube(o);
    // OBJ quads, and STL triangles merged back into quads.
    let mut obj = String::from("o cube\n");
    for p in &v {
        obj.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
    }
    for (f, _) in &faces {
        obj.push_str(&format!(
            "f {} {} {} {}\n",
            f[0] + 1,
            f[1] + 1,
            f[2] + 1,
            f[3] + 1
        ));
    }
    let from_obj = quads(MESH, &[("m.obj", obj.as_bytes())]);
    let stl = binary_stl(b"cube", &cube_triangles(o));
    let from_stl = quads(
        "[structure]\nmesh = \"cube.stl\"\nthickness = 0.05\n",
        &[("cube.stl", &stl)],
    );
    for (what, qs) in [
        ("OBJ quads", &from_obj),
        ("merged STL triangles", &from_stl),
    ] {
        assert_eq!(qs.len(), 6, "{what}: one panel per face");
        for (k, (q, (f, normal))) in qs.iter().zip(&faces).enumerate() {
            let quad = Quad::new(q).unwrap();
            let n = Vector3::from(*normal);
            assert!(
                (quad.normal - n).norm() < 1e-15,
                "{what} face {k}: normal {:?}, the cube's {n:?}",
                quad.normal
            );
            // The corners are the face's, in its order (up to where it
            // starts): same set, area 1, centroid at the face's centre.
            let mut got: Vec<[f64; 3]> = q.corners_m.to_vec();
            let mut want: Vec<[f64; 3]> = f.iter().map(|&i| v[i]).collect();
            got.sort_by(|a, b| a.partial_cmp(b).unwrap());
            want.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(got, want, "{what} face {k}");
            let c: Vector3<f64> = q
                .corners_m
                .iter()
                .map(|&p| Vector3::from(p))
                .sum::<Vector3<f64>>()
                / 4.0;
            let centre = Vector3::from(o) + Vector3::new(0.5, 0.5, 0.5) + n * 0.5;
            assert!(
                (c - centre).norm() < 1e-15,
                "{what} face {k}: centroid {c:?}"
            );
            let area = (Vector3::from(q.corners_m[2]) - Vector3::from(q.corners_m[0]))
                .cross(&(Vector3::from(q.corners_m[3]) - Vector3::from(q.corners_m[1])))
                .norm()
                / 2.0;
            assert!((area - 1.0).abs() < 1e-15, "{what} face {k}: area {area}");
            assert_eq!(q.thickness_m, 0.05);
            assert_eq!(q.friction, 0.3, "the default friction");
            assert_eq!(q.restitution, 0.5, "the default restitution");
        }
    }
    assert_eq!(from_obj[0].name, "cube 1");
    assert_eq!(
        from_stl[5].name, "cube 6",
        "an STL object is named after the file"
    );
}

#[test]
fn val_mesh_obj_and_stl_of_the_same_geometry_give_the_same_panels() {
    // Coordinates exact in f32 (STL's precision), a cube and a skewed
    // planar quad split into two triangles.
    let mut tris = cube_triangles([1.5, -2.25, 0.5]);
    let (a, b, c, d) = (
        [4.0, 0.0, 1.0],
        [9.5, 0.5, 1.0],
        [8.0, 6.0, 1.0],
        [3.0, 4.0, 1.0],
    );
    tris.push([a, b, c]);
    tris.push([a, c, d]);
    let obj = obj_of_triangles("m", &tris);
    let structure = |file: &str| format!("[structure]\nmesh = \"{file}\"\nthickness = 0.05\n");
    let ascii = ascii_stl("whatever", &tris);
    // A binary STL whose header starts with `solid`, as some exporters
    // write: told from ASCII by its size.
    let binary = binary_stl(b"solid exported by a CAD tool", &tris);
    let files: [(&str, &[u8]); 4] = [
        ("m.obj", obj.as_bytes()),
        ("m.stl", ascii.as_bytes()),
        ("b/m.stl", &binary),
        ("m.OBJ", obj.as_bytes()),
    ];
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("b")).unwrap();
    for (n, bytes) in files {
        std::fs::write(dir.path().join(n), bytes).unwrap();
    }
    let read_in = |file: &str| {
        Scenario::from_str(
            &ORBITAL
                .replace("UNITS", "si")
                .replace("STRUCTURE", &structure(file)),
            "s.toml",
            dir.path(),
        )
        .unwrap_or_else(|e| panic!("{e}"))
        .config()
        .space
        .quads
        .clone()
    };
    let from_obj = read_in("m.obj");
    assert_eq!(
        from_obj.len(),
        7,
        "6 cube faces and the skewed quad, merged"
    );
    assert_eq!(from_obj[6].corners_m, vec![a, b, c, d]);
    for file in ["m.stl", "b/m.stl", "m.OBJ"] {
        assert_eq!(read_in(file), from_obj, "{file} against m.obj");
    }
    // Unmerged: one triangle panel per triangle, the same from each file.
    let unmerged = |file: &str| {
        Scenario::from_str(
            &ORBITAL.replace("UNITS", "si").replace(
                "STRUCTURE",
                &format!("{}merge_coplanar = false\n", structure(file)),
            ),
            "s.toml",
            dir.path(),
        )
        .unwrap_or_else(|e| panic!("{e}"))
        .config()
        .space
        .quads
        .clone()
    };
    let triangles = unmerged("m.obj");
    assert_eq!(triangles.len(), tris.len());
    for (q, t) in triangles.iter().zip(&tris) {
        assert_eq!(q.corners_m, t.to_vec());
    }
    assert_eq!(unmerged("b/m.stl"), triangles);
}

#[test]
fn val_mesh_of_one_quad_runs_bit_for_bit_as_the_typed_quad() {
    // The solar-panel swing against its wing only: contact at 58 s.
    let swing = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/space/solar-panel-swing.toml"),
    )
    .unwrap();
    let head = &swing[..swing.find("[[structure.quad]]").unwrap()];
    let head = head.replace("end_time = 150 ", "end_time = 70 ");
    assert!(head.contains("end_time = 70 "));
    let typed = format!(
        "{head}[[structure.quad]]\nname = \"wing 1\"\n\
         corners = [[3, 2, 4], [15, 2, 4], [15, 10, 4], [3, 10, 4]]\n\
         thickness = 0.05\nfriction = 0.2\nrestitution = 0.5\n"
    );
    let meshed = format!(
        "{head}[structure]\nmesh = \"wing.obj\"\nthickness = 0.05\nfriction = 0.2\nrestitution = 0.5\n"
    );
    let obj = "# one quad\no wing\nv 3 2 4\nv 15 2 4\nv 15 10 4\nv 3 10 4\nf 1 2 3 4\n";
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("wing.obj"), obj).unwrap();
    let a = Scenario::from_str(&typed, "typed.toml", dir.path()).unwrap();
    let b = Scenario::from_str(&meshed, "meshed.toml", dir.path()).unwrap();
    assert_eq!(a.config(), b.config(), "the same engine configuration");
    let run = |s: &Scenario| {
        let (mut summary, rec) = Simulation::new(s.config())
            .unwrap()
            .run_recorded(10.0)
            .unwrap();
        summary.wall_time_s = 0.0;
        (summary, rec)
    };
    let ((sa, ra), (sb, rb)) = (run(&a), run(&b));
    assert!(sa.contacts >= 1, "the swing reaches the wing");
    assert_eq!(
        serde_json::to_string(&sa).unwrap(),
        serde_json::to_string(&sb).unwrap(),
        "the same run, bit for bit"
    );
    assert_eq!(ra.bead_position_m, rb.bead_position_m);
    assert_eq!(ra.time_s, rb.time_s);
}

#[test]
fn val_mesh_objects_take_their_own_properties_and_units() {
    let obj = "o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n\
               g b\nv 0 0 5\nv 2 0 5\nv 2 2 5\nf 5 6 7\nf 5 7 8\nv 0 2 5\n\
               l 1 2\n";
    let s = "[structure]\nmesh = \"m.obj\"\nthickness = 0.05\nfriction = 0.1\n\
             [[structure.object]]\nname = \"b\"\nthickness = 0.01\nrestitution = 0.9\n";
    let (_d, sc) = read("si", s, &[("m.obj", obj.as_bytes())]);
    let sc = sc.unwrap_or_else(|e| panic!("{e}"));
    let q = &sc.config().space.quads;
    assert_eq!(q.len(), 2);
    assert_eq!(
        (
            q[0].name.as_str(),
            q[0].thickness_m,
            q[0].friction,
            q[0].restitution
        ),
        ("a 1", 0.05, 0.1, 0.5)
    );
    assert_eq!(
        (
            q[1].name.as_str(),
            q[1].thickness_m,
            q[1].friction,
            q[1].restitution
        ),
        ("b 1", 0.01, 0.1, 0.9)
    );
    assert_eq!(
        q[1].corners_m,
        vec![
            [0.0, 0.0, 5.0],
            [2.0, 0.0, 5.0],
            [2.0, 2.0, 5.0],
            [0.0, 2.0, 5.0]
        ]
    );
    assert!(
        sc.warnings().iter().any(|w| w.contains("1 line element")),
        "{:?}",
        sc.warnings()
    );
    // Typed quads come first and keep their indices.
    let text = "[structure]\nmesh = \"m.obj\"\nthickness = 0.05\n[[structure.quad]]\n\
                corners = [[0, 0, -9], [1, 0, -9], [1, 1, -9], [0, 1, -9]]\nthickness = 0.2\n";
    let q = quads(text, &[("m.obj", obj.as_bytes())]);
    assert_eq!(q.len(), 3);
    assert_eq!(q[0].name, "quad 0");
    assert_eq!(q[1].name, "a 1");
    // US units: the mesh is in feet, as corners are.
    let (_d, us) = read("us", MESH, &[("m.obj", obj.as_bytes())]);
    let us = us.unwrap_or_else(|e| panic!("{e}"));
    let q = &us.config().space.quads;
    let ft = tether_core::units::FOOT_M;
    assert_eq!(q[0].corners_m[1], [ft, 0.0, 0.0]);
    assert_eq!(q[0].thickness_m, 0.05 * ft);
}

/// The error's text, with its location checked: `file:line:` (when a line
/// is given), the key, and each of `parts`.
fn check_error(e: &ScenarioError, file_end: &str, line: Option<usize>, key: &str, parts: &[&str]) {
    let text = e.to_string();
    assert!(e.file.ends_with(file_end), "file {} in {text}", e.file);
    assert_eq!(e.line, line, "{text}");
    assert_eq!(e.key.as_deref(), Some(key), "{text}");
    for p in parts {
        assert!(text.contains(p), "`{p}` not in: {text}");
    }
}

#[test]
fn val_mesh_errors_name_the_file_line_key_and_what_was_expected() {
    let quad = "o w\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    // A missing file.
    let e = error("[structure]\nmesh = \"nope.obj\"\nthickness = 1\n", &[]);
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(
        e.to_string().contains("cannot read mesh") && e.to_string().contains("nope.obj"),
        "{e}"
    );
    assert_eq!(e.key.as_deref(), Some("structure.mesh"));
    // Not OBJ or STL.
    let e = error(
        "[structure]\nmesh = \"m.ply\"\nthickness = 1\n",
        &[("m.ply", b"ply")],
    );
    check_error(
        &e,
        "s.toml",
        Some(39),
        "structure.mesh",
        &["m.ply", "expected a Wavefront OBJ (.obj) or STL (.stl)"],
    );
    // A non-planar quad: line 6 of the file.
    let obj = quad.replace("v 0 1 0", "v 0 1 0.1") + "f 1 2 3 4\n";
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "m.obj",
        Some(6),
        "structure.mesh",
        &[
            "face 1",
            "coplanar",
            "non-planar quad",
            "split it into two triangles",
        ],
    );
    // A non-convex quad.
    let obj = quad.replace("v 1 1 0", "v 0.3 0.3 0") + "f 1 2 3 4\n";
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(&e, "m.obj", Some(6), "structure.mesh", &["convex"]);
    // A zero-area triangle and a repeated corner.
    let obj = format!("{quad}f 1 2 3 4\nf 1 2 1\n");
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "m.obj",
        Some(7),
        "structure.mesh",
        &["face 2", "coincide", "degenerate"],
    );
    let obj = format!("{quad}v 2 0 0\nf 1 2 3 4\n\nf 1 2 5\n");
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "m.obj",
        Some(9),
        "structure.mesh",
        &["non-zero area", "zero-area face"],
    );
    // NaN.
    let obj = quad.replace("v 1 1 0", "v 1 nan 0") + "f 1 2 3 4\n";
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "m.obj",
        Some(4),
        "structure.mesh",
        &["vertex 3", "finite", "`nan`"],
    );
    // A face index beyond the vertices, and a malformed one.
    let obj = format!("{quad}f 1 2 3 9\n");
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(&e, "m.obj", Some(6), "structure.mesh", &["1 to 4", "`9`"]);
    let obj = format!("{quad}f 1 2 3 x\n");
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(&e, "m.obj", Some(6), "structure.mesh", &["`x`"]);
    // A pentagon, a face of two corners.
    let obj = format!("{quad}v 0.5 1.5 0\nf 1 2 3 5 4\n");
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "m.obj",
        Some(7),
        "structure.mesh",
        &["5 corners", "a triangle or a quad"],
    );
    let obj = format!("{quad}f 1 2\n");
    let e = error(MESH, &[("m.obj", obj.as_bytes())]);
    check_error(&e, "m.obj", Some(6), "structure.mesh", &["2 corners"]);
    // No faces.
    let e = error(MESH, &[("m.obj", quad.as_bytes())]);
    check_error(&e, "s.toml", Some(39), "structure.mesh", &["no faces"]);
    // An unknown object name, with a suggestion; a duplicate.
    let obj = format!("{quad}f 1 2 3 4\n");
    let s = format!("{MESH}[[structure.object]]\nname = \"W\"\n");
    let e = error(&s, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "s.toml",
        Some(42),
        "structure.object[0].name",
        &["\"W\" is not an object", "expected one of \"w\""],
    );
    let s =
        format!("{MESH}[[structure.object]]\nname = \"w\"\n[[structure.object]]\nname = \"w\"\n");
    let e = error(&s, &[("m.obj", obj.as_bytes())]);
    assert_eq!(e.key.as_deref(), Some("structure.object[1].name"), "{e}");
    // No thickness anywhere; a bad one on an object; a restitution of 2.
    let e = error(
        "[structure]\nmesh = \"m.obj\"\n",
        &[("m.obj", obj.as_bytes())],
    );
    check_error(
        &e,
        "s.toml",
        Some(38),
        "structure.thickness",
        &["missing", "object \"w\""],
    );
    let s = format!("{MESH}[[structure.object]]\nname = \"w\"\nthickness = -1\n");
    let e = error(&s, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "s.toml",
        Some(43),
        "structure.object[0].thickness",
        &["-1 m", "> 0"],
    );
    let s = format!("{MESH}restitution = 2\n");
    let e = error(&s, &[("m.obj", obj.as_bytes())]);
    check_error(
        &e,
        "s.toml",
        Some(41),
        "structure.restitution",
        &["from 0 to 1"],
    );
    // An unknown key of an object.
    let s = format!("{MESH}[[structure.object]]\nname = \"w\"\nthicknes = 1\n");
    let e = error(&s, &[("m.obj", obj.as_bytes())]);
    assert_eq!(e.kind, ErrorKind::UnknownKey, "{e}");
    assert!(e.to_string().contains("did you mean `thickness`"), "{e}");
    // Binary STL: a count the size does not hold, a huge count, too short.
    let tris = cube_triangles([0.0; 3]);
    let mut stl = binary_stl(b"", &tris);
    stl.truncate(stl.len() - 10);
    let st = "[structure]\nmesh = \"m.stl\"\nthickness = 0.05\n";
    let e = error(st, &[("m.stl", &stl)]);
    check_error(
        &e,
        "s.toml",
        Some(39),
        "structure.mesh",
        &["m.stl", "12 triangles", "684 bytes"],
    );
    let mut stl = binary_stl(b"", &tris);
    stl[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = error(st, &[("m.stl", &stl)]);
    check_error(
        &e,
        "s.toml",
        Some(39),
        "structure.mesh",
        &["4294967295 triangles", "at most 100000"],
    );
    let e = error(st, &[("m.stl", b"abc")]);
    check_error(
        &e,
        "s.toml",
        Some(39),
        "structure.mesh",
        &["3 bytes", "ASCII STL", "binary STL"],
    );
    // Binary STL with a NaN corner: the triangle's number.
    let mut bad = tris.clone();
    bad[3][1][2] = f64::NAN;
    let e = error(st, &[("m.stl", &binary_stl(b"", &bad))]);
    check_error(
        &e,
        "s.toml",
        Some(39),
        "structure.mesh",
        &["triangle 4", "finite"],
    );
    // ASCII STL: a broken facet, with its line; two solids.
    let ascii = ascii_stl("c", &tris[..2]).replace("outer loop", "outer lop");
    let e = error(st, &[("m.stl", ascii.as_bytes())]);
    check_error(
        &e,
        "m.stl",
        Some(2),
        "structure.mesh",
        &["facet 1", "invalid ASCII STL"],
    );
    let ascii = ascii_stl("c", &tris[..2]) + &ascii_stl("d", &tris[2..4]);
    let e = error(st, &[("m.stl", ascii.as_bytes())]);
    check_error(&e, "m.stl", Some(17), "structure.mesh", &["a second solid"]);
    // Too many faces (OBJ).
    let mut big = String::from(quad);
    big.push_str(&"f 1 2 3\n".repeat(100_001));
    let e = error(MESH, &[("m.obj", big.as_bytes())]);
    check_error(
        &e,
        "s.toml",
        Some(39),
        "structure.mesh",
        &["100001 faces", "at most 100000"],
    );
    // The mesh keys without a mesh draw warnings.
    let (_d, s) = read("si", "[structure]\nthickness = 1\n", &[]);
    let s = s.unwrap();
    assert!(
        s.warnings()
            .iter()
            .any(|w| w.contains("structure.thickness is ignored")),
        "{:?}",
        s.warnings()
    );
}
