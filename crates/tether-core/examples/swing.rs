//! An elastic line hanging from a fixed point with a mass at its end,
//! released from horizontal so that it swings: the case
//! `scripts/bench/moordyn_compare.py` runs in both MoorDyn and tether.
//! Prints one JSON object: the end mass's trajectory and the anchor
//! element's tension at the output rate, the peak tensions, the work
//! counters and the wall time.
//!
//! ```text
//! cargo run --release -p tether-core --example swing -- [KEY=VALUE ...]
//! ```
//!
//! Keys (SI units, defaults in brackets): `length` [10] m, `mass_per_length`
//! [0.1] kg/m, `diameter` [0.01] m, `ea` [1e5] N, `ba` [30] N·s (internal
//! damping: MoorDyn's BA, our `Damping::Viscous`, `c = BA / l` per element),
//! `end_mass` [5] kg, `gravity` [9.80665] m/s², `density` [0] kg/m³ (air;
//! 0 is vacuum), `cd_normal` [1.2] and `cd_axial` [0.008] (the line's
//! drag coefficients when `density` > 0), `beads` [19], `t_end` [3] s,
//! `rtol` [1e-6], `atol` [1e-6], `rate` [100] Hz (output samples),
//! `repeat` [5] (timed runs without output; the median is reported).
//!
//! The model: the anchor is the lead body, held fixed at the origin; the
//! end mass is the follower; the line starts straight along +x,
//! unstretched and at rest (`Deployment::FullyDeployed`), no reel, no
//! ground. Tether elements are tension-only Voigt elements with
//! `k = EA/l` and `c = BA/l`: MoorDyn's segment stiffness and internal
//! damping (MoorDyn's damping also acts in compression and when slack;
//! the two agree while the line is taut). Beads carry `m_l L/(n−1)` each,
//! the end elements are half length (Frost 1999, eqs. 11–12); MoorDyn's
//! segments are all `L/N` with half masses at the ends, so the two are
//! different discretisations of the same line.

use std::process::ExitCode;
use std::time::Instant;

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Damping, Deployment, EndMotion};
use tether_core::{Simulation, SystemConfig};

/// The swing case's parameters.
#[derive(Debug, Clone)]
struct Case {
    length: f64,
    mass_per_length: f64,
    diameter: f64,
    ea: f64,
    ba: f64,
    end_mass: f64,
    gravity: f64,
    density: f64,
    cd_normal: f64,
    cd_axial: f64,
    beads: usize,
    t_end: f64,
    rtol: f64,
    atol: f64,
    rate: f64,
    repeat: usize,
}

impl Default for Case {
    fn default() -> Self {
        Case {
            length: 10.0,
            mass_per_length: 0.1,
            diameter: 0.01,
            ea: 1e5,
            ba: 30.0,
            end_mass: 5.0,
            gravity: 9.80665,
            density: 0.0,
            cd_normal: 1.2,
            cd_axial: 0.008,
            beads: 19,
            t_end: 3.0,
            rtol: 1e-6,
            atol: 1e-6,
            rate: 100.0,
            repeat: 5,
        }
    }
}

