//! The error type of `flexarm-sim`.

use crate::Simulation;
use flexarm_control::ControlError;
use flexarm_dynamics::DynamicsError;

/// Everything that can go wrong when setting up or running a simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A setting is out of range.
    #[error("invalid setting `{name}` = {value}: {reason}")]
    InvalidSetting {
        /// Its name (`sample_time`, `duration`, …).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// The controller was designed for another state size than the plant (or its sensor)
    /// gives it, or an initial state has the wrong length.
    #[error("controller or initial state expects a state of {controller} entries, the plant (after its sensor) has {plant}")]
    DimensionMismatch {
        /// The controller's 2m + 2.
        controller: usize,
        /// The plant's 2m + 2.
        plant: usize,
    },
    /// The state or torque became non-finite or left the configured bounds. The partial
    /// trajectory up to and including the offending sample is kept.
    #[error("simulation diverged at t = {t} s: {reason}")]
    Diverged {
        /// Time of the first offending sample (s).
        t: f64,
        /// What was exceeded.
        reason: String,
        /// Everything recorded up to then.
        partial: Box<Simulation>,
    },
    /// The ODE solver failed (step-size underflow, stiffness, too many steps).
    #[error("solver failed at t = {t} s: {reason}")]
    SolverFailed {
        /// Time the solver stopped at (s).
        t: f64,
        /// The solver's message.
        reason: String,
        /// Everything recorded up to the last completed sample.
        partial: Box<Simulation>,
    },
    /// The initial state is invalid (wrong length is [`SimError::DimensionMismatch`]).
    #[error("invalid initial state: entry {index} = {value}: {reason}")]
    InvalidInitialState {
        /// Zero-based index into the state.
        index: usize,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// A run would exceed a resource budget (samples, recorded values or solver work); refused
    /// before anything is allocated.
    #[error("{what} = {requested:e} exceeds the limit of {limit:e}; {hint}")]
    Budget {
        /// What was estimated, e.g. `duration / sample_time (samples)`.
        what: &'static str,
        /// The estimate for the request.
        requested: f64,
        /// The documented limit.
        limit: f64,
        /// How to stay within it.
        hint: &'static str,
    },
    /// The run used up [`crate::Settings::max_rhs_evaluations`] before reaching its end; the
    /// partial trajectory is kept.
    #[error("simulation stopped at t = {t} s: it used the budget of {limit} right-hand-side evaluations (raise max_rhs_evaluations or loosen the tolerances)")]
    BudgetExceeded {
        /// Time of the last completed sample (s).
        t: f64,
        /// The budget.
        limit: u64,
        /// Everything recorded up to then.
        partial: Box<Simulation>,
    },
    /// The solver needs another scalar type (Dop853 runs in f64 only).
    #[error(
        "solver `{solver}` runs in f64 only, not in `{scalar}`: use dopri5 or rk4, which run in any scalar"
    )]
    UnsupportedSolver {
        /// The solver.
        solver: &'static str,
        /// The scalar type asked for.
        scalar: &'static str,
    },
    /// The solver cannot integrate this plant.
    #[error("solver `{solver}` cannot integrate this plant: {reason}")]
    SolverNotApplicable {
        /// The solver.
        solver: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A run of a sweep could not be set up for its parameter value.
    #[error("refused: {reason}")]
    Refused {
        /// Why.
        reason: String,
    },
    /// An error of a control law.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// An error of the dynamics model.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

impl SimError {
    /// The partial simulation of a diverged or failed run.
    pub fn partial(&self) -> Option<&Simulation> {
        match self {
            SimError::Diverged { partial, .. }
            | SimError::SolverFailed { partial, .. }
            | SimError::BudgetExceeded { partial, .. } => Some(partial),
            _ => None,
        }
    }
}
