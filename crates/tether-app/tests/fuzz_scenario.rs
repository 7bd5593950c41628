//! Fuzz targets of the scenario reader (issue 15, item 15), on stable
//! `cargo test` with proptest: mutated scenario files, `--set` assignments
//! and CSV tables must give a scenario or a located [`ScenarioError`] —
//! never a panic, an abort or a hang — and a rejected `--set` leaves the
//! scenario exactly as it was.
//!
//! Each target runs a short seeded campaign in the normal test run (the
//! same inputs every time, a few seconds). The long run is the same tests
//! with more cases and a seed of your choice (docs/testing.md):
//!
//! ```text
//! TETHER_FUZZ_CASES=200000 TETHER_FUZZ_SEED=7 \
//!     cargo test --release -p tether-app --test fuzz_scenario -- --nocapture
//! ```
//!
//! A failing input is printed (shrunk) with the seed that found it.

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use tether_app::scenario::{apply_sets, Scenario};

/// Cases of each target: `TETHER_FUZZ_CASES`, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("TETHER_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A runner with a fixed seed (`TETHER_FUZZ_SEED`, else 0): the same
/// inputs on every run, so the short campaign in CI is reproducible.
fn runner(default_cases: u32) -> TestRunner {
    let seed: u64 = std::env::var("TETHER_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config {
        cases: cases(default_cases),
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

/// Runs `test` on `strategy` with `runner`, printing how many inputs ran;
/// a failure panics with the shrunk input.
fn campaign<S: Strategy>(
    name: &str,
    mut runner: TestRunner,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let n = runner.config().cases;
    let start = std::time::Instant::now();
    if let Err(e) = runner.run(&strategy, test) {
        panic!("{name}: {e}");
    }
    eprintln!(
        "{name}: {n} inputs in {:.1} s, no failure",
        start.elapsed().as_secs_f64()
    );
}

fn repo() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// Every shipped scenario: (file name, text).
fn shipped() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for dir in ["scenarios", "scenarios/frost1999", "scenarios/space"] {
        let d = repo().join(dir);
        let mut files: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        for f in files {
            out.push((
                f.display().to_string(),
                std::fs::read_to_string(&f).unwrap(),
            ));
        }
    }
    assert!(out.len() >= 13, "the shipped scenarios: {}", out.len());
    out
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the byte at (position modulo the length) by this one.
    Set(usize, u8),
    /// Insert these bytes at the position.
    Insert(usize, Vec<u8>),
    /// Remove this many bytes from the position.
    Remove(usize, usize),
    /// Repeat the range from the position of this length this many times.
    Repeat(usize, usize, usize),
}

/// Bytes that matter to TOML and CSV, besides arbitrary ones.
fn interesting_byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        any::<u8>(),
        prop::sample::select(b"[]{}=\"'.,#\n\r\t -+0123456789eE_:\\infa".to_vec()),
        prop::sample::select(vec![0x00, 0x7f, 0x80, 0xc0, 0xe2, 0xf0, 0xff]),
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), interesting_byte()).prop_map(|(p, b)| Edit::Set(p, b)),
        3 => (any::<usize>(), prop::collection::vec(interesting_byte(), 1..12))
            .prop_map(|(p, b)| Edit::Insert(p, b)),
        2 => (any::<usize>(), 1usize..40).prop_map(|(p, n)| Edit::Remove(p, n)),
        1 => (any::<usize>(), 1usize..16, 1usize..64).prop_map(|(p, n, k)| Edit::Repeat(p, n, k)),
    ]
}

/// `bytes` with `edits` applied.
fn mutate(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for e in edits {
        let at = |p: usize, len: usize| if len == 0 { 0 } else { p % (len + 1) };
        match e {
            Edit::Set(p, x) => {
                if !b.is_empty() {
                    let i = p % b.len();
                    b[i] = *x;
                }
            }
            Edit::Insert(p, x) => {
                let i = at(*p, b.len());
                b.splice(i..i, x.iter().copied());
            }
            Edit::Remove(p, n) => {
                let i = at(*p, b.len());
                let j = (i + n).min(b.len());
                b.drain(i..j);
            }
            Edit::Repeat(p, n, k) => {
                let i = at(*p, b.len());
                let j = (i + n).min(b.len());
                let piece = b[i..j].to_vec();
                for _ in 0..*k {
                    b.splice(j..j, piece.iter().copied());
                }
            }
        }
    }
    b
}

