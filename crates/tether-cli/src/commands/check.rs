//! `tether check SCENARIO [--set KEY=VALUE]... [--json]`
//!
//! Validates a scenario without running it (exit 0 if valid, 2 with the
//! error otherwise) and prints quantities derived from it that decide how
//! hard it is to integrate:
//!
//! - the discretisation: elements n = beads + 1, bead mass
//!   `m_b = m_l L / (n−1)`, interior element length `l = L/(n−1)` and end
//!   element length `l/2`;
//! - the interior element stiffness `k = EA/l` and the longitudinal wave
//!   speed `c = sqrt(EA/m_l)`;
//! - the highest natural frequency of the bead chain, `ω_max ≈ 2 sqrt(k/m_b)`
//!   (the top of the spectrum of an evenly spaced spring–mass chain), and
//!   the damping ratio of that mode, `ζ_top = c_e ω_max / (2k)` with `c_e`
//!   the element damping (`2ζ` for a damping ratio ζ);
//! - the explicit stability step `h ≈ R / ω_max`. R is the distance from the
//!   origin to the boundary of DOPRI5's stability region along the
//!   direction of the top mode's eigenvalue `ω(−ζ_top ± i sqrt(1−ζ_top²))`,
//!   computed from DOPRI5's stability polynomial
//!   `1 + z + z²/2 + z³/6 + z⁴/24 + z⁵/120 + z⁶/600` (from the engine's
//!   tableau, `tether_core::integrator::tableau::DOPRI5`). It is ≈ 3.3 for the
//!   damped modes of a Voigt line (3.31 on the negative real axis, 3.2–3.4
//!   for ζ between 0.3 and 1), but only ≈ 1.0 on the imaginary axis, i.e. for
//!   an undamped line;
//! - for pop-out, the shortest exit element `l_min` (its stiffness
//!   `EA/l_min` and the frequency `sqrt((EA/l_min + k)/m_b)` of the bead
//!   next to it, with its own stability step);
//! - for all-out, the chain frequency and stability step at the initial
//!   line out s0 (lengths and masses scale with s, so ω grows as L/s0);
//! - the estimated number of steps, DOPRI5's stability bound
//!   `∫ |λ(t)| / r(θ(t)) dt` over the run, λ the stiffest eigenvalue of the
//!   axial chain (the exact damped eigenvalue, with the end elements and the
//!   bodies, not the formula above) as the line comes out
//!   ([`tether_core::stability::estimate_steps`], shared with the
//!   `step_counts` benchmark): a run takes about that many accepted steps
//!   (within a factor of two in the tests), more where accuracy asks for
//!   shorter ones (several times more for all-out with many beads from
//!   little line out). All-out from little line out is much stiffer at the
//!   start (λ grows as L/s), which the estimate follows with a free-flight
//!   model of the line out;
//!   The bound is DOPRI5's: a run with `simulation.integrator = "auto"`
//!   (the default) or `"rosenbrock"` takes the stiff phases with the
//!   L-stable method and is not held to it (nor warned about it).
//! - `simulation.max_steps`: when the estimate exceeds it the scenario is
//!   "valid, but" the run would stop early, and `check` says so (and warns
//!   on standard error).

use serde::Serialize;
use tether_core::chain::Chain;
use tether_core::config::{Damping, Deployment, SystemConfig};
use tether_core::integrator::tableau::DOPRI5;
use tether_core::stability::estimate_steps;
use tether_core::ConfigError;

use super::{format_number, load_scenario, shows_us, simulation_of, Dim, QuantityTable};
use crate::exit::CliError;

/// Distance from the origin to the boundary of DOPRI5's stability region
/// along the eigenvalue direction of a mode with damping ratio `zeta`
/// (0 = the imaginary axis; >= 1 = the negative real axis), from the
/// engine's tableau.
pub fn dopri5_stability_radius(zeta: f64) -> f64 {
    DOPRI5.stability_polynomial().radius_for_damping_ratio(zeta)
}

/// Stability step of a mode of natural frequency `omega` (rad/s) and damping
/// ratio `zeta`: overdamped modes (`zeta > 1`) use their fastest real
/// eigenvalue `ω (ζ + sqrt(ζ² − 1))`.
fn stable_step(omega: f64, zeta: f64) -> (f64, f64) {
    let r = dopri5_stability_radius(zeta);
    let magnitude = if zeta > 1.0 {
        omega * (zeta + (zeta * zeta - 1.0).sqrt())
    } else {
        omega
    };
    (r, r / magnitude)
}

