//! Errors of the integrator.

/// Why an integration could not be set up or continued.
///
/// Times are in the units of the system's independent variable (seconds in
/// this project).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// A method or run parameter is out of its allowed range.
    #[error("invalid {name} = {value:?}: expected {expected}")]
    InvalidParameter {
        /// Name of the parameter, e.g. `"rtol"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// The integration interval is empty, reversed or not finite.
    #[error(
        "invalid integration interval: need finite t0 < t_end, got t0 = {t0} s, t_end = {t_end} s"
    )]
    InvalidInterval {
        /// Start (or current) time.
        t0: f64,
        /// Requested end time.
        t_end: f64,
    },
    /// A state vector does not have the system's dimension.
    #[error("dimension mismatch: the system has {expected} components, got {got}")]
    DimensionMismatch {
        /// The system's dimension, `OdeSystem::dim()`.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
    /// The step size fell below the smallest usable value (the solution is
    /// probably singular or extremely stiff there).
    #[error("step size underflow at t = {t} s (h = {h:e} s)")]
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The state or its derivative became NaN or infinite and shrinking the
    /// step did not help.
    #[error("non-finite state at t = {t} s in {component}")]
    NonFinite {
        /// Time reached.
        t: f64,
        /// Name of the first offending component (`OdeSystem::component_name`).
        component: String,
    },
    /// The step budget (`Dopri5::with_max_steps`) is exhausted.
    #[error("maximum number of steps ({steps}) reached at t = {t} s")]
    MaxSteps {
        /// Time reached.
        t: f64,
        /// Step attempts made.
        steps: u64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_time_and_component() {
        let e = IntegrationError::StepSizeUnderflow { t: 1.5, h: 2e-16 };
        assert_eq!(
            e.to_string(),
            "step size underflow at t = 1.5 s (h = 2e-16 s)"
        );
        let e = IntegrationError::NonFinite {
            t: 0.25,
            component: "bead 3 velocity z".into(),
        };
        assert_eq!(
            e.to_string(),
            "non-finite state at t = 0.25 s in bead 3 velocity z"
        );
        let e = IntegrationError::InvalidParameter {
            name: "rtol",
            value: -1.0,
            expected: "finite, in [1e-14, 1]",
        };
        assert!(e.to_string().contains("rtol = -1"));
    }
}
