//! Jacobians of the right-hand side and the linear algebra of the stiff
//! methods: the door for linearly implicit (Rosenbrock-W) methods.
//!
//! The explicit methods never call these. A Rosenbrock-W method solves
//! `(σ I − W) u = r`, `σ = 1/(hγ)`, once per stage with one factorisation
//! per step attempt, `W ≈ J = ∂f/∂y`. A system says how it provides `W`
//! ([`WSupport`], from
//! [`OdeSystem::w_support`](super::OdeSystem::w_support)): as a dense
//! matrix, which the method factors with [`DenseLu`] (small test problems),
//! or with its own factorisation (the bead chain: its `W` reduces to a
//! block-tridiagonal matrix of 3×3 blocks, factored in O(n) by
//! [`BlockTridiagonal::factor`]). A system that provides neither returns
//! [`JacobianUnavailable`] (the default), and the methods refuse it.

/// The system does not provide the requested Jacobian (the default of the
/// [`OdeSystem`](super::OdeSystem) Jacobian methods).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the system does not provide this Jacobian")]
pub struct JacobianUnavailable;

/// How a system provides the matrix `W` of a linearly implicit method (see
/// the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WSupport {
    /// Not at all (the default): linearly implicit methods refuse the
    /// system.
    None,
    /// A dense Jacobian from
    /// [`OdeSystem::dense_jacobian`](super::OdeSystem::dense_jacobian),
    /// factored by the method ([`DenseLu`]); for small systems.
    Dense,
    /// The system's own `W` and factorisation
    /// ([`OdeSystem::w_update`](super::OdeSystem::w_update),
    /// [`OdeSystem::w_factor`](super::OdeSystem::w_factor),
    /// [`OdeSystem::w_solve`](super::OdeSystem::w_solve)).
    Own,
}

/// What an [`OdeSystem::w_update`](super::OdeSystem::w_update) cost and
/// found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WUpdate {
    /// Right-hand-side evaluations it made (finite differences), counted in
    /// [`Stats::rhs_evals`](super::Stats::rhs_evals).
    pub rhs_evals: u64,
    /// An upper bound on the spectral radius of `W`, 1/s (e.g. from
    /// Gershgorin's theorem): what decides whether an explicit method would
    /// be stable at a given step.
    pub spectral_radius_bound: f64,
}

/// The matrix to factor was singular (or not finite).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("singular or non-finite matrix")]
pub struct Singular;

/// A square block-tridiagonal matrix: `blocks` diagonal blocks of size
/// `block × block`, with the blocks just below and above them. Every block
/// is stored row-major.
///
/// Row block `i` couples to column blocks `i − 1` ([`lower`](Self::lower),
/// for `i >= 1`), `i` ([`diag`](Self::diag)) and `i + 1`
/// ([`upper`](Self::upper), for `i + 1 < blocks`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlockTridiagonal {
    block: usize,
    blocks: usize,
    /// `blocks − 1` blocks, row block 1.. (column block i − 1).
    lower: Vec<f64>,
    /// `blocks` blocks.
    diag: Vec<f64>,
    /// `blocks − 1` blocks, row block 0.. (column block i + 1).
    upper: Vec<f64>,
}

impl BlockTridiagonal {
    /// The zero matrix with `blocks` diagonal blocks of size `block`.
    pub fn zeros(blocks: usize, block: usize) -> Self {
        let bb = block * block;
        let off = blocks.saturating_sub(1) * bb;
        Self {
            block,
            blocks,
            lower: vec![0.0; off],
            diag: vec![0.0; blocks * bb],
            upper: vec![0.0; off],
        }
    }

    /// Size of one block.
    pub fn block_size(&self) -> usize {
        self.block
    }

    /// Number of diagonal blocks.
    pub fn blocks(&self) -> usize {
        self.blocks
    }

    /// Dimension of the matrix, `blocks × block`.
    pub fn dim(&self) -> usize {
        self.blocks * self.block
    }

    /// Sets every entry to zero (keeps the storage).
    pub fn set_zero(&mut self) {
        for v in [&mut self.lower, &mut self.diag, &mut self.upper] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
    }

    fn range(&self, i: usize) -> std::ops::Range<usize> {
        let bb = self.block * self.block;
        i * bb..(i + 1) * bb
    }

    /// Diagonal block `i` (row-major).
    pub fn diag(&self, i: usize) -> &[f64] {
        &self.diag[self.range(i)]
    }

