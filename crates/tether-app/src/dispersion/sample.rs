//! Seeded sample points in the unit hypercube (0, 1)^d: plain Monte Carlo,
//! Latin hypercube, Owen-scrambled Sobol' and Saltelli's design for Sobol'
//! indices, and the Gaussian copula that correlates them.
//!
//! Every point is a function of (seed, run index) alone (the Latin
//! hypercube's permutations are drawn once from the seed), never of the
//! order runs are computed in: the same seed gives the same points, bit for
//! bit, on any number of threads or cluster workers, and any range of runs
//! can be generated on its own ([`Sampler::point`]).
//!
//! Generators: ChaCha12 ([`rand_chacha`]) with one stream per run (Monte
//! Carlo, the Latin hypercube's jitter, the Sobol' points' low bits) and
//! the Burley hash-based Owen scrambling of Sobol' sequences
//! ([`sobol_burley`], at most 2^16 points of at most 256 dimensions).

use rand_chacha::ChaCha12Rng;
use rand_core::{RngCore, SeedableRng};

use super::dist::{normal_cdf, normal_quantile};

/// The most points of a Sobol' sequence (and base samples of a Saltelli
/// design): the length `sobol_burley` supports.
pub const MAX_SOBOL_POINTS: usize = 1 << 16;

/// The most dimensions of a Sobol' point (twice the inputs for Saltelli).
pub const MAX_SOBOL_DIMS: usize = 256;

/// How the points are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Independent pseudo-random points.
    MonteCarlo,
    /// Latin hypercube: in each dimension exactly one point per stratum
    /// `[k/N, (k+1)/N)`, placed at random inside it.
    LatinHypercube,
    /// An Owen-scrambled Sobol' sequence (low discrepancy; N ≤ 65536).
    Sobol,
    /// Saltelli's design for Sobol' indices on a Sobol' sequence of 2d
    /// dimensions: for each of N base points, the runs A, B and AB₁ … AB_d
    /// (A with its i-th coordinate from B), N·(d + 2) runs in that order.
    Saltelli,
}

impl Method {
    /// The name in a spec (`monte-carlo`, `lhs`, `sobol`, `saltelli`).
    pub fn name(self) -> &'static str {
        match self {
            Method::MonteCarlo => "monte-carlo",
            Method::LatinHypercube => "lhs",
            Method::Sobol => "sobol",
            Method::Saltelli => "saltelli",
        }
    }

    /// The method named `s`.
    pub fn parse(s: &str) -> Option<Method> {
        Some(match s {
            "monte-carlo" | "mc" => Method::MonteCarlo,
            "lhs" | "latin-hypercube" => Method::LatinHypercube,
            "sobol" => Method::Sobol,
            "saltelli" => Method::Saltelli,
            _ => return None,
        })
    }

    /// The number of runs of `n` samples of `d` inputs (N·(d + 2) for
    /// Saltelli, else N).
    pub fn runs(self, n: usize, d: usize) -> usize {
        match self {
            Method::Saltelli => n.saturating_mul(d + 2),
            _ => n,
        }
    }
}

