//! The error type of `flexarm-chain`.

use flexarm_modes::ModesError;

/// Everything that can go wrong when building or evaluating a chain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ChainError {
    /// A chain needs at least one link.
    #[error("a chain needs at least one `[[link]]`")]
    NoLinks,
    /// More links than [`crate::MAX_LINKS`].
    #[error("{requested} links requested, at most {limit} are accepted")]
    TooManyLinks {
        /// Links given.
        requested: usize,
        /// [`crate::MAX_LINKS`].
        limit: usize,
    },
    /// A parameter is non-finite or outside its admissible range.
    #[error("invalid `{key}` = {value}: {reason}")]
    InvalidParameter {
        /// The key as a scenario file spells it: `link[i].length` (i from 0), `payload.mass`,
        /// `gravity`.
        key: String,
        /// The rejected value.
        value: f64,
        /// What the parameter must satisfy.
        reason: &'static str,
    },
    /// The clamped-mass eigenproblem of a link failed.
    #[error(
        "the modes of `link[{link}]` (tip mass {tip_mass:e}, tip inertia {tip_inertia:e}): {source}"
    )]
    Modes {
        /// Zero-based link index.
        link: usize,
        /// The point mass the link's modes carry at its tip (everything beyond it).
        tip_mass: f64,
        /// The inertia the link's modes carry at its tip.
        tip_inertia: f64,
        /// The eigenproblem's error.
        #[source]
        source: ModesError,
    },
    /// A modal constant of a link is not finite in f64 (parameters too extreme).
    #[error(
        "`link[{link}]`: its {quantity} is {value} (not finite): the link's parameters are too extreme for f64"
    )]
    NonFinite {
        /// Zero-based link index.
        link: usize,
        /// Which constant (`"stiffness"`, `"mass"`, …).
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// A vector has the wrong number of entries.
    #[error("`{what}` has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// The inertia matrix is not positive definite at the given configuration (a deflection
    /// far outside the model's small-deflection range).
    #[error("the inertia matrix B(q) is not positive definite at this configuration")]
    NotPositiveDefinite,
}