    /// Diagonal block `i`, mutable.
    pub fn diag_mut(&mut self, i: usize) -> &mut [f64] {
        let r = self.range(i);
        &mut self.diag[r]
    }

    /// Block (row `i`, column `i − 1`), `1 <= i < blocks`.
    pub fn lower(&self, i: usize) -> &[f64] {
        &self.lower[self.range(i - 1)]
    }

    /// Block (row `i`, column `i − 1`), mutable.
    pub fn lower_mut(&mut self, i: usize) -> &mut [f64] {
        let r = self.range(i - 1);
        &mut self.lower[r]
    }

    /// Block (row `i`, column `i + 1`), `i + 1 < blocks`.
    pub fn upper(&self, i: usize) -> &[f64] {
        &self.upper[self.range(i)]
    }

    /// Block (row `i`, column `i + 1`), mutable.
    pub fn upper_mut(&mut self, i: usize) -> &mut [f64] {
        let r = self.range(i);
        &mut self.upper[r]
    }

    /// `out = M x` (`x.len() == out.len() == self.dim()`).
    pub fn mul_vec(&self, x: &[f64], out: &mut [f64]) {
        let b = self.block;
        assert_eq!(x.len(), self.dim(), "BlockTridiagonal::mul_vec: x");
        assert_eq!(out.len(), self.dim(), "BlockTridiagonal::mul_vec: out");
        let mul_add = |m: &[f64], xs: &[f64], o: &mut [f64]| {
            for (r, o) in o.iter_mut().enumerate() {
                *o += m[r * b..(r + 1) * b]
                    .iter()
                    .zip(xs)
                    .map(|(a, v)| a * v)
                    .sum::<f64>();
            }
        };
        out.iter_mut().for_each(|o| *o = 0.0);
        for i in 0..self.blocks {
            let o = &mut out[i * b..(i + 1) * b];
            mul_add(self.diag(i), &x[i * b..(i + 1) * b], o);
            if i >= 1 {
                mul_add(self.lower(i), &x[(i - 1) * b..i * b], o);
            }
            if i + 1 < self.blocks {
                mul_add(self.upper(i), &x[(i + 1) * b..(i + 2) * b], o);
            }
        }
    }
}

/// Inverts the `b × b` row-major matrix `m` in place by Gauss–Jordan
/// elimination with partial pivoting (`scratch`: `b` entries).
fn invert_block(m: &mut [f64], b: usize, piv: &mut [usize]) -> Result<(), Singular> {
    // In-place Gauss–Jordan with row pivoting; column swaps undone at the end.
    for k in 0..b {
        let mut p = k;
        let mut best = m[k * b + k].abs();
        for r in k + 1..b {
            let v = m[r * b + k].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return Err(Singular);
        }
        piv[k] = p;
        if p != k {
            for c in 0..b {
                m.swap(k * b + c, p * b + c);
            }
        }
        let inv = 1.0 / m[k * b + k];
        m[k * b + k] = 1.0;
        for c in 0..b {
            m[k * b + c] *= inv;
        }
        for r in 0..b {
            if r != k {
                let f = m[r * b + k];
                if f != 0.0 {
                    m[r * b + k] = 0.0;
                    for c in 0..b {
                        m[r * b + c] -= f * m[k * b + c];
                    }
                }
            }
        }
    }
    for k in (0..b).rev() {
        let p = piv[k];
        if p != k {
            for r in 0..b {
                m.swap(r * b + k, r * b + p);
            }
        }
    }
    Ok(())
}

/// `out = a · x` for a `b × b` row-major block `a`.
#[inline]
fn block_mul_vec(a: &[f64], x: &[f64], out: &mut [f64], b: usize) {
    for r in 0..b {
        out[r] = (0..b).map(|c| a[r * b + c] * x[c]).sum();
    }
}

