//! The state of every node and element at an output time, for the outputs
//! only (the dynamics never read it): element strain and strain rate, and
//! the air drag on every node.
//!
//! For the element from node a to node b with rest length l (its rate l̇;
//! in all-out deployment l = l_full s/L grows with line out s) and length
//! d = |x_b − x_a| (rate ḋ = u·(v_b − v_a), u the unit vector a → b):
//!
//! ```text
//! ε = (d − l) / l,     ε̇ = ḋ / l − d l̇ / l²
//! ```
//!
//! (engineering strain against the current rest length; negative when the
//! element is slack). An element not in the air (pop-out: on the reel), or
//! cut, has NaN; so has a pop-out exit element of zero rest length.
//!
//! The drag on a node is the line drag of the elements that meet there
//! (half of each element's area, [`LineDrag::on_node`], in the air and the
//! wind at the node) plus, on the lead and the follower, the body drag
//! ([`BodyDrag::on_end`](crate::forces::projectile_drag::BodyDrag::on_end)):
//! the same laws, air and wind as the right-hand side. An element over edge
//! contacts gets its drag here along its straight chord (the sweep uses the
//! directions to the contact points; the two differ only for such an
//! element). A node on the reel has NaN; in vacuum every drag is 0.

use super::{element_spec, pos, vel, TetherOde};

/// Per-node and per-element states filled by [`TetherOde::node_states`].
pub(crate) struct NodeStates<'a> {
    /// Strain of every element (full-chain index), resized to n.
    pub strain: &'a mut Vec<f64>,
    /// Strain rate, 1/s, like `strain`.
    pub strain_rate_1_s: &'a mut Vec<f64>,
    /// Drag on every node 0..=n, N.
    pub node_drag_n: &'a mut Vec<[f64; 3]>,
}

impl TetherOde<'_> {
    /// Fills `out` for the state `y` at time `t` (s).
    pub(crate) fn node_states(&self, t: f64, y: &[f64], out: NodeStates<'_>) {
        let p = self.p;
        let n = p.chain.elements;
        let (s, rate) = self.line_out(y);
        out.strain.clear();
        out.strain.resize(n, f64::NAN);
        out.strain_rate_1_s.clear();
        out.strain_rate_1_s.resize(n, f64::NAN);
        out.node_drag_n.clear();
        out.node_drag_n.resize(n + 1, [f64::NAN; 3]);
        let drag = out.node_drag_n;
        // Nodes in the air: the lead, the released beads, the follower.
        let first = self.first_airborne();
        for i in std::iter::once(0).chain(first..=n) {
            drag[i] = [0.0; 3];
        }
        let air = p.has_air;
        for k in 0..self.elements_in_air() {
            let Some(spec) = element_spec(p, &self.mode, k, s, rate) else {
                break;
            };
            let e = self.element_index(k);
            if self.mode.space.cut.get(e).copied().unwrap_or(false) {
                continue;
            }
            let (pa, pb) = (pos(y, spec.a), pos(y, spec.b));
            let (va, vb) = (vel(y, spec.a), vel(y, spec.b));
            let dp = pb - pa;
            let d = dp.norm();
            let l = spec.rest_m;
            if l > 0.0 && d > 0.0 {
                let u = dp / d;
                let d_rate = u.dot(&(vb - va));
                out.strain[e] = (d - l) / l;
                out.strain_rate_1_s[e] = d_rate / l - d * spec.rest_rate_m_s / (l * l);
                if air {
                    for (node, x, v) in [(spec.a, pa, va), (spec.b, pb, vb)] {
                        let rho = p.env.air_density(&x);
                        let f = p.line_drag.on_node(rho, l, &u, &(v - p.env.wind_at(&x, t)));
                        for j in 0..3 {
                            drag[node][j] += f[j];
                        }
                    }
                }
            }
        }
        if let (true, Some(body)) = (air, &p.forces.body_drag) {
            for i in [0, n] {
                let x = pos(y, i);
                let a = p.env.air(&x);
                let f = body.on_end(
                    i == n,
                    a.density_kg_m3,
                    a.speed_of_sound_m_s,
                    &(vel(y, i) - p.env.wind_at(&x, t)),
                );
                for j in 0..3 {
                    drag[i][j] += f[j];
                }
            }
        }
    }
}
