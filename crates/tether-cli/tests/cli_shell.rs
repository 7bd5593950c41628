//! `tether completions`, `tether man` and the top-level help, checked
//! against the command line's documented contract: every subcommand is
//! completed and has a manual page, the help names both kinds of run, and
//! `plot --units` lists the unit systems the figures are drawn in.

use std::process::Command;

const SUBCOMMANDS: [&str; 9] = [
    "run",
    "check",
    "atmosphere",
    "envelope",
    "optimize",
    "converge",
    "plot",
    "completions",
    "man",
];

fn tether(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tether"))
        .args(args)
        .output()
        .expect("the tether binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn completions_name_every_subcommand() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let (code, out, err) = tether(&["completions", shell]);
        assert_eq!(code, 0, "{shell}: {err}");
        for sub in SUBCOMMANDS {
            assert!(out.contains(sub), "{shell} completion lacks {sub}");
        }
        // Options of a subcommand are completed too.
        assert!(out.contains("initial-line-out"), "{shell}");
    }
    let (_, bash, _) = tether(&["completions", "bash"]);
    assert!(bash.contains("complete -F _tether"), "{bash}");
    let (code, _, err) = tether(&["completions", "tcsh"]);
    assert_eq!(code, 2);
    assert!(err.contains("tcsh") && err.contains("bash"), "{err}");
}

#[test]
fn man_page_renders() {
    let (code, page, err) = tether(&["man"]);
    assert_eq!(code, 0, "{err}");
    assert!(page.contains(".TH tether 1"), "{page}");
    assert!(page.contains(".SH NAME") && page.contains(".SH SYNOPSIS"));
    assert!(page.contains(".SH SUBCOMMANDS"), "{page}");
    for sub in SUBCOMMANDS {
        assert!(
            page.contains(&format!("tether\\-{sub}")),
            "man page lacks {sub}"
        );
    }
    assert!(
        page.contains("space"),
        "the description names space tethers"
    );
    // Every line is text or a roff request (no stray control characters).
    assert!(page.lines().all(|l| !l.contains('\0')));

    let dir = tempfile::tempdir().unwrap();
    let (code, out, err) = tether(&["man", "--out", dir.path().to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for name in std::iter::once("tether".to_string())
        .chain(SUBCOMMANDS.iter().map(|s| format!("tether-{s}")))
    {
        let f = dir.path().join(format!("{name}.1"));
        let text = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(text.contains(&format!(".TH {name} 1")), "{name}");
        assert!(out.contains(&format!("{name}.1")), "{out}");
    }
    // No page for the `help` pseudo-subcommand.
    assert!(!dir.path().join("tether-help.1").exists());
    let run = std::fs::read_to_string(dir.path().join("tether-run.1")).unwrap();
    assert!(run.contains("\\-\\-quiet") || run.contains("\\-q"), "{run}");
}

#[test]
fn top_level_help_names_space_tethers() {
    let (code, out, _) = tether(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("atmosphere") && out.contains("space"), "{out}");
    assert!(out.contains("completions") && out.contains("man"), "{out}");
}

#[test]
fn plot_units_list_the_figure_units() {
    let (code, out, _) = tether(&["plot", "--help"]);
    assert_eq!(code, 0);
    // The figures are drawn in m, N, m/s or ft, lbf, ft/s: the help says
    // so, not the atmosphere's pressure and temperature units.
    let units = &out[out.find("--units").expect("--units documented")..];
    assert!(units.contains("si") && units.contains("us"), "{units}");
    assert!(units.contains("lbf") && units.contains("ft/s"), "{units}");
}
