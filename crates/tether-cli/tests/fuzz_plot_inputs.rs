//! Fuzz targets of the readers behind `tether plot` (issue 15, item 15),
//! on stable `cargo test` with proptest: mutated and truncated bytes of a
//! real `run.mcap` (the MCAP reader) and of a real `envelope.csv` must give
//! a record or an error — never a panic, an abort (a huge allocation) or a
//! hang.
//!
//! A short seeded campaign runs in the normal test run; the long run is the
//! same test with more cases and a seed of your choice (docs/testing.md):
//!
//! ```text
//! TETHER_FUZZ_CASES=100000 TETHER_FUZZ_SEED=7 \
//!     cargo test --release -p tether-cli --test fuzz_plot_inputs -- --nocapture
//! ```

use std::process::Command;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use tether_cli::plot::mcap_read::read_run_bytes;
use tether_cli::plot::read_envelope_csv;

fn env_number<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A real `run.mcap`: the quickstart scenario, 2 s at 20 Hz.
fn run_mcap() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/quickstart.toml"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(["run", scenario, "--quiet", "--out"])
        .arg(dir.path())
        .args([
            "--set",
            "simulation.end_time=2",
            "--set",
            "simulation.output_rate=20",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(dir.path().join("run.mcap")).unwrap()
}

/// One edit of the file's bytes.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the byte at (position modulo the length).
    Set(usize, u8),
    /// Overwrite eight bytes with a little-endian number (a length field).
    Length(usize, u64),
    /// Cut the file at (position modulo the length).
    Truncate(usize),
    /// Insert bytes.
    Insert(usize, Vec<u8>),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        5 => (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Set(p, b)),
        2 => (
            any::<usize>(),
            prop_oneof![any::<u64>(), Just(u64::MAX), Just(1 << 40), 0u64..4096]
        )
            .prop_map(|(p, v)| Edit::Length(p, v)),
        1 => any::<usize>().prop_map(Edit::Truncate),
        1 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(p, b)| Edit::Insert(p, b)),
    ]
}

fn mutate(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for e in edits {
        if b.is_empty() {
            break;
        }
        match e {
            Edit::Set(p, x) => {
                let i = p % b.len();
                b[i] = *x;
            }
            Edit::Length(p, v) => {
                let i = p % b.len();
                let j = (i + 8).min(b.len());
                b[i..j].copy_from_slice(&v.to_le_bytes()[..j - i]);
            }
            Edit::Truncate(p) => b.truncate(p % b.len()),
            Edit::Insert(p, x) => {
                let i = p % (b.len() + 1);
                b.splice(i..i, x.iter().copied());
            }
        }
    }
    b
}

/// A runner with the seed `TETHER_FUZZ_SEED` (default 0) and
/// `TETHER_FUZZ_CASES` cases (default `default_cases`).
fn runner(default_cases: u32) -> TestRunner {
    let seed: u64 = env_number("TETHER_FUZZ_SEED", 0);
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config {
        cases: env_number("TETHER_FUZZ_CASES", default_cases),
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key))
}

// Found by this target at once (within 200 inputs for seeds 0 to 3): the
// mcap crate's chunk decompression allocated the chunk's declared size
// (e.g. 3.3e18 bytes) and aborted — issue 15, item 8, fixed in the reader
// (records bounded by the file, chunk CRCs checked before use).
#[test]
fn fuzz_mutated_run_mcap() {
    let original = run_mcap();
    read_run_bytes(&original).expect("the unmutated file reads");
    let mut runner = runner(3000);
    let n = runner.config().cases;
    let start = std::time::Instant::now();
    let strategy = prop::collection::vec(edit(), 1..4);
    if let Err(e) = runner.run(&strategy, |edits| {
        // Ok or Err: both are fine; a panic fails the case (an abort kills
        // the test, which fails too).
        let _ = read_run_bytes(&mutate(&original, &edits));
        Ok(())
    }) {
        panic!("mutated run.mcap: {e}");
    }
    eprintln!(
        "mutated run.mcap: {n} inputs in {:.1} s, no failure",
        start.elapsed().as_secs_f64()
    );
}

/// A real `envelope.csv`: a two-point stiffness sweep of the quickstart.
fn envelope_csv() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/quickstart.toml"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(["envelope", scenario, "--quiet", "--param", "stiffness"])
        .args([
            "--values",
            "20000,40000",
            "--set",
            "simulation.end_time=1",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(dir.path().join("envelope.csv")).unwrap()
}

#[test]
fn fuzz_mutated_envelope_csv() {
    let original = envelope_csv();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("envelope.csv");
    std::fs::write(&path, &original).unwrap();
    read_envelope_csv(&path).expect("the unmutated file reads");
    let mut runner = runner(3000);
    let n = runner.config().cases;
    let start = std::time::Instant::now();
    let strategy = prop::collection::vec(edit(), 1..4);
    if let Err(e) = runner.run(&strategy, |edits| {
        std::fs::write(&path, mutate(&original, &edits)).unwrap();
        if let Err(m) = read_envelope_csv(&path) {
            prop_assert!(!m.is_empty());
        }
        Ok(())
    }) {
        panic!("mutated envelope.csv: {e}");
    }
    eprintln!(
        "mutated envelope.csv: {n} inputs in {:.1} s, no failure",
        start.elapsed().as_secs_f64()
    );
}
