//! The bounds the application layer puts on inputs, which the `tether`
//! command and the Python package share: the output-size check of a
//! scenario (issue 14 item 10), the input-file cap, and located UTF-8 and
//! TOML syntax errors (issue 15 items 11 and 13).

use std::path::Path;

use tether_app::scenario::{check_output_size, sample_bytes, Scenario, MAX_SAMPLE_BYTES};

const SMALL: &str = "[simulation]\nend_time = 10\noutput_rate = 100\n\
                     [release]\naltitude = 1000\nvelocity = [50, 0, 0]\n\
                     [lead]\nmass = 100\narea = 0.05\n[follower]\nmass = 5\narea = 0.05\n\
                     [tether]\nlength = 100\nlinear_density = 0.01\ndiameter = 0.003\n\
                     stiffness = 5e4\nbeads = 10\n[reel]\nradius = 0.05\n";

#[test]
fn output_rate_whose_samples_exceed_the_memory_limit_is_refused() {
    // The documented contract: samples x bytes per sample <= 4 GiB.
    let e = check_output_size(10.0, 1e7, 10).unwrap_err();
    assert_eq!(e.key, "simulation.output_rate");
    assert!(e.value.contains("10000000 Hz"), "{e}");
    assert!(e.to_string().contains("4 GiB"), "{e}");
    // The highest rate the message names fits; 1 % more does not.
    let text = e.to_string();
    let max: f64 = text
        .split("at most ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{text}"));
    assert!(check_output_size(10.0, max, 10).is_ok());
    assert!(check_output_size(10.0, max * 1.01, 10).is_err());
    let samples = |rate: f64| (10.0 * rate + 1.0) * sample_bytes(10);
    assert!(samples(max) <= MAX_SAMPLE_BYTES && samples(max * 1.01) > MAX_SAMPLE_BYTES);
    // Through a scenario: the error names the key.
    let fast = SMALL.replace("output_rate = 100", "output_rate = 1e7");
    let e = Scenario::from_str(&fast, "fast.toml", Path::new(".")).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("simulation.output_rate"), "{e}");
    assert_eq!(e.line, Some(3), "{e}");
    let mut s = Scenario::from_str(SMALL, "small.toml", Path::new(".")).unwrap();
    let e = s.set("simulation.output_rate=1e9").unwrap_err();
    assert_eq!(e.key.as_deref(), Some("simulation.output_rate"), "{e}");
}

#[test]
fn scenario_files_are_capped_utf8_and_located() {
    let d = tempfile::tempdir().unwrap();
    // Over the 64 MiB cap (sparse: refused before reading).
    let big = d.path().join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(65 << 20)
        .unwrap();
    let e = Scenario::from_path(&big).unwrap_err();
    assert!(e.to_string().contains("larger than 64 MiB"), "{e}");
    // Invalid UTF-8: the first bad byte's line and column.
    let bad = d.path().join("bad.toml");
    let mut bytes = SMALL.as_bytes().to_vec();
    let at = SMALL.find("mass = 5").unwrap() + "mass = ".len();
    bytes[at] = 0xff;
    std::fs::write(&bad, &bytes).unwrap();
    let e = Scenario::from_path(&bad).unwrap_err();
    assert_eq!((e.line, e.column), (Some(11), Some(8)), "{e}");
    assert!(e.message.contains("byte 0xff"), "{e}");
}

#[test]
fn toml_syntax_errors_name_their_key() {
    let dup = SMALL.replace("beads = 10\n", "beads = 10\nbeads = 12\n");
    let e = Scenario::from_str(&dup, "dup.toml", Path::new(".")).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("tether.beads"), "{e}");
    assert_eq!(e.line, Some(19), "{e}");
    assert!(e.message.contains("first defined at line 18"), "{e}");
    let ovf = SMALL.replace("beads = 10", "beads = 99999999999999999999");
    let e = Scenario::from_str(&ovf, "ovf.toml", Path::new(".")).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("tether.beads"), "{e}");
    assert!(e.message.contains("integer number overflowed"), "{e}");
    let table = format!("{SMALL}[lead]\nmass = 3\n");
    let e = Scenario::from_str(&table, "t.toml", Path::new(".")).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("lead"), "{e}");
    assert!(e.message.contains("first defined at line 7"), "{e}");
}