/// Quantities derived from a valid scenario (SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Derived {
    /// Number of elements n.
    pub elements: usize,
    /// Number of beads n − 1.
    pub beads: usize,
    /// Bead mass m_l L/(n−1), kg.
    pub bead_mass_kg: f64,
    /// Interior element length L/(n−1), m.
    pub interior_element_length_m: f64,
    /// End element length, m (half the interior length).
    pub end_element_length_m: f64,
    /// Interior element stiffness EA/l, N/m.
    pub element_stiffness_n_m: f64,
    /// End element stiffness, N/m.
    pub end_element_stiffness_n_m: f64,
    /// Longitudinal wave speed sqrt(EA/m_l), m/s.
    pub wave_speed_m_s: f64,
    /// Highest natural frequency of the chain 2 sqrt(k/m_b), rad/s.
    pub omega_max_rad_s: f64,
    /// Damping ratio of that mode.
    pub top_mode_damping_ratio: f64,
    /// DOPRI5 stability radius along that mode's eigenvalue direction.
    pub stability_radius: f64,
    /// Stability step of the chain R/ω_max, s.
    pub stable_step_s: f64,
    /// Pop-out: shortest exit element, m.
    pub exit_min_length_m: Option<f64>,
    /// Pop-out: stiffness of the shortest exit element EA/l_min, N/m.
    pub exit_max_stiffness_n_m: Option<f64>,
    /// Pop-out: frequency of the bead next to the shortest exit element, rad/s.
    pub exit_omega_rad_s: Option<f64>,
    /// Pop-out: its stability step, s.
    pub exit_stable_step_s: Option<f64>,
    /// All-out: frequency of the chain at the initial line out s0, where
    /// lengths and masses scale with s (ω grows as L/s), rad/s.
    pub all_out_start_omega_rad_s: Option<f64>,
    /// All-out: its stability step, s.
    pub all_out_start_stable_step_s: Option<f64>,
    /// Modulus of the axial chain's stiffest (damped) eigenvalue at full
    /// deployment (pop-out: exit element at its shortest), rad/s.
    pub stiffest_mode_rad_s: f64,
    /// All-out: when the bodies flying free are a tether length apart (the
    /// end of the stiff start in the estimate), s.
    pub all_out_line_out_time_s: Option<f64>,
    /// Simulated end time, s.
    pub end_time_s: f64,
    /// Estimated accepted steps: DOPRI5's stability bound over the run
    /// ([`tether_core::stability::estimate_steps`]).
    pub expected_steps: f64,
    /// The run's step limit, `simulation.max_steps`.
    pub max_steps: u64,
    /// Whether the estimate is within `simulation.max_steps`.
    pub within_max_steps: bool,
    /// The run's integrator (`simulation.integrator`).
    pub integrator: tether_core::integrator::MethodKind,
    /// Whether `expected_steps` binds the run: only under DOPRI5. Under
    /// `"auto"` or `"rosenbrock"` the stiff phases go to the L-stable
    /// Rosenbrock-W method, whose steps accuracy sets, and the bound is an
    /// upper estimate ([`W_METHOD_STEP_RATIOS`]).
    pub stability_bound_binds: bool,
}

/// The accepted steps of `simulation.integrator = "auto"` as a fraction of
/// DOPRI5's stability bound in shipped scenarios at the default
/// tolerances (docs/benchmarks.md, "`tether check` under auto"): the
/// nominal drop 23,901 / 42,054 = 0.57, the steady tow
/// (`scenarios/bench/tow.toml`) 8,220 / 77,072 = 0.11; `tether check`
/// prints the range under auto and rosenbrock.
pub const W_METHOD_STEP_RATIOS: (f64, f64) = (0.1, 0.6);