/// Reads `bytes` as a scenario; a panic fails the case, and an error must
/// say something.
fn read(bytes: &[u8], origin: &str, base: &Path) -> Result<(), TestCaseError> {
    // The reader takes text: invalid UTF-8 is the caller's error to report
    // (`Scenario::from_path` does); take it lossily here so every mutant
    // reaches the parser.
    let text = String::from_utf8_lossy(bytes);
    match Scenario::from_str(&text, origin, base) {
        Ok(s) => {
            // What was read writes back to a document that reads the same.
            let again = Scenario::from_str(&s.to_toml(), origin, base)
                .map_err(|e| TestCaseError::fail(format!("to_toml does not read back: {e}")))?;
            prop_assert_eq!(again.to_toml(), s.to_toml());
        }
        Err(e) => prop_assert!(!e.to_string().is_empty()),
    }
    Ok(())
}

#[test]
fn fuzz_mutated_scenario_files() {
    let files = shipped();
    let base = repo().join("scenarios");
    let strategy = (0..files.len(), prop::collection::vec(edit(), 1..6));
    campaign(
        "mutated scenario files",
        runner(5000),
        strategy,
        |(i, edits)| {
            let (name, text) = &files[i];
            read(&mutate(text.as_bytes(), &edits), name, &base)
        },
    );
}

/// Key paths of the schema (and near misses), for `--set`.
const KEYS: &[&str] = &[
    "name",
    "units",
    "simulation.end_time",
    "simulation.output_rate",
    "simulation.rtol",
    "simulation.max_steps",
    "environment.gravity",
    "environment.ground",
    "environment.atmosphere",
    "release.altitude",
    "release.velocity",
    "release.velocity[0]",
    "release.velocity[2]",
    "release.velocity[3]",
    "lead.mass",
    "lead.area",
    "lead.drag",
    "lead.drag.mach",
    "lead.drag.cd[0]",
    "lead.motion",
    "follower.drag_ratio",
    "follower.velocity",
    "tether.length",
    "tether.stiffness",
    "tether.beads",
    "tether.beads[0]",
    "tether.damping_ratio",
    "reel.law",
    "reel.r1",
    "reel.r2",
    "reel.table",
    "reel.table.x",
    "deployment.method",
    "deployment.direction",
    "structure.quad",
    "structure.quad[0].friction",
    "tether.",
    ".tether",
    "tether..beads",
    "tether.beads[",
    "tether.beads[-1]",
    "tether.beads[99999999999999999999]",
    "tehter.beads",
];

/// Values of `--set` (TOML, bare words, near misses).
fn set_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:e}")),
        any::<i64>().prop_map(|x| x.to_string()),
        prop::sample::select(vec![
            "0",
            "-1",
            "1e400",
            "-1e400",
            "nan",
            "inf",
            "-inf",
            "true",
            "false",
            "\"\"",
            "\"pop-out\"",
            "all-out",
            "fully-deployed",
            "line-out",
            "rate",
            "table",
            "[]",
            "[1,2,3]",
            "[1,2]",
            "[[1]]",
            "{}",
            "{ mach = [0], cd = [1] }",
            "[1,",
            "\"",
            "'",
            "1_000",
            "0x10",
            "2.5",
            "99999999999999999999",
            "=",
            "us",
            "si",
        ])
        .prop_map(str::to_string),
        "[ -~]{0,24}",
    ]
}

fn assignment() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (prop::sample::select(KEYS), set_value()).prop_map(|(k, v)| format!("{k}={v}")),
        1 => "[ -~]{0,40}",
        1 => ("[a-z._\\[\\]0-9]{0,20}", set_value()).prop_map(|(k, v)| format!("{k}={v}")),
    ]
}

#[test]
fn fuzz_set_assignments() {
    let files = shipped();
    let base = repo().join("scenarios");
    let scenarios: Vec<Scenario> = files
        .iter()
        .map(|(name, text)| {
            // Relative table files are read from the scenario's own folder.
            let dir = std::path::Path::new(name).parent().unwrap_or(&base);
            Scenario::from_str(text, name, dir).unwrap()
        })
        .collect();
    let strategy = (
        0..scenarios.len(),
        prop::collection::vec(assignment(), 1..4),
    );
    campaign("--set assignments", runner(5000), strategy, |(i, sets)| {
        let mut s = scenarios[i].clone();
        let before = s.to_toml();
        match apply_sets(&mut s, &sets) {
            Ok(()) => {
                // Every key set reads back.
                for a in &sets {
                    if let Some((k, _)) = a.split_once('=') {
                        s.get_value(k.trim())
                            .map_err(|e| TestCaseError::fail(format!("get {k}: {e}")))?;
                    }
                }
            }
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                prop_assert_eq!(s.to_toml(), before, "a rejected --set changed the scenario");
            }
        }
        Ok(())
    });
}

/// A CSV table file named by a scenario: the drag table of the lead or
/// the reel's resistance table.
#[derive(Debug, Clone, Copy)]
enum Table {
    Drag,
    Reel,
}

