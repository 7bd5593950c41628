//! Jacobians of the right-hand side: the door for implicit and Rosenbrock
//! methods.
//!
//! The explicit methods never call these. A stiff method (e.g. a
//! Rosenbrock-W method, which solves `(I − h γ J) k = …` once per stage)
//! asks the system for its Jacobian `J = ∂f/∂y` through
//! [`OdeSystem::block_tridiagonal_jacobian`](super::OdeSystem::block_tridiagonal_jacobian)
//! (a bead chain couples each node to its two neighbours only, so with the
//! state ordered node by node `J` is block tridiagonal) or, matrix-free,
//! through
//! [`OdeSystem::jacobian_vector_product`](super::OdeSystem::jacobian_vector_product).
//! A system that provides neither returns [`JacobianUnavailable`] (the
//! default), and such a method must then refuse it or fall back to finite
//! differences.

/// The system does not provide the requested Jacobian (the default of the
/// [`OdeSystem`](super::OdeSystem) Jacobian methods).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the system does not provide this Jacobian")]
pub struct JacobianUnavailable;

/// A square block-tridiagonal matrix: `blocks` diagonal blocks of size
/// `block × block`, with the blocks just below and above them. Every block
/// is stored row-major.
///
/// Row block `i` couples to column blocks `i − 1` ([`lower`](Self::lower),
/// for `i >= 1`), `i` ([`diag`](Self::diag)) and `i + 1`
/// ([`upper`](Self::upper), for `i + 1 < blocks`).
#[derive(Clone, Debug, PartialEq)]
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
}
