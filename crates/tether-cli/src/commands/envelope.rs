//! `tether envelope SCENARIO --param NAME (--from A --to B --steps N | --values V,...)
//! [--param2 NAME (--from2 A --to2 B --steps2 N | --values2 V,...)]
//! [--deployment pop-out,all-out [--initial-line-out L]]
//! [--jobs J] [--out DIR] [--limits SET|FILE] [--law LAW] [--optimize-at V,...] [--set ...] [--quiet]`
//!
//! Runs the scenario once per parameter value (in parallel), streams
//! `envelope.csv` in parameter order as the runs finish, and draws one PNG
//! per headline metric against the parameter (the allowable as a dashed line
//! with `--limits`).
//!
//! With `--param2` the sweep is a grid: every value of `--param` for each
//! value of `--param2` (the first parameter varies fastest in the file);
//! the figures are then contour figures `contour_<metric>.png` over the
//! two parameters (the allowable a thick red iso-line).
//!
//! With `--deployment pop-out,all-out` every point is run with each
//! deployment method (`deployment.method`; all-out starting with
//! `--initial-line-out` of line out, default the scenario's): one curve per
//! method in each figure (Frost 1999, figs. 14, 15, 25, 26), or one contour
//! panel per method side by side on one colour scale. `envelope.csv` gets a
//! `deployment` column.
//!
//! With `--optimize-at V1,V2,...` (and `--law`), the reel law is first
//! optimised at each design value ([`tether_app::optimize`]), then every design
//! is swept over the values off-design: one curve per design value in each
//! figure (Frost 1999, figs. 38–61). `optima.csv` lists the designs, and
//! `envelope.csv` gets a `design_value` column.
//!
//! Bounds: at most [`MAX_SWEEP_VALUES`] (100,000) runs (`--steps`, or the
//! count of `--values`, times the `--param2` values, times the
//! `--optimize-at` designs or `--deployment` methods); a sweep in
//! which no value is valid for the parameter (e.g. `--param beads --values
//! 2.5`) is a usage error (status 2) before any run; a single invalid value
//! among valid ones is its row's `error`.
//!
//! `--limits maximum` depends on the law (800 lbf for line-out, 1000 lbf
//! for line-out-rate): the law is `--law`, else the scenario's reel law,
//! else line-out-rate.

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use clap::Args;
use tether_core::SystemConfig;

use super::load_scenario;
use super::progress::{optimize_bar, progress_bar};
use super::run::default_out_dir;
use super::ScenarioArgs;
use crate::exit::CliError;
use crate::plot::{envelope_figures, grid_figures, Display, EnvelopeCurve};
use tether_app::converge::Method;
use tether_app::optimize::{
    law_for_limits, limits_from_arg, optimize_config_controlled, weights_of, Law, Limits,
    OptimizeOptions, OptimizeResult,
};
use tether_app::output::atomic::AtomicOutputs;
use tether_app::scenario::{Scenario, Units};
use tether_app::sweep::{
    apply_param, linspace, run_indexed, run_point_transient, CsvSink, EnvelopeLayout, RowKeys,
    SweepParam, SweepRow, ENVELOPE_FILE,
};

/// A change to a run's engine configuration (the optimised reel law).
type Hook = Box<dyn Fn(&mut SystemConfig) + Sync>;