/// Computes the derived quantities of a configuration (an invalid one is
/// the error).
pub fn derive(c: &SystemConfig) -> Result<Derived, ConfigError> {
    let estimate = estimate_steps(c)?;
    let t = &c.tether;
    let chain = Chain::new(t.length_m, t.linear_density_kg_m, t.beads);
    let l = chain.interior_length_m;
    let mb = chain.bead_mass_kg;
    let ea = t.axial_stiffness_n;
    let k = ea / l;
    let omega = 2.0 * (k / mb).sqrt();
    // Element damping coefficient as a function of element stiffness.
    let damping_of = |ki: f64, li: f64| match t.damping {
        Damping::Ratio { ratio } => 2.0 * ratio * (ki * mb).sqrt(),
        Damping::Viscous { coefficient_n_s } => coefficient_n_s / li,
    };
    let zeta_top = damping_of(k, l) * omega / (2.0 * k);
    let (r, h) = stable_step(omega, zeta_top);
    let mut d = Derived {
        elements: chain.elements,
        beads: chain.elements - 1,
        bead_mass_kg: mb,
        interior_element_length_m: l,
        end_element_length_m: chain.rest_length_m[0],
        element_stiffness_n_m: k,
        end_element_stiffness_n_m: ea / chain.rest_length_m[0],
        wave_speed_m_s: (ea / t.linear_density_kg_m).sqrt(),
        omega_max_rad_s: omega,
        top_mode_damping_ratio: zeta_top,
        stability_radius: r,
        stable_step_s: h,
        exit_min_length_m: None,
        exit_max_stiffness_n_m: None,
        exit_omega_rad_s: None,
        exit_stable_step_s: None,
        all_out_start_omega_rad_s: None,
        all_out_start_stable_step_s: None,
        stiffest_mode_rad_s: estimate.full_lambda_rad_s,
        all_out_line_out_time_s: estimate.line_out_time_s,
        end_time_s: c.solver.end_time_s,
        expected_steps: estimate.steps,
        max_steps: c.solver.max_steps,
        // The bound is DOPRI5's: with the stiff method in the run
        // (simulation.integrator = "auto" or "rosenbrock") the run is not
        // held to it.
        within_max_steps: c.solver.method != tether_core::integrator::MethodKind::Dopri5
            || estimate.steps <= c.solver.max_steps as f64,
        integrator: c.solver.method,
        stability_bound_binds: c.solver.method == tether_core::integrator::MethodKind::Dopri5,
    };
    if matches!(c.deployment, Deployment::PopOut) {
        let lmin = c.solver.exit_min_length_fraction * l;
        let ke = ea / lmin;
        let w = ((ke + k) / mb).sqrt();
        let zeta = (damping_of(ke, lmin) + damping_of(k, l)) / (2.0 * mb * w);
        let (_, he) = stable_step(w, zeta);
        d.exit_min_length_m = Some(lmin);
        d.exit_max_stiffness_n_m = Some(ke);
        d.exit_omega_rad_s = Some(w);
        d.exit_stable_step_s = Some(he);
    }
    if let Deployment::AllOut {
        initial_line_out_m, ..
    } = c.deployment
    {
        // Element lengths and bead masses scale with s / L, so k/m_b scales
        // with (L/s)^2 and the damping ratio stays that of full deployment.
        let s0 =
            initial_line_out_m.max(tether_core::model::ALL_OUT_LINE_FLOOR_FRACTION * t.length_m);
        let w = omega * t.length_m / s0;
        let h0 = h * s0 / t.length_m;
        d.all_out_start_omega_rad_s = Some(w);
        d.all_out_start_stable_step_s = Some(h0);
    }
    Ok(d)
}

/// The warning of a scenario whose estimated steps exceed
/// `simulation.max_steps` (`None` when within).
pub fn max_steps_warning(d: &Derived) -> Option<String> {
    (!d.within_max_steps).then(|| {
        format!(
            "the run is estimated to need about {} steps (DOPRI5's stability bound), more than \
             simulation.max_steps = {}: it would stop early; raise simulation.max_steps{}",
            format_number(Some(d.expected_steps.ceil()), Dim::Count),
            d.max_steps,
            if d.all_out_start_omega_rad_s.is_some() {
                " or start with more line out (deployment.initial_line_out)"
            } else {
                " or use fewer beads"
            }
        )
    })
}

