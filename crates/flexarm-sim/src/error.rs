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
    /// The controller was designed for another state size than the plant's.
    #[error("controller expects a state of {controller} entries, the plant has {plant}")]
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
            SimError::Diverged { partial, .. } | SimError::SolverFailed { partial, .. } => {
                Some(partial)
            }
            _ => None,
        }
    }
}