/// Arguments of `tether envelope`.
#[derive(Debug, Clone, Args)]
pub struct EnvelopeArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The parameter: mass-ratio (a fraction: 0.01 = 1 %), drag-ratio,
    /// stiffness, drop-speed, beads, altitude, or a scenario key path.
    /// Values in the scenario's units.
    #[arg(long, value_name = "NAME")]
    pub param: SweepParam,
    /// First value.
    #[arg(long, allow_negative_numbers = true, requires_all = ["to", "steps"], conflicts_with = "values")]
    pub from: Option<f64>,
    /// Last value.
    #[arg(long, allow_negative_numbers = true, requires_all = ["from", "steps"])]
    pub to: Option<f64>,
    /// Number of values from --from to --to (inclusive), at most 100000.
    #[arg(long, requires_all = ["from", "to"])]
    pub steps: Option<usize>,
    /// Explicit values, comma-separated (the first may be negative:
    /// `--values -5,0,5`).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "V,..."
    )]
    pub values: Vec<f64>,
    /// The second parameter of a grid sweep (names as for --param): every
    /// value of --param for each value of --param2; contour figures.
    #[arg(long, value_name = "NAME")]
    pub param2: Option<SweepParam>,
    /// First value of --param2.
    #[arg(long, allow_negative_numbers = true, requires_all = ["param2", "to2", "steps2"], conflicts_with = "values2")]
    pub from2: Option<f64>,
    /// Last value of --param2.
    #[arg(long, allow_negative_numbers = true, requires_all = ["param2", "from2", "steps2"])]
    pub to2: Option<f64>,
    /// Number of values of --param2 from --from2 to --to2 (inclusive).
    #[arg(long, requires_all = ["param2", "from2", "to2"])]
    pub steps2: Option<usize>,
    /// Explicit values of --param2, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "V,...",
        requires = "param2"
    )]
    pub values2: Vec<f64>,
    /// Run every point with each of these deployment methods
    /// (pop-out, all-out; comma-separated): one curve (or contour panel)
    /// per method.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "METHOD,...",
        conflicts_with = "optimize_at"
    )]
    pub deployment: Vec<Method>,
    /// Line out at the start of the all-out runs of --deployment, in the
    /// scenario's length unit (default: the scenario's own when it is
    /// all-out, else 0).
    #[arg(
        long,
        value_name = "LENGTH",
        requires = "deployment",
        allow_negative_numbers = true
    )]
    pub initial_line_out: Option<f64>,
    /// Worker threads (default: every core).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Output directory (default `./<scenario name>-envelope/`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Allowables to draw (and to optimise against): maximum, conservative
    /// or a TOML file (see `tether optimize --help`).
    #[arg(long, value_name = "SET|FILE")]
    pub limits: Option<String>,
    /// Reel law for --optimize-at (and for the maximum limit set).
    #[arg(long, value_name = "LAW")]
    pub law: Option<Law>,
    /// Optimise the reel law at each of these design values, then sweep
    /// each design off-design (not with --param2 or --deployment).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "V,...",
        conflicts_with = "param2"
    )]
    pub optimize_at: Vec<f64>,
    /// Cost weights C1..C4 for --optimize-at.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1,1,1,1",
        value_name = "C1,C2,C3,C4"
    )]
    pub weights: Vec<f64>,
    /// Optimiser starts per design value.
    #[arg(long, default_value_t = 4)]
    pub starts: usize,
    /// Most Nelder–Mead iterations per start.
    #[arg(long, default_value_t = 60)]
    pub max_iters: u64,
    /// No progress bar and no table.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The most parameter values of one sweep (`--steps`, or the count of
/// `--values`), and of runs (values times `--optimize-at` designs).
pub const MAX_SWEEP_VALUES: usize = 100_000;

/// The values of one parameter: `--from A --to B --steps N` or `--values`
/// (`flag`: the parameter's option names, for messages).
fn values_from(
    range: (Option<f64>, Option<f64>, Option<usize>),
    values: &[f64],
    flags: (&str, &str),
) -> Result<Vec<f64>, CliError> {
    let (steps_flag, param_flag) = flags;
    let v = match range {
        (Some(f), Some(t), Some(n)) => {
            if n == 0 || n > MAX_SWEEP_VALUES {
                return Err(CliError::Settings(format!(
                    "{steps_flag} {n}: expected a number of values from 1 to {MAX_SWEEP_VALUES}"
                )));
            }
            linspace(f, t, n)
        }
        _ => values.to_vec(),
    };
    if v.is_empty() {
        let s = if param_flag == "--param" { "" } else { "2" };
        return Err(CliError::Settings(format!(
            "give the values of {param_flag}: --from{s} A --to{s} B --steps{s} N, or --values{s} V1,V2,..."
        )));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(CliError::Settings(format!(
            "{param_flag} values must be finite, got {x}"
        )));
    }
    Ok(v)
}

