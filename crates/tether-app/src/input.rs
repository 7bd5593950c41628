//! Reading input files with a size cap: every file tether reads (scenario
//! files, drag and atmosphere CSV tables, `--limits` files, `envelope.csv`
//! and `run.mcap` given to `tether plot`) goes through [`read_capped`].
//!
//! | input | cap |
//! | --- | --- |
//! | text: scenario (TOML), CSV tables, limits files, `envelope.csv` | [`TEXT_LIMIT_BYTES`] = 64 MiB |
//! | `run.mcap` read back by `tether plot` | [`MCAP_LIMIT_BYTES`] = 4 GiB |
//!
//! The caps are far above any real input (the largest shipped scenario is
//! a few kB; a one-hour run at 100 Hz with 100 beads writes an MCAP file
//! of a few hundred MB) and keep a wrong file from exhausting memory.
//! A regular file larger than its cap is refused before it is read (so a
//! sparse file of any size costs nothing); anything else — a FIFO, a
//! character device such as `/dev/zero`, standard input as
//! `/dev/stdin` — is read up to the cap and refused when more follows.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// The most bytes of a text input (scenario, CSV table, limits file,
/// envelope.csv): 64 MiB.
pub const TEXT_LIMIT_BYTES: u64 = 64 * 1024 * 1024;

/// The most bytes of an MCAP file read by `tether plot`: 4 GiB.
pub const MCAP_LIMIT_BYTES: u64 = 4 * 1024 * 1024 * 1024;

/// A byte count as `64 MiB`, `4 GiB` or `100 bytes`.
pub fn format_bytes(n: u64) -> String {
    const UNITS: [(&str, u64); 3] = [("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (u, size) in UNITS {
        if n >= size {
            let x = n as f64 / size as f64;
            return if x.fract() == 0.0 {
                format!("{x} {u}")
            } else {
                format!("{x:.1} {u}")
            };
        }
    }
    format!("{n} bytes")
}

/// Reads the whole file at `path`, refusing more than `limit` bytes (an
/// [`io::ErrorKind::InvalidData`] error saying so) and directories.
pub fn read_capped(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    read_capped_with_magic(path, limit, &[])
}

/// As [`read_capped`], for a format whose files start with `magic`: the
/// first bytes are checked before the rest is read, so a wrong file (or
/// `/dev/zero`) is refused at once (an [`io::ErrorKind::InvalidData`]
/// error).
pub fn read_capped_with_magic(path: &Path, limit: u64, magic: &[u8]) -> io::Result<Vec<u8>> {
    let mut file = File::open(path)?;
    let meta = file.metadata()?;
    if meta.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "is a directory, not a file",
        ));
    }
    let too_large = || {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "larger than {}, the limit for this kind of input file",
                format_bytes(limit)
            ),
        )
    };
    if meta.is_file() && meta.len() > limit {
        return Err(too_large());
    }
    let mut buf = Vec::new();
    if meta.is_file() {
        buf.reserve_exact(meta.len() as usize);
    }
    if !magic.is_empty() {
        buf.resize(magic.len(), 0);
        let mut got = 0;
        while got < magic.len() {
            match file.read(&mut buf[got..])? {
                0 => break,
                n => got += n,
            }
        }
        if buf[..got] != *magic {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "not of this format (wrong magic bytes at the start)",
            ));
        }
    }
    file.take(limit.saturating_add(1).saturating_sub(buf.len() as u64))
        .read_to_end(&mut buf)?;
    if buf.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(buf)
}

/// Where the first byte that is not UTF-8 is: 1-based line and column (in
/// characters), the byte's value, and the line's text up to it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Utf8Fault {
    /// Byte offset of the bad byte.
    pub offset: usize,
    /// 1-based line.
    pub line: usize,
    /// 1-based column in characters.
    pub column: usize,
    /// The bad byte.
    pub byte: u8,
    /// The line (bad bytes shown as U+FFFD).
    pub source_line: String,
}

impl Utf8Fault {
    /// The message without the position: `invalid UTF-8: byte 0xff is
    /// not UTF-8 text`.
    pub fn message(&self) -> String {
        format!("invalid UTF-8: byte {:#04x} is not UTF-8 text", self.byte)
    }

    /// `FILE:LINE:COLUMN: ` and [`message`](Self::message).
    pub fn located(&self, file: &str) -> String {
        format!("{file}:{}:{}: {}", self.line, self.column, self.message())
    }
}

/// The bytes as text, or where the first byte that is not UTF-8 is.
pub fn utf8_text(bytes: Vec<u8>) -> Result<String, Utf8Fault> {
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let bytes = e.into_bytes();
        // The prefix is valid UTF-8 by construction.
        let valid = std::str::from_utf8(&bytes[..offset]).unwrap_or_default();
        let line_start = valid.rfind('\n').map_or(0, |i| i + 1);
        let line_end = bytes[offset..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| offset + i);
        Utf8Fault {
            offset,
            line: valid.matches('\n').count() + 1,
            column: valid[line_start..].chars().count() + 1,
            byte: bytes[offset],
            source_line: String::from_utf8_lossy(&bytes[line_start..line_end])
                .trim_end_matches('\r')
                .to_string(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caps_regular_files_and_devices() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.txt");
        std::fs::write(&p, "12345").unwrap();
        assert_eq!(read_capped(&p, 5).unwrap(), b"12345");
        let e = read_capped(&p, 4).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidData);
        assert!(e.to_string().contains("larger than 4 bytes"), "{e}");
        assert!(read_capped(d.path(), 4).is_err());
        #[cfg(unix)]
        {
            let e = read_capped(Path::new("/dev/zero"), 1 << 20).unwrap_err();
            assert!(e.to_string().contains("larger than 1 MiB"), "{e}");
        }
    }

    #[test]
    fn utf8_positions() {
        let f = utf8_text(b"a = 1\nb = \"x\xffy\"\n".to_vec()).unwrap_err();
        assert_eq!((f.line, f.column, f.byte, f.offset), (2, 7, 0xff, 12));
        assert_eq!(f.source_line, "b = \"x\u{fffd}y\"");
        let f = utf8_text("é\u{e9}\n".bytes().chain([0xc3]).collect()).unwrap_err();
        assert_eq!((f.line, f.column), (2, 1));
        assert_eq!(utf8_text(b"ok".to_vec()).unwrap(), "ok");
        assert_eq!(format_bytes(64 << 20), "64 MiB");
        assert_eq!(format_bytes(4 << 30), "4 GiB");
    }
}
