//! The capstan law over an edge (Note eqs. 10–15): how a tether element
//! wrapped over one or more edges shares its unstretched line between the
//! pieces on either side of each contact.
//!
//! Each piece k between consecutive points (node, contact, …, node) has a
//! stretched length `SL_k` and an unstretched length `UL_k` (eqs. 11–13,
//! `Σ UL_k` = the element's rest length) and carries
//! `T_k = EA (SL_k/UL_k − 1)` (tension only). Over a contact with lap angle
//! θ and friction μ the ratio of the larger to the smaller neighbouring
//! tension cannot exceed `e^(μθ)` (eq. 10). While it is below, the line
//! sticks on the edge (the split `UL_k` stays as it is); when it would
//! exceed it, line slips over the edge from the slack side to the taut side
//! until the ratio is exactly `e^(μθ)` (eqs. 14–15) — the kinetic capstan.
//! Which side is taut follows the motion, as the Note requires: it is the
//! side whose stretching has raised its tension.

/// The split of line between two pieces that makes `T1 = k T2` exactly
/// (Note eqs. 11–15), for pieces of stretched lengths `sl1_m` (the taut
/// side) and `sl2_m` sharing `total_m` of unstretched line, `k = e^(μθ) >= 1`.
///
/// Returns the taut side's unstretched length UL1, m, in `(0, total)`, or
/// `None` when the two pieces together are not stretched
/// (`sl1 + sl2 <= total`: both slack, no tension to share).
///
/// Eq. 14 of the scan is garbled; this solves eqs. 11–13 with T1 = k T2
/// directly: `(1 − k) x² + (kU − U − SL1 − k SL2) x + SL1 U = 0`, taking its
/// root in (0, U) in the cancellation-free form `x = 2c / (−b + √(b² − 4ac))`.
///
/// ```
/// use tether_core::contact::capstan_split;
/// let (ea, u, sl1, sl2, k) = (1.0e5, 10.0, 6.2, 4.1, 2.0_f64);
/// let x = capstan_split(sl1, sl2, u, k).unwrap();
/// let t1 = ea * (sl1 / x - 1.0);
/// let t2 = ea * (sl2 / (u - x) - 1.0);
/// assert!((t1 / t2 - k).abs() < 1e-12);
/// ```
pub fn capstan_split(sl1_m: f64, sl2_m: f64, total_m: f64, k: f64) -> Option<f64> {
    let stretched = sl1_m + sl2_m;
    if stretched.is_nan() || stretched <= total_m || total_m <= 0.0 {
        return None;
    }
    let a = 1.0 - k;
    let b = k * total_m - total_m - sl1_m - k * sl2_m;
    let c = sl1_m * total_m;
    let disc = (b * b - 4.0 * a * c).max(0.0);
    let x = 2.0 * c / (-b + disc.sqrt());
    Some(x.clamp(0.0, total_m))
}

/// Tension of a piece, N: `EA (SL/UL − 1)`, zero when slack.
#[inline]
pub fn piece_tension(ea_n: f64, sl_m: f64, ul_m: f64) -> f64 {
    if ul_m > 0.0 {
        (ea_n * (sl_m / ul_m - 1.0)).max(0.0)
    } else if sl_m > 0.0 {
        f64::INFINITY
    } else {
        0.0
    }
}

