//! The error type of `flexarm-estimate`.

use flexarm_analysis::AnalysisError;
use flexarm_dynamics::DynamicsError;
use flexarm_modes::ModesError;

/// Everything that can go wrong when building a measurement model, an estimator or a design.
/// Every variant names the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EstimateError {
    /// A matrix of the wrong shape.
    #[error("`{what}` is {}x{}, expected {}x{}", got.0, got.1, expected.0, expected.1)]
    Shape {
        /// Which matrix.
        what: &'static str,
        /// Its expected (rows, columns).
        expected: (usize, usize),
        /// Its (rows, columns).
        got: (usize, usize),
    },
    /// A matrix with a NaN or infinite entry.
    #[error("`{what}` has an entry that is not finite")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
    },
    /// A weight or covariance matrix that is not symmetric.
    #[error("`{what}` is not symmetric")]
    NotSymmetric {
        /// Which matrix.
        what: &'static str,
    },
    /// A weight or covariance matrix that is not positive definite where it must be.
    #[error("`{what}` is not positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
    },
    /// A Riccati equation without a stabilizing solution (or one the solver cannot reach).
    #[error("the Riccati equation has no stabilizing solution: {reason}")]
    NoStabilizingSolution {
        /// Why.
        reason: String,
    },
    /// A parameter out of its range.
    #[error("`{name}` = {value} {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// An estimator without any measurement.
    #[error("an estimator needs at least one measurement")]
    NoMeasurement,
    /// The eigenvalues of a matrix cannot be computed in f64: an entry is not finite, or the
    /// QR iteration does not converge within LAPACK's limit ([`flexarm_dynamics::linalg`]).
    #[error(
        "the eigenvalues of {what} cannot be computed in f64 (an entry is not finite or the QR iteration does not converge)"
    )]
    Eigen {
        /// Which matrix.
        what: &'static str,
    },
    /// The model of the arm cannot be built or linearized.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// A mode shape cannot be evaluated.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// The zero-order-hold discretization failed.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
}
