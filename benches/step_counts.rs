//! Step counts of the nominal case (Frost 1999, Table 2) beside the explicit
//! stability bound: `cargo bench --bench step_counts` (add `-- --quick` for
//! 10 and 25 beads only).
//!
//! For each deployment method (pop-out; all-out starting with one interior
//! element length of line out, L/(n−1)) and bead count (10, 25, 50, 100,
//! 200) it runs the 45 s case at the default tolerances and reports the
//! accepted and rejected steps and right-hand-side evaluations, beside
//!
//! ```text
//! N_min = ∫ |λ(t)| / r(θ(t)) dt
//! ```
//!
//! the fewest steps any method with Dormand–Prince's stability region could
//! take: at every instant the step h must keep `h λ` inside the region for
//! the chain's stiffest mode λ, i.e. `h <= r(θ) / |λ|` with `r(θ)` the
//! stability radius along that mode's direction `θ = arg λ`. `λ(t)` is the
//! damped eigenvalue of largest modulus of the axial chain (masses, element
//! stiffness `EA/l` and damping, slack elements removed, grounded nodes
//! fixed) rebuilt from the run's state sampled at 1 kHz (2 kHz for
//! all-out): bead count and exit length (pop-out) or line out (all-out),
//! which elements carry tension, which nodes are down. See
//! `tether_core::stability` for the stability polynomial and the eigenvalue
//! solver. For a constant chain the bound is simply `t_end |λ| / r(θ)`.
//!
//! Writes `target/step_counts.csv` and `target/step_counts.md`
//! (`step_counts_quick.*` with `--quick`).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;

use nalgebra::Complex;
use tether_core::config::{Damping, Deployment};
use tether_core::integrator::{Dopri5, OdeSystem, StepOutcome, Stepper};
use tether_core::model::{Params, TetherOde, ALL_OUT_LINE_FLOOR_FRACTION};
use tether_core::output::{Observer, RunInfo, Sample};
use tether_core::{RunOptions, Simulation, SystemConfig};

use tether_core::integrator::tableau::{StabilityPolynomial, DOPRI5};
use tether_core::stability::{radius_at, AxialChain};

type C64 = Complex<f64>;

/// Deployment methods compared.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Method {
    PopOut,
    AllOut,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::PopOut => "pop-out",
            Method::AllOut => "all-out",
        }
    }
}

/// The nominal configuration with `beads` beads and `method`; all-out
/// starts with one interior element length of line out (the thesis
/// suggests starting with some line out: with none the first elements are
/// arbitrarily stiff).
fn config(method: Method, beads: usize) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = beads;
    if method == Method::AllOut {
        c.deployment = Deployment::AllOut {
            initial_line_out_m: c.tether.length_m / beads as f64,
            direction: None,
        };
    }
    c
}

/// The axial vibration model of the system as one output sample shows it.
fn axial_chain(p: &Params, s: &Sample) -> AxialChain {
    let n = p.chain.elements;
    let c = &p.config;
    let l = c.tether.length_m;
    let ea = c.tether.axial_stiffness_n;
    let all_out = matches!(c.deployment, Deployment::AllOut { .. });
    let released = s.bead_position_m.iter().filter(|q| !q[0].is_nan()).count();
    let m = n - released;
    let line_out = s.line_out_m.clamp(0.0, l);
    let stiff_out = line_out.max(ALL_OUT_LINE_FLOOR_FRACTION * l);
    let bead_mass = if all_out {
        p.chain.bead_mass_kg * stiff_out / l
    } else {
        p.chain.bead_mass_kg
    };
    let lead_mass = c.lead.mass_kg
        + if all_out {
            c.tether.linear_density_kg_m * (l - line_out)
        } else {
            (n - 1 - released) as f64 * p.chain.bead_mass_kg
        };
    let down = |z: f64| c.environment.ground && z <= 0.0;
    let free = |mass: f64, z: f64| if down(z) { f64::INFINITY } else { mass };
    let damping = |k: f64, stiff_len: f64| match c.tether.damping {
        Damping::Ratio { ratio } => 2.0 * ratio * (k * bead_mass).sqrt(),
        Damping::Viscous { coefficient_n_s } => coefficient_n_s / stiff_len,
    };
    let mut chain = AxialChain::default();
    chain.mass.push(free(lead_mass, s.lead.position_m[2]));
    // Element (index in the full chain, stiffness length).
    let mut elements: Vec<(usize, f64)> = Vec::new();
    if all_out {
        for e in 0..n {
            elements.push((e, p.chain.rest_length_m[e] * stiff_out / l));
        }
    } else {
        let exit_rest = (line_out - p.chain.suffix_length_m[m]).max(0.0);
        elements.push((0, exit_rest.max(p.exit_min_length_m)));
        for e in m..n {
            elements.push((e, p.chain.rest_length_m[e]));
        }
    }
    let first_bead = if all_out { 1 } else { m };
    for j in first_bead..n {
        chain
            .mass
            .push(free(bead_mass, s.bead_position_m[j - 1][2]));
    }
    chain
        .mass
        .push(free(c.follower.mass_kg, s.follower.position_m[2]));
    for (idx, stiff_len) in elements {
        let taut = s.tension_n[idx] > 0.0;
        let k = ea / stiff_len;
        chain.k.push(if taut { k } else { 0.0 });
        chain.c.push(if taut { damping(k, stiff_len) } else { 0.0 });
    }
    assert_eq!(chain.k.len() + 1, chain.mass.len());
    chain
}

