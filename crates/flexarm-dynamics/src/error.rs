//! The error type of `flexarm-dynamics`.

use flexarm_modes::ModesError;
use std::fmt::Write as _;

/// `` `key` = value, … `` for the [`DynamicsError::NonFinite`] message.
///
/// This is the same helper as `flexarm-modes`' (and so is `list_keys`). It is kept private in
/// each crate rather than exported from `flexarm-modes` as API.
fn list_parameters(parameters: &[(&'static str, f64)]) -> String {
    let mut s = String::new();
    for (i, (k, v)) in parameters.iter().enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(s, "{sep}`{k}` = {v:e}");
    }
    s
}

/// `` `a`, `b` `` for the [`DynamicsError::NonFinite`] message.
fn list_keys(keys: &[&'static str]) -> String {
    keys.iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Everything that can go wrong when building or analysing the arm model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A parameter is non-finite or outside its admissible range.
    #[error("invalid parameter `{field}` = {}: {reason}", flexarm_modes::shown(*value))]
    InvalidParameter {
        /// Name of the parameter (as in the `[arm]` table).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the parameter must satisfy.
        reason: &'static str,
    },
    /// A name that is not an `[arm]` parameter key.
    #[error("unknown arm parameter `{name}` (expected one of {expected})")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The accepted keys, comma-separated.
        expected: String,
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
    /// A constant of the model (b₁₁, B₁₂, D₀, W, g, B₁₂ᵀg, k, f, the dense B₂₂, …) is not
    /// finite in f64 or in the model's scalar type, or b₁₁(0) − B₁₂ᵀB₂₂⁻¹B₁₂ is not positive
    /// in the scalar type: the arm's parameters are too extreme (for that type).
    #[error(
        "model constant {quantity} = {value:e} is not {requirement}: the `[arm]` parameters {} \
         are too extreme (arm: {})",
        list_keys(.keys),
        list_parameters(.parameters)
    )]
    NonFinite {
        /// The constant, with its index where it has one (e.g. `B12[2]`).
        quantity: String,
        /// Its value (in f64, or in the scalar type when only that fails).
        value: f64,
        /// What it must be: `finite`, or `finite and > 0 in the model's scalar type` for
        /// 1/d₁₁(0) = b₁₁(0) − B₁₂ᵀB₂₂⁻¹B₁₂, which low-precision scalars can cancel.
        requirement: &'static str,
        /// The `[arm]` keys it is computed from.
        keys: Vec<&'static str>,
        /// All the arm's parameters (`[arm]` keys) with their values.
        parameters: Vec<(&'static str, f64)>,
    },
    /// More modes than [`crate::MAX_MODEL_MODES`].
    #[error("{requested} modes requested; the model accepts at most {limit}")]
    TooManyModes {
        /// Modes requested.
        requested: usize,
        /// The limit, [`crate::MAX_MODEL_MODES`].
        limit: usize,
    },
    /// An error of the beam eigenproblem.
    #[error(transparent)]
    Modes(#[from] ModesError),
}
