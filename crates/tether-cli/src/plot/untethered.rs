//! The untethered lead of a run (`tether plot --untethered`): the lead
//! alone, without tether or reel, released as in the run's scenario (read
//! back from the MCAP file's `scenario` metadata) and flown to the ground,
//! sampled at the run's output interval. It is the reference the thesis
//! draws beside the tethered trajectories (Frost 1999, figs. 9, 12 and 16)
//! and the one `untethered_lead_range_m` of `summary.json` is measured on.

use std::path::Path;

use tether_app::scenario::Scenario;
use tether_core::integrator::{Dopri5, StepOutcome, Stepper};
use tether_core::reference::FreeBody;
use tether_core::Simulation;

use super::mcap_read::{BodyTrack, RunRecord};

/// The most samples of one untethered flight (a lone body that never lands
/// is flown to the run's last sample time only).
const MAX_SAMPLES: usize = 2_000_000;

/// The scenario of a run, rebuilt from its MCAP metadata (the resolved
/// scenario as JSON); tables named by relative paths are read relative to
/// `base_dir` (the MCAP file's directory).
pub fn scenario_of(rec: &RunRecord, base_dir: &Path) -> Result<Scenario, String> {
    let json = rec
        .scenario
        .as_ref()
        .ok_or("the file has no scenario metadata (written by another program?)")?;
    let value: toml::Value = toml::Value::try_from(json)
        .map_err(|e| format!("its scenario metadata is not a TOML document: {e}"))?;
    let text = toml::to_string(&value)
        .map_err(|e| format!("its scenario metadata is not a TOML document: {e}"))?;
    let origin = format!(
        "{}.toml",
        rec.scenario_name.as_deref().unwrap_or("scenario")
    );
    Scenario::from_str(&text, &origin, base_dir)
        .map_err(|e| format!("its scenario metadata does not rebuild the scenario: {e}"))
}

/// Flies the lead of `rec`'s scenario alone (DOPRI5 at the scenario's
/// tolerances, the ground stopping it when the scenario has one) from the
/// release, sampled every `interval_s` (the run's sample interval) up to
/// the landing, which is the last sample (exactly at z = 0); without a
/// ground, up to `rec`'s last sample time. Positions m, speeds m/s.
pub fn untethered_lead(rec: &RunRecord, base_dir: &Path) -> Result<BodyTrack, String> {
    let s = scenario_of(rec, base_dir)?;
    let sim = Simulation::new(s.config()).map_err(|e| format!("invalid scenario: {e}"))?;
    let p = sim.params();
    let c = &p.config;
    if !matches!(c.lead.motion, tether_core::config::EndMotion::Free) {
        return Err("its lead is not a free body (lead.motion), so it has no free flight".into());
    }
    let times = &rec.lead.time_s;
    let interval_s = match times.len() {
        0 | 1 => 0.01,
        n => (times[n - 1] - times[0]) / (n - 1) as f64,
    };
    if !(interval_s.is_finite() && interval_s > 0.0) {
        return Err("its sample times do not increase".into());
    }
    let ground = c.environment.ground;
    let t_end = if ground {
        10.0 * c.solver.end_time_s + 600.0
    } else {
        times.last().copied().unwrap_or(c.solver.end_time_s)
    };
    let mut body = FreeBody {
        env: &p.env,
        drag: &p.lead_drag,
        area_m2: c.lead.reference_area_m2,
        mass_kg: c.lead.mass_kg,
        ground,
    };
    let method = Dopri5::new(c.solver.rtol, c.solver.atol)
        .and_then(|m| m.with_max_steps(c.solver.max_steps))
        .map_err(|e| format!("integrator settings: {e}"))?;
    let (p0, v0) = (c.initial.lead_position_m, c.initial.lead_velocity_m_s);
    let y0 = [p0[0], p0[1], p0[2], v0[0], v0[1], v0[2]];
    let fail = |e: tether_core::integrator::IntegrationError| format!("untethered flight: {e}");
    let mut st = Stepper::new(&method, &mut body, 0.0, &y0, t_end).map_err(fail)?;
    let mut track = BodyTrack::default();
    let mut push = |t: f64, y: &[f64]| {
        track.time_s.push(t);
        track.position_m.push([y[0], y[1], y[2]]);
        track
            .speed_m_s
            .push((y[3] * y[3] + y[4] * y[4] + y[5] * y[5]).sqrt());
    };
    push(0.0, &y0);
    let mut k = 1usize;
    let mut y = [0.0; 6];
    loop {
        let outcome = st.step(&mut body).map_err(fail)?;
        let t_now = st.t();
        // Samples inside the step just taken, from its dense output.
        while (k as f64) * interval_s < t_now && k < MAX_SAMPLES {
            st.dense_eval(k as f64 * interval_s, &mut y);
            push(k as f64 * interval_s, &y);
            k += 1;
        }
        match outcome {
            StepOutcome::Accepted => {}
            StepOutcome::Finished => {
                push(t_now, st.y());
                return Ok(track);
            }
            StepOutcome::Event { t, .. } => {
                let mut y = [0.0; 6];
                y.copy_from_slice(&st.y()[..6]);
                y[2] = 0.0;
                push(t, &y);
                return Ok(track);
            }
        }
    }
}
