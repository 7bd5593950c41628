//! Explicit Runge–Kutta tableaux, in one place, with their linear stability.
//!
//! A [`ButcherTableau`] holds an embedded explicit Runge–Kutta pair exactly
//! as published, as exact rationals ([`Ratio`]): nodes `c`, matrix `a`,
//! weights `b`, embedded weights `b̂`, dense-output coefficients, and what
//! the method is (name, orders, FSAL, source). The integrators take their
//! floating-point coefficients from here (a `Ratio` converts to the
//! correctly rounded `f64`, the same value as the literal `num.0 / den.0`),
//! and `tether check` and the benches take the stability polynomial from
//! here.
//!
//! # Stability
//! Applied to the test equation `y' = λ y`, one step of size `h` multiplies
//! `y` by the stability polynomial `R(z) = Σ_k c_k z^k`, `z = hλ`, with
//! `c_0 = 1` and `c_k = bᵀ A^{k−1} 𝟙` (Hairer & Wanner, *Solving ODEs II*,
//! §IV.2, eq. 2.9). [`ButcherTableau::stability_polynomial`] computes these
//! in exact arithmetic; [`StabilityPolynomial`] evaluates `|R|` on the
//! complex plane and the stability radius along a ray (the distance from
//! the origin to the boundary `|R| = 1` of the stability region).
//!
//! The one instance today is [`DOPRI5`]. A new explicit pair is a new
//! `const` here (and a stepper for it, see the module docs of
//! [`integrator`](super)).

use nalgebra::Complex;

/// An exact rational number `num / den` (`den > 0`, reduced), for tableau
/// coefficients as they are published.
///
/// The arithmetic is exact; it panics on overflow of the 128-bit numerator
/// or denominator (far beyond what the tableaux here need: the largest
/// intermediate denominator of DOPRI5's stability polynomial is below
/// 10¹⁸).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Ratio {
    num: i128,
    den: i128,
}

