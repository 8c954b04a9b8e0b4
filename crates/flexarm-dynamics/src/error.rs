//! The error type of `flexarm-dynamics`.

use flexarm_modes::ModesError;

/// Everything that can go wrong when building or analysing the arm model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A parameter is non-finite or outside its admissible range.
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter (as in the `[arm]` table).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the parameter must satisfy.
        reason: &'static str,
    },
    /// A vector or basis has the wrong number of entries.
    #[error("`{what}` has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Entries expected (the number of modes, or the state size).
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A link position η outside [0, L] (or (0, L] where η = 0 is meaningless).
    #[error("link position eta = {eta} is outside {range} (L = {length})")]
    PositionOutOfRange {
        /// The rejected position.
        eta: f64,
        /// The link length.
        length: f64,
        /// The admissible range, e.g. `[0, L]`.
        range: &'static str,
    },
    /// The zero-dynamics inertia matrix B22 − B12Φᵀ/η is singular: η is a zero of Γ.
    #[error("zero dynamics undefined at eta = {eta}: Gamma(eta) = {gamma:e} (singular inertia)")]
    SingularZeroDynamics {
        /// The position.
        eta: f64,
        /// Γ(η) there.
        gamma: f64,
    },
    /// The inertia matrix is not positive definite (non-physical parameters).
    #[error("inertia matrix is not positive definite at the given deflection")]
    NotPositiveDefinite,
    /// An eigenvalue computation did not converge.
    #[error("eigenvalue computation for {what} did not converge")]
    Eigen {
        /// What was being computed.
        what: &'static str,
    },
    /// An error of the beam eigenproblem.
    #[error(transparent)]
    Modes(#[from] ModesError),
}
