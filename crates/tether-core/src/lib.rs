//! # tether-core
//!
//! Simulation engine for two bodies joined by a flexible tether that pays out
//! from a reel and snatches taut: a bead-chain (lumped-mass) line of
//! tension-only Voigt elements, the U.S. Standard Atmosphere 1976, Mach drag
//! tables, a reel with resistance laws, pop-out / all-out / fully-deployed
//! deployment, and a hand-written Dormand–Prince 5(4) integrator with dense
//! output and event location.
//!
//! The library does no file or terminal I/O: output goes to an
//! [`output::Observer`].
//!
//! SI units throughout; every quantity's unit is in its name or its doc
//! comment. Axes: x forward, y to the side, z up; the ground is z = 0.
//!
//! ```
//! use tether_core::{Simulation, SystemConfig};
//! let mut config = SystemConfig::frost1999_nominal();
//! config.tether.beads = 10;
//! config.solver.end_time_s = 5.0;
//! let sim = Simulation::new(&config)?;
//! let (summary, rec) = sim.run_recorded(20.0)?;
//! assert_eq!(rec.time_s.len(), 101);
//! assert!(summary.max_tension_n > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod atmosphere;
pub mod chain;
pub mod config;
pub mod contact;
pub mod deployment;
pub mod drag_table;
pub mod environment;
pub mod equilibrium;
pub mod error;
pub mod forces;
pub mod geometry;
pub mod history;
pub mod integrator;
pub mod model;
pub mod output;
pub mod reel;
pub mod reference;
pub mod rigid;
pub mod sim;
pub mod stability;
pub mod summary;
pub mod table;
pub mod tension;
pub mod turbulence;
pub mod units;
pub mod wind;

pub use config::SystemConfig;
pub use error::{ConfigError, SimError};
pub use output::{Event, EventName, Observer, Recorder, Sample};
pub use sim::{Checkpoint, Run, RunOptions, Simulation};
pub use summary::{IntegratorReport, MethodReport, Summary};
