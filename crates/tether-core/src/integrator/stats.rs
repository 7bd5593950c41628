//! Work counters of an integration run.

/// Counts of the work done by a [`Stepper`](super::Stepper).
///
/// `rhs_evals` counts every evaluation of [`OdeSystem::rhs`](super::OdeSystem::rhs):
/// the one at the initial point, the trial one of the initial-step heuristic,
/// six per step attempt (the seventh stage is reused as the next first stage,
/// FSAL) and one after every [`Stepper::restart`](super::Stepper::restart) or
/// continuation from an event. Event-function calls are counted separately in
/// `event_evals`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps (including steps later truncated at an event).
    pub accepted: u64,
    /// Rejected step attempts (error too large or a non-finite stage).
    pub rejected: u64,
    /// Evaluations of the right-hand side `f(t, y)`.
    pub rhs_evals: u64,
    /// Evaluations of the event functions (`OdeSystem::events`).
    pub event_evals: u64,
    /// Jacobian (`W`) evaluations of a linearly implicit method: one per
    /// step (0 for the explicit methods).
    pub jacobian_evals: u64,
    /// Factorisations of `σ I − W`: one per step attempt of a linearly
    /// implicit method.
    pub factorizations: u64,
    /// Linear solves with a factorisation: one per stage.
    pub linear_solves: u64,
    /// Steps of an explicit method rejected, or cut short, because the step
    /// left the method's stability region (the stability guard; see
    /// [`Dopri5`](super::Dopri5)), counted in `rejected` too when rejected.
    pub stability_limited: u64,
}

impl Stats {
    /// Adds the counts of `other` to `self` (e.g. to total several runs).
    pub fn merge(&mut self, other: &Stats) {
        self.accepted += other.accepted;
        self.rejected += other.rejected;
        self.rhs_evals += other.rhs_evals;
        self.event_evals += other.event_evals;
        self.jacobian_evals += other.jacobian_evals;
        self.factorizations += other.factorizations;
        self.linear_solves += other.linear_solves;
        self.stability_limited += other.stability_limited;
    }

    /// Step attempts so far, `accepted + rejected`.
    pub fn attempts(&self) -> u64 {
        self.accepted + self.rejected
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_adds_counts() {
        let mut a = Stats {
            accepted: 1,
            rejected: 2,
            rhs_evals: 3,
            event_evals: 4,
            jacobian_evals: 5,
            factorizations: 6,
            linear_solves: 7,
            stability_limited: 8,
        };
        let b = Stats {
            accepted: 10,
            rejected: 20,
            rhs_evals: 30,
            event_evals: 40,
            jacobian_evals: 50,
            factorizations: 60,
            linear_solves: 70,
            stability_limited: 80,
        };
        a.merge(&b);
        assert_eq!(
            a,
            Stats {
                accepted: 11,
                rejected: 22,
                rhs_evals: 33,
                event_evals: 44,
                jacobian_evals: 55,
                factorizations: 66,
                linear_solves: 77,
                stability_limited: 88,
            }
        );
        assert_eq!(a.attempts(), 33);
        assert_eq!(Stats::default().attempts(), 0);
    }
}