/// The values of --param and of --param2 (one `None` without a grid),
/// within the run bound.
fn values_of(a: &EnvelopeArgs) -> Result<(Vec<f64>, Vec<Option<f64>>), CliError> {
    let v = values_from((a.from, a.to, a.steps), &a.values, ("--steps", "--param"))?;
    let v2: Vec<Option<f64>> = match &a.param2 {
        Some(p2) => {
            if *p2 == a.param {
                return Err(CliError::Settings(format!(
                    "--param2 {p2}: the second parameter of a grid must differ from --param"
                )));
            }
            values_from(
                (a.from2, a.to2, a.steps2),
                &a.values2,
                ("--steps2", "--param2"),
            )?
            .into_iter()
            .map(Some)
            .collect()
        }
        None => vec![None],
    };
    let curves = a.optimize_at.len().max(a.deployment.len()).max(1);
    let total = v.len().saturating_mul(v2.len()).saturating_mul(curves);
    if total > MAX_SWEEP_VALUES {
        return Err(CliError::Settings(format!(
            "{} x {} values x {curves} designs or methods = {total} runs: at most {MAX_SWEEP_VALUES} runs per sweep",
            v.len(),
            v2.len()
        )));
    }
    Ok((v, v2))
}

/// Checks that `p` exists in the scenario and that some of `values` is
/// valid for it (a usage error before any run otherwise; `flag` names the
/// option).
fn check_param(s: &Scenario, p: &SweepParam, values: &[f64], flag: &str) -> Result<(), CliError> {
    // A parameter the scenario does not have fails here, before any run
    // (probing with its current value, so that a bad sweep value is only
    // that row's error).
    let probe = p.current(s).unwrap_or(values[0]);
    apply_param(&mut s.clone(), p, probe)?;
    // A sweep in which no value is valid is a usage error, found before
    // any run (this stops at the first valid value).
    if !values
        .iter()
        .any(|v| apply_param(&mut s.clone(), p, *v).is_ok())
    {
        let e = apply_param(&mut s.clone(), p, values[0])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        return Err(CliError::Settings(format!(
            "no value of {flag} {p} is valid (the first: {p} = {}: {e})",
            values[0]
        )));
    }
    Ok(())
}

fn io_err(path: &Path) -> impl Fn(io::Error) -> CliError + '_ {
    move |e| CliError::output(path, e)
}

/// One row of the printed table: its key values (design, method, second
/// parameter), the row and its transient line load.
type TableRow<'a> = (Vec<String>, &'a SweepRow, Option<f64>);