const fn gcd(mut a: i128, mut b: i128) -> i128 {
    if a < 0 {
        a = -a;
    }
    if b < 0 {
        b = -b;
    }
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

const fn mul_checked(a: i128, b: i128) -> i128 {
    match a.checked_mul(b) {
        Some(v) => v,
        None => panic!("Ratio arithmetic overflowed i128"),
    }
}

const fn add_checked(a: i128, b: i128) -> i128 {
    match a.checked_add(b) {
        Some(v) => v,
        None => panic!("Ratio arithmetic overflowed i128"),
    }
}

impl Ratio {
    /// 0.
    pub const ZERO: Ratio = Ratio { num: 0, den: 1 };
    /// 1.
    pub const ONE: Ratio = Ratio { num: 1, den: 1 };

    /// `num / den`, reduced. Panics if `den == 0`.
    pub const fn new(num: i128, den: i128) -> Ratio {
        assert!(den != 0, "Ratio with a zero denominator");
        let g = gcd(num, den);
        let (mut num, mut den) = if g == 0 { (0, 1) } else { (num / g, den / g) };
        if den < 0 {
            num = -num;
            den = -den;
        }
        Ratio { num, den }
    }

    /// The integer `n`.
    pub const fn int(n: i128) -> Ratio {
        Ratio { num: n, den: 1 }
    }

    /// Numerator (of the reduced fraction; carries the sign).
    pub const fn num(self) -> i128 {
        self.num
    }

    /// Denominator (of the reduced fraction; `> 0`).
    pub const fn den(self) -> i128 {
        self.den
    }

    /// `self + o`, exact.
    pub const fn add(self, o: Ratio) -> Ratio {
        let g = gcd(self.den, o.den);
        let l = mul_checked(self.den / g, o.den);
        Ratio::new(
            add_checked(
                mul_checked(self.num, l / self.den),
                mul_checked(o.num, l / o.den),
            ),
            l,
        )
    }

    /// `self − o`, exact.
    pub const fn sub(self, o: Ratio) -> Ratio {
        self.add(o.neg())
    }

    /// `−self`.
    pub const fn neg(self) -> Ratio {
        Ratio {
            num: -self.num,
            den: self.den,
        }
    }

    /// `self · o`, exact.
    pub const fn mul(self, o: Ratio) -> Ratio {
        let g1 = gcd(self.num, o.den);
        let g2 = gcd(o.num, self.den);
        let (g1, g2) = (if g1 == 0 { 1 } else { g1 }, if g2 == 0 { 1 } else { g2 });
        Ratio::new(
            mul_checked(self.num / g1, o.num / g2),
            mul_checked(self.den / g2, o.den / g1),
        )
    }

    /// `self / o`, exact. Panics if `o` is zero.
    pub const fn div(self, o: Ratio) -> Ratio {
        assert!(o.num != 0, "Ratio division by zero");
        self.mul(Ratio::new(o.den, o.num))
    }

    /// The nearest `f64` when numerator and denominator are at most 2⁵³ in
    /// magnitude (then both convert exactly and the one division rounds
    /// correctly: the same value as the literal `num.0 / den.0`); otherwise
    /// within a few units in the last place.
    pub const fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
}

impl std::fmt::Display for Ratio {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

/// An embedded explicit Runge–Kutta pair with `S` stages.
///
/// One step of size `h` from `(t, y)` evaluates the stages
/// `k_i = f(t + c_i h, y + h Σ_{j<i} a_ij k_j)`, advances with
/// `y_new = y + h Σ b_i k_i` and estimates the local error by
/// `h Σ (b_i − b̂_i) k_i` ([`ButcherTableau::error_weights`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ButcherTableau<const S: usize> {
    /// Short name, e.g. `"DOPRI5"`.
    pub name: &'static str,
    /// Where the coefficients are published.
    pub source: &'static str,
    /// Order of the solution that advances the step (weights `b`).
    pub order: u32,
    /// Order of the embedded solution (weights `b̂`).
    pub embedded_order: u32,
    /// Nodes `c_i` (fractions of the step).
    pub c: [Ratio; S],
    /// Coupling coefficients `a_ij`, strictly lower triangular (explicit).
    pub a: [[Ratio; S]; S],
    /// Weights `b_i` of the solution that advances the step.
    pub b: [Ratio; S],
    /// Weights `b̂_i` of the embedded solution (for the error estimate).
    pub b_hat: [Ratio; S],
    /// Dense-output coefficients `d_i` of the continuous extension, in the
    /// form of Hairer's `CONTD5` (see `integrator/dense.rs`): with
    /// `θ = (t − t_n)/h`,
    /// `u(θ) = y_n + θ (Δ + (1−θ)(h k_1 − Δ + θ (2Δ − h(k_1 + k_S) + (1−θ) h Σ d_i k_i)))`,
    /// `Δ = y_{n+1} − y_n`.
    pub dense: [Ratio; S],
    /// First same as last: `c_S = 1` and `a_Sj = b_j`, so the last stage is
    /// `f(t + h, y_new)` and serves as the first stage of the next step.
    pub fsal: bool,
}

const fn r(num: i128, den: i128) -> Ratio {
    Ratio::new(num, den)
}

const Z: Ratio = Ratio::ZERO;

/// The Dormand–Prince 5(4) pair, `DOPRI5`: 7 stages, FSAL, local
/// extrapolation (advances with the 5th-order weights), 4th-order dense
/// output.
pub const DOPRI5: ButcherTableau<7> = ButcherTableau {
    name: "DOPRI5",
    source: "J. R. Dormand and P. J. Prince, \"A family of embedded Runge-Kutta formulae\", \
             J. Comp. Appl. Math. 6(1), 19-26 (1980); E. Hairer, S. P. Norsett and G. Wanner, \
             Solving Ordinary Differential Equations I, 2nd ed., Springer (1993), Table II.5.2, \
             and the dense output CONTD5 of their Fortran code DOPRI5",
    order: 5,
    embedded_order: 4,
    c: [
        r(0, 1),
        r(1, 5),
        r(3, 10),
        r(4, 5),
        r(8, 9),
        r(1, 1),
        r(1, 1),
    ],
    a: [
        [Z; 7],
        [r(1, 5), Z, Z, Z, Z, Z, Z],
        [r(3, 40), r(9, 40), Z, Z, Z, Z, Z],
        [r(44, 45), r(-56, 15), r(32, 9), Z, Z, Z, Z],
        [
            r(19372, 6561),
            r(-25360, 2187),
            r(64448, 6561),
            r(-212, 729),
            Z,
            Z,
            Z,
        ],
        [
            r(9017, 3168),
            r(-355, 33),
            r(46732, 5247),
            r(49, 176),
            r(-5103, 18656),
            Z,
            Z,
        ],
        [
            r(35, 384),
            Z,
            r(500, 1113),
            r(125, 192),
            r(-2187, 6784),
            r(11, 84),
            Z,
        ],
    ],
    b: [
        r(35, 384),
        Z,
        r(500, 1113),
        r(125, 192),
        r(-2187, 6784),
        r(11, 84),
        Z,
    ],
    b_hat: [
        r(5179, 57600),
        Z,
        r(7571, 16695),
        r(393, 640),
        r(-92097, 339200),
        r(187, 2100),
        r(1, 40),
    ],
    dense: [
        r(-12715105075, 11282082432),
        Z,
        r(87487479700, 32700410799),
        r(-10690763975, 1880347072),
        r(701980252875, 199316789632),
        r(-1453857185, 822651844),
        r(69997945, 29380423),
    ],
    fsal: true,
};

impl<const S: usize> ButcherTableau<S> {
    /// Number of stages.
    pub const fn stages(&self) -> usize {
        S
    }

    /// Error weights `e_i = b_i − b̂_i`, exact (the local error estimate is
    /// `h Σ e_i k_i`).
    pub const fn error_weights(&self) -> [Ratio; S] {
        let mut e = [Ratio::ZERO; S];
        let mut i = 0;
        while i < S {
            e[i] = self.b[i].sub(self.b_hat[i]);
            i += 1;
        }
        e
    }

    /// The stability polynomial `R(z) = Σ_k c_k z^k` of the weights `b`,
    /// `c_0 = 1`, `c_k = bᵀ A^{k−1} 𝟙`, computed exactly (trailing zero
    /// coefficients dropped).
    pub fn stability_polynomial(&self) -> StabilityPolynomial {
        let mut exact = vec![Ratio::ONE];
        let mut v = [Ratio::ONE; S]; // A^{k-1} 1
        for _ in 0..S {
            let mut ck = Ratio::ZERO;
            for (b, x) in self.b.iter().zip(&v) {
                ck = ck.add(b.mul(*x));
            }
            exact.push(ck);
            let mut w = [Ratio::ZERO; S];
            for (i, wi) in w.iter_mut().enumerate() {
                for (a, x) in self.a[i].iter().zip(&v) {
                    *wi = wi.add(a.mul(*x));
                }
            }
            v = w;
        }
        while exact.len() > 1 && exact.last() == Some(&Ratio::ZERO) {
            exact.pop();
        }
        StabilityPolynomial::from_exact(exact)
    }
}

/// The linear stability polynomial `R(z) = Σ_k c_k z^k` of a Runge–Kutta
/// method: one step of `y' = λ y` with `z = hλ` multiplies `y` by `R(z)`,
/// and the step is stable for that mode when `|R(z)| <= 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityPolynomial {
    exact: Vec<Ratio>,
    coefficients: Vec<f64>,
}