const DRAG_CSV: &str = "# Cd of the lead\nmach,cd\n0,0.2\n0.8,0.22\n1.2,0.4\n2.0,0.35\n";
const REEL_CSV: &str = "x,resistance\n0,0\n100,0\n300,50\n";

#[test]
fn fuzz_csv_tables() {
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path();
    let quickstart = std::fs::read_to_string(repo().join("scenarios/quickstart.toml")).unwrap();
    let drag_text = quickstart.replace("[follower]", "drag = \"table.csv\"\n\n[follower]");
    let reel_text = quickstart.replace(
        "law = \"none\"",
        "law = \"table\"\ntable = \"table.csv\"\ntable_against = \"line-out\"",
    );
    // The unmutated tables are read.
    for (csv, text) in [(DRAG_CSV, &drag_text), (REEL_CSV, &reel_text)] {
        std::fs::write(base.join("table.csv"), csv).unwrap();
        Scenario::from_str(text, "q.toml", base).unwrap();
    }
    let strategy = (
        prop::sample::select(vec![Table::Drag, Table::Reel]),
        prop::collection::vec(edit(), 1..6),
    );
    campaign("CSV tables", runner(5000), strategy, |(table, edits)| {
        let (csv, text) = match table {
            Table::Drag => (DRAG_CSV, &drag_text),
            Table::Reel => (REEL_CSV, &reel_text),
        };
        std::fs::write(base.join("table.csv"), mutate(csv.as_bytes(), &edits)).unwrap();
        match Scenario::from_str(text, "q.toml", base) {
            Ok(_) => {}
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
        Ok(())
    });
}

/// The example station's mesh (`scenarios/space/station.obj`) and a binary
/// STL of its first module's triangles, mutated and read through a
/// scenario (`[structure] mesh`): a scenario or an error with a message.
#[test]
fn fuzz_mesh_files() {
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path();
    let obj = std::fs::read(repo().join("scenarios/space/station.obj")).unwrap();
    let station =
        std::fs::read_to_string(repo().join("scenarios/space/station-severance-recoil.toml"))
            .unwrap();
    let obj_text = station.replace("station.obj", "m.obj");
    let stl_text = station.replace("station.obj", "m.stl");
    // A binary STL: the core module's six faces as 12 triangles.
    let mut stl = vec![b' '; 80];
    let v = |x: f32, y: f32, z: f32| [x, y, z];
    let quads = [
        [
            v(-14., -2., -2.),
            v(-14., 2., -2.),
            v(-2., 2., -2.),
            v(-2., -2., -2.),
        ],
        [
            v(-14., -2., 2.),
            v(-2., -2., 2.),
            v(-2., 2., 2.),
            v(-14., 2., 2.),
        ],
        [
            v(-14., -2., -2.),
            v(-2., -2., -2.),
            v(-2., -2., 2.),
            v(-14., -2., 2.),
        ],
        [
            v(-2., 2., -2.),
            v(-14., 2., -2.),
            v(-14., 2., 2.),
            v(-2., 2., 2.),
        ],
        [
            v(-2., -2., -2.),
            v(-2., 2., -2.),
            v(-2., 2., 2.),
            v(-2., -2., 2.),
        ],
        [
            v(-14., -2., -2.),
            v(-14., -2., 2.),
            v(-14., 2., 2.),
            v(-14., 2., -2.),
        ],
    ];
    stl.extend(12u32.to_le_bytes());
    for q in &quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            stl.extend([0u8; 12]);
            for p in t {
                for x in p {
                    stl.extend(x.to_le_bytes());
                }
            }
            stl.extend([0u8; 2]);
        }
    }
    // The unmutated files are read (the STL's one object takes the
    // defaults; the wings' tables then name no object of it).
    std::fs::write(base.join("m.obj"), &obj).unwrap();
    Scenario::from_str(&obj_text, "s.toml", base).unwrap();
    let stl_text = stl_text[..stl_text.find("[[structure.object]]").unwrap()].to_string();
    std::fs::write(base.join("m.stl"), &stl).unwrap();
    assert_eq!(
        Scenario::from_str(&stl_text, "s.toml", base)
            .unwrap()
            .config()
            .space
            .quads
            .len(),
        6
    );
    let strategy = (any::<bool>(), prop::collection::vec(edit(), 1..6));
    campaign("mesh files", runner(2000), strategy, |(is_obj, edits)| {
        let (file, bytes, text) = if is_obj {
            ("m.obj", &obj, &obj_text)
        } else {
            ("m.stl", &stl, &stl_text)
        };
        std::fs::write(base.join(file), mutate(bytes, &edits)).unwrap();
        match Scenario::from_str(text, "s.toml", base) {
            Ok(_) => {}
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
        Ok(())
    });
}
