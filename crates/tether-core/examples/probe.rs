use tether_core::{Simulation, SystemConfig};
fn main() {
    let c = SystemConfig::frost1999_nominal();
    let sim = Simulation::new(&c).unwrap();
    let (s, rec) = sim.run_recorded(10.0).unwrap();
    for (i, t) in rec.time_s.iter().enumerate() {
        let l = rec.lead[i];
        let f = rec.follower[i];
        let dv: f64 = (0..3)
            .map(|k| (f.velocity_m_s[k] - l.velocity_m_s[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let sp = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if i % 5 == 0 {
            println!("{t:6.2} s={:8.2} rate={:7.2} dv={dv:8.3} vl={:7.2} vf={:7.2} Tmax={:8.1} zl={:8.1}", rec.line_out_m[i], rec.line_out_rate_m_s[i], sp(l.velocity_m_s), sp(f.velocity_m_s), rec.max_tension_n[i], l.position_m[2]);
        }
    }
    println!("{:?}", s.time_to_steady_state_s);
}