/// Step of the outward march of [`StabilityPolynomial::radius_along`].
const RADIUS_MARCH: f64 = 1e-3;
/// Largest radius [`StabilityPolynomial::radius_along`] looks at.
const RADIUS_MAX: f64 = 10.0;
/// Slack on `|R| <= 1` in [`StabilityPolynomial::radius_along`] (so that
/// round-off at `|R| = 1`, e.g. near the origin on the imaginary axis,
/// does not end the march).
const RADIUS_SLACK: f64 = 1e-12;

impl StabilityPolynomial {
    /// The polynomial with exact coefficients `exact[k]` of `z^k`.
    pub fn from_exact(exact: Vec<Ratio>) -> Self {
        let coefficients = exact.iter().map(|c| c.to_f64()).collect();
        Self {
            exact,
            coefficients,
        }
    }

    /// Exact coefficients, `[c_0, c_1, …]`.
    pub fn exact_coefficients(&self) -> &[Ratio] {
        &self.exact
    }

    /// Coefficients as `f64` (each the nearest double to the exact value).
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// Degree of the polynomial.
    pub fn degree(&self) -> usize {
        self.coefficients.len() - 1
    }

    /// `R(z)` by Horner's rule in complex arithmetic.
    pub fn eval(&self, z: Complex<f64>) -> Complex<f64> {
        let (re, im) = (z.re, z.im);
        let (mut pr, mut pi) = (0.0, 0.0);
        for &c in self.coefficients.iter().rev() {
            let (nr, ni) = (pr * re - pi * im + c, pr * im + pi * re);
            pr = nr;
            pi = ni;
        }
        Complex::new(pr, pi)
    }

