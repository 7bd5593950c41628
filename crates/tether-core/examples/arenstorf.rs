//! Integrates one period of the Arenstorf orbit (the restricted three-body
//! problem AREN of Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.0) with
//! the project's DOPRI5 and prints one JSON line with the work counters and
//! the distance between the final and the initial position.
//!
//! ```text
//! cargo run --release -p tether-core --example arenstorf -- 1e-8
//! {"rtol":1e-8,"accepted":…,"rejected":…,"rhs_evals":…,"return_error":…}
//! ```
//!
//! The argument is used for both `rtol` and `atol` (default 1e-8).
//! `scripts/arenstorf_scipy.py` compares the figures with SciPy.

use std::process::ExitCode;

use tether_core::integrator::problems::Arenstorf;
use tether_core::integrator::{Dopri5, IntegrationError, StepOutcome, Stepper};

const Y0: [f64; 4] = Arenstorf::Y0;
const PERIOD: f64 = Arenstorf::PERIOD;

fn run(tol: f64) -> Result<String, IntegrationError> {
    let method = Dopri5::new(tol, tol)?;
    let mut sys = Arenstorf;
    let mut stepper = Stepper::new(&method, &mut sys, 0.0, &Y0, PERIOD)?;
    while stepper.step(&mut sys)? != StepOutcome::Finished {}
    let y = stepper.y();
    let return_error = (y[0] - Y0[0]).hypot(y[1] - Y0[1]);
    let s = stepper.stats();
    Ok(format!(
        "{{\"rtol\":{},\"accepted\":{},\"rejected\":{},\"rhs_evals\":{},\"return_error\":{}}}",
        json_number(tol),
        s.accepted,
        s.rejected,
        s.rhs_evals,
        json_number(return_error)
    ))
}

/// A JSON number (`null` for NaN or infinity, which JSON cannot express).
fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        "null".to_string()
    }
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let tol = match (args.next(), args.next()) {
        (None, _) => 1e-8,
        (Some(a), None) => match a.parse::<f64>() {
            Ok(t) if t.is_finite() && t > 0.0 => t,
            _ => {
                eprintln!("arenstorf: tolerance must be a positive number, got {a:?}");
                return ExitCode::from(2);
            }
        },
        (Some(_), Some(_)) => {
            eprintln!("usage: arenstorf [TOL]   (rtol = atol = TOL, default 1e-8)");
            return ExitCode::from(2);
        }
    };
    match run(tol) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("arenstorf: {e}");
            ExitCode::from(if matches!(e, IntegrationError::InvalidParameter { .. }) {
                2
            } else {
                1
            })
        }
    }
}