/// The table of the derived quantities.
pub fn derived_table(d: &Derived, us: bool) -> QuantityTable {
    let mut t = QuantityTable::new(us);
    t.row("elements", Some(d.elements as f64), Dim::Count)
        .row("beads", Some(d.beads as f64), Dim::Count)
        .row("bead mass", Some(d.bead_mass_kg), Dim::Mass)
        .row(
            "interior element length",
            Some(d.interior_element_length_m),
            Dim::Length,
        )
        .row(
            "end element length",
            Some(d.end_element_length_m),
            Dim::Length,
        )
        .row(
            "element stiffness EA/l",
            Some(d.element_stiffness_n_m),
            Dim::Stiffness,
        )
        .row(
            "end element stiffness",
            Some(d.end_element_stiffness_n_m),
            Dim::Stiffness,
        )
        .row(
            "wave speed sqrt(EA/m_l)",
            Some(d.wave_speed_m_s),
            Dim::Speed,
        )
        .row(
            "omega_max 2 sqrt(k/m_b)",
            Some(d.omega_max_rad_s),
            Dim::AngularRate,
        )
        .row(
            "top mode damping ratio",
            Some(d.top_mode_damping_ratio),
            Dim::None,
        )
        .row(
            "DOPRI5 stability radius R",
            Some(d.stability_radius),
            Dim::None,
        )
        .row("stable step R/omega_max", Some(d.stable_step_s), Dim::Time);
    if d.exit_min_length_m.is_some() {
        t.row("exit min length", d.exit_min_length_m, Dim::Length)
            .row(
                "exit max stiffness EA/l_min",
                d.exit_max_stiffness_n_m,
                Dim::Stiffness,
            )
            .row("exit bead frequency", d.exit_omega_rad_s, Dim::AngularRate)
            .row("exit stable step", d.exit_stable_step_s, Dim::Time);
    }
    if d.all_out_start_omega_rad_s.is_some() {
        t.row(
            "all-out initial omega",
            d.all_out_start_omega_rad_s,
            Dim::AngularRate,
        )
        .row(
            "all-out initial stable step",
            d.all_out_start_stable_step_s,
            Dim::Time,
        );
    }
    if d.all_out_line_out_time_s.is_some() {
        t.row(
            "all-out line out by (free flight)",
            d.all_out_line_out_time_s,
            Dim::Time,
        );
    }
    t.row(
        "stiffest mode |lambda| (axial chain)",
        Some(d.stiffest_mode_rad_s),
        Dim::AngularRate,
    )
    .row("end time", Some(d.end_time_s), Dim::Time)
    .row(
        if d.stability_bound_binds {
            "DOPRI5 steps at its stability bound"
        } else {
            "DOPRI5 steps at its stability bound*"
        },
        Some(d.expected_steps.ceil()),
        Dim::Count,
    );
    if !d.stability_bound_binds {
        let (lo, hi) = W_METHOD_STEP_RATIOS;
        t.row(
            "steps expected (W-method), from",
            Some((lo * d.expected_steps).ceil()),
            Dim::Count,
        )
        .row(
            "steps expected (W-method), to",
            Some((hi * d.expected_steps).ceil()),
            Dim::Count,
        );
    }
    t.row("simulation.max_steps", Some(d.max_steps as f64), Dim::Count);
    t
}

/// The footnote of the step rows under `"auto"` / `"rosenbrock"`.
fn w_method_note(d: &Derived) -> Option<String> {
    (!d.stability_bound_binds).then(|| {
        let (lo, hi) = W_METHOD_STEP_RATIOS;
        format!(
            "*simulation.integrator = \"{}\": the stiff phases (the taut tow, all-out's start) \
             go to the L-stable Rosenbrock-W method, which is not held to DOPRI5's bound; its \
             steps are set by accuracy, so the run takes fewer steps than the bound: {lo}-{hi} \
             times it in the shipped scenarios at the default tolerances (a ROS34PW2 step \
             costs about 3 DOPRI5 attempts at 100 beads; docs/benchmarks.md).\n",
            d.integrator.as_str()
        )
    })
}

/// Arguments of `tether check`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: super::ScenarioArgs,
    /// Print the derived quantities as JSON (SI units).
    #[arg(long)]
    pub json: bool,
}

/// Runs `tether check`.
pub fn check(args: &CheckArgs) -> Result<(), CliError> {
    let scenario = load_scenario(&args.scenario)?;
    simulation_of(&scenario)?;
    let d = derive(scenario.config())?;
    let equilibrium = equilibrium_report(&scenario);
    let warning = max_steps_warning(&d);
    if let Some(w) = &warning {
        super::print_err(&format!("warning: {w}"));
    }
    if let Some(w) = output_size_warning(&scenario) {
        super::print_err(&w);
    }
    if args.json {
        let mut v =
            serde_json::to_value(&d).map_err(|e| CliError::output("standard output", e.into()))?;
        v["scenario_name"] = scenario.name().into();
        v["valid"] = true.into();
        v["warnings"] = warning.iter().cloned().collect::<Vec<_>>().into();
        if let Some(r) = &equilibrium {
            v["equilibrium"] = serde_json::to_value(r).unwrap_or_default();
        }
        super::print_out(format!(
            "{}\n",
            serde_json::to_string_pretty(&v).unwrap_or_default()
        ))?;
    } else {
        let mut text = format!(
            "{}: valid{} ({} units)\n\n",
            args.scenario.scenario.display(),
            warning
                .as_ref()
                .map_or(String::new(), |w| format!(", but {w}")),
            scenario.units().as_str()
        );
        text.push_str(&derived_table(&d, shows_us(scenario.units())).render());
        text.push_str(
            "\nR: DOPRI5 stability radius along the top mode's eigenvalue direction \
             (3.31 on the negative real axis, about 1.0 on the imaginary axis).\n",
        );
        if let Some(note) = w_method_note(&d) {
            text.push_str(&note);
        }
        text.push_str(&output_size_line(&scenario));
        if let Some(r) = &equilibrium {
            text.push_str(&format!(
                "initial shape: the static equilibrium (deployment.initial_shape), found in {} \
                 Newton iterations ({} evaluations): last correction {:.3e} m, largest \
                 residual force {:.3e} N ({:.2e} of the forces on its node), largest tension \
                 {:.6} N, every node at {:?} m/s\n",
                r.iterations,
                r.rhs_evaluations,
                r.correction_m,
                r.residual_n,
                r.relative_residual,
                r.max_tension_n,
                r.velocity_m_s
            ));
        }
        super::print_out(text)?;
    }
    Ok(())
}

