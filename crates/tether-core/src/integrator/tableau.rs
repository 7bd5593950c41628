//! Butcher tableau of the Dormand–Prince 5(4) pair (DOPRI5).
//!
//! Sources:
//! - J. R. Dormand and P. J. Prince, "A family of embedded Runge–Kutta
//!   formulae", J. Comp. Appl. Math. 6(1), 19–26 (1980);
//! - E. Hairer, S. P. Nørsett and G. Wanner, *Solving Ordinary Differential
//!   Equations I*, 2nd ed., Springer (1993), Table 5.2 (p. 178), and the
//!   dense output `CONTD5` of their Fortran code `DOPRI5`.
//!
//! The method has 7 stages; the 7th is evaluated at the new point with the
//! 5th-order weights (`A7j == Bj`), so it is reused as the first stage of the
//! next step (FSAL). The solution advances with the 5th-order weights `B*`
//! (local extrapolation); `E* = b - b̂` are the differences to the embedded
//! 4th-order weights and give the local error estimate.

// Nodes.
/// Node `c2`.
pub const C2: f64 = 1.0 / 5.0;
/// Node `c3`.
pub const C3: f64 = 3.0 / 10.0;
/// Node `c4`.
pub const C4: f64 = 4.0 / 5.0;
/// Node `c5`.
pub const C5: f64 = 8.0 / 9.0;
// c6 = c7 = 1.

// Coupling coefficients a_ij.
/// `a21`.
pub const A21: f64 = 1.0 / 5.0;
/// `a31`.
pub const A31: f64 = 3.0 / 40.0;
/// `a32`.
pub const A32: f64 = 9.0 / 40.0;
/// `a41`.
pub const A41: f64 = 44.0 / 45.0;
/// `a42`.
pub const A42: f64 = -56.0 / 15.0;
/// `a43`.
pub const A43: f64 = 32.0 / 9.0;
/// `a51`.
pub const A51: f64 = 19372.0 / 6561.0;
/// `a52`.
pub const A52: f64 = -25360.0 / 2187.0;
/// `a53`.
pub const A53: f64 = 64448.0 / 6561.0;
/// `a54`.
pub const A54: f64 = -212.0 / 729.0;
/// `a61`.
pub const A61: f64 = 9017.0 / 3168.0;
/// `a62`.
pub const A62: f64 = -355.0 / 33.0;
/// `a63`.
pub const A63: f64 = 46732.0 / 5247.0;
/// `a64`.
pub const A64: f64 = 49.0 / 176.0;
/// `a65`.
pub const A65: f64 = -5103.0 / 18656.0;

// 5th-order weights b_i (= a_7i; b2 = b7 = 0).
/// `b1`.
pub const B1: f64 = 35.0 / 384.0;
/// `b3`.
pub const B3: f64 = 500.0 / 1113.0;
/// `b4`.
pub const B4: f64 = 125.0 / 192.0;
/// `b5`.
pub const B5: f64 = -2187.0 / 6784.0;
/// `b6`.
pub const B6: f64 = 11.0 / 84.0;

// Error coefficients e_i = b_i - b̂_i (e2 = 0).
/// `e1 = b1 - b̂1`.
pub const E1: f64 = 71.0 / 57600.0;
/// `e3 = b3 - b̂3`.
pub const E3: f64 = -71.0 / 16695.0;
/// `e4 = b4 - b̂4`.
pub const E4: f64 = 71.0 / 1920.0;
/// `e5 = b5 - b̂5`.
pub const E5: f64 = -17253.0 / 339200.0;
/// `e6 = b6 - b̂6`.
pub const E6: f64 = 22.0 / 525.0;
/// `e7 = b7 - b̂7`.
pub const E7: f64 = -1.0 / 40.0;

// Dense output (Hairer's CONTD5, 4th-order continuous extension; d2 = 0).
/// Dense-output coefficient `d1`.
pub const D1: f64 = -12715105075.0 / 11282082432.0;
/// Dense-output coefficient `d3`.
pub const D3: f64 = 87487479700.0 / 32700410799.0;
/// Dense-output coefficient `d4`.
pub const D4: f64 = -10690763975.0 / 1880347072.0;
/// Dense-output coefficient `d5`.
pub const D5: f64 = 701980252875.0 / 199316789632.0;
/// Dense-output coefficient `d6`.
pub const D6: f64 = -1453857185.0 / 822651844.0;
/// Dense-output coefficient `d7`.
pub const D7: f64 = 69997945.0 / 29380423.0;

#[cfg(test)]
mod tests {
    use super::*;

    const C: [f64; 7] = [0.0, C2, C3, C4, C5, 1.0, 1.0];
    const A: [[f64; 7]; 7] = [
        [0.0; 7],
        [A21, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A31, A32, 0.0, 0.0, 0.0, 0.0, 0.0],
        [A41, A42, A43, 0.0, 0.0, 0.0, 0.0],
        [A51, A52, A53, A54, 0.0, 0.0, 0.0],
        [A61, A62, A63, A64, A65, 0.0, 0.0],
        [B1, 0.0, B3, B4, B5, B6, 0.0],
    ];
    const B: [f64; 7] = [B1, 0.0, B3, B4, B5, B6, 0.0];
    const E: [f64; 7] = [E1, 0.0, E3, E4, E5, E6, E7];
    const TOL: f64 = 1e-14;

