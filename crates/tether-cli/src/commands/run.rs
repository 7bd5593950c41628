//! `tether run SCENARIO [--out DIR] [--set KEY=VALUE]... [--nodes] [--json] [--quiet]`
//!
//! Loads the scenario, applies the overrides, runs it and writes
//! `summary.json`, `timeseries.csv` and `run.mcap` (with `--nodes` also
//! `nodes.csv`, `elements.csv` and the MCAP topic `/nodes`: every node's
//! and element's state at every sample) into the output directory
//! (default `./<scenario name>/` under the current directory, created if
//! missing). The files appear only when the run has succeeded: they are
//! written into a private staging directory and committed together at the
//! end ([`tether_app::output::atomic`]), replacing every file a previous
//! run left there ([`RUN_OWNED_FILES`], including a `contacts.csv` this run
//! does not write). A failed or interrupted run leaves the directory as it
//! was; two runs into one directory commit one after the other, so its
//! files always come from one run. A scenario file that the outputs would
//! overwrite (e.g. named `summary.json` inside `--out`) is refused
//! (status 2).
//!
//! Standard output gets a table of the summary metrics (SI, plus US units
//! for a US scenario), or with `--json` the `summary.json` document and
//! nothing else. A progress bar goes to standard error when it is a
//! terminal (not with `--quiet`).

use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tether_core::output::{RunInfo, Tee};
use tether_core::{Event, EventName, Observer, RunOptions, Summary};

use super::{load_scenario, shows_us, QuantityTable, ScenarioArgs};
use crate::exit::CliError;
use tether_app::format::Dim;
use tether_app::output::atomic::would_replace;
use tether_app::output::foxglove::SceneStyle;
use tether_app::output::mcap_writer::McapInfo;
use tether_app::output::summary_json::summary_document;
use tether_app::output::{RunOutput, RUN_OWNED_FILES};
use tether_app::simulation_of;

/// Arguments of `tether run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output directory (created if missing). Default: `./<scenario name>/`
    /// in the current directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also write every node's and element's state at every sample:
    /// nodes.csv (position, velocity, acceleration and air drag of every
    /// node), elements.csv (tension, strain and strain rate of every
    /// element) and the run.mcap topic /nodes. Adds about 0.8 kB per
    /// element per sample on disk.
    #[arg(long)]
    pub nodes: bool,
    /// Print summary.json to standard output instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Print no table and no progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The default output directory of a scenario: `./<name>/`, with every
/// character other than ASCII letters, digits, `-`, `_` and `.` replaced by
/// `_` (and `run` for an empty name or one made of dots only).
pub fn default_out_dir(scenario_name: &str) -> PathBuf {
    let clean: String = scenario_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.chars().all(|c| c == '.') {
        PathBuf::from("run")
    } else {
        PathBuf::from(clean)
    }
}

/// Progress bar over simulated time (hidden unless stderr is a terminal).
struct Progress {
    bar: ProgressBar,
    end_time_s: f64,
    last: u64,
}

const PROGRESS_STEPS: u64 = 1000;

impl Progress {
    fn new(end_time_s: f64, enabled: bool) -> Self {
        let target = if enabled && io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(Some(PROGRESS_STEPS), target);
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {percent:>3}%  t = {msg} s  [{elapsed_precise}, eta {eta}]",
        ) {
            bar.set_style(style);
        }
        Progress {
            bar,
            end_time_s,
            last: 0,
        }
    }
}

impl Observer for Progress {
    fn on_start(&mut self, info: &RunInfo) {
        self.end_time_s = info.end_time_s;
        self.bar.set_message("0");
    }
    fn on_step(&mut self, _t0_s: f64, t1_s: f64) {
        let k = ((t1_s / self.end_time_s).clamp(0.0, 1.0) * PROGRESS_STEPS as f64) as u64;
        if k != self.last {
            self.last = k;
            self.bar.set_position(k);
            self.bar.set_message(format!("{t1_s:.2}"));
        }
    }
}

