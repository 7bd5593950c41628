//! `tether plot` on a corrupted or truncated `run.mcap` (issue 15, item 8):
//! never an abort or a panic, always `unreadable MCAP: …` with exit status 2.
//!
//! On main, one changed byte made the mcap crate allocate a length read from
//! corrupt data ("memory allocation of 8751657548837167157 bytes failed",
//! SIGABRT): a byte inside a chunk's compressed records decompresses to a
//! garbage record length, which the crate's `MessageStream` (no record
//! length limit) tried to allocate. The tests below corrupt the fields a
//! reader must not trust — each chunk's uncompressed-size field (found by
//! walking the file's records, so the offsets follow the file) and bytes of
//! each chunk's compressed data — and sweep seeded random byte changes and
//! truncations over the whole file.

use std::path::{Path, PathBuf};
use std::process::Command;

use tether_cli::plot::mcap_read::read_run_bytes;

const BIN: &str = env!("CARGO_BIN_EXE_tether");

/// A run.mcap of the quickstart scenario (2 s of it), written now.
fn fixture() -> (tempfile::TempDir, PathBuf, Vec<u8>) {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/quickstart.toml");
    let out = tmp.path().join("run");
    let o = Command::new(BIN)
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(["--set", "simulation.end_time=2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let path = out.join("run.mcap");
    let bytes = std::fs::read(&path).unwrap();
    (tmp, path, bytes)
}

/// A chunk record of the file: where its uncompressed-size field and its
/// compressed records are (byte offsets).
struct Chunk {
    uncompressed_size_at: usize,
    records: std::ops::Range<usize>,
}

/// The chunks of an MCAP file, found by walking its top-level records
/// (opcode u8, length u64 LE, body; a chunk body is start time u64, end
/// time u64, uncompressed size u64, CRC u32, compression string (u32 length
/// + bytes), records length u64, records).
fn chunks(b: &[u8]) -> Vec<Chunk> {
    let u64_at = |i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap()) as usize;
    let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap()) as usize;
    let mut out = Vec::new();
    let mut p = 8;
    while p + 9 <= b.len() {
        let (op, len) = (b[p], u64_at(p + 1));
        let body = p + 9;
        if op == 0x06 {
            let comp_len = u32_at(body + 28);
            let rec_len_at = body + 32 + comp_len;
            let start = rec_len_at + 8;
            out.push(Chunk {
                uncompressed_size_at: body + 16,
                records: start..start + u64_at(rec_len_at),
            });
        }
        if op == 0x02 {
            break; // footer
        }
        p = body + len;
    }
    out
}

fn assert_unreadable(bytes: &[u8], what: &str) {
    match read_run_bytes(bytes) {
        Err(e) => assert!(e.starts_with("unreadable MCAP"), "{what}: {e}"),
        Ok(_) => panic!("{what}: read as a good file"),
    }
}

/// The `tether plot` command on `bytes`: exit status 2 and the message.
fn plot_fails(dir: &Path, bytes: &[u8], what: &str) {
    let path = dir.join("bad.mcap");
    std::fs::write(&path, bytes).unwrap();
    let o = Command::new(BIN)
        .args([
            "plot",
            path.to_str().unwrap(),
            "--out",
            dir.join("fig").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: {err}");
    assert!(
        err.starts_with("error: ") && err.contains("unreadable MCAP"),
        "{what}: {err}"
    );
    assert_eq!(err.lines().count(), 1, "{what}: {err}");
}

#[test]
fn a_corrupt_uncompressed_chunk_size_is_unreadable_mcap() {
    let (tmp, _, good) = fixture();
    assert!(read_run_bytes(&good).is_ok());
    let cs = chunks(&good);
    assert!(cs.len() >= 2, "{} chunks", cs.len());
    for (i, c) in cs.iter().enumerate() {
        // The change (0x13 -> 0xad) in the most significant byte of
        // the size: about 1.2e19 bytes declared.
        for at in [
            c.uncompressed_size_at + 7,
            c.uncompressed_size_at + 3,
            c.uncompressed_size_at,
        ] {
            let mut b = good.clone();
            // (A byte that is already 0xad gets the other value.)
            b[at] = if good[at] == 0xad { 0x13 } else { 0xad };
            assert_unreadable(&b, &format!("chunk {i}, byte {at}"));
            if i == 0 {
                plot_fails(tmp.path(), &b, &format!("byte {at}"));
            }
        }
    }
}

/// Bytes of each chunk's compressed records changed: on main some of these
/// aborted the process (a garbage record length inside the chunk).
#[test]
fn corrupt_compressed_chunk_data_is_unreadable_mcap() {
    let (tmp, _, good) = fixture();
    let cs = chunks(&good);
    let mut n = 0;
    for c in &cs {
        let len = c.records.len();
        for k in (0..len.min(600)).chain((len / 2..len).step_by(97)) {
            for v in [0x34u8, 0xad, 0xff] {
                let at = c.records.start + k;
                if good[at] == v {
                    continue;
                }
                let mut b = good.clone();
                b[at] = v;
                assert_unreadable(&b, &format!("byte {at} = {v:#x}"));
                n += 1;
            }
        }
    }
    assert!(n > 1000, "{n}");
    let mut b = good.clone();
    b[cs[0].records.start + 281] ^= 0x5a;
    plot_fails(tmp.path(), &b, "a compressed byte");
}

/// A small seeded generator (xorshift64*), so the sweep is the same on
/// every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// 3000 seeded mutations of the whole file — one to four bytes changed, or
/// the file cut short — each either reads (a byte the file does not
/// protect, such as the writer's library name) or is `unreadable MCAP`;
/// every truncation is unreadable.
#[test]
fn seeded_byte_and_truncation_sweep_never_crashes() {
    let (tmp, _, good) = fixture();
    let mut rng = Rng(0x7e7e_5eed);
    let mut unreadable = 0;
    for trial in 0..3000 {
        let mut b = good.clone();
        let what;
        if trial % 3 == 2 {
            let at = rng.below(good.len());
            b.truncate(at);
            what = format!("truncated at {at}");
            assert_unreadable(&b, &what);
        } else {
            let n = 1 + rng.below(4);
            for _ in 0..n {
                let at = rng.below(good.len());
                b[at] = rng.next() as u8;
            }
            what = format!("trial {trial}: {n} bytes changed");
            if let Err(e) = read_run_bytes(&b) {
                assert!(
                    e.starts_with("unreadable MCAP") || e.starts_with("no samples"),
                    "{what}: {e}"
                );
            }
        }
        if read_run_bytes(&b).is_err() {
            unreadable += 1;
        }
    }
    assert!(unreadable > 1500, "{unreadable}");
    // Through the command: a few truncations.
    for at in [0, 7, 8, 100, good.len() / 2, good.len() - 1] {
        plot_fails(tmp.path(), &good[..at], &format!("truncated at {at}"));
    }
}