/// One sample's stiffest mode.
#[derive(Clone, Copy)]
struct Mode {
    lambda: C64,
    radius: f64,
}

impl Mode {
    /// Steps per second the stability region demands, `|λ| / r(θ)`.
    fn rate(&self) -> f64 {
        if self.lambda.norm() == 0.0 {
            0.0
        } else {
            self.lambda.norm() / self.radius
        }
    }
}

/// Integrates `|λ(t)| / r(θ(t))` over the run from its samples.
struct BoundObserver<'a> {
    p: &'a Params,
    stab: &'a StabilityPolynomial,
    cache: HashMap<(usize, i64, u64, u64), Mode>,
    last: Option<(f64, f64)>,
    /// ∫ |λ|/r dt.
    bound: f64,
    /// ∫ |λ| dt, ∫ ζ |λ| dt (for a mean frequency and damping).
    lambda_integral: f64,
    zeta_weighted: f64,
    /// Largest |λ| and its mode over the run.
    peak: Option<Mode>,
    t_end: f64,
}

impl BoundObserver<'_> {
    fn mode_of(&mut self, s: &Sample) -> Mode {
        let all_out = matches!(self.p.config.deployment, Deployment::AllOut { .. });
        let released = s.bead_position_m.iter().filter(|q| !q[0].is_nan()).count();
        // Cache key: what the chain depends on, the line out quantised to
        // 1e-4 of an interior element (pop-out's exit length) or 1e-4
        // relative (all-out, where everything scales with it).
        let q = if all_out {
            (s.line_out_m.max(1e-9).ln() * 1e4).round() as i64
        } else {
            (s.line_out_m / self.p.chain.interior_length_m * 1e4).round() as i64
        };
        let mut slack = 0u64;
        for (i, t) in s.tension_n.iter().enumerate() {
            if *t <= 0.0 {
                slack = slack.rotate_left(7) ^ (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            }
        }
        let mut down = 0u64;
        let zs = std::iter::once(s.lead.position_m[2])
            .chain(s.bead_position_m.iter().map(|b| b[2]))
            .chain(std::iter::once(s.follower.position_m[2]));
        for (i, z) in zs.enumerate() {
            if z <= 0.0 {
                down = down.rotate_left(5) ^ (i as u64 + 1).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
            }
        }
        let key = (released, q, slack, down);
        if let Some(m) = self.cache.get(&key) {
            return *m;
        }
        let lambda = axial_chain(self.p, s).highest_mode();
        let radius = if lambda.norm() == 0.0 {
            1.0
        } else {
            radius_at(self.stab, lambda.arg())
        };
        let m = Mode { lambda, radius };
        self.cache.insert(key, m);
        m
    }
}