/// Runs `tether run`.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let scenario = load_scenario(&args.scenario)?;
    let config = scenario.config();
    let sim = simulation_of(&scenario)?;
    let opts = RunOptions::with_output_rate(scenario.output_rate_hz())
        .map(|o| RunOptions {
            reference_lead: true,
            ..o
        })
        .map_err(|e| CliError::Scenario(scenario.config_error(&e)))?;
    if args.nodes {
        tether_app::scenario::check_output_size_with_nodes(
            config.solver.end_time_s,
            scenario.output_rate_hz(),
            config.tether.beads,
        )
        .map_err(|e| CliError::Scenario(scenario.config_error(&e)))?;
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(scenario.name()));
    if would_replace(&dir, &RUN_OWNED_FILES, &args.scenario.scenario) {
        return Err(CliError::Settings(format!(
            "the scenario file {} is inside the output directory {} under the name of an output \
             that the run would replace ({}); rename it or give another --out",
            args.scenario.scenario.display(),
            dir.display(),
            RUN_OWNED_FILES.join(", ")
        )));
    }
    let scenario_json = scenario.to_json();
    let info = McapInfo {
        scenario_name: scenario.name().to_string(),
        scenario: scenario_json.clone(),
        style: SceneStyle::for_bodies(
            config.lead.reference_area_m2,
            config.follower.reference_area_m2,
            config.tether.length_m,
        ),
        quads: config.space.quads.clone(),
    };
    let mut out = RunOutput::create_with_nodes(&dir, &info, args.nodes)?;
    let mut progress = Progress::new(config.solver.end_time_s, !args.quiet);
    let result = sim.run(&opts, &mut Tee(&mut out, &mut progress));
    progress.bar.finish_and_clear();
    let summary = match result {
        Ok(s) => s,
        Err(e) => {
            // `out` is dropped here: its temporary files are removed.
            drop(out);
            return Err(e.into());
        }
    };
    let samples = out.samples();
    let doc = summary_document(scenario.name(), scenario_json, &summary, out.events());
    let events = out.events().to_vec();
    let paths = out.finish(&doc)?;
    if let Some(w) = through_panel_warning(&summary) {
        super::print_err(&format!("warning: {w}"));
    }

    let mut stdout = io::stdout().lock();
    let print = |stdout: &mut io::StdoutLock<'_>, text: &str| {
        stdout
            .write_all(text.as_bytes())
            .and_then(|_| stdout.flush())
            .map_err(|e| CliError::output(crate::exit::STDOUT, e))
    };
    if args.json {
        let mut text = serde_json::to_string_pretty(&doc)
            .map_err(|e| CliError::output("standard output", e.into()))?;
        text.push('\n');
        print(&mut stdout, &text)?;
    } else if !args.quiet {
        let mut text = format!(
            "scenario {} ({} units): {} samples at {} Hz, wall time {:.3} s\n\n",
            scenario.name(),
            scenario.units().as_str(),
            samples,
            scenario.output_rate_hz(),
            summary.wall_time_s
        );
        let space = config.space.is_active();
        text.push_str(&summary_table(&summary, shows_us(scenario.units()), space).render());
        text.push('\n');
        text.push_str(&events_line(&events));
        text.push_str("wrote ");
        let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        text.push_str(&names.join(", "));
        text.push('\n');
        print(&mut stdout, &text)?;
    }
    Ok(())
}

/// The warning for a run in which a piece of the line passed through a
/// panel (printed on standard error, even with `--quiet`).
fn through_panel_warning(s: &Summary) -> Option<String> {
    let first = s.first_through_panel_time_s?;
    Some(format!(
        "a piece of the line passed through a panel for {:.4} s from {first:.4} s (deepest {:.4} m \
         inside its edges): the contact model missed a crossing of an edge, and the contact \
         history after {first:.4} s is suspect (see docs/space.md, \"The line through a panel\")",
        s.time_through_panel_s,
        s.max_through_panel_depth_m.unwrap_or(0.0),
    ))
}