impl BlockTridiagonal {
    /// Factors the matrix in place by block LU without pivoting between
    /// blocks (Thomas' algorithm on blocks; each diagonal block inverted
    /// with partial pivoting): O(blocks · block³) operations, no allocation
    /// beyond `scratch` (`2 × block²` entries, plus `block` pivots in
    /// `piv`). Afterwards [`BlockTridiagonal::solve_factored`] solves with
    /// it; the entries are no longer those of the matrix.
    ///
    /// Stable for block diagonally dominant matrices, which `σ² M − σ C −
    /// K` of a bead chain is for the step sizes of a stiff method.
    pub fn factor(&mut self, scratch: &mut [f64], piv: &mut [usize]) -> Result<(), Singular> {
        let b = self.block;
        let bb = b * b;
        let (tmp, _) = scratch.split_at_mut(bb);
        for i in 0..self.blocks {
            if i > 0 {
                // L_i ← L_i D⁻¹_{i−1};  D_i ← D_i − L_i U_{i−1}.
                let (lo, dg, up) = (&mut self.lower, &mut self.diag, &self.upper);
                let l = &mut lo[(i - 1) * bb..i * bb];
                let dinv = &dg[(i - 1) * bb..i * bb];
                for r in 0..b {
                    for c in 0..b {
                        tmp[r * b + c] = (0..b).map(|k| l[r * b + k] * dinv[k * b + c]).sum();
                    }
                }
                l.copy_from_slice(tmp);
                let u = &up[(i - 1) * bb..i * bb];
                let (_, rest) = dg.split_at_mut(i * bb);
                let d = &mut rest[..bb];
                for r in 0..b {
                    for c in 0..b {
                        d[r * b + c] -= (0..b).map(|k| l[r * b + k] * u[k * b + c]).sum::<f64>();
                    }
                }
            }
            invert_block(&mut self.diag[i * bb..(i + 1) * bb], b, piv)?;
        }
        Ok(())
    }

    /// Solves `M x = r` in place (`x` holds `r` on entry) with the factors
    /// of [`BlockTridiagonal::factor`]; `scratch`: `2 × block` entries.
    pub fn solve_factored(&self, x: &mut [f64], scratch: &mut [f64]) {
        let b = self.block;
        let bb = b * b;
        let (t1, rest) = scratch.split_at_mut(b);
        let t2 = &mut rest[..b];
        // Forward: z_i = r_i − L_i z_{i−1}.
        for i in 1..self.blocks {
            let (prev, cur) = x.split_at_mut(i * b);
            block_mul_vec(
                &self.lower[(i - 1) * bb..i * bb],
                &prev[(i - 1) * b..],
                t1,
                b,
            );
            for r in 0..b {
                cur[r] -= t1[r];
            }
        }
        // Backward: x_i = D⁻¹_i (z_i − U_i x_{i+1}).
        for i in (0..self.blocks).rev() {
            if i + 1 < self.blocks {
                let (cur, next) = x.split_at_mut((i + 1) * b);
                block_mul_vec(&self.upper[i * bb..(i + 1) * bb], &next[..b], t1, b);
                for r in 0..b {
                    cur[i * b + r] -= t1[r];
                }
            }
            t2.copy_from_slice(&x[i * b..(i + 1) * b]);
            block_mul_vec(
                &self.diag[i * bb..(i + 1) * bb],
                t2,
                &mut x[i * b..(i + 1) * b],
                b,
            );
        }
    }
}

/// A dense LU factorisation with partial pivoting of an `n × n` row-major
/// matrix, for the small systems of [`WSupport::Dense`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    piv: Vec<usize>,
}