impl Observer for BoundObserver<'_> {
    fn on_start(&mut self, info: &RunInfo) {
        self.t_end = info.end_time_s;
    }

    fn on_sample(&mut self, s: &Sample) {
        let m = self.mode_of(s);
        let (rate, lam) = (m.rate(), m.lambda.norm());
        if let Some((t0, r0)) = self.last {
            let dt = s.time_s - t0;
            self.bound += 0.5 * (r0 + rate) * dt;
            self.lambda_integral += lam * dt;
            self.zeta_weighted += -m.lambda.re * dt;
        }
        if self.peak.is_none_or(|p| lam > p.lambda.norm()) {
            self.peak = Some(m);
        }
        self.last = Some((s.time_s, rate));
    }
}

/// One row of the table.
struct Row {
    method: Method,
    beads: usize,
    end_time_s: f64,
    accepted: u64,
    rejected: u64,
    rhs_evals: u64,
    mean_lambda: f64,
    mean_zeta: f64,
    peak_lambda: f64,
    peak_zeta: f64,
    peak_radius: f64,
    bound: f64,
}

fn measure(method: Method, beads: usize, stab: &StabilityPolynomial) -> Row {
    let cfg = config(method, beads);
    let sim = Simulation::new(&cfg).expect("valid configuration");
    let summary = sim.run_summary().expect("nominal run");
    let mut obs = BoundObserver {
        p: sim.params(),
        stab,
        cache: HashMap::new(),
        last: None,
        bound: 0.0,
        lambda_integral: 0.0,
        zeta_weighted: 0.0,
        peak: None,
        t_end: 0.0,
    };
    let rate = if method == Method::AllOut {
        2000.0
    } else {
        1000.0
    };
    let opts = RunOptions {
        output_rate_hz: Some(rate),
        reference_lead: false,
    };
    let sampled = sim.run(&opts, &mut obs).expect("sampled run");
    // Sampling reads the dense output only: the steps are the same.
    assert_eq!(
        (sampled.steps_accepted, sampled.steps_rejected),
        (summary.steps_accepted, summary.steps_rejected)
    );
    let t = summary.end_time_s;
    let peak = obs.peak.expect("samples");
    Row {
        method,
        beads,
        end_time_s: t,
        accepted: summary.steps_accepted,
        rejected: summary.steps_rejected,
        rhs_evals: summary.rhs_evals,
        mean_lambda: obs.lambda_integral / t,
        mean_zeta: obs.zeta_weighted / obs.lambda_integral,
        peak_lambda: peak.lambda.norm(),
        peak_zeta: -peak.lambda.re / peak.lambda.norm(),
        peak_radius: peak.radius,
        bound: obs.bound,
    }
}