    fn dot(u: &[f64; 7], v: &[f64; 7]) -> f64 {
        u.iter().zip(v).map(|(a, b)| a * b).sum()
    }

    fn map(v: &[f64; 7], f: impl Fn(usize, f64) -> f64) -> [f64; 7] {
        let mut out = [0.0; 7];
        for (i, o) in out.iter_mut().enumerate() {
            *o = f(i, v[i]);
        }
        out
    }

    /// `(A v)_i`.
    fn a_times(v: &[f64; 7]) -> [f64; 7] {
        map(v, |i, _| dot(&A[i], v))
    }

    #[test]
    fn row_sums_equal_nodes() {
        for i in 0..7 {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < TOL, "row {i}: {s} vs {}", C[i]);
        }
    }

    #[test]
    fn weights_sum_to_one_and_error_weights_to_zero() {
        assert!((B.iter().sum::<f64>() - 1.0).abs() < TOL);
        assert!(E.iter().sum::<f64>().abs() < TOL);
        // The embedded weights b̂ = b - e also sum to one.
        let bhat: f64 = B.iter().zip(&E).map(|(b, e)| b - e).sum();
        assert!((bhat - 1.0).abs() < TOL);
    }

    #[test]
    fn embedded_weights_match_hairer_table() {
        // b̂ as printed in HNW Table 5.2.
        let bhat = [
            5179.0 / 57600.0,
            0.0,
            7571.0 / 16695.0,
            393.0 / 640.0,
            -92097.0 / 339200.0,
            187.0 / 2100.0,
            1.0 / 40.0,
        ];
        for i in 0..7 {
            assert!((B[i] - E[i] - bhat[i]).abs() < TOL, "i = {i}");
        }
    }

    /// All 17 order conditions up to order 5 (Butcher trees), written with
    /// the row-sum simplification c = A·1.
    #[test]
    fn order_conditions_up_to_five() {
        let c = C;
        let c2 = map(&c, |_, x| x * x);
        let c3 = map(&c, |_, x| x * x * x);
        let c4 = map(&c, |_, x| x.powi(4));
        let ac = a_times(&c);
        let ac2 = a_times(&c2);
        let ac3 = a_times(&c3);
        let aac = a_times(&ac);
        let aac2 = a_times(&ac2);
        let aaac = a_times(&aac);
        let c_ac = map(&c, |i, x| x * ac[i]);
        let a_c_ac = a_times(&c_ac);
        let ac_sq = map(&ac, |_, x| x * x);
        let conds: [(f64, f64); 17] = [
            // order 1
            (B.iter().sum(), 1.0),
            // order 2
            (dot(&B, &c), 1.0 / 2.0),
            // order 3
            (dot(&B, &c2), 1.0 / 3.0),
            (dot(&B, &ac), 1.0 / 6.0),
            // order 4
            (dot(&B, &c3), 1.0 / 4.0),
            (dot(&B, &c_ac), 1.0 / 8.0),
            (dot(&B, &ac2), 1.0 / 12.0),
            (dot(&B, &aac), 1.0 / 24.0),
            // order 5
            (dot(&B, &c4), 1.0 / 5.0),
            (dot(&B, &map(&c2, |i, x| x * ac[i])), 1.0 / 10.0),
            (dot(&B, &map(&c, |i, x| x * ac2[i])), 1.0 / 15.0),
            (dot(&B, &map(&c, |i, x| x * aac[i])), 1.0 / 30.0),
            (dot(&B, &ac_sq), 1.0 / 20.0),
            (dot(&B, &ac3), 1.0 / 20.0),
            (dot(&B, &a_c_ac), 1.0 / 40.0),
            (dot(&B, &aac2), 1.0 / 60.0),
            (dot(&B, &aaac), 1.0 / 120.0),
        ];
        for (k, (got, want)) in conds.iter().enumerate() {
            assert!((got - want).abs() < TOL, "condition {k}: {got} vs {want}");
        }
    }

    /// The embedded solution is of order 4 but not 5 (otherwise the error
    /// estimate would be useless).
    #[test]
    fn embedded_weights_are_order_four_only() {
        let bhat = map(&B, |i, b| b - E[i]);
        let c = C;
        let ac = a_times(&c);
        let c2 = map(&c, |_, x| x * x);
        let ac2 = a_times(&c2);
        let four = [
            (dot(&bhat, &c), 0.5),
            (dot(&bhat, &c2), 1.0 / 3.0),
            (dot(&bhat, &ac), 1.0 / 6.0),
            (dot(&bhat, &map(&c, |_, x| x.powi(3))), 0.25),
            (dot(&bhat, &map(&c, |i, x| x * ac[i])), 0.125),
            (dot(&bhat, &ac2), 1.0 / 12.0),
            (dot(&bhat, &a_times(&ac)), 1.0 / 24.0),
        ];
        for (k, (got, want)) in four.iter().enumerate() {
            assert!((got - want).abs() < TOL, "condition {k}");
        }
        let fifth = dot(&bhat, &map(&c, |_, x| x.powi(4)));
        assert!((fifth - 0.2).abs() > 1e-6);
    }

    #[test]
    fn seventh_stage_is_fsal() {
        // c7 = 1 and a_7j = b_j: the last stage is f at the new solution.
        assert_eq!(A[6], B);
        assert_eq!(C[6], 1.0);
    }
}