/// A ChaCha12 stream of `seed`: `stream` picks one of 2^64 independent
/// sequences (the run index, or a tag for other uses).
pub fn stream(seed: u64, stream: u64) -> ChaCha12Rng {
    let mut r = ChaCha12Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// A uniform number in (0, 1) (never 0 or 1: 53 random bits, centred).
pub fn open01(r: &mut impl RngCore) -> f64 {
    ((r.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// Streams of the Latin hypercube's jitter and the Sobol' low bits start
/// here (far from the small tags of the permutations and bootstraps).
const RUN_STREAMS: u64 = 1 << 40;

/// The points of a study: `n` samples of `d` dimensions by `method` from
/// `seed`.
#[derive(Debug, Clone)]
pub struct Sampler {
    method: Method,
    n: usize,
    d: usize,
    seed: u64,
    /// Latin hypercube: the stratum of sample i in dimension k is
    /// `perms[k][i]`.
    perms: Vec<Vec<u32>>,
}

impl Sampler {
    /// A sampler of `n` samples (base samples for Saltelli) of `d`
    /// dimensions (inputs). Fails when the method cannot give that many
    /// (Sobol': N ≤ 65536 and d ≤ 256; Saltelli: 2d ≤ 256).
    pub fn new(method: Method, n: usize, d: usize, seed: u64) -> Result<Sampler, String> {
        let dims = if method == Method::Saltelli { 2 * d } else { d };
        if matches!(method, Method::Sobol | Method::Saltelli) {
            if n > MAX_SOBOL_POINTS {
                return Err(format!(
                    "{} sampling gives at most {MAX_SOBOL_POINTS} points, got {n} (use lhs or monte-carlo)",
                    method.name()
                ));
            }
            if dims > MAX_SOBOL_DIMS {
                return Err(format!(
                    "{} sampling of {d} inputs needs {dims} Sobol' dimensions, at most {MAX_SOBOL_DIMS}",
                    method.name()
                ));
            }
        }
        if method == Method::LatinHypercube && n > u32::MAX as usize {
            return Err(format!("lhs sampling of {n} points: at most {}", u32::MAX));
        }
        let perms = if method == Method::LatinHypercube {
            (0..d)
                .map(|k| {
                    let mut r = stream(seed, k as u64);
                    let mut p: Vec<u32> = (0..n as u32).collect();
                    // Fisher–Yates with an unbiased bounded draw.
                    for i in (1..n).rev() {
                        let j = bounded(&mut r, i as u64 + 1) as usize;
                        p.swap(i, j);
                    }
                    p
                })
                .collect()
        } else {
            Vec::new()
        };
        Ok(Sampler {
            method,
            n,
            d,
            seed,
            perms,
        })
    }

    /// The sampling method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The number of samples (base samples for Saltelli).
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The number of runs ([`Method::runs`]).
    pub fn runs(&self) -> usize {
        self.method.runs(self.n, self.d)
    }

    /// The Saltelli block of run `j`: 0 for A, 1 for B, 2 + i for ABᵢ
    /// (always 0 for the other methods).
    pub fn block(&self, j: usize) -> usize {
        match self.method {
            Method::Saltelli => j % (self.d + 2),
            _ => 0,
        }
    }

    /// The point of run `j` (`0 <= j < runs()`), d numbers in (0, 1).
    pub fn point(&self, j: usize) -> Vec<f64> {
        let d = self.d;
        match self.method {
            Method::MonteCarlo => {
                let mut r = stream(self.seed, RUN_STREAMS + j as u64);
                (0..d).map(|_| open01(&mut r)).collect()
            }
            Method::LatinHypercube => {
                let mut r = stream(self.seed, RUN_STREAMS + j as u64);
                let n = self.n as f64;
                (0..d)
                    .map(|k| (self.perms[k][j] as f64 + open01(&mut r)) / n)
                    .collect()
            }
            Method::Sobol => self.sobol(j, 0..d, j),
            Method::Saltelli => {
                let (i, block) = (j / (d + 2), j % (d + 2));
                // The base point's own stream: A, B and every ABᵢ of base i
                // share their coordinates exactly.
                let a = self.sobol(i, 0..d, i);
                let b = self.sobol(i, d..2 * d, i);
                match block {
                    0 => a,
                    1 => b,
                    k => {
                        let mut ab = a;
                        ab[k - 2] = b[k - 2];
                        ab
                    }
                }
            }
        }
    }

    /// Dimensions `dims` of Sobol' point `i`: the scrambled 24-bit value
    /// with random low bits (from stream `tag`) so that the numbers are
    /// continuous f64 in (0, 1).
    fn sobol(&self, i: usize, dims: std::ops::Range<usize>, tag: usize) -> Vec<f64> {
        let mut r = stream(self.seed, RUN_STREAMS + tag as u64);
        let seed = (self.seed ^ (self.seed >> 32)) as u32;
        // Draw the low bits of every dimension up to the last one used so
        // that dimension k always gets the same ones.
        let low: Vec<f64> = (0..dims.end).map(|_| open01(&mut r)).collect();
        dims.map(|k| {
            let s = sobol_burley::sample(i as u32, k as u32, seed) as f64;
            (s + low[k] * (1.0 / (1u32 << 24) as f64)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON)
        })
        .collect()
    }
}

/// A uniform integer in `0..n` (n > 0), without modulo bias (Lemire).
pub fn bounded(r: &mut impl RngCore, n: u64) -> u64 {
    // 2^64 mod n: the low words below it are the biased ones.
    let threshold = n.wrapping_neg() % n;
    loop {
        let m = (r.next_u64() as u128) * (n as u128);
        if (m as u64) >= threshold {
            return (m >> 64) as u64;
        }
    }
}

/// A Gaussian copula: correlates the coordinates of a point through their
/// normal scores, z = Φ⁻¹(u), z' = L z, u' = Φ(z') with L the lower
/// Cholesky factor of the normal-score correlation matrix. Each marginal
/// stays exactly uniform (so every input keeps its distribution); the
/// rank correlation of inputs i, j becomes (6/π)·asin(R_ij / 2).
#[derive(Debug, Clone, PartialEq)]
pub struct Copula {
    /// Lower-triangular factor, row-major d×d.
    l: Vec<Vec<f64>>,
}

impl Copula {
    /// From a lower-triangular factor `l` (rows of unit length, so that
    /// L·Lᵀ has a unit diagonal).
    pub fn from_cholesky(l: Vec<Vec<f64>>) -> Result<Copula, String> {
        let d = l.len();
        for (i, row) in l.iter().enumerate() {
            if row.len() != d {
                return Err(format!(
                    "row {} has {} entries, expected {d}",
                    i + 1,
                    row.len()
                ));
            }
            if let Some((j, _)) = row.iter().enumerate().find(|(j, x)| *j > i && **x != 0.0) {
                return Err(format!(
                    "entry ({}, {}) above the diagonal is not 0: a Cholesky factor is lower-triangular",
                    i + 1,
                    j + 1
                ));
            }
            if row[i] <= 0.0 {
                return Err(format!("diagonal entry ({0}, {0}) must be > 0", i + 1));
            }
            let norm: f64 = row.iter().map(|x| x * x).sum();
            if (norm - 1.0).abs() > 1e-9 {
                return Err(format!(
                    "row {} has length {norm:.6}^½, expected 1 (L·Lᵀ must be a correlation matrix)",
                    i + 1
                ));
            }
        }
        Ok(Copula { l })
    }

    /// From a matrix of Spearman rank correlations between the inputs
    /// (symmetric, unit diagonal, entries in [-1, 1]): the normal-score
    /// correlation 2·sin(π ρ / 6), factored by Cholesky.
    pub fn from_rank_correlation(rho: &[Vec<f64>]) -> Result<Copula, String> {
        let d = rho.len();
        let mut r = vec![vec![0.0; d]; d];
        for i in 0..d {
            if rho[i].len() != d {
                return Err(format!(
                    "row {} has {} entries, expected {d}",
                    i + 1,
                    rho[i].len()
                ));
            }
            for j in 0..d {
                let x = rho[i][j];
                if i == j && x != 1.0 {
                    return Err(format!(
                        "diagonal entry ({0}, {0}) must be 1, got {x}",
                        i + 1
                    ));
                }
                if !(-1.0..=1.0).contains(&x) {
                    return Err(format!(
                        "entry ({}, {}) = {x}: a correlation is in [-1, 1]",
                        i + 1,
                        j + 1
                    ));
                }
                if rho[j][i] != x {
                    return Err(format!(
                        "not symmetric: ({0}, {1}) = {x} but ({1}, {0}) = {2}",
                        i + 1,
                        j + 1,
                        rho[j][i]
                    ));
                }
                r[i][j] = 2.0 * (std::f64::consts::PI * x / 6.0).sin();
            }
        }
        let mut l = vec![vec![0.0; d]; d];
        for i in 0..d {
            for j in 0..=i {
                let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
                if i == j {
                    let v = r[i][i] - s;
                    if v <= 1e-12 {
                        return Err(
                            "the matrix is not positive definite (no joint distribution has these correlations)"
                                .into(),
                        );
                    }
                    l[i][j] = v.sqrt();
                } else {
                    l[i][j] = (r[i][j] - s) / l[j][j];
                }
            }
        }
        Ok(Copula { l })
    }

    /// The correlated point of `u` (same length as the factor).
    pub fn apply(&self, u: &[f64]) -> Vec<f64> {
        let z: Vec<f64> = u.iter().map(|x| normal_quantile(*x)).collect();
        self.l
            .iter()
            .map(|row| {
                let zi: f64 = row.iter().zip(&z).map(|(a, b)| a * b).sum();
                normal_cdf(zi).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Kolmogorov–Smirnov distance of `x` from the uniform on (0, 1).
    fn ks_uniform(mut x: Vec<f64>) -> f64 {
        x.sort_by(f64::total_cmp);
        let n = x.len() as f64;
        x.iter()
            .enumerate()
            .map(|(i, v)| (v - i as f64 / n).abs().max(((i + 1) as f64 / n - v).abs()))
            .fold(0.0, f64::max)
    }

    #[test]
    fn val_lhs_and_sobol_marginals_are_stratified() {
        // LHS and a 2^m-point Sobol' sequence put exactly one point in each
        // stratum [k/N, (k+1)/N) of every dimension, so their KS distance
        // from the uniform is at most 1/N; plain Monte Carlo only reaches
        // the DKW bound (≈ 1.36/√N at 95 %).
        let n = 1024;
        for m in [Method::LatinHypercube, Method::Sobol] {
            let s = Sampler::new(m, n, 5, 42).unwrap();
            let pts: Vec<Vec<f64>> = (0..n).map(|j| s.point(j)).collect();
            for k in 0..5 {
                let col: Vec<f64> = pts.iter().map(|p| p[k]).collect();
                let mut strata: Vec<usize> = col.iter().map(|u| (u * n as f64) as usize).collect();
                strata.sort();
                assert_eq!(strata, (0..n).collect::<Vec<_>>(), "{m:?} dim {k}");
                assert!(ks_uniform(col) <= 1.0 / n as f64 + 1e-12);
            }
        }
        let s = Sampler::new(Method::MonteCarlo, n, 3, 42).unwrap();
        let col: Vec<f64> = (0..n).map(|j| s.point(j)[1]).collect();
        assert!(ks_uniform(col) < 1.36 / (n as f64).sqrt());
    }

    #[test]
    fn points_depend_only_on_seed_and_index() {
        for m in [
            Method::MonteCarlo,
            Method::LatinHypercube,
            Method::Sobol,
            Method::Saltelli,
        ] {
            let a = Sampler::new(m, 64, 3, 7).unwrap();
            let b = Sampler::new(m, 64, 3, 7).unwrap();
            let c = Sampler::new(m, 64, 3, 8).unwrap();
            for j in (0..a.runs()).rev() {
                assert_eq!(a.point(j), b.point(j));
                assert!(a.point(j).iter().all(|u| *u > 0.0 && *u < 1.0));
            }
            assert_ne!(a.point(3), c.point(3), "{m:?}");
        }
        // Saltelli: ABᵢ is A with coordinate i of B.
        let s = Sampler::new(Method::Saltelli, 8, 3, 1).unwrap();
        let (a, b, ab1) = (s.point(5), s.point(6), s.point(8));
        assert_eq!(ab1, vec![a[0], b[1], a[2]]);
        assert_eq!(s.runs(), 40);
        assert!(Sampler::new(Method::Sobol, 70_000, 2, 1).is_err());
    }

    #[test]
    fn val_copula_rank_correlation() {
        // Spearman's ρ of a Gaussian copula is (6/π)·asin(r/2): asking for
        // ρ = 0.6 gives it (within the sampling error of 4096 points).
        let c = Copula::from_rank_correlation(&[vec![1.0, 0.6], vec![0.6, 1.0]]).unwrap();
        let s = Sampler::new(Method::LatinHypercube, 4096, 2, 3).unwrap();
        let pts: Vec<Vec<f64>> = (0..4096).map(|j| c.apply(&s.point(j))).collect();
        let x: Vec<f64> = pts.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = pts.iter().map(|p| p[1]).collect();
        let rho = super::super::stats::spearman(&x, &y);
        assert!((rho - 0.6).abs() < 0.03, "{rho}");
        assert!(Copula::from_rank_correlation(&[vec![1.0, 1.0], vec![1.0, 1.0]]).is_err());
        assert!(Copula::from_rank_correlation(&[vec![1.0, 0.5], vec![0.4, 1.0]]).is_err());
        assert!(Copula::from_cholesky(vec![vec![1.0, 0.0], vec![0.6, 0.8]]).is_ok());
        assert!(Copula::from_cholesky(vec![vec![1.0, 0.2], vec![0.6, 0.8]]).is_err());
    }
}