impl DenseLu {
    /// Storage for `n × n` matrices.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            lu: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// Factors `σ I − J` (`jac` row-major, `n²` entries).
    pub fn factor_shifted(&mut self, sigma: f64, jac: &[f64]) -> Result<(), Singular> {
        let n = self.n;
        for (o, j) in self.lu.iter_mut().zip(jac) {
            *o = -j;
        }
        for i in 0..n {
            self.lu[i * n + i] += sigma;
        }
        for k in 0..n {
            let (mut p, mut best) = (k, self.lu[k * n + k].abs());
            for r in k + 1..n {
                let v = self.lu[r * n + k].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return Err(Singular);
            }
            self.piv[k] = p;
            if p != k {
                for c in 0..n {
                    self.lu.swap(k * n + c, p * n + c);
                }
            }
            let inv = 1.0 / self.lu[k * n + k];
            for r in k + 1..n {
                let f = self.lu[r * n + k] * inv;
                self.lu[r * n + k] = f;
                if f != 0.0 {
                    for c in k + 1..n {
                        self.lu[r * n + c] -= f * self.lu[k * n + c];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves with the last factorisation, in place.
    pub fn solve(&self, x: &mut [f64]) {
        let n = self.n;
        for k in 0..n {
            x.swap(k, self.piv[k]);
        }
        for r in 1..n {
            let s: f64 = (0..r).map(|c| self.lu[r * n + c] * x[c]).sum();
            x[r] -= s;
        }
        for r in (0..n).rev() {
            let s: f64 = (r + 1..n).map(|c| self.lu[r * n + c] * x[c]).sum();
            x[r] = (x[r] - s) / self.lu[r * n + r];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `mul_vec` against the dense product of the same matrix.
    #[test]
    fn product_matches_dense_matrix() {
        let (blocks, b) = (4, 2);
        let mut m = BlockTridiagonal::zeros(blocks, b);
        let n = m.dim();
        let mut dense = vec![vec![0.0; n]; n];
        let mut v = 1.0;
        for i in 0..blocks {
            for (cb, which) in [(i.wrapping_sub(1), 0), (i, 1), (i + 1, 2)] {
                if cb >= blocks {
                    continue;
                }
                for r in 0..b {
                    for c in 0..b {
                        v += 0.37;
                        let blk = match which {
                            0 => m.lower_mut(i),
                            1 => m.diag_mut(i),
                            _ => m.upper_mut(i),
                        };
                        blk[r * b + c] = v;
                        dense[i * b + r][cb * b + c] = v;
                    }
                }
            }
        }
        let x: Vec<f64> = (0..n).map(|k| (k as f64 * 0.7).sin()).collect();
        let mut got = vec![0.0; n];
        m.mul_vec(&x, &mut got);
        for (r, g) in got.iter().enumerate() {
            let want: f64 = dense[r].iter().zip(&x).map(|(a, v)| a * v).sum();
            assert!((g - want).abs() < 1e-12, "row {r}: {g} vs {want}");
        }
        m.set_zero();
        m.mul_vec(&x, &mut got);
        assert!(got.iter().all(|&g| g == 0.0));
    }

    /// A diagonally dominant block-tridiagonal system solved by the block LU
    /// reproduces its right-hand side (residual of the product).
    #[test]
    fn val_block_lu_solves_to_round_off() {
        for (blocks, b) in [(1, 3), (2, 3), (7, 3), (5, 2), (4, 1)] {
            let mut m = BlockTridiagonal::zeros(blocks, b);
            let mut v = 0.3;
            for i in 0..blocks {
                for r in 0..b {
                    for c in 0..b {
                        v = (v * 7.3f64 + 0.11).fract();
                        m.diag_mut(i)[r * b + c] = v - 0.5 + if r == c { 4.0 } else { 0.0 };
                        if i > 0 {
                            m.lower_mut(i)[r * b + c] = v * 0.7 - 0.3;
                        }
                        if i + 1 < blocks {
                            m.upper_mut(i)[r * b + c] = 0.4 - v * 0.6;
                        }
                    }
                }
            }
            let n = m.dim();
            let r: Vec<f64> = (0..n).map(|k| (k as f64 * 1.3).cos()).collect();
            let orig = m.clone();
            let mut x = r.clone();
            let mut scratch = vec![0.0; 2 * b * b];
            let mut piv = vec![0; b];
            m.factor(&mut scratch, &mut piv).unwrap();
            m.solve_factored(&mut x, &mut scratch);
            let mut back = vec![0.0; n];
            orig.mul_vec(&x, &mut back);
            for (a, w) in back.iter().zip(&r) {
                assert!((a - w).abs() < 1e-12, "{blocks}x{b}: {a} vs {w}");
            }
        }
    }

    /// The dense LU of σI − J against the product.
    #[test]
    fn val_dense_lu_solves_shifted_system() {
        let n = 5;
        let jac: Vec<f64> = (0..n * n).map(|k| ((k * 37 % 11) as f64) - 5.0).collect();
        let sigma = 0.7;
        let mut lu = DenseLu::new(n);
        lu.factor_shifted(sigma, &jac).unwrap();
        let r: Vec<f64> = (0..n).map(|k| k as f64 - 1.5).collect();
        let mut x = r.clone();
        lu.solve(&mut x);
        for i in 0..n {
            let ax: f64 = sigma * x[i] - (0..n).map(|j| jac[i * n + j] * x[j]).sum::<f64>();
            assert!((ax - r[i]).abs() < 1e-10, "row {i}: {ax} vs {}", r[i]);
        }
        assert_eq!(
            DenseLu::new(2).factor_shifted(0.0, &[0.0; 4]),
            Err(Singular)
        );
    }
}