/// Prints a table of the headline metrics of each row, after the key
/// columns named `keys`.
fn print_rows(
    out: &mut impl Write,
    p: &SweepParam,
    units: Units,
    keys: &[String],
    rows: &[TableRow<'_>],
) -> io::Result<()> {
    let d = Display(units);
    let mut head = String::new();
    for k in keys {
        head.push_str(&format!("{k:>12} "));
    }
    head.push_str(&format!(
        "{:>12} {:>14} {:>14} {:>10} {:>9} {:>12} {:>10}",
        p.name(),
        format!("Tmax ({})", d.force_unit()),
        format!("Ttrans ({})", d.force_unit()),
        "accel (g)",
        "tss (s)",
        format!("range ({})", d.length_unit()),
        "full out (s)"
    ));
    writeln!(out, "{head}")?;
    let f = |x: Option<f64>, prec: usize| x.map_or("—".to_string(), |v| format!("{v:.prec$}"));
    for (kv, r, tr) in rows {
        let mut line = String::new();
        for k in kv {
            line.push_str(&format!("{k:>12} "));
        }
        line.push_str(&format!("{:>12}", format!("{}", r.value)));
        match &r.result {
            Ok(s) => line.push_str(&format!(
                " {:>14} {:>14} {:>10} {:>9} {:>12} {:>10}",
                f(Some(d.force(s.max_tension_n)), 1),
                f(tr.map(|t| d.force(t)), 1),
                f(Some(s.max_follower_accel_g), 2),
                f(s.time_to_steady_state_s, 2),
                f(Some(d.length(s.lead_range_m)), 0),
                f(s.line_fully_out_time_s, 3)
            )),
            Err(e) => line.push_str(&format!("  error: {e}")),
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// The designs of `--optimize-at`: one optimum per design value.
fn optimise_designs(
    a: &EnvelopeArgs,
    s: &Scenario,
    law: Law,
    limits: &Limits,
    weights: [f64; 4],
) -> Result<Vec<(f64, OptimizeResult)>, CliError> {
    let opts = OptimizeOptions {
        nelder_mead: tether_app::optimize::NelderMeadOptions {
            max_iters: a.max_iters,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut out = Vec::new();
    let bar = optimize_bar(a.optimize_at.len(), a.starts, a.max_iters, a.quiet);
    for (i, &v) in a.optimize_at.iter().enumerate() {
        if i > 0 {
            bar.next_optimisation();
        }
        let note = format!("optimising the {law} law at {} = {v} ...", a.param);
        if bar.bar.is_hidden() {
            if !a.quiet {
                eprintln!("{note}");
            }
        } else {
            bar.bar.println(note);
        }
        let mut sd = s.clone();
        apply_param(&mut sd, &a.param, v)?;
        let on_progress = |d: usize, t: usize| bar.report(d, t);
        let ctl = tether_app::control::Control::new().with_progress(&on_progress);
        let r = optimize_config_controlled(
            sd.config(),
            law,
            limits,
            weights,
            a.starts,
            a.jobs,
            &opts,
            &ctl,
        )
        .map_err(|e| CliError::Settings(format!("optimisation at {} = {v}: {e}", a.param)))?;
        out.push((v, r));
    }
    bar.bar.finish_and_clear();
    Ok(out)
}

/// Runs `tether envelope`.
pub fn envelope(a: &EnvelopeArgs) -> Result<(), CliError> {
    let s = load_scenario(&a.scenario)?;
    let (values, values2) = values_of(a)?;
    check_param(&s, &a.param, &values, "--param")?;
    if let Some(p2) = &a.param2 {
        let v2: Vec<f64> = values2.iter().flatten().copied().collect();
        check_param(&s, p2, &v2, "--param2")?;
    }
    let mut methods: Vec<Method> = Vec::new();
    for m in &a.deployment {
        if methods.contains(m) {
            return Err(CliError::Settings(format!(
                "--deployment {m} is given twice: expected each method once (pop-out, all-out)"
            )));
        }
        methods.push(*m);
    }
    let initial_line_out_m = match a.initial_line_out {
        Some(x) if !(x.is_finite() && x >= 0.0) => {
            return Err(CliError::Settings(format!(
                "--initial-line-out {x}: expected a finite length >= 0"
            )))
        }
        Some(x) => Some(match s.units() {
            Units::Si => x,
            Units::Us => x * tether_core::units::FOOT_M,
        }),
        None => None,
    };
    let law = law_for_limits(a.law, s.config());
    let optimise = !a.optimize_at.is_empty();
    if optimise && a.law.is_none() {
        return Err(CliError::Settings(
            "--optimize-at needs --law line-out or --law line-out-rate".into(),
        ));
    }
    let limits_arg = match (&a.limits, optimise) {
        (Some(l), _) => Some(l.as_str()),
        (None, true) => Some("maximum"),
        (None, false) => None,
    };
    let limits = limits_arg
        .map(|l| limits_from_arg(l, law))
        .transpose()
        .map_err(|e| CliError::Settings(e.to_string()))?;
    let weights = weights_of(&a.weights)?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&format!("{}-envelope", s.name())));
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let units = s.units();

    let designs = if optimise {
        let d = optimise_designs(a, &s, law, limits.as_ref().expect("set above"), weights)?;
        write_optima(&dir, &a.param, units, &d, a.quiet)?;
        d
    } else {
        Vec::new()
    };
    // The curves (one per design, or per deployment method, or one), each
    // over every value of --param2 (or once), each over every value.
    let hooks: Vec<Hook> = if optimise {
        designs
            .iter()
            .map(|(_, r)| {
                let resistance = r.law.resistance(r.r1, r.r2);
                Box::new(move |c: &mut SystemConfig| c.reel.resistance = resistance.clone()) as Hook
            })
            .collect()
    } else if !methods.is_empty() {
        methods
            .iter()
            .map(|&m| {
                Box::new(move |c: &mut SystemConfig| {
                    c.deployment = m.deployment(&c.deployment, initial_line_out_m)
                }) as Hook
            })
            .collect()
    } else {
        vec![Box::new(|_: &mut SystemConfig| {})]
    };
    let n_curves = hooks.len();
    let (nv, n2) = (values.len(), values2.len());
    let total = n_curves * n2 * nv;
    // The base scenario of each value of --param2 (an invalid value is the
    // error of its rows).
    let bases: Vec<Result<Scenario, String>> = values2
        .iter()
        .map(|v2| match (&a.param2, v2) {
            (Some(p2), Some(v)) => {
                let mut b = s.clone();
                apply_param(&mut b, p2, *v)
                    .map(|_| b)
                    .map_err(|e| format!("{p2} = {v}: {e}"))
            }
            _ => Ok(s.clone()),
        })
        .collect();
    let split = |k: usize| (k / (n2 * nv), (k / nv) % n2, k % nv);
    let keys_of = |k: usize| {
        let (c, j, _) = split(k);
        RowKeys {
            design: designs.get(c).map(|(v, _)| *v),
            deployment: methods.get(c).map(|m| m.name()),
            value2: values2[j],
        }
    };
    let layout = EnvelopeLayout {
        param: a.param.clone(),
        param2: a.param2.clone(),
        design: optimise,
        deployment: !methods.is_empty(),
        transient: true,
    };
    let csv_path = dir.join(ENVELOPE_FILE);
    let sink = CsvSink::create_layout(&csv_path, &layout, s.units()).map_err(io_err(&csv_path))?;
    let bar = progress_bar(total as u64, a.quiet, "runs");
    let write_error: Mutex<Option<io::Error>> = Mutex::new(None);
    let results = run_indexed(
        total,
        a.jobs,
        |k| {
            let (c, j, i) = split(k);
            let r = match &bases[j] {
                Ok(base) => run_point_transient(base, &a.param, values[i], hooks[c].as_ref()),
                Err(e) => Err(e.clone()),
            };
            let transient = r.as_ref().ok().map(|(_, t)| *t);
            let row = SweepRow {
                index: k,
                value: values[i],
                result: r.map(|(s, _)| s),
            };
            (row, transient)
        },
        |k, (row, transient)| {
            if let Err(e) = sink.push_keys(row, &keys_of(k), *transient) {
                write_error
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get_or_insert(e);
            }
            bar.inc(1);
        },
    );
    let (rows, transients): (Vec<SweepRow>, Vec<Option<f64>>) = results.into_iter().unzip();
    bar.finish_and_clear();
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(CliError::output(&csv_path, e));
    }
    sink.finish(total).map_err(io_err(&csv_path))?;

    // Figures: one curve per design or method (and per --param2 value).
    let curves: Vec<EnvelopeCurve> = (0..n_curves * n2)
        .map(|g| {
            let keys = keys_of(g * nv);
            let mut label: Vec<String> = Vec::new();
            if let Some(v) = keys.design {
                label.push(format!("design {} = {v}", a.param));
            }
            if let Some(m) = keys.deployment {
                label.push(m.to_string());
            }
            if let (Some(p2), Some(v2)) = (&a.param2, keys.value2) {
                label.push(format!("{p2} = {v2}"));
            }
            EnvelopeCurve {
                label: label.join(", "),
                rows: rows[g * nv..(g + 1) * nv]
                    .iter()
                    .map(|r| SweepRow {
                        index: r.index - g * nv,
                        ..r.clone()
                    })
                    .collect(),
                transient: transients[g * nv..(g + 1) * nv].to_vec(),
                deployment: keys.deployment.map(str::to_string),
                value2: keys.value2,
            }
        })
        .collect();
    let note = if optimise {
        format!("({law} law)")
    } else {
        String::new()
    };
    let figures = match &a.param2 {
        Some(p2) => grid_figures(&dir, &a.param, p2, units, &curves, limits.as_ref(), &note),
        None => envelope_figures(&dir, &a.param, units, &curves, limits.as_ref(), &note),
    }
    .map_err(CliError::Settings)?;

    let failed = rows.iter().filter(|r| r.result.is_err()).count();
    if !a.quiet {
        // Written in one piece, so that a closed or full standard output
        // is one error (see `print_out`).
        let mut out: Vec<u8> = Vec::new();
        let mut key_names: Vec<String> = Vec::new();
        if optimise {
            key_names.push("design".into());
        }
        if !methods.is_empty() {
            key_names.push("deployment".into());
        }
        if let Some(p2) = &a.param2 {
            key_names.push(p2.name().to_string());
        }
        let table: Vec<TableRow<'_>> = rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let kv = keys_of(k);
                let mut v: Vec<String> = Vec::new();
                if let Some(d) = kv.design {
                    v.push(format!("{d:.4}"));
                }
                if let Some(m) = kv.deployment {
                    v.push(m.to_string());
                }
                if let Some(x) = kv.value2 {
                    v.push(format!("{x}"));
                }
                (v, r, transients[k])
            })
            .collect();
        let _ = print_rows(&mut out, &a.param, units, &key_names, &table);
        let _ = writeln!(
            out,
            "\n{total} runs, {failed} failed; wrote {}",
            csv_path.display()
        );
        for f in &figures {
            let _ = writeln!(out, "wrote {}", f.display());
        }
        super::print_out(&out)?;
    }
    Ok(())
}

/// Writes `optima.csv`: each design value's R1, R2 (scenario units and SI),
/// J and whether it is within every limit; prints them.
fn write_optima(
    dir: &Path,
    p: &SweepParam,
    units: Units,
    designs: &[(f64, OptimizeResult)],
    quiet: bool,
) -> Result<(), CliError> {
    let mut files = AtomicOutputs::new(dir)?;
    let name = "optima.csv";
    let path = dir.join(name);
    let f = files.create(name)?;
    let mut w = csv::Writer::from_writer(io::BufWriter::new(f));
    let mut write = || -> Result<(), csv::Error> {
        w.write_record([
            "design_value",
            "law",
            "r1",
            "r2",
            "r1_unit",
            "r2_unit",
            "r1_si",
            "r2_si",
            "cost",
            "feasible",
        ])?;
        for (v, r) in designs {
            let (r1, r2) = r.law.to_units(r.r1, r.r2, units);
            let (u1, u2) = r.law.units(units);
            w.write_record([
                format!("{v}"),
                r.law.to_string(),
                format!("{r1}"),
                format!("{r2}"),
                u1.to_string(),
                u2.to_string(),
                format!("{}", r.r1),
                format!("{}", r.r2),
                format!("{}", r.cost),
                r.feasible().to_string(),
            ])?;
            if quiet {
                continue;
            }
            eprintln!(
                "  {p} = {v}: R1 = {r1:.6} {u1}, R2 = {r2:.6} {u2}, J = {:.4}{}",
                r.cost,
                if r.feasible() { "" } else { " (infeasible)" }
            );
        }
        w.flush()?;
        Ok(())
    };
    write().map_err(|e| CliError::output(&path, io::Error::other(e)))?;
    drop(w);
    files.commit()?;
    Ok(())
}