/// The table of every summary metric. `space`: the scenario has
/// space-tether features (a structure, severance, retrieval, …), so the
/// contact, impact, severance and retrieval metrics are shown too; without
/// them the table is the Frost (1999) one.
pub fn summary_table(s: &Summary, us: bool, space: bool) -> QuantityTable {
    let mut t = QuantityTable::new(us);
    let count = |n: u64| Some(n as f64);
    let time = |x: f64| tether_app::format::format_number(Some(x), Dim::Time);
    // A space run shows the deployment rows only if its line deployed, and
    // none of the drop's (ranges, impacts, steady state).
    let deployed = !space || s.line_fully_out_time_s.is_some();
    if deployed {
        t.row("line fully out time", s.line_fully_out_time_s, Dim::Time)
            .row("snatch time", s.snatch_time_s, Dim::Time)
            .row("snatch load", s.snatch_load_n, Dim::Force)
            .row("snatch load time", s.snatch_load_time_s, Dim::Time)
            .row("snatches", count(s.snatches as u64), Dim::Count)
            .row("deployment load", s.deployment_max_tension_n, Dim::Force);
    }
    t.row("max tension", Some(s.max_tension_n), Dim::Force)
        .row("max tension time", Some(s.max_tension_time_s), Dim::Time)
        .row(
            "max tension element",
            count(s.max_tension_element as u64),
            Dim::Count,
        )
        .row(
            "max follower acceleration",
            Some(s.max_follower_accel_g),
            Dim::Gravities,
        );
    if deployed {
        t.row(
            "max line-out rate",
            Some(s.max_line_out_rate_m_s),
            Dim::Speed,
        );
    }
    if !space {
        let at_end = |impact: Option<f64>| match impact {
            Some(ti) => format!("at impact, {} s", time(ti)),
            None => format!("airborne at the end, {} s", time(s.end_time_s)),
        };
        t.row("time to steady state", s.time_to_steady_state_s, Dim::Time)
            .row("lead impact time", s.lead_impact_time_s, Dim::Time)
            .row("follower impact time", s.follower_impact_time_s, Dim::Time)
            .row_note(
                "lead range",
                Some(s.lead_range_m),
                Dim::Length,
                at_end(s.lead_impact_time_s),
            )
            .row_note(
                "follower range",
                Some(s.follower_range_m),
                Dim::Length,
                at_end(s.follower_impact_time_s),
            )
            .row_note(
                "untethered lead range",
                s.untethered_lead_range_m,
                Dim::Length,
                match s.untethered_lead_impact_time_s {
                    Some(ti) if s.lead_impact_time_s.is_none() => format!(
                        "at its landing, {} s (the tethered lead is still airborne)",
                        time(ti)
                    ),
                    Some(ti) => format!("at its landing, {} s", time(ti)),
                    None => String::new(),
                },
            )
            .row(
                "lead impact deviation",
                s.lead_impact_deviation_m,
                Dim::Length,
            );
    }
    t.row("beads released", count(s.beads_released as u64), Dim::Count);
    if space {
        t.row("contacts", count(s.contacts as u64), Dim::Count)
            .row("first contact time", s.first_contact_time_s, Dim::Time)
            .row("max contact force", s.max_contact_force_n, Dim::Force)
            .row("time in contact", Some(s.time_in_contact_s), Dim::Time)
            .row("face impacts", count(s.face_impacts as u64), Dim::Count)
            .row(
                "time through a panel",
                Some(s.time_through_panel_s),
                Dim::Time,
            )
            .row(
                "first through a panel",
                s.first_through_panel_time_s,
                Dim::Time,
            )
            .row(
                "deepest through a panel",
                s.max_through_panel_depth_m,
                Dim::Length,
            )
            .row("max wrap round an edge, rad", s.max_wrap_rad, Dim::None)
            .row("entangled time", s.entangled_time_s, Dim::Time)
            .row("severance time", s.severance_time_s, Dim::Time)
            .row("beads absorbed", count(s.beads_absorbed as u64), Dim::Count);
    }
    if let Some(ed) = &s.electrodynamic {
        // The electrodynamic tether's circuit (SI whatever the units).
        t.row("EDT max current, A", Some(ed.max_current_a), Dim::None)
            .row("EDT max EMF, V", Some(ed.max_emf_v), Dim::None)
            .row(
                "EDT max drag power, W",
                Some(ed.max_drag_power_w),
                Dim::None,
            )
            .row("EDT ohmic energy, J", Some(ed.ohmic_energy_j), Dim::None)
            .row(
                "EDT contact energy, J",
                Some(ed.contact_energy_j),
                Dim::None,
            );
    }
    t.row("end time", Some(s.end_time_s), Dim::Time)
        .row("steps accepted", count(s.steps_accepted), Dim::Count)
        .row("steps rejected", count(s.steps_rejected), Dim::Count)
        .row("rhs evaluations", count(s.rhs_evals), Dim::Count);
    let ig = &s.integrator;
    if ig.method == "auto" {
        t.row(
            "steps DOPRI5 (auto)",
            count(ig.dopri5.steps_accepted),
            Dim::Count,
        )
        .row(
            "steps ROS34PW2 (auto)",
            count(ig.rosenbrock.steps_accepted),
            Dim::Count,
        )
        .row(
            "time in ROS34PW2 (auto)",
            Some(ig.rosenbrock.simulated_time_s),
            Dim::Time,
        )
        .row("method switches", count(ig.switches), Dim::Count);
    }
    t.row("wall time", Some(s.wall_time_s), Dim::Time);
    t
}

/// How many contact and face-impact events of the bodies and the line are
/// listed one by one; more are counted by kind.
const LISTED_CONTACT_EVENTS: usize = 4;

