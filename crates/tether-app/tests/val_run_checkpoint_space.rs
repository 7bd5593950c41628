//! A space run checkpointed while the line is on a panel's edge resumes bit
//! for bit: the reference is the same scenario run straight through
//! (`Simulation::run`), whose every step the resumed run must retake. The
//! scenario is the shipped `scenarios/space/solar-panel-swing.toml` (the
//! Note's Fig. 3 case: contact from 58.2 s, sliding along the edge, face
//! impacts, release at 86.5 s).

use std::path::PathBuf;

use tether_app::scenario::Scenario;
use tether_core::output::Recorder;
use tether_core::sim::{Checkpoint, Run};
use tether_core::{RunOptions, Simulation, Summary};

fn bits(s: &Summary, r: &Recorder) -> (Vec<u8>, Vec<u8>) {
    let s = Summary {
        wall_time_s: 0.0,
        ..s.clone()
    };
    (
        postcard::to_allocvec(&s).unwrap(),
        postcard::to_allocvec(r).unwrap(),
    )
}

#[test]
fn checkpoint_in_contact_resumes_bit_identical() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/space/solar-panel-swing.toml");
    let scenario = Scenario::from_path(&path).unwrap();
    let sim = Simulation::new(scenario.config()).unwrap();
    let opts = RunOptions::with_output_rate(20.0).unwrap();
    let mut rec_ref = Recorder::default();
    let s_ref = sim.run(&opts, &mut rec_ref).unwrap();
    assert!(s_ref.contacts >= 1, "the swing catches the wing's edge");

    // Into the contact (made at 58.2 s, released at 86.5 s), between steps.
    let t_check = 70.0;
    let mut run = sim.start(&opts, Recorder::default()).unwrap();
    run.step_to(t_check).unwrap();
    let bytes = run.checkpoint().to_bytes();
    let rec = run.into_observer();
    let in_contact = rec
        .contacts
        .iter()
        .any(|(i, _)| (rec.time_s[*i] - t_check).abs() <= 0.05 + 1e-9);
    assert!(
        in_contact,
        "the checkpoint is taken while the line is in contact"
    );

    let ck = Checkpoint::from_bytes(&bytes).unwrap();
    let sim2 = Simulation::new(ck.config()).unwrap();
    let (s, r) = Run::resume(&sim2, &ck, rec).unwrap().finish().unwrap();
    assert_eq!(
        bits(&s, &r),
        bits(&s_ref, &rec_ref),
        "resumed space run differs"
    );
    println!(
        "solar-panel swing checkpointed at {t_check} s in contact ({} bytes): resumed bit-identical, \
         {} contacts, max contact force {:.3} N, {} steps",
        bytes.len(),
        s.contacts,
        s.max_contact_force_n.unwrap_or(0.0),
        s.steps_accepted
    );
}
