//! DOPRI5's coefficients as `f64`, from [`DOPRI5`] (each the correctly
//! rounded value of the published fraction).

use super::tableau::DOPRI5;

/// Node `c2`.
pub const C2: f64 = DOPRI5.c[1].to_f64();
/// Node `c3`.
pub const C3: f64 = DOPRI5.c[2].to_f64();
/// Node `c4`.
pub const C4: f64 = DOPRI5.c[3].to_f64();
/// Node `c5`.
pub const C5: f64 = DOPRI5.c[4].to_f64();
/// `a21`.
pub const A21: f64 = DOPRI5.a[1][0].to_f64();
/// `a31`.
pub const A31: f64 = DOPRI5.a[2][0].to_f64();
/// `a32`.
pub const A32: f64 = DOPRI5.a[2][1].to_f64();
/// `a41`.
pub const A41: f64 = DOPRI5.a[3][0].to_f64();
/// `a42`.
pub const A42: f64 = DOPRI5.a[3][1].to_f64();
/// `a43`.
pub const A43: f64 = DOPRI5.a[3][2].to_f64();
/// `a51`.
pub const A51: f64 = DOPRI5.a[4][0].to_f64();
/// `a52`.
pub const A52: f64 = DOPRI5.a[4][1].to_f64();
/// `a53`.
pub const A53: f64 = DOPRI5.a[4][2].to_f64();
/// `a54`.
pub const A54: f64 = DOPRI5.a[4][3].to_f64();
/// `a61`.
pub const A61: f64 = DOPRI5.a[5][0].to_f64();
/// `a62`.
pub const A62: f64 = DOPRI5.a[5][1].to_f64();
/// `a63`.
pub const A63: f64 = DOPRI5.a[5][2].to_f64();
/// `a64`.
pub const A64: f64 = DOPRI5.a[5][3].to_f64();
/// `a65`.
pub const A65: f64 = DOPRI5.a[5][4].to_f64();
/// `b1` (b2 = b7 = 0).
pub const B1: f64 = DOPRI5.b[0].to_f64();
/// `b3`.
pub const B3: f64 = DOPRI5.b[2].to_f64();
/// `b4`.
pub const B4: f64 = DOPRI5.b[3].to_f64();
/// `b5`.
pub const B5: f64 = DOPRI5.b[4].to_f64();
/// `b6`.
pub const B6: f64 = DOPRI5.b[5].to_f64();
const E: [super::tableau::Ratio; 7] = DOPRI5.error_weights();
/// `e1 = b1 − b̂1` (e2 = 0).
pub const E1: f64 = E[0].to_f64();
/// `e3`.
pub const E3: f64 = E[2].to_f64();
/// `e4`.
pub const E4: f64 = E[3].to_f64();
/// `e5`.
pub const E5: f64 = E[4].to_f64();
/// `e6`.
pub const E6: f64 = E[5].to_f64();
/// `e7`.
pub const E7: f64 = E[6].to_f64();
/// Dense-output `d1` (d2 = 0).
pub const D1: f64 = DOPRI5.dense[0].to_f64();
/// `d3`.
pub const D3: f64 = DOPRI5.dense[2].to_f64();
/// `d4`.
pub const D4: f64 = DOPRI5.dense[3].to_f64();
/// `d5`.
pub const D5: f64 = DOPRI5.dense[4].to_f64();
/// `d6`.
pub const D6: f64 = DOPRI5.dense[5].to_f64();
/// `d7`.
pub const D7: f64 = DOPRI5.dense[6].to_f64();