/// Whether an event is one of the contact kinds, which may be many.
fn is_contact_event(kind: EventName) -> bool {
    matches!(
        kind,
        EventName::ContactMade
            | EventName::ContactSlidPastBead
            | EventName::ContactTurnedCorner
            | EventName::LineThroughPanel
            | EventName::ContactReleased
            | EventName::FaceImpact
    )
}

/// One line listing the events: those of the bodies and the line with
/// their times; events of beads (releases, ground and face impacts,
/// absorptions) only counted; contact events listed while there are few
/// ([`LISTED_CONTACT_EVENTS`]), else counted by kind with the first time.
fn events_line(events: &[Event]) -> String {
    let of_bead = |e: &Event| e.kind == EventName::BeadRelease || e.detail.starts_with("bead ");
    let time = |t: f64| tether_app::format::format_number(Some(t), Dim::Time);
    let contacts = events
        .iter()
        .filter(|e| !of_bead(e) && is_contact_event(e.kind))
        .count();
    let list_contacts = contacts <= LISTED_CONTACT_EVENTS;
    let mut parts: Vec<String> = events
        .iter()
        .filter(|e| !of_bead(e) && (list_contacts || !is_contact_event(e.kind)))
        .map(|e| {
            let t = time(e.time_s);
            if e.detail.is_empty() {
                format!("{} at {t} s", e.kind.as_str())
            } else {
                format!("{} ({}) at {t} s", e.kind.as_str(), e.detail)
            }
        })
        .collect();
    if !list_contacts {
        for kind in tether_app::output::mcap_writer::EVENT_KINDS {
            if !is_contact_event(kind) {
                continue;
            }
            let mut of_kind = events.iter().filter(|e| e.kind == kind && !of_bead(e));
            if let Some(first) = of_kind.next() {
                let n = 1 + of_kind.count();
                parts.push(format!(
                    "{n} {} (first at {} s)",
                    kind.as_str(),
                    time(first.time_s)
                ));
            }
        }
    }
    for kind in tether_app::output::mcap_writer::EVENT_KINDS {
        let n = events
            .iter()
            .filter(|e| e.kind == kind && of_bead(e))
            .count();
        if n > 0 {
            let what = match kind {
                EventName::BeadRelease => "bead releases".to_string(),
                EventName::GroundImpact => "bead ground impacts".to_string(),
                EventName::FaceImpact => "bead face impacts".to_string(),
                EventName::BeadAbsorbed => "beads absorbed".to_string(),
                other => format!("bead {} events", other.as_str()),
            };
            parts.push(format!("{n} {what}"));
        }
    }
    if parts.is_empty() {
        "events: none\n".to_string()
    } else {
        format!("events: {}\n", parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bead_events_are_counted() {
        let ev = |kind, detail: &str, t| Event {
            time_s: t,
            kind,
            detail: detail.into(),
        };
        let line = events_line(&[
            ev(EventName::Separation, "", 0.0),
            ev(EventName::BeadRelease, "bead 3", 0.1),
            ev(EventName::BeadRelease, "bead 2", 0.2),
            ev(EventName::GroundImpact, "lead", 40.0),
            ev(EventName::GroundImpact, "bead 1", 40.1),
        ]);
        assert_eq!(
            line,
            "events: separation at 0 s, ground-impact (lead) at 40 s, 2 bead releases, 1 bead ground impacts\n"
        );
    }

    #[test]
    fn bead_and_contact_events() {
        let ev = |kind, detail: &str, t| Event {
            time_s: t,
            kind,
            detail: detail.into(),
        };
        // Few contact events: listed; bead face impacts and absorptions counted.
        let line = events_line(&[
            ev(EventName::ContactMade, "contact 1", 0.5),
            ev(EventName::FaceImpact, "bead 2 on panel", 0.6),
            ev(EventName::FaceImpact, "follower on panel", 0.7),
            ev(EventName::ContactReleased, "contact 1", 0.8),
            ev(EventName::BeadAbsorbed, "bead 4", 0.9),
            ev(EventName::BeadAbsorbed, "bead 3", 1.0),
        ]);
        assert_eq!(
            line,
            "events: contact-made (contact 1) at 0.5 s, face-impact (follower on panel) at 0.7 s, \
             contact-released (contact 1) at 0.8 s, 1 bead face impacts, 2 beads absorbed\n"
        );
        // Many: counted by kind, with the first time; the others still listed.
        let mut many = vec![ev(EventName::Separation, "", 0.0)];
        for k in 0..5 {
            let t = 1.0 + k as f64;
            many.push(ev(EventName::ContactMade, "contact", t));
            many.push(ev(EventName::ContactReleased, "contact", t + 0.5));
        }
        many.push(ev(EventName::Severance, "element 2", 9.0));
        assert_eq!(
            events_line(&many),
            "events: separation at 0 s, severance (element 2) at 9 s, \
             5 contact-made (first at 1 s), 5 contact-released (first at 1.5 s)\n"
        );
    }

    #[test]
    fn out_dir_names() {
        assert_eq!(default_out_dir("nominal"), PathBuf::from("nominal"));
        assert_eq!(default_out_dir("a/b c"), PathBuf::from("a_b_c"));
        assert_eq!(default_out_dir(".."), PathBuf::from("run"));
        assert_eq!(default_out_dir(""), PathBuf::from("run"));
    }

    #[test]
    fn through_panel_warning_names_time_and_depth() {
        assert_eq!(through_panel_warning(&Summary::default()), None);
        let s = Summary {
            time_through_panel_s: 0.25,
            first_through_panel_time_s: Some(94.5),
            max_through_panel_depth_m: Some(0.0233),
            ..Default::default()
        };
        let w = through_panel_warning(&s).unwrap();
        assert!(w.contains("for 0.2500 s from 94.5000 s"), "{w}");
        assert!(w.contains("deepest 0.0233 m"), "{w}");
    }

    const SPACE_LABELS: [&str; 12] = [
        "contacts",
        "first contact time",
        "max contact force",
        "time in contact",
        "face impacts",
        "time through a panel",
        "first through a panel",
        "deepest through a panel",
        "severance time",
        "beads absorbed",
        "max wrap round an edge, rad",
        "entangled time",
    ];

    #[test]
    fn table_has_every_metric() {
        let text = summary_table(&Summary::default(), true, false).render();
        for label in [
            "snatch time",
            "max tension",
            "lead impact deviation",
            "rhs evaluations",
        ] {
            assert!(text.contains(label), "{label}");
        }
        assert!(text.contains("lbf"));
        // Without space features, none of their rows.
        for label in SPACE_LABELS {
            assert!(
                !text.lines().any(|l| l.starts_with(label)),
                "{label} in\n{text}"
            );
        }
        // A metric that did not occur is a bare dash.
        let line = text.lines().find(|l| l.starts_with("snatch time")).unwrap();
        assert!(line.ends_with('—') && !line.contains("— s"), "{line}");
    }

    #[test]
    fn space_rows() {
        let s = Summary {
            contacts: 2,
            first_contact_time_s: Some(0.5),
            max_contact_force_n: Some(12.5),
            time_in_contact_s: 1.25,
            face_impacts: 1,
            beads_absorbed: 3,
            ..Default::default()
        };
        let text = summary_table(&s, false, true).render();
        let line = |label: &str| {
            text.lines()
                .find(|l| l.starts_with(label) && l[label.len()..].starts_with("  "))
                .unwrap_or_else(|| panic!("{label} missing from\n{text}"))
                .split_whitespace()
                .skip(label.split_whitespace().count())
                .collect::<Vec<_>>()
                .join(" ")
        };
        assert_eq!(line("contacts"), "2");
        assert_eq!(line("first contact time"), "0.5 s");
        assert_eq!(line("max contact force"), "12.5 N");
        assert_eq!(line("time in contact"), "1.25 s");
        assert_eq!(line("face impacts"), "1");
        assert_eq!(line("time through a panel"), "0 s");
        assert_eq!(line("first through a panel"), "—");
        assert_eq!(line("deepest through a panel"), "—");
        assert_eq!(line("severance time"), "—");
        assert_eq!(line("beads absorbed"), "3");
        // The drop-only rows (ranges, impacts, steady state, snatch) are
        // left out of a space table; the others keep the drop table's order.
        let frost = summary_table(&s, false, false).render();
        let labels = |t: &str| -> Vec<String> {
            t.lines()
                .skip(2)
                .map(|l| l.split("  ").next().unwrap().to_string())
                .collect()
        };
        let with: Vec<String> = labels(&text)
            .into_iter()
            .filter(|l| !SPACE_LABELS.contains(&l.as_str()))
            .collect();
        let frost = labels(&frost);
        let mut rest = frost.iter();
        for l in &with {
            assert!(
                rest.any(|f| f == l),
                "{l} out of the drop table's order: {frost:?}"
            );
        }
        for gone in [
            "lead range",
            "untethered lead range",
            "time to steady state",
            "snatch load",
        ] {
            assert!(!with.iter().any(|l| l == gone), "{gone} in a space table");
        }
        assert!(with.iter().any(|l| l == "max tension"));
    }
}
