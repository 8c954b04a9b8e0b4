//! How a run ended: [`Termination`], a result of the simulation, not an error.

/// How a run ended. Every ending is a normal outcome of a simulation and comes with the record
/// up to it ([`crate::Simulation::termination`]); only a run that cannot be set up is an error
/// ([`crate::SimError`]).
///
/// ```
/// use flexarm_sim::Termination;
/// let t = Termination::Diverged { time: 1.5, reason: "non-finite state".into() };
/// assert_eq!(t.to_string(), "simulation diverged at t = 1.5 s: non-finite state");
/// assert_eq!((t.time(), t.is_completed(), t.is_failure()), (Some(1.5), false, true));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Termination {
    /// Ran to the end of [`crate::Settings::duration`].
    Completed,
    /// An [`crate::Observer`] returned [`crate::Flow::Stop`] after the sample at `time`.
    StoppedByObserver {
        /// Time of that sample (s).
        time: f64,
    },
    /// The torque or the state became non-finite, the state norm exceeded
    /// [`crate::Settings::max_state_norm`] or the tip deflection
    /// [`crate::Settings::max_tip_deflection_ratio`]·L. The record ends with the offending
    /// sample when its state is still finite.
    Diverged {
        /// Time of the first offending sample (s).
        time: f64,
        /// What was exceeded.
        reason: String,
    },
    /// The integrator failed (step-size underflow, stiffness, too many steps) over the hold
    /// interval that starts at `time`; the record ends with the last completed sample.
    SolverFailed {
        /// Start of the interval the integrator could not cross (s).
        time: f64,
        /// The integrator's message.
        reason: String,
    },
    /// The run used up its budget of plant evaluations
    /// ([`crate::Settings::max_rhs_evaluations`]); the record ends with the state reached at
    /// `time`.
    BudgetExceeded {
        /// Time of the last completed sample (s).
        time: f64,
        /// The budget.
        limit: u64,
    },
}

impl Termination {
    /// Whether the run reached its end.
    pub fn is_completed(&self) -> bool {
        matches!(self, Termination::Completed)
    }

    /// Whether the run ended before its end for another reason than an observer's request: it
    /// diverged, its integrator failed or it exhausted its budget (`flexarm run` exits with
    /// code 3 then).
    pub fn is_failure(&self) -> bool {
        matches!(
            self,
            Termination::Diverged { .. }
                | Termination::SolverFailed { .. }
                | Termination::BudgetExceeded { .. }
        )
    }

    /// When the run ended before its end (s); `None` for a completed run.
    pub fn time(&self) -> Option<f64> {
        match self {
            Termination::Completed => None,
            Termination::StoppedByObserver { time }
            | Termination::Diverged { time, .. }
            | Termination::SolverFailed { time, .. }
            | Termination::BudgetExceeded { time, .. } => Some(*time),
        }
    }

    /// The same ending with its time moved by `offset` (s), for a run whose clock was shifted.
    pub fn shifted(mut self, offset: f64) -> Self {
        match &mut self {
            Termination::Completed => {}
            Termination::StoppedByObserver { time }
            | Termination::Diverged { time, .. }
            | Termination::SolverFailed { time, .. }
            | Termination::BudgetExceeded { time, .. } => *time += offset,
        }
        self
    }

    /// What went wrong, for an ending that [`Termination::is_failure`]: the divergence's or the
    /// integrator's reason, and for an exhausted budget its whole message (the Display of this
    /// variant). `None` otherwise. `summary.json`, `sweep.csv` and `flexarm run` report an
    /// exhausted budget as a solver failure with this message.
    ///
    /// ```
    /// use flexarm_sim::Termination;
    /// let budget = Termination::BudgetExceeded { time: 1.5, limit: 100 };
    /// assert_eq!(budget.reason().as_deref(), Some(budget.to_string().as_str()));
    /// let failed = Termination::SolverFailed { time: 1.5, reason: "step too small".into() };
    /// assert_eq!(failed.reason().as_deref(), Some("step too small"));
    /// assert_eq!(Termination::StoppedByObserver { time: 1.0 }.reason(), None);
    /// // A shifted ending keeps its reason and moves its time.
    /// assert_eq!(failed.clone().shifted(-0.5).time(), Some(1.0));
    /// assert_eq!(failed.shifted(-0.5).reason().as_deref(), Some("step too small"));
    /// ```
    pub fn reason(&self) -> Option<String> {
        match self {
            Termination::Diverged { reason, .. } | Termination::SolverFailed { reason, .. } => {
                Some(reason.clone())
            }
            Termination::BudgetExceeded { .. } => Some(self.to_string()),
            Termination::Completed | Termination::StoppedByObserver { .. } => None,
        }
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Termination::Completed => write!(f, "completed"),
            Termination::StoppedByObserver { time } => {
                write!(f, "stopped by an observer at t = {time} s")
            }
            Termination::Diverged { time, reason } => {
                write!(f, "simulation diverged at t = {time} s: {reason}")
            }
            Termination::SolverFailed { time, reason } => {
                write!(f, "solver failed at t = {time} s: {reason}")
            }
            Termination::BudgetExceeded { time, limit } => write!(
                f,
                "simulation stopped at t = {time} s: it used the budget of {limit} right-hand-side evaluations (raise max_rhs_evaluations or loosen the tolerances)"
            ),
        }
    }
}