/// Checks of the two halves of the bound, printed before the table.
fn self_checks(stab: &StabilityPolynomial) -> String {
    let mut out = String::new();
    let c = stab.coefficients();
    let _ = writeln!(
        out,
        "DOPRI5 stability polynomial (5th-order weights): R(z) = 1 + z + z^2/{:.0} + z^3/{:.0} + z^4/{:.0} + z^5/{:.0} + z^6/{:.0}",
        1.0 / c[2],
        1.0 / c[3],
        1.0 / c[4],
        1.0 / c[5],
        1.0 / c[6]
    );
    let _ = write!(out, "stability radius r(theta):");
    for (deg, zeta) in [
        (180.0, 1.0),
        (126.87, 0.6),
        (120.0, 0.5),
        (107.46, 0.3),
        (95.74, 0.1),
    ] {
        let r = radius_at(stab, f64::to_radians(deg));
        let _ = write!(out, "  {deg:.1}° (ζ {zeta}) {r:.4};");
    }
    let _ = writeln!(out);

    // The eigenvalue solver against a dense eigen-decomposition, on the
    // nominal 25-bead chain fully out and mid pop-out with a short exit.
    let cfg = config(Method::PopOut, 25);
    let p = Params::new(&cfg).unwrap();
    let ea = cfg.tether.axial_stiffness_n;
    let mb = p.chain.bead_mass_kg;
    let ratio = 0.3;
    let chain_of = |exit_len: f64, beads_out: usize| {
        let mut ch = AxialChain::default();
        ch.mass.push(cfg.lead.mass_kg);
        let mut push = |k: f64| {
            ch.k.push(k);
            ch.c.push(2.0 * ratio * (k * mb).sqrt());
        };
        push(ea / exit_len);
        for e in (p.chain.elements - beads_out)..p.chain.elements {
            push(ea / p.chain.rest_length_m[e]);
        }
        for _ in 0..beads_out {
            ch.mass.push(mb);
        }
        ch.mass.push(cfg.follower.mass_kg);
        ch
    };
    for (label, ch) in [
        (
            "25 beads, fully out",
            chain_of(p.chain.rest_length_m[0], 24),
        ),
        (
            "12 beads out, exit 0.25 l",
            chain_of(p.exit_min_length_m, 12),
        ),
        (
            "12 beads out, exit 1.25 l",
            chain_of(1.25 * p.chain.interior_length_m, 12),
        ),
    ] {
        let top = ch.highest_mode();
        let all = ch.dense_eigenvalues();
        let dense_top = all
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap();
        // Rigid-body modes (λ = 0 up to round-off) have no stability limit.
        let binding = all
            .iter()
            .filter(|z| z.norm() > 1e-6 * dense_top.norm())
            .map(|z| z.norm() / radius_at(stab, z.arg().abs()))
            .fold(0.0, f64::max);
        let _ = writeln!(
            out,
            "check {label}: highest mode |λ| {:.1} 1/s, ζ {:.4} (dense: {:.1}, ζ {:.4}; rel. diff {:.1e}); \
             max over all modes of |λ|/r {:.1} vs top mode {:.1}",
            top.norm(),
            -top.re / top.norm(),
            dense_top.norm(),
            -dense_top.re / dense_top.norm(),
            (top.norm() - dense_top.norm()).abs() / dense_top.norm(),
            binding,
            top.norm() / radius_at(stab, top.arg())
        );
    }

    // The axial model against the eigenvalues of the full model's Jacobian
    // (finite differences of the right-hand side) at a taut, towed state.
    let mut cfg = config(Method::PopOut, 10);
    cfg.deployment = Deployment::FullyDeployed { direction: None };
    let p = Params::new(&cfg).unwrap();
    let mut ode = TetherOde::new(&p);
    let y0 = tether_core::deployment::initial_state(&p).unwrap();
    let method = Dopri5::new(1e-8, 1e-8).unwrap();
    let mut st = Stepper::new(&method, &mut ode, 0.0, &y0, 1.0).unwrap();
    while st.step(&mut ode).unwrap() != StepOutcome::Finished {}
    let y = st.y().to_vec();
    let dim = y.len();
    let mut f0 = vec![0.0; dim];
    ode.rhs(1.0, &y, &mut f0);
    let tensions = ode.tensions().to_vec();
    let mut jac = nalgebra::DMatrix::<f64>::zeros(dim, dim);
    let (mut fp, mut fm) = (vec![0.0; dim], vec![0.0; dim]);
    for j in 0..dim {
        let h = 1e-7 * y[j].abs().max(1.0);
        let mut yp = y.clone();
        yp[j] += h;
        ode.rhs(1.0, &yp, &mut fp);
        yp[j] = y[j] - h;
        ode.rhs(1.0, &yp, &mut fm);
        for i in 0..dim {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let jac_top = jac
        .complex_eigenvalues()
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap();
    let sample = Sample {
        time_s: 1.0,
        line_out_m: cfg.tether.length_m,
        tension_n: tensions,
        bead_position_m: (1..p.chain.elements)
            .map(|j| [y[6 * j], y[6 * j + 1], y[6 * j + 2]])
            .collect(),
        lead: tether_core::output::BodyState {
            position_m: [y[0], y[1], y[2]],
            ..Default::default()
        },
        follower: tether_core::output::BodyState {
            position_m: {
                let n = p.chain.elements;
                [y[6 * n], y[6 * n + 1], y[6 * n + 2]]
            },
            ..Default::default()
        },
        ..Default::default()
    };
    // A fully deployed chain: the exit element is element 0 at its rest length.
    let ax_top = axial_chain_fully_deployed(&p, &sample).highest_mode();
    let _ = writeln!(
        out,
        "check full-model Jacobian (10 beads, towed 1 s, taut): |λ| {:.1} 1/s, ζ {:.4}; axial chain {:.1} 1/s, ζ {:.4} (rel. diff {:.1e})",
        jac_top.norm(),
        -jac_top.re / jac_top.norm(),
        ax_top.norm(),
        -ax_top.re / ax_top.norm(),
        (ax_top.norm() - jac_top.norm()).abs() / jac_top.norm()
    );
    out
}

/// The axial chain of a fully deployed line (every element at its rest
/// length) from a sample.
fn axial_chain_fully_deployed(p: &Params, s: &Sample) -> AxialChain {
    let c = &p.config;
    let n = p.chain.elements;
    let mut ch = AxialChain::default();
    ch.mass.push(c.lead.mass_kg);
    for _ in 1..n {
        ch.mass.push(p.chain.bead_mass_kg);
    }
    ch.mass.push(c.follower.mass_kg);
    for e in 0..n {
        let taut = s.tension_n[e] > 0.0;
        ch.k.push(if taut { p.element_k[e] } else { 0.0 });
        ch.c.push(if taut { p.element_c[e] } else { 0.0 });
    }
    ch
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let stab = DOPRI5.stability_polynomial();
    let checks = self_checks(&stab);
    print!("{checks}");
    let beads: &[usize] = if quick {
        &[10, 25]
    } else {
        &[10, 25, 50, 100, 200]
    };
    let mut rows = Vec::new();
    for method in [Method::PopOut, Method::AllOut] {
        for &b in beads {
            let t0 = std::time::Instant::now();
            let r = measure(method, b, &stab);
            eprintln!(
                "{} {} beads: {} accepted, {} rejected, bound {:.0} ({:.1} s)",
                method.name(),
                b,
                r.accepted,
                r.rejected,
                r.bound,
                t0.elapsed().as_secs_f64()
            );
            rows.push(r);
        }
    }
    let mut csv = String::from(
        "method,beads,end_time_s,accepted,rejected,rhs_evals,mean_lambda_per_s,mean_modal_damping,peak_lambda_per_s,peak_modal_damping,peak_radius,bound_steps,accepted_over_bound,attempts_over_bound\n",
    );
    let mut md = String::new();
    let _ = writeln!(
        md,
        "| method | beads | t_end (s) | accepted | rejected | RHS evals | mean \\|λ\\| (1/s) | mean ζ_mode | peak \\|λ\\| (1/s), ζ, r(θ) | bound N_min | accepted / N_min | (acc.+rej.) / N_min |"
    );
    let _ = writeln!(
        md,
        "|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|"
    );
    for r in &rows {
        let acc_ratio = r.accepted as f64 / r.bound;
        let att_ratio = (r.accepted + r.rejected) as f64 / r.bound;
        let _ = writeln!(
            csv,
            "{},{},{:.4},{},{},{},{:.2},{:.4},{:.2},{:.4},{:.4},{:.1},{:.4},{:.4}",
            r.method.name(),
            r.beads,
            r.end_time_s,
            r.accepted,
            r.rejected,
            r.rhs_evals,
            r.mean_lambda,
            r.mean_zeta,
            r.peak_lambda,
            r.peak_zeta,
            r.peak_radius,
            r.bound,
            acc_ratio,
            att_ratio
        );
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {} | {} | {} | {:.0} | {:.3} | {:.0}, {:.3}, {:.3} | {:.0} | {:.2} | {:.2} |",
            r.method.name(),
            r.beads,
            r.end_time_s,
            r.accepted,
            r.rejected,
            r.rhs_evals,
            r.mean_lambda,
            r.mean_zeta,
            r.peak_lambda,
            r.peak_zeta,
            r.peak_radius,
            r.bound,
            acc_ratio,
            att_ratio
        );
    }
    println!();
    print!("{md}");
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    std::fs::create_dir_all(&target).expect("target directory");
    let write = |name: &str, text: &str| {
        let path = target.join(name);
        let mut f = std::fs::File::create(&path).expect("create output");
        f.write_all(text.as_bytes()).expect("write output");
        println!("wrote {}", path.display());
    };
    // The quick run must not overwrite the full table.
    let stem = if quick {
        "step_counts_quick"
    } else {
        "step_counts"
    };
    write(&format!("{stem}.csv"), &csv);
    write(&format!("{stem}.md"), &format!("{checks}\n{md}"));
}
