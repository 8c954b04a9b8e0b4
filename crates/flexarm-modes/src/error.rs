//! The error type of `flexarm-modes`.

/// Everything that can go wrong when building a beam, solving its eigenproblem or
/// identifying its parameters. Every variant names the offending quantity and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModesError {
    /// A physical parameter is non-finite or outside its admissible range.
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter (as in the `[arm]` table, e.g. `payload_mass`).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the parameter must satisfy.
        reason: &'static str,
    },
    /// A normalized position ξ = η/L outside [0, 1] or non-finite.
    #[error("normalized position xi = {xi} is outside [0, 1]")]
    PositionOutOfRange {
        /// The rejected position.
        xi: f64,
    },
    /// The root search of the frequency equation did not find as many roots as requested.
    #[error("frequency equation: found {found} of {requested} roots below beta = {beta_max}")]
    RootSearch {
        /// Roots found.
        found: usize,
        /// Roots requested.
        requested: usize,
        /// Largest β scanned.
        beta_max: f64,
    },
    /// Identification targets are inconsistent (lengths differ, non-positive values, ...).
    #[error("invalid identification target `{field}` = {value}: {reason}")]
    InvalidTarget {
        /// Which target, e.g. `frequencies_hz[1]`.
        field: String,
        /// The rejected value.
        value: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The identification least-squares problem did not converge.
    #[error(
        "parameter identification did not converge after {iterations} iterations (cost {cost:e})"
    )]
    IdentificationFailed {
        /// Iterations performed.
        iterations: usize,
        /// Final sum of squared relative residuals.
        cost: f64,
    },
}
