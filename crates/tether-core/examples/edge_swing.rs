//! A pendulum tether swinging up into the edge of a horizontal panel:
//! prints the events and the contact timeline.
//!
//! `cargo run --release -p tether-core --example edge_swing -- [friction] [v0]`
use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Damping, Deployment, EndMotion, QuadConfig};
use tether_core::{Simulation, SystemConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let mu = args.first().copied().unwrap_or(0.3);
    let v0 = args.get(1).copied().unwrap_or(5.0);
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.ground = false;
    c.environment.gravity_m_s2 = 9.81;
    c.lead.motion = EndMotion::Fixed;
    c.initial.lead_position_m = [0.0, 0.0, 0.0];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = Some([v0, 0.0, 0.0]);
    c.deployment = Deployment::FullyDeployed {
        direction: Some([0.0, 0.0, -1.0]),
    };
    c.follower.mass_kg = 1.0;
    c.tether.length_m = 2.0;
    c.tether.linear_density_kg_m = 0.01;
    c.tether.axial_stiffness_n = 1e4;
    c.tether.beads = 4;
    c.tether.damping = Damping::Ratio { ratio: 0.0 };
    c.solver.end_time_s = 3.0;
    c.solver.rtol = 1e-8;
    c.solver.atol = 1e-9;
    c.space.quads.push(QuadConfig {
        name: "panel".into(),
        corners_m: vec![
            [0.8, -1.0, -0.6],
            [2.0, -1.0, -0.6],
            [2.0, 1.0, -0.6],
            [0.8, 1.0, -0.6],
        ],
        thickness_m: 0.002,
        friction: mu,
        restitution: 0.5,
    });
    let sim = Simulation::new(&c)?;
    let (s, rec) = sim.run_recorded(100.0)?;
    for e in &rec.events {
        println!("{:10.6} s  {:24} {}", e.time_s, e.kind.as_str(), e.detail);
    }
    println!(
        "contacts {} first {:?} max force {:?} N time in contact {:.4} s impacts {}",
        s.contacts,
        s.first_contact_time_s,
        s.max_contact_force_n,
        s.time_in_contact_s,
        s.face_impacts
    );
    // Energy: kinetic + gravity + elastic (path over the contact points).
    let chain = &sim.params().chain;
    let (ea, g) = (c.tether.axial_stiffness_n, c.environment.gravity_m_s2);
    let nb = c.tether.beads;
    let mut e0 = None;
    let mut worst = 0.0f64;
    for k in 0..rec.time_s.len() {
        let f = &rec.follower[k];
        let mut pts = vec![[0.0; 3]];
        let mut e = 0.5 * c.follower.mass_kg * dot(&f.velocity_m_s, &f.velocity_m_s)
            + c.follower.mass_kg * g * f.position_m[2];
        for j in 0..nb {
            let p = rec.bead_position_m[k * nb + j];
            let v = rec.bead_velocity_m_s[k * nb + j];
            e += chain.bead_mass_kg * (0.5 * dot(&v, &v) + g * p[2]);
            pts.push(p);
        }
        pts.push(f.position_m);
        for el in 0..=nb {
            let mut path = vec![pts[el]];
            for (_, cs) in rec
                .contacts
                .iter()
                .filter(|(i, cs)| *i == k && cs.element == el + 1)
            {
                path.push(cs.point_m);
            }
            path.push(pts[el + 1]);
            let len: f64 = path.windows(2).map(|w| dist(&w[0], &w[1])).sum();
            let l0 = chain.rest_length_m[el];
            if len > l0 {
                e += 0.5 * ea / l0 * (len - l0).powi(2);
            }
        }
        let e0 = *e0.get_or_insert(e);
        worst = worst.max(((e - e0) / e0.abs().max(1e-12)).abs());
    }
    println!("energy: worst relative drift over samples {worst:.3e}");
    println!(
        "steps {} / {} rhs {} wall {:.3} s",
        s.steps_accepted, s.steps_rejected, s.rhs_evals, s.wall_time_s
    );
    Ok(())
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    dot(&d, &d).sqrt()
}
