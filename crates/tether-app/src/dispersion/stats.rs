//! The statistics of a dispersion: moments and percentiles with bootstrap
//! confidence intervals, exceedance probabilities with Wilson intervals,
//! Spearman rank correlations and Sobol' indices from a Saltelli design.

use serde::Serialize;

use super::dist::normal_quantile;
use super::sample::{bounded, stream};

/// The percentiles reported: 1, 2, …, 99.
pub const PERCENTILES: std::ops::RangeInclusive<u32> = 1..=99;

/// The mean of `x` (NaN for none).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The sample standard deviation of `x` (denominator n − 1; NaN for fewer
/// than two values).
pub fn std_dev(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() as f64 - 1.0)).sqrt()
}

/// The `p`-quantile (0 ≤ p ≤ 1) of sorted values, linear between order
/// statistics (Hyndman–Fan type 7, numpy's default).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// A value and its confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The estimate from the whole sample.
    pub value: f64,
    /// Lower end of the confidence interval.
    pub ci_low: f64,
    /// Upper end of the confidence interval.
    pub ci_high: f64,
}

/// The statistics of one metric over the successful runs in which it
/// occurred.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricStats {
    /// The metric's column name (SI unit in its name).
    pub metric: String,
    /// Runs in which the metric had a value.
    pub n: usize,
    /// Mean.
    pub mean: Estimate,
    /// Sample standard deviation.
    pub std: Estimate,
    /// Percentiles 1 … 99 (index 0 is the 1st).
    pub percentiles: Vec<Estimate>,
}

/// Percentile-bootstrap statistics of `x` (non-finite values dropped):
/// `resamples` resamples drawn from stream `tag` of `seed`, intervals at
/// `confidence` (e.g. 0.95). The same arguments give the same numbers.
pub fn metric_stats(
    metric: &str,
    x: &[f64],
    resamples: usize,
    confidence: f64,
    seed: u64,
    tag: u64,
) -> MetricStats {
    let mut v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    let n = v.len();
    let point_mean = mean(&v);
    let point_std = std_dev(&v);
    v.sort_by(f64::total_cmp);
    let point_q: Vec<f64> = PERCENTILES
        .map(|p| quantile_sorted(&v, p as f64 / 100.0))
        .collect();
    let nq = point_q.len();
    // Bootstrap replicates of each statistic.
    let mut means = Vec::with_capacity(resamples);
    let mut stds = Vec::with_capacity(resamples);
    let mut qs: Vec<Vec<f64>> = vec![Vec::with_capacity(resamples); nq];
    if n > 0 {
        let mut r = stream(seed, tag);
        let mut buf = vec![0.0; n];
        for _ in 0..resamples {
            for b in buf.iter_mut() {
                *b = v[bounded(&mut r, n as u64) as usize];
            }
            means.push(mean(&buf));
            stds.push(std_dev(&buf));
            buf.sort_by(f64::total_cmp);
            for (k, p) in PERCENTILES.enumerate() {
                qs[k].push(quantile_sorted(&buf, p as f64 / 100.0));
            }
        }
    }
    let alpha = (1.0 - confidence) / 2.0;
    let interval = |value: f64, mut reps: Vec<f64>| -> Estimate {
        reps.retain(|x| x.is_finite());
        reps.sort_by(f64::total_cmp);
        Estimate {
            value,
            ci_low: quantile_sorted(&reps, alpha),
            ci_high: quantile_sorted(&reps, 1.0 - alpha),
        }
    };
    MetricStats {
        metric: metric.to_string(),
        n,
        mean: interval(point_mean, means),
        std: interval(point_std, stds),
        percentiles: point_q
            .into_iter()
            .zip(qs)
            .map(|(q, reps)| interval(q, reps))
            .collect(),
    }
}

/// The probability that a metric exceeds a threshold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exceedance {
    /// The metric.
    pub metric: String,
    /// The threshold (SI, the metric's unit).
    pub threshold: f64,
    /// Runs counted (every successful run).
    pub runs: usize,
    /// Runs in which the metric exceeded the threshold.
    pub exceeded: usize,
    /// The probability k/n with its Wilson score interval.
    pub probability: Estimate,
}

/// P(x > threshold) from `exceeded` of `runs`, with the Wilson score
/// interval at `confidence` (sound also when no run or every run exceeds).
pub fn exceedance(
    metric: &str,
    threshold: f64,
    exceeded: usize,
    runs: usize,
    confidence: f64,
) -> Exceedance {
    let n = runs as f64;
    let p = exceeded as f64 / n;
    let z = normal_quantile(1.0 - (1.0 - confidence) / 2.0);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    Exceedance {
        metric: metric.to_string(),
        threshold,
        runs,
        exceeded,
        probability: Estimate {
            value: p,
            ci_low: (centre - half).max(0.0),
            ci_high: (centre + half).min(1.0),
        },
    }
}

