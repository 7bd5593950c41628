//! Error tolerances, shared by the methods.

use serde::{Deserialize, Serialize};

use super::IntegrationError;

/// Smallest accepted relative tolerance (about 45 ulps of 1).
const RTOL_MIN: f64 = 1e-14;

/// Error tolerances: a component `i` of a step is acceptable when its local
/// error estimate is below `atol + rtol * max(|y_i|, |y_new_i|)` (in the
/// root-mean-square over components).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    /// Relative tolerance, finite and in `[1e-14, 1]`.
    pub rtol: f64,
    /// Absolute tolerance, finite and `> 0` (units of the state).
    pub atol: f64,
}

impl Tolerances {
    /// Checks both ranges; the error names the offending field.
    pub fn validate(&self) -> Result<(), IntegrationError> {
        if !(self.rtol >= RTOL_MIN && self.rtol <= 1.0) {
            return Err(IntegrationError::InvalidParameter {
                name: "rtol",
                value: self.rtol,
                expected: "finite, in [1e-14, 1]",
            });
        }
        if !(self.atol > 0.0 && self.atol.is_finite()) {
            return Err(IntegrationError::InvalidParameter {
                name: "atol",
                value: self.atol,
                expected: "finite and > 0",
            });
        }
        Ok(())
    }
}
