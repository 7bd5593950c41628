//! Runs the thesis' nominal case (Frost 1999, Table 2) and prints its summary
//! as JSON: `cargo run --release -p tether-core --example nominal [BEADS] [pop-out|all-out]`.
use tether_core::config::Deployment;
use tether_core::{Simulation, SystemConfig};

fn main() {
    let mut args = std::env::args().skip(1);
    let mut config = SystemConfig::frost1999_nominal();
    if let Some(b) = args.next() {
        match b.parse() {
            Ok(b) => config.tether.beads = b,
            Err(_) => {
                eprintln!("error: BEADS must be a whole number, got '{b}'");
                std::process::exit(2);
            }
        }
    }
    if let Some(m) = args.next() {
        config.deployment = match m.as_str() {
            "pop-out" => Deployment::PopOut,
            "all-out" => Deployment::AllOut {
                initial_line_out_m: 0.0,
                direction: None,
            },
            other => {
                eprintln!("error: method must be pop-out or all-out, got '{other}'");
                std::process::exit(2);
            }
        };
    }
    match Simulation::new(&config)
        .map_err(tether_core::SimError::from)
        .and_then(|s| s.run_summary())
    {
        Ok(summary) => println!("{}", serde_json::to_string_pretty(&summary).unwrap()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