/// The ranks of `x` (1-based; ties get their mean rank).
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|a, b| x[*a].total_cmp(&x[*b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && x[idx[j + 1]] == x[idx[i]] {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        for k in &idx[i..=j] {
            r[*k] = rank;
        }
        i = j + 1;
    }
    r
}

/// Pearson's correlation of `x` and `y` (NaN when either is constant).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    sxy / (sxx * syy).sqrt()
}

/// Spearman's rank correlation of the pairs where both are finite.
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let (a, b): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .unzip();
    pearson(&ranks(&a), &ranks(&b))
}

/// Sobol' indices of one input for one metric.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolIndex {
    /// First-order index Sᵢ (Saltelli 2010 estimator) with a bootstrap
    /// interval.
    pub first: Estimate,
    /// Total index S_Ti (Jansen 1999 estimator) with a bootstrap interval.
    pub total: Estimate,
}

/// First-order and total Sobol' indices of `d` inputs from the metric's
/// values of a Saltelli design in run order (for each base sample: A, B,
/// AB₁ … AB_d). A base sample with any non-finite value is left out.
/// Intervals: percentile bootstrap over base samples (`resamples` from
/// stream `tag` of `seed`).
///
/// With V the variance of f over the A and B runs:
/// Sᵢ = mean(f(B)·(f(ABᵢ) − f(A))) / V and
/// S_Ti = mean((f(A) − f(ABᵢ))²) / (2V).
pub fn sobol_indices(
    y: &[f64],
    d: usize,
    resamples: usize,
    confidence: f64,
    seed: u64,
    tag: u64,
) -> Vec<SobolIndex> {
    let groups: Vec<&[f64]> = y
        .chunks_exact(d + 2)
        .filter(|g| g.iter().all(|v| v.is_finite()))
        .collect();
    let estimate = |sel: &[usize]| -> (Vec<f64>, Vec<f64>) {
        let n = sel.len() as f64;
        let all: Vec<f64> = sel
            .iter()
            .flat_map(|g| [groups[*g][0], groups[*g][1]])
            .collect();
        let m = mean(&all);
        let var = all.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / all.len() as f64;
        let mut first = vec![0.0; d];
        let mut total = vec![0.0; d];
        for g in sel {
            let g = groups[*g];
            let (fa, fb) = (g[0], g[1]);
            for ((s1, st), fab) in first.iter_mut().zip(total.iter_mut()).zip(&g[2..]) {
                *s1 += fb * (fab - fa);
                *st += (fa - fab) * (fa - fab);
            }
        }
        (
            first.iter().map(|s| s / n / var).collect(),
            total.iter().map(|s| s / (2.0 * n) / var).collect(),
        )
    };
    let all: Vec<usize> = (0..groups.len()).collect();
    let (s1, st) = estimate(&all);
    let mut reps1: Vec<Vec<f64>> = vec![Vec::new(); d];
    let mut repst: Vec<Vec<f64>> = vec![Vec::new(); d];
    if !groups.is_empty() {
        let mut r = stream(seed, tag);
        let mut sel = vec![0; groups.len()];
        for _ in 0..resamples {
            for s in sel.iter_mut() {
                *s = bounded(&mut r, groups.len() as u64) as usize;
            }
            let (a, b) = estimate(&sel);
            for (r, x) in reps1.iter_mut().zip(a) {
                r.push(x);
            }
            for (r, x) in repst.iter_mut().zip(b) {
                r.push(x);
            }
        }
    }
    let alpha = (1.0 - confidence) / 2.0;
    let interval = |value: f64, mut reps: Vec<f64>| {
        reps.retain(|x| x.is_finite());
        reps.sort_by(f64::total_cmp);
        Estimate {
            value,
            ci_low: quantile_sorted(&reps, alpha),
            ci_high: quantile_sorted(&reps, 1.0 - alpha),
        }
    };
    (0..d)
        .map(|i| SobolIndex {
            first: interval(s1[i], std::mem::take(&mut reps1[i])),
            total: interval(st[i], std::mem::take(&mut repst[i])),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::dist::Distribution;
    use super::super::sample::{Method, Sampler};
    use super::*;

    #[test]
    fn val_ishigami_sobol_indices() {
        // Ishigami f = sin x1 + a sin² x2 + b x3⁴ sin x1, xᵢ ~ U(−π, π),
        // a = 7, b = 0.1: analytic indices (Ishigami & Homma 1990; Sobol'
        // & Levitan 1999) S = (0.3139, 0.4424, 0), S_T = (0.5576, 0.4424,
        // 0.2437).
        let (a, b) = (7.0, 0.1);
        let s = Sampler::new(Method::Saltelli, 1 << 13, 3, 2024).unwrap();
        let u = Distribution::Uniform {
            low: -std::f64::consts::PI,
            high: std::f64::consts::PI,
        };
        let y: Vec<f64> = (0..s.runs())
            .map(|j| {
                let x: Vec<f64> = s.point(j).iter().map(|p| u.quantile(*p)).collect();
                x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
            })
            .collect();
        let idx = sobol_indices(&y, 3, 100, 0.95, 1, 1);
        let s1 = [0.3139, 0.4424, 0.0];
        let st = [0.5576, 0.4424, 0.2437];
        for i in 0..3 {
            assert!(
                (idx[i].first.value - s1[i]).abs() < 0.02,
                "S{} = {:?}",
                i + 1,
                idx[i]
            );
            assert!(
                (idx[i].total.value - st[i]).abs() < 0.02,
                "ST{} = {:?}",
                i + 1,
                idx[i]
            );
            assert!(idx[i].first.ci_low <= idx[i].first.ci_high);
            assert!(idx[i].total.ci_low < st[i] + 0.02 && idx[i].total.ci_high > st[i] - 0.02);
        }
    }

    #[test]
    fn val_linear_metric_of_normal_inputs() {
        // y = 3 + 2 x1 − 0.5 x2 with x1 ~ N(1, 0.2²), x2 ~ N(4, 1): y is
        // normal with mean 3 + 2 − 2 = 3 and std √(0.16 + 0.25) = √0.41;
        // its percentiles are 3 + √0.41 Φ⁻¹(p).
        let n = 20_000;
        let s = Sampler::new(Method::LatinHypercube, n, 2, 11).unwrap();
        let d1 = Distribution::Normal {
            mean: 1.0,
            std: 0.2,
        };
        let d2 = Distribution::Normal {
            mean: 4.0,
            std: 1.0,
        };
        let y: Vec<f64> = (0..n)
            .map(|j| {
                let p = s.point(j);
                3.0 + 2.0 * d1.quantile(p[0]) - 0.5 * d2.quantile(p[1])
            })
            .collect();
        let st = metric_stats("y", &y, 200, 0.95, 5, 0);
        let sd = 0.41f64.sqrt();
        assert!((st.mean.value - 3.0).abs() < 0.005, "{:?}", st.mean);
        assert!(st.mean.ci_low < 3.0 + 0.005 && st.mean.ci_high > 3.0 - 0.005);
        assert!((st.std.value - sd).abs() < 0.01, "{:?}", st.std);
        assert!(st.std.ci_low < sd && st.std.ci_high > sd, "{:?}", st.std);
        for (k, p) in PERCENTILES.enumerate() {
            let exact = 3.0 + sd * normal_quantile(p as f64 / 100.0);
            let e = st.percentiles[k];
            assert!((e.value - exact).abs() < 0.03, "p{p}: {e:?} vs {exact}");
            assert!(e.ci_low <= e.value && e.value <= e.ci_high);
        }
        assert_eq!(st.n, n);
    }

    #[test]
    fn val_wilson_interval() {
        // Wilson (1927) 95 % interval of 0 of 100: [0, 0.0370]; of 50 of
        // 100: 0.5 ± 0.0962.
        let e = exceedance("m", 1.0, 0, 100, 0.95);
        assert_eq!(e.probability.value, 0.0);
        assert!(e.probability.ci_low.abs() < 1e-15);
        assert!((e.probability.ci_high - 0.0370).abs() < 1e-4);
        let e = exceedance("m", 1.0, 50, 100, 0.95);
        assert!((e.probability.ci_high - 0.5962).abs() < 1e-4);
        assert!((e.probability.ci_low - 0.4038).abs() < 1e-4);
    }

    #[test]
    fn ranks_and_spearman() {
        assert_eq!(ranks(&[3.0, 1.0, 2.0, 1.0]), vec![4.0, 1.5, 3.0, 1.5]);
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [1.0, 8.0, 27.0, 64.0, 125.0];
        assert!((spearman(&x, &y) - 1.0).abs() < 1e-15);
        let z = [5.0, 4.0, 3.0, 2.0, 1.0];
        assert!((spearman(&x, &z) + 1.0).abs() < 1e-15);
    }
}