/// The report of the equilibrium solve of a scenario that starts from its
/// static equilibrium (`None` for a straight start; the solve already
/// succeeded in [`simulation_of`]).
fn equilibrium_report(
    s: &tether_app::scenario::Scenario,
) -> Option<tether_core::equilibrium::EquilibriumReport> {
    let p = tether_core::model::Params::new(s.config()).ok()?;
    tether_core::deployment::equilibrium_start(&p)
        .ok()
        .flatten()
        .map(|e| e.report)
}

/// Outputs larger than this get a warning from `tether check`: 1 GiB.
pub const LARGE_OUTPUT_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// The size of a run's outputs (about): samples × bytes per sample
/// ([`tether_app::scenario::sample_bytes`]).
fn output_bytes(s: &tether_app::scenario::Scenario) -> (f64, f64) {
    let n = tether_app::scenario::sample_count(s.config().solver.end_time_s, s.output_rate_hz());
    (
        n,
        n * tether_app::scenario::sample_bytes(s.config().tether.beads),
    )
}

/// The line of `tether check` on the outputs' size.
fn output_size_line(s: &tether_app::scenario::Scenario) -> String {
    let (n, bytes) = output_bytes(s);
    format!(
        "outputs: {n} samples at {} Hz, up to about {} (timeseries.csv and run.mcap on disk, \
         or the memory of a Python run)\n",
        s.output_rate_hz(),
        tether_app::input::format_bytes(bytes as u64)
    )
}

/// A warning when the outputs would be over [`LARGE_OUTPUT_BYTES`].
fn output_size_warning(s: &tether_app::scenario::Scenario) -> Option<String> {
    let (n, bytes) = output_bytes(s);
    (bytes > LARGE_OUTPUT_BYTES).then(|| {
        format!(
            "warning: the outputs will be large: {n} samples, about {} (lower \
             simulation.output_rate to write less)",
            tether_app::input::format_bytes(bytes as u64)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stability_radii() {
        // Negative real axis: the classical 3.3066 of DOPRI5.
        assert!((dopri5_stability_radius(1.0) - 3.3066).abs() < 1e-3);
        // Imaginary axis: just under 1.
        let r0 = dopri5_stability_radius(0.0);
        assert!((0.99..1.0).contains(&r0), "{r0}");
        let r = dopri5_stability_radius(0.6);
        assert!((3.3..3.45).contains(&r), "{r}");
    }

    #[test]
    fn nominal_quantities() {
        let c = SystemConfig::frost1999_nominal();
        let d = derive(&c).unwrap();
        assert_eq!(d.elements, 101);
        let l = c.tether.length_m / 100.0;
        assert!((d.interior_element_length_m - l).abs() < 1e-12);
        assert!((d.end_element_length_m - l / 2.0).abs() < 1e-12);
        let c_wave = (c.tether.axial_stiffness_n / c.tether.linear_density_kg_m).sqrt();
        assert!((d.wave_speed_m_s - c_wave).abs() < 1e-9);
        // Damping ratio 0.3 per element: the top mode has 0.6.
        assert!((d.top_mode_damping_ratio - 0.6).abs() < 1e-12);
        assert!(d.exit_stable_step_s.unwrap() < d.stable_step_s);
        assert!(d.expected_steps > 0.0 && d.within_max_steps);
        assert!(max_steps_warning(&d).is_none());
    }
}