impl Case {
    fn parse(args: impl Iterator<Item = String>) -> Result<Self, String> {
        let mut c = Case::default();
        for a in args {
            let (k, v) = a
                .split_once('=')
                .ok_or_else(|| format!("expected KEY=VALUE, got {a:?}"))?;
            let num = || -> Result<f64, String> {
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| format!("{k}: not a number: {v:?}"))
            };
            let whole = || -> Result<usize, String> {
                v.parse::<usize>()
                    .map_err(|_| format!("{k}: not a whole number: {v:?}"))
            };
            match k {
                "length" => c.length = num()?,
                "mass_per_length" => c.mass_per_length = num()?,
                "diameter" => c.diameter = num()?,
                "ea" => c.ea = num()?,
                "ba" => c.ba = num()?,
                "end_mass" => c.end_mass = num()?,
                "gravity" => c.gravity = num()?,
                "density" => c.density = num()?,
                "cd_normal" => c.cd_normal = num()?,
                "cd_axial" => c.cd_axial = num()?,
                "beads" => c.beads = whole()?,
                "t_end" => c.t_end = num()?,
                "rtol" => c.rtol = num()?,
                "atol" => c.atol = num()?,
                "rate" => c.rate = num()?,
                "repeat" => c.repeat = whole()?.max(1),
                _ => return Err(format!("unknown key {k:?}")),
            }
        }
        Ok(c)
    }

    /// The engine configuration of the case.
    fn config(&self) -> SystemConfig {
        let mut c = SystemConfig::frost1999_nominal();
        c.lead.motion = EndMotion::Fixed;
        c.lead.reference_area_m2 = 0.0;
        c.follower.mass_kg = self.end_mass;
        c.follower.reference_area_m2 = 0.0;
        c.tether.length_m = self.length;
        c.tether.linear_density_kg_m = self.mass_per_length;
        c.tether.diameter_m = self.diameter;
        c.tether.axial_stiffness_n = self.ea;
        c.tether.damping = Damping::Viscous {
            coefficient_n_s: self.ba,
        };
        // MoorDyn's transverse drag ½ ρ Cd d l |v⊥| v⊥ and axial drag
        // ½ ρ CdAx π d l |v∥| v∥ are the thesis' flat-plate and skin-friction
        // forms.
        c.tether.flat_plate_cd = self.cd_normal;
        c.tether.skin_friction_cd = self.cd_axial;
        c.tether.beads = self.beads;
        c.deployment = Deployment::FullyDeployed {
            direction: Some([1.0, 0.0, 0.0]),
        };
        c.initial.lead_position_m = [0.0; 3];
        c.initial.lead_velocity_m_s = [0.0; 3];
        c.initial.follower_velocity_m_s = None;
        c.initial.separation_time_s = 0.0;
        c.environment.gravity_m_s2 = self.gravity;
        c.environment.ground = false;
        c.environment.atmosphere = if self.density > 0.0 {
            Atmosphere::Constant {
                density_kg_m3: self.density,
                speed_of_sound_m_s: 340.294,
            }
        } else {
            Atmosphere::Vacuum
        };
        c.solver.end_time_s = self.t_end;
        c.solver.rtol = self.rtol;
        c.solver.atol = self.atol;
        c
    }
}

fn json_f64(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        "null".into()
    }
}

fn run(case: &Case) -> Result<String, String> {
    let sim = Simulation::new(&case.config()).map_err(|e| e.to_string())?;
    // Timed runs without output (the comparison's wall time).
    let mut walls = Vec::with_capacity(case.repeat);
    let mut summary = None;
    for _ in 0..case.repeat {
        let t0 = Instant::now();
        let s = sim.run_summary().map_err(|e| e.to_string())?;
        walls.push(t0.elapsed().as_secs_f64());
        summary = Some(s);
    }
    walls.sort_by(f64::total_cmp);
    let wall = walls[walls.len() / 2];
    let summary = summary.expect("at least one run");
    // One recorded run for the trajectory and the tensions.
    let (_, rec) = sim.run_recorded(case.rate).map_err(|e| e.to_string())?;
    let n = rec.elements;
    let anchor: Vec<f64> = (0..rec.time_s.len())
        .map(|k| rec.tension_n[k * n])
        .collect();
    let anchor_peak = anchor.iter().copied().fold(0.0, f64::max);
    let sampled_peak = rec.max_tension_n.iter().copied().fold(0.0, f64::max);
    let traj: Vec<String> = rec
        .follower
        .iter()
        .map(|b| {
            format!(
                "[{},{},{}]",
                json_f64(b.position_m[0]),
                json_f64(b.position_m[1]),
                json_f64(b.position_m[2])
            )
        })
        .collect();
    let times: Vec<String> = rec.time_s.iter().map(|t| json_f64(*t)).collect();
    Ok(format!(
        concat!(
            "{{\"beads\":{},\"rtol\":{},\"atol\":{},\"t_end\":{},",
            "\"wall_time_s\":{},\"wall_times_s\":[{}],",
            "\"steps_accepted\":{},\"steps_rejected\":{},\"rhs_evals\":{},",
            "\"peak_tension_n\":{},\"peak_anchor_tension_n\":{},\"peak_tension_steps_n\":{},",
            "\"t\":[{}],\"end_mass\":[{}],\"anchor_tension_n\":[{}]}}"
        ),
        case.beads,
        json_f64(case.rtol),
        json_f64(case.atol),
        json_f64(case.t_end),
        json_f64(wall),
        walls
            .iter()
            .map(|w| json_f64(*w))
            .collect::<Vec<_>>()
            .join(","),
        summary.steps_accepted,
        summary.steps_rejected,
        summary.rhs_evals,
        json_f64(sampled_peak),
        json_f64(anchor_peak),
        json_f64(summary.max_tension_n),
        times.join(","),
        traj.join(","),
        anchor
            .iter()
            .map(|x| json_f64(*x))
            .collect::<Vec<_>>()
            .join(",")
    ))
}

fn main() -> ExitCode {
    let case = match Case::parse(std::env::args().skip(1)) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("swing: {e}");
            return ExitCode::from(2);
        }
    };
    match run(&case) {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("swing: {e}");
            ExitCode::from(1)
        }
    }
}
