//! The distributions of uncertain inputs, each drawn by its quantile
//! function from a uniform number in (0, 1) (so that Latin hypercube and
//! Sobol' points keep their stratification through the transform).
//!
//! Values are in the units of the parameter they set (the scenario's:
//! ft, ft/s, lbf, slug for `units = "us"`; m, m/s, N, kg for `"si"`).

use statrs::distribution::{ContinuousCDF, Normal};

/// The standard normal distribution.
fn std_normal() -> Normal {
    Normal::standard()
}

/// Φ⁻¹(u), the standard normal quantile.
pub fn normal_quantile(u: f64) -> f64 {
    std_normal().inverse_cdf(u)
}

/// Φ(z), the standard normal distribution function.
pub fn normal_cdf(z: f64) -> f64 {
    std_normal().cdf(z)
}

/// A distribution of one input.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Normal with mean `mean` and standard deviation `std` (> 0).
    Normal {
        /// Mean (parameter units).
        mean: f64,
        /// Standard deviation (parameter units, > 0).
        std: f64,
    },
    /// A normal of `mean`, `std` truncated to `[low, high]` (low < high).
    TruncatedNormal {
        /// Mean of the untruncated normal (parameter units).
        mean: f64,
        /// Standard deviation of the untruncated normal (parameter units).
        std: f64,
        /// Lower bound (parameter units).
        low: f64,
        /// Upper bound (parameter units).
        high: f64,
    },
    /// Uniform on `[low, high]` (low < high).
    Uniform {
        /// Lower bound (parameter units).
        low: f64,
        /// Upper bound (parameter units).
        high: f64,
    },
    /// Lognormal: `median · exp(sigma · Z)`, Z standard normal (median > 0,
    /// `sigma` the standard deviation of the logarithm, dimensionless).
    LogNormal {
        /// Median (parameter units, > 0).
        median: f64,
        /// Standard deviation of ln X (dimensionless, > 0).
        sigma: f64,
    },
    /// A tabulated distribution function, linear between the points:
    /// `cdf[i]` = P(X ≤ `x[i]`), `x` strictly and `cdf` non-strictly
    /// increasing from 0 to 1.
    Table {
        /// Values (parameter units), strictly increasing.
        x: Vec<f64>,
        /// Cumulative probabilities, from 0 to 1, non-decreasing.
        cdf: Vec<f64>,
    },
}

impl Distribution {
    /// The value whose cumulative probability is `u` (0 < u < 1).
    pub fn quantile(&self, u: f64) -> f64 {
        match self {
            Distribution::Normal { mean, std } => mean + std * normal_quantile(u),
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => {
                let a = normal_cdf((low - mean) / std);
                let b = normal_cdf((high - mean) / std);
                let x = mean + std * normal_quantile(a + u * (b - a));
                // Far in a tail Φ rounds to 0 or 1: stay in the bounds.
                x.clamp(*low, *high)
            }
            Distribution::Uniform { low, high } => low + u * (high - low),
            Distribution::LogNormal { median, sigma } => {
                median * (sigma * normal_quantile(u)).exp()
            }
            Distribution::Table { x, cdf } => {
                // The first segment whose upper probability reaches u.
                let k = cdf.partition_point(|p| *p < u).clamp(1, cdf.len() - 1);
                let (p0, p1) = (cdf[k - 1], cdf[k]);
                if p1 <= p0 {
                    x[k]
                } else {
                    x[k - 1] + (u - p0) / (p1 - p0) * (x[k] - x[k - 1])
                }
            }
        }
    }

    /// The distribution's name as in a spec (`normal`, `truncated-normal`,
    /// `uniform`, `lognormal`, `table`).
    pub fn kind(&self) -> &'static str {
        match self {
            Distribution::Normal { .. } => "normal",
            Distribution::TruncatedNormal { .. } => "truncated-normal",
            Distribution::Uniform { .. } => "uniform",
            Distribution::LogNormal { .. } => "lognormal",
            Distribution::Table { .. } => "table",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles() {
        let n = Distribution::Normal {
            mean: 10.0,
            std: 2.0,
        };
        assert!((n.quantile(0.5) - 10.0).abs() < 1e-12);
        // Φ⁻¹(0.975) = 1.959963984540054.
        assert!((n.quantile(0.975) - (10.0 + 2.0 * 1.959963984540054)).abs() < 1e-9);
        let u = Distribution::Uniform {
            low: 1.0,
            high: 3.0,
        };
        assert_eq!(u.quantile(0.25), 1.5);
        let t = Distribution::TruncatedNormal {
            mean: 0.0,
            std: 1.0,
            low: 0.0,
            high: f64::INFINITY,
        };
        // Half-normal: median Φ⁻¹(0.75) = 0.6744897501960817.
        assert!((t.quantile(0.5) - 0.6744897501960817).abs() < 1e-9);
        let l = Distribution::LogNormal {
            median: 5.0,
            sigma: 0.3,
        };
        assert!((l.quantile(0.5) - 5.0).abs() < 1e-12);
        let tab = Distribution::Table {
            x: vec![0.0, 1.0, 3.0],
            cdf: vec![0.0, 0.5, 1.0],
        };
        assert_eq!(tab.quantile(0.25), 0.5);
        assert_eq!(tab.quantile(0.75), 2.0);
    }
}
