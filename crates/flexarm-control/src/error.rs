//! The error type of `flexarm-control`.

use flexarm_dynamics::DynamicsError;

/// Everything that can go wrong when building a trajectory or a controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain or other numeric parameter is non-finite or out of range.
    #[error("invalid parameter `{name}` = {}: {reason}", flexarm_dynamics::modes::shown(*value))]
    InvalidParameter {
        /// Its name (`kp`, `kv`, `duration`, …).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// The output point η is outside (0, L].
    #[error("output point eta = {eta} is outside (0, L] with L = {length}")]
    InvalidEta {
        /// The rejected η.
        eta: f64,
        /// The link length.
        length: f64,
    },
    /// Inversion for y(η) at or beyond η* has unstable zero dynamics (paper §4).
    #[error(
        "inversion for eta = {eta} is unstable: eta is at or beyond eta* = {eta_star} (first zero of Gamma); ask for an unstable design explicitly to proceed"
    )]
    UnstableDesign {
        /// The requested η.
        eta: f64,
        /// The first zero of Γ.
        eta_star: f64,
    },
    /// Sizes that must agree do not.
    #[error("`{what}` has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected entries.
        expected: usize,
        /// Given entries.
        got: usize,
    },
    /// The open-loop δ generator of §3.1 is unstable along the trajectory.
    #[error("the open-loop deflection generator is unstable at t = {t}: {reason}")]
    UnstableGenerator {
        /// Time at which instability was detected.
        t: f64,
        /// Why (centrifugal loss of stiffness, or growth of δ).
        reason: String,
    },
    /// The ODE solver did not integrate the δ generator over the whole horizon (step budget
    /// exhausted, step-size underflow or stiffness).
    #[error(
        "the open-loop deflection generator could not integrate a horizon of {horizon} s \
         within {max_steps} steps{}: {reason}",
        match stopped_at { Some(t) => format!(" (stopped at t = {t} s)"), None => String::new() }
    )]
    GeneratorFailed {
        /// The requested horizon (s): the simulation's duration for the open-loop law.
        horizon: f64,
        /// The step budget ([`crate::DeflectionGenerator::max_steps`]).
        max_steps: u32,
        /// Where the solver stopped, if it says.
        stopped_at: Option<f64>,
        /// The solver's message.
        reason: String,
    },
    /// An error of the dynamics model.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// An error of a chain's model (`flexarm-chain`).
    #[error(transparent)]
    Chain(#[from] flexarm_chain::ChainError),
}

/// A beam error reaches control code through the dynamics layer that owns the modes
/// ([`DynamicsError::Modes`]), so that `?` on a [`flexarm_dynamics::modes::ModesError`]
/// works in a function returning [`ControlError`].
impl From<flexarm_dynamics::modes::ModesError> for ControlError {
    fn from(e: flexarm_dynamics::modes::ModesError) -> Self {
        ControlError::Dynamics(DynamicsError::Modes(e))
    }
}

pub(crate) fn check_gain(name: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ControlError::InvalidParameter {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}
