//! `tether dispersion` on small runs (4 beads: the snatch is at about 24 s,
//! the lead lands at about 43 s): the shipped spec, bit-for-bit reproducibility across thread
//! counts, the Parquet table against the CSV one, and spec errors.

use std::path::{Path, PathBuf};
use std::process::Command;

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tether(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(args)
        .output()
        .unwrap()
}

fn study(out: &Path, jobs: &str, runs: &str, spec: &Path) -> std::process::Output {
    let scenario = repo().join("scenarios/frost1999/reel-line-out-rate.toml");
    tether(&[
        "dispersion",
        scenario.to_str().unwrap(),
        "--spec",
        spec.to_str().unwrap(),
        "--runs",
        runs,
        "--jobs",
        jobs,
        "--set",
        "tether.beads=4",
        "--out",
        out.to_str().unwrap(),
        "--no-figures",
    ])
}

#[test]
fn same_files_whatever_the_thread_count() {
    let d = tempfile::tempdir().unwrap();
    let spec = repo().join("scenarios/frost1999/studies/dispersion.toml");
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    let ra = study(&a, "1", "12", &spec);
    assert!(
        ra.status.success(),
        "{}",
        String::from_utf8_lossy(&ra.stderr)
    );
    let rb = study(&b, "2", "12", &spec);
    assert!(
        rb.status.success(),
        "{}",
        String::from_utf8_lossy(&rb.stderr)
    );
    for f in [
        "dispersion.csv",
        "dispersion.parquet",
        "statistics.csv",
        "sensitivity.csv",
        "statistics.json",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(!x.is_empty(), "{f}");
        assert_eq!(x, y, "{f} differs between --jobs 1 and --jobs 2");
    }
    let stdout = String::from_utf8_lossy(&ra.stdout);
    assert!(stdout.contains("P(snatch_load_n > 2500.0 lbf)"), "{stdout}");

    // The CSV: 12 rows; each input inside its band (uniform ± of the
    // scenario's nominal values).
    let mut r = csv::Reader::from_path(a.join("dispersion.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 12);
    let bands = [
        ("drop-speed", 475.0, 525.0),
        ("altitude", 24500.0, 25500.0),
        ("drag-ratio", 1.8, 2.2),
        ("stiffness", 56250.0, 68750.0),
        ("reel.r1", 1697.26 * 0.9, 1697.26 * 1.1),
    ];
    for (name, lo, hi) in bands {
        let mut strata = Vec::new();
        for row in &rows {
            let v: f64 = row[col(name)].parse().unwrap();
            assert!(v > lo && v < hi, "{name} = {v}");
            strata.push(((v - lo) / (hi - lo) * 12.0) as usize);
        }
        // A Latin hypercube: one run in each twelfth of the band.
        strata.sort();
        assert_eq!(strata, (0..12).collect::<Vec<_>>(), "{name}");
    }
    for row in &rows {
        assert_eq!(&row[col("error")], "", "a run failed");
        assert_eq!(&row[col("units")], "us");
        assert!(row[col("snatch_load_n")].parse::<f64>().unwrap() > 0.0);
        // The impact point lies at the summary's range from the release
        // point (the lead lands at about 43 s; the follower may still be in
        // the air at the end, 45 s: then its columns are empty).
        assert!(!row[col("lead_impact_x_m")].is_empty());
        for body in ["lead", "follower"] {
            if row[col(&format!("{body}_impact_x_m"))].is_empty() {
                assert!(row[col("follower_impact_time_s")].is_empty());
                continue;
            }
            let x: f64 = row[col(&format!("{body}_impact_x_m"))].parse().unwrap();
            let y: f64 = row[col(&format!("{body}_impact_y_m"))].parse().unwrap();
            let range: f64 = row[col(&format!("{body}_range_m"))].parse().unwrap();
            assert!(
                (x.hypot(y) - range).abs() < 0.05,
                "{body}: ({x}, {y}) vs {range}"
            );
        }
    }

    // The Parquet table holds the same numbers.
    let f = std::fs::File::open(a.join("dispersion.parquet")).unwrap();
    let reader = SerializedFileReader::new(f).unwrap();
    assert_eq!(reader.metadata().file_metadata().num_rows(), 12);
    let mut n = 0;
    for (k, rec) in reader.get_row_iter(None).unwrap().enumerate() {
        let rec = rec.unwrap();
        for (name, field) in rec.get_column_iter() {
            let text = &rows[k][col(name)];
            match field {
                Field::Double(x) => assert_eq!(*x, text.parse::<f64>().unwrap(), "{name}"),
                Field::Long(x) => assert_eq!(x.to_string(), *text, "{name}"),
                Field::Str(s) => assert_eq!(s, text, "{name}"),
                Field::Null => assert_eq!(text, "", "{name}"),
                other => panic!("{name}: unexpected {other:?}"),
            }
            n += 1;
        }
    }
    assert_eq!(n, 12 * h.len());
}

#[test]
fn spec_errors_name_file_line_column() {
    let d = tempfile::tempdir().unwrap();
    let spec = d.path().join("bad.toml");
    std::fs::write(
        &spec,
        "seed = 1\n[[input]]\nparam = \"stiffness\"\ndist = \"gaussian\"\nstd = 10\n",
    )
    .unwrap();
    let out = study(&d.path().join("o"), "1", "4", &spec);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml:4:8: input[0].dist: 'gaussian': expected normal, truncated-normal, uniform, lognormal or table"),
        "{err}"
    );
    assert!(!d.path().join("o").exists(), "no output on a spec error");

    for (text, want) in [
        ("[[input]]\nparam = \"stifness\"\ndist = \"normal\"\nstd = 1\n", "bad.toml:2:9: input[0].param: unknown sweep parameter 'stifness'"),
        ("[[input]]\nparam = \"tether.nope\"\ndist = \"normal\"\nmean = 1\nstd = 1\n", "bad.toml:2:9: input[0].param: 'tether.nope' cannot be set"),
        ("[[input]]\nparam = \"stiffness\"\ndist = \"uniform\"\nlow = 5\nhigh = 1\n", "input[0].high: bounds [5, 1]: expected low < high"),
        ("[[input]]\nparam = \"stiffness\"\ndist = \"normal\"\nstd = -1\n", "bad.toml:4:7: input[0].std: -1: expected a value > 0"),
        ("[[input]]\nparam = \"stiffness\"\ndist = \"normal\"\nstd = 1\nlow = 0\n", "bad.toml:5:1: input[0].low: not a parameter of a normal distribution"),
        ("sampling = \"grid\"\n[[input]]\nparam = \"stiffness\"\ndist = \"normal\"\nstd = 1\n", "bad.toml:1:12: sampling: 'grid': expected monte-carlo, lhs, sobol or saltelli"),
        ("metrics = [\"snatch\"]\n[[input]]\nparam = \"stiffness\"\ndist = \"normal\"\nstd = 1\n", "bad.toml:1:12: metrics[0]: unknown metric 'snatch'"),
        ("[[input]]\nparam = \"stiffness\"\ndist = \"normal\"\nstd = 1\n[[input]]\nparam = \"altitude\"\ndist = \"normal\"\nstd = 1\n[correlation]\nrank = [[1, 2], [2, 1]]\n", "bad.toml:10:8: correlation.rank: entry (1, 2) = 2: a correlation is in [-1, 1]"),
        ("seed = 1\n", "input: no [[input]]"),
        ("seed = \n", "bad.toml:1:8"),
    ] {
        std::fs::write(&spec, text).unwrap();
        let out = study(&d.path().join("o"), "1", "4", &spec);
        assert_eq!(out.status.code(), Some(2), "{text}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{text}\n--- got:\n{err}");
    }
}