    /// The amplification factor `|R(z)|`.
    pub fn abs(&self, z: Complex<f64>) -> f64 {
        let w = self.eval(z);
        (w.re * w.re + w.im * w.im).sqrt()
    }

    /// Stability radius along the ray `z = r d`, `r > 0`: the first `r` at
    /// which `|R(r d)|` exceeds 1 (`+1e-12` for round-off), found by a march
    /// in steps of `1e-3` and 60 bisections; at most 10. Pass a unit
    /// direction `d` to get the distance from the origin to the boundary of
    /// the stability region.
    pub fn radius_along(&self, d: Complex<f64>) -> f64 {
        let stable = |r: f64| self.abs(Complex::new(r * d.re, r * d.im)) <= 1.0 + RADIUS_SLACK;
        let mut r = RADIUS_MARCH;
        while r < RADIUS_MAX && stable(r) {
            r += RADIUS_MARCH;
        }
        let (mut lo, mut hi) = (r - RADIUS_MARCH, r);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if stable(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Stability radius along the eigenvalue direction of a damped mode with
    /// damping ratio `zeta`, `λ ∝ −ζ + i √(1 − ζ²)` (ζ clamped to `[0, 1]`:
    /// 0 is the imaginary axis, 1 and above the negative real axis, where an
    /// overdamped mode's eigenvalues lie).
    pub fn radius_for_damping_ratio(&self, zeta: f64) -> f64 {
        let z = zeta.clamp(0.0, 1.0);
        self.radius_along(Complex::new(-z, (1.0 - z * z).sqrt()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_arithmetic_is_exact_and_reduced() {
        let a = Ratio::new(6, -8);
        assert_eq!((a.num(), a.den()), (-3, 4));
        assert_eq!(a.add(Ratio::new(1, 4)), Ratio::new(-1, 2));
        assert_eq!(a.mul(Ratio::new(-8, 3)), Ratio::int(2));
        assert_eq!(a.sub(a), Ratio::ZERO);
        assert_eq!(a.div(a), Ratio::ONE);
        assert_eq!(Ratio::new(0, -5), Ratio::ZERO);
        assert_eq!(Ratio::new(1, 3).to_f64(), 1.0 / 3.0);
        assert_eq!(Ratio::new(-17253, 339200).to_string(), "-17253/339200");
    }

    #[test]
    fn coefficients_convert_to_the_literal_quotients() {
        // The values the unrolled DOPRI5 step used as literals before the
        // tableau was public.
        assert_eq!(DOPRI5.a[4][1].to_f64(), -25360.0 / 2187.0);
        assert_eq!(DOPRI5.error_weights()[0].to_f64(), 71.0 / 57600.0);
        assert_eq!(DOPRI5.error_weights()[4].to_f64(), -17253.0 / 339200.0);
        assert_eq!(DOPRI5.error_weights()[6].to_f64(), -1.0 / 40.0);
        assert_eq!(DOPRI5.dense[4].to_f64(), 701980252875.0 / 199316789632.0);
    }
}

/// A Rosenbrock-W method with `S` stages, as published (Hairer & Wanner,
/// *Solving ODEs II*, §IV.7, eq. 7.4, with `J` replaced by any matrix `W`
/// for a W-method):
///
/// ```text
/// (I − h γ W) k_i = h f(t + α_i h, y + Σ_{j<i} α_ij k_j) + h W Σ_{j<i} γ_ij k_j
/// y_new = y + Σ b_i k_i,      ŷ_new = y + Σ b̂_i k_i (error estimate)
/// ```
///
/// with `α_i = Σ_j α_ij`. The coefficients are the published decimals
/// (these methods have irrational coefficients). The stepper
/// ([`Rosenbrock`](super::Rosenbrock)) uses the transformed form of
/// Hairer & Wanner (eq. 7.4'), computed from these by
/// [`RosenbrockTableau::transformed`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RosenbrockTableau<const S: usize> {
    /// Short name, e.g. `"ROS34PW2"`.
    pub name: &'static str,
    /// Where the coefficients are published.
    pub source: &'static str,
    /// Order of the solution that advances the step (weights `b`), for any
    /// `W` (a W-method) unless [`RosenbrockTableau::w_method`] is false.
    pub order: u32,
    /// Order of the embedded solution (weights `b̂`).
    pub embedded_order: u32,
    /// Whether the order holds for any `W` (a W-method) rather than only
    /// for the exact Jacobian.
    pub w_method: bool,
    /// The diagonal `γ = γ_ii`, the same for every stage.
    pub gamma: f64,
    /// `α_ij`, strictly lower triangular.
    pub alpha: [[f64; S]; S],
    /// `γ_ij` below the diagonal (the diagonal is [`RosenbrockTableau::gamma`]).
    pub gamma_ij: [[f64; S]; S],
    /// Weights `b_i`.
    pub b: [f64; S],
    /// Embedded weights `b̂_i`.
    pub b_hat: [f64; S],
}

/// The transformed coefficients of a [`RosenbrockTableau`] (Hairer &
/// Wanner II, §IV.7, eq. 7.4'): with `Γ = (γ_ij)` including its diagonal,
/// `a = A Γ⁻¹`, `c_ij = −(Γ⁻¹)_ij` (j < i), `m = bᵀ Γ⁻¹`, `m̂ = b̂ᵀ Γ⁻¹`, the
/// stage equations become
///
/// ```text
/// (1/(h γ) I − W) u_i = f(t + α_i h, y + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij / h) u_j
/// y_new = y + Σ m_i u_i,     error = Σ (m_i − m̂_i) u_i
/// ```
///
/// so that one factorisation of `1/(hγ) I − W` serves every stage and no
/// product with `W` is needed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RosenbrockCoefficients<const S: usize> {
    /// `γ`.
    pub gamma: f64,
    /// Stage times `α_i = Σ_j α_ij` (fractions of the step).
    pub alpha_sum: [f64; S],
    /// `a = A Γ⁻¹`, strictly lower triangular.
    pub a: [[f64; S]; S],
    /// `c_ij = −(Γ⁻¹)_ij`, strictly lower triangular.
    pub c: [[f64; S]; S],
    /// `m = bᵀ Γ⁻¹`.
    pub m: [f64; S],
    /// `m − m̂`, the weights of the error estimate.
    pub e: [f64; S],
}

impl<const S: usize> RosenbrockTableau<S> {
    /// Number of stages.
    pub const fn stages(&self) -> usize {
        S
    }

    /// `Γ` with its diagonal.
    pub fn gamma_matrix(&self) -> [[f64; S]; S] {
        let mut g = self.gamma_ij;
        for (i, row) in g.iter_mut().enumerate() {
            row[i] = self.gamma;
        }
        g
    }

    /// The transformed coefficients (see [`RosenbrockCoefficients`]).
    pub fn transformed(&self) -> RosenbrockCoefficients<S> {
        // Γ⁻¹ of the lower-triangular Γ by forward substitution.
        let g = self.gamma_matrix();
        let mut inv = [[0.0; S]; S];
        for col in 0..S {
            for i in col..S {
                let mut s = if i == col { 1.0 } else { 0.0 };
                for (j, row) in inv.iter().enumerate().take(i).skip(col) {
                    s -= g[i][j] * row[col];
                }
                inv[i][col] = s / g[i][i];
            }
        }
        let mut a = [[0.0; S]; S];
        let mut c = [[0.0; S]; S];
        for i in 0..S {
            for j in 0..i {
                a[i][j] = (0..S).map(|k| self.alpha[i][k] * inv[k][j]).sum();
                c[i][j] = -inv[i][j];
            }
        }
        let m: [f64; S] = std::array::from_fn(|j| (0..S).map(|k| self.b[k] * inv[k][j]).sum());
        let m_hat: [f64; S] =
            std::array::from_fn(|j| (0..S).map(|k| self.b_hat[k] * inv[k][j]).sum());
        RosenbrockCoefficients {
            gamma: self.gamma,
            alpha_sum: std::array::from_fn(|i| self.alpha[i].iter().sum()),
            a,
            c,
            m,
            e: std::array::from_fn(|i| m[i] - m_hat[i]),
        }
    }

    /// The stability function `R(z) = 1 + z bᵀ (I − z B)⁻¹ 𝟙`, `B = (α_ij +
    /// γ_ij)` with the diagonal `γ` (Hairer & Wanner II, §IV.7, eq. 7.13),
    /// at complex `z` (`∞` is `R(∞) = 1 − bᵀ B⁻¹ 𝟙`, which is 0 for an
    /// L-stable method); with `weights` = `b` or `b̂`.
    pub fn stability_function(&self, weights: &[f64; S], z: Complex<f64>) -> Complex<f64> {
        let mut beta = self.gamma_matrix();
        for (i, row) in beta.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate().take(i) {
                *v += self.alpha[i][j];
            }
        }
        // Solve (I − z B) x = 𝟙 by forward substitution (B lower triangular).
        let one = Complex::new(1.0, 0.0);
        let mut x = [Complex::new(0.0, 0.0); S];
        for i in 0..S {
            let mut s = one;
            for j in 0..i {
                s += z * beta[i][j] * x[j];
            }
            x[i] = s / (one - z * beta[i][i]);
        }
        one + z * (0..S).map(|i| weights[i] * x[i]).sum::<Complex<f64>>()
    }

    /// `R(∞) = 1 − wᵀ B⁻¹ 𝟙` of the weights `w` (0 for an L-stable method).
    pub fn stability_at_infinity(&self, weights: &[f64; S]) -> f64 {
        let mut beta = self.gamma_matrix();
        for (i, row) in beta.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate().take(i) {
                *v += self.alpha[i][j];
            }
        }
        let mut x = [0.0; S];
        for i in 0..S {
            let s: f64 = 1.0 - (0..i).map(|j| beta[i][j] * x[j]).sum::<f64>();
            x[i] = s / beta[i][i];
        }
        1.0 - (0..S).map(|i| weights[i] * x[i]).sum::<f64>()
    }
}

/// ROS34PW2 (Rang & Angermann 2005): a 4-stage Rosenbrock-W method of order
/// 3 with an embedded method of order 2; L-stable, stiffly accurate
/// (`b_i = α_4i + γ_4i`), and of order 3 for any `W`. The coefficients as
/// published (Table 3 of the paper, 17 significant digits).
#[allow(clippy::excessive_precision)]
pub const ROS34PW2: RosenbrockTableau<4> = RosenbrockTableau {
    name: "ROS34PW2",
    source: "J. Rang and L. Angermann, \"New Rosenbrock W-methods of order 3 for partial \
             differential algebraic equations of index 1\", BIT Numerical Mathematics 45 \
             (2005) 761-787, Table 3",
    order: 3,
    embedded_order: 2,
    w_method: true,
    gamma: 4.3586652150845900e-01,
    alpha: [
        [0.0, 0.0, 0.0, 0.0],
        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    gamma_ij: [
        [0.0, 0.0, 0.0, 0.0],
        [-8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [-9.0338057013044082e-01, 5.4180672388095326e-02, 0.0, 0.0],
        [
            2.4212380706095346e-01,
            -1.2232505839045147e+00,
            5.4526025533510214e-01,
            0.0,
        ],
    ],
    b: [
        2.4212380706095346e-01,
        -1.2232505839045147e+00,
        1.5452602553351020e+00,
        4.3586652150845900e-01,
    ],
    b_hat: [
        3.7810903145819369e-01,
        -9.6042292212423178e-02,
        5.0000000000000000e-01,
        2.1793326075422950e-01,
    ],
};

/// RODAS4P (Steinebach 1995, also "RODASP"): a 6-stage Rosenbrock method of
/// order 4 with an embedded method of order 3; L-stable and stiffly
/// accurate (both the solution and the embedded solution are stage
/// values: `y_new = y + Σ a_6j u_j + u_6`, the error estimate is `u_6`).
/// Order 4 needs the exact Jacobian (it is not a W-method); with an
/// approximate `W` the order drops, which is why
/// [`RosenbrockTableau::w_method`] is false.
///
/// Steinebach published the method in the transformed form (the
/// coefficients `a_ij`, `c_ij`, `γ` and the stage times, as in Hairer's
/// `rodas.f`, where RODAS4P is its third coefficient set). The values
/// here are that form converted to the form of [`RosenbrockTableau`] in
/// 40-digit arithmetic (`Γ = (diag(1/γ) − C)⁻¹`, `α = a Γ`, `b = m Γ`)
/// and rounded to 17 digits; a test checks that
/// [`RosenbrockTableau::transformed`] gives the published decimals back
/// and that the published `γ_i = Σ_j γ_ij` (0.25, −0.5, −0.023504,
/// −0.0362, 0, 0) follow.
#[allow(clippy::excessive_precision)]
pub const RODAS4P: RosenbrockTableau<6> = RosenbrockTableau {
    name: "RODAS4P",
    source: "G. Steinebach, \"Order-reduction of ROW-methods for DAEs and method of lines \
             applications\", Preprint 1741, FB Mathematik, TH Darmstadt (1995); transformed \
             coefficients as in E. Hairer, rodas.f (RODAS4P coefficient set)",
    order: 4,
    embedded_order: 3,
    w_method: false,
    gamma: 0.25,
    alpha: [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [7.5000000000000000e-01, 0.0, 0.0, 0.0, 0.0, 0.0],
        [
            8.6120400814155132e-02,
            1.2387959918584487e-01,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            7.7493453550732516e-01,
            1.4926515495087028e-01,
            -2.9419969045819550e-01,
            0.0,
            0.0,
            0.0,
        ],
        [
            5.3087466826461451e+00,
            1.3308921400372704e+00,
            -5.3741378116555651e+00,
            -2.6550101102785023e-01,
            0.0,
            0.0,
        ],
        [
            -1.7644376487744868e+00,
            -4.7475655720630344e-01,
            2.3696918469158055e+00,
            6.1950235906498352e-01,
            2.5000000000000000e-01,
            0.0,
        ],
    ],
    gamma_ij: [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-7.5000000000000000e-01, 0.0, 0.0, 0.0, 0.0, 0.0],
        [
            -1.3551240081415505e-01,
            -1.3799159918584489e-01,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            -1.2569840048950807e+00,
            -2.5014471050642584e-01,
            1.2209287154015063e+00,
            0.0,
            0.0,
            0.0,
        ],
        [
            -7.0731843314206317e+00,
            -1.8056486972435737e+00,
            7.7438296585713706e+00,
            8.8500337009283370e-01,
            0.0,
            0.0,
        ],
        [
            1.6840692779853743e+00,
            4.1826594361385699e-01,
            -1.8814062168730106e+00,
            -1.1378614758336444e-01,
            -3.5714285714285732e-01,
            0.0,
        ],
    ],
    b: [
        -8.0368370789112603e-02,
        -5.6490613592446476e-02,
        4.8828563004279502e-01,
        5.0571621148161905e-01,
        -1.0714285714285732e-01,
        2.5000000000000000e-01,
    ],
    b_hat: [
        -1.7644376487744868e+00,
        -4.7475655720630344e-01,
        2.3696918469158055e+00,
        6.1950235906498352e-01,
        2.5000000000000000e-01,
        0.0,
    ],
};