/// Elastic tensions of the pieces of one wrapped element with the capstan
/// limit at each contact.
///
/// `sl_m[k]` are the stretched piece lengths, `ul_m[k]` the unstretched ones
/// (updated in place when line slips), `limit[c] = e^(μ_c θ_c)` the ratio
/// allowed over contact c (between pieces c and c + 1). Fills `tension_n`
/// and returns whether line slipped over any contact. Several contacts are
/// relaxed in turn (Gauss–Seidel) until every ratio holds.
pub fn wrap_tensions(
    ea_n: f64,
    sl_m: &[f64],
    ul_m: &mut [f64],
    limit: &[f64],
    tension_n: &mut [f64],
) -> bool {
    debug_assert_eq!(sl_m.len(), ul_m.len());
    debug_assert_eq!(limit.len() + 1, sl_m.len());
    for k in 0..sl_m.len() {
        tension_n[k] = piece_tension(ea_n, sl_m[k], ul_m[k]);
    }
    let mut slipped = false;
    for _sweep in 0..64 {
        let mut changed = false;
        for c in 0..limit.len() {
            let (t_a, t_b) = (tension_n[c], tension_n[c + 1]);
            let (hi, lo) = if t_a >= t_b { (c, c + 1) } else { (c + 1, c) };
            let (t_hi, t_lo) = (tension_n[hi], tension_n[lo]);
            let within = t_hi <= limit[c] * t_lo * (1.0 + 1e-12);
            if within || t_hi.is_nan() || t_hi == 0.0 {
                continue;
            }
            let total = ul_m[c] + ul_m[c + 1];
            match capstan_split(sl_m[hi], sl_m[lo], total, limit[c]) {
                Some(x) => {
                    ul_m[hi] = x;
                    ul_m[lo] = total - x;
                }
                None => {
                    // Both slack together: share the line in proportion, no tension.
                    let s = sl_m[hi] + sl_m[lo];
                    let f = if s > 0.0 { sl_m[hi] / s } else { 0.5 };
                    ul_m[hi] = total * f;
                    ul_m[lo] = total - ul_m[hi];
                }
            }
            tension_n[hi] = piece_tension(ea_n, sl_m[hi], ul_m[hi]);
            tension_n[lo] = piece_tension(ea_n, sl_m[lo], ul_m[lo]);
            changed = true;
            slipped = true;
        }
        if !changed {
            break;
        }
    }
    slipped
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn val_frictionless_edge_gives_equal_tension_equal_to_the_straight_line() {
        let (ea, u) = (2.0e4, 5.0);
        let x = capstan_split(3.0, 2.5, u, 1.0).unwrap();
        let t1 = piece_tension(ea, 3.0, x);
        let t2 = piece_tension(ea, 2.5, u - x);
        assert!((t1 - t2).abs() < 1e-9 * t1);
        // Same as one element of stretched length 5.5.
        assert!((t1 - ea * (5.5 / u - 1.0)).abs() < 1e-9 * t1);
    }

    #[test]
    fn val_ratio_is_exactly_the_capstan_factor_across_a_range() {
        for &k in &[1.0, 1.01, 1.5, 3.0, 20.0] {
            for &(sl1, sl2) in &[(1.0, 9.5), (5.0, 5.2), (9.0, 1.3)] {
                let u = 10.0;
                let x = capstan_split(sl1, sl2, u, k).unwrap();
                assert!(x > 0.0 && x < u);
                let t1 = piece_tension(1.0, sl1, x);
                let t2 = piece_tension(1.0, sl2, u - x);
                assert!((t1 - k * t2).abs() < 1e-10 * t1, "k {k}: {t1} {t2}");
            }
        }
    }

    #[test]
    fn sticks_below_the_limit_and_slips_above() {
        let sl = [5.05, 5.01];
        let mut ul = [5.0, 5.0];
        let mut t = [0.0; 2];
        // Ratio 5 (0.05/0.01) is below e^(μθ) = e^(0.6 π) ≈ 6.6: holds.
        let k = (0.6f64 * std::f64::consts::PI).exp();
        assert!(!wrap_tensions(1e4, &sl, &mut ul, &[k], &mut t));
        assert_eq!(ul, [5.0, 5.0]);
        // Limit 2: slips until the ratio is 2.
        assert!(wrap_tensions(1e4, &sl, &mut ul, &[2.0], &mut t));
        assert!((t[0] / t[1] - 2.0).abs() < 1e-9);
        assert!((ul[0] + ul[1] - 10.0).abs() < 1e-12);
    }

    #[test]
    fn two_contacts_relax_to_both_limits() {
        let sl = [4.2, 3.0, 3.0];
        let mut ul = [3.0, 3.5, 3.5];
        let mut t = [0.0; 3];
        wrap_tensions(1e3, &sl, &mut ul, &[1.5, 1.5], &mut t);
        assert!(t[0] <= 1.5 * t[1] * (1.0 + 1e-9) && t[1] <= 1.5 * t[2] * (1.0 + 1e-9));
        assert!((ul.iter().sum::<f64>() - 10.0).abs() < 1e-12);
    }
}
