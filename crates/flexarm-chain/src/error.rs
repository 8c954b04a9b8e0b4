//! The error type of `flexarm-chain`.

use flexarm_modes::ModesError;
use std::fmt::Write;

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
    #[error("invalid `{key}` = {}: {reason}", flexarm_modes::shown(*value))]
    InvalidParameter {
        /// The key as a scenario file spells it: `link[i].length` (i from 0), `payload.mass`,
        /// `gravity`.
        key: String,
        /// The rejected value.
        value: f64,
        /// What the parameter must satisfy.
        reason: &'static str,
    },
    /// The clamped-mass eigenproblem of a link failed. The message names the parameters in the
    /// chain's terms: `link[i].length`, `link[i].mass_per_length`, `link[i].flexural_rigidity`
    /// for the link's own, "the tip mass" and "the tip inertia" for the load it carries
    /// (everything beyond it), where the eigenproblem's own error names one-link parameters.
    #[error(
        "the modes of `link[{link}]` (tip mass {tip_mass:e}, tip inertia {tip_inertia:e}): {}",
        in_chain_terms(*.link, .source)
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
    /// An eigenvalue problem of the linearized chain cannot be solved in f64: a matrix entry is
    /// not finite, or the QR iteration does not converge within LAPACK's limit
    /// ([`flexarm_dynamics::linalg`]).
    #[error(
        "the eigenvalues of the linearized chain cannot be computed in f64 (an entry is not finite or the QR iteration does not converge): the links' parameters are too extreme"
    )]
    Eigen,
}

/// A link's parameter as a chain file names it: the beam's own keys under `link[i]`, the load
/// at its tip (the eigenproblem's `payload_mass`, `payload_inertia`) as what it is in a chain.
fn chain_name(link: usize, key: &str) -> String {
    match key {
        "payload_mass" => "the tip mass".to_string(),
        "payload_inertia" => "the tip inertia".to_string(),
        own => format!("`link[{link}].{own}`"),
    }
}

/// The eigenproblem's error for link `link` with its parameters named as in a chain file
/// ([`chain_name`]); errors that name no parameter as they are.
fn in_chain_terms(link: usize, source: &ModesError) -> String {
    match source {
        ModesError::DegenerateParameters {
            quantity,
            value,
            requirement,
            parameters,
        } => {
            let mut s = String::new();
            for (i, (k, v)) in parameters.iter().enumerate() {
                let sep = if i == 0 { "" } else { ", " };
                let _ = write!(s, "{sep}{} = {v:e}", chain_name(link, k));
            }
            format!("{s} give {quantity} = {value:e}, which must be {requirement}")
        }
        ModesError::NonFinite {
            quantity,
            value,
            mass_ratio,
            inertia_ratio,
            keys,
        } => {
            let names: Vec<String> = keys.iter().map(|k| chain_name(link, k)).collect();
            format!(
                "{quantity} = {value:e} is not finite: {} too extreme for f64 (dimensionless tip load \
                 M_L/(rho_A L) = {mass_ratio:e}, J_L/(rho_A L^3) = {inertia_ratio:e})",
                if names.is_empty() {
                    "the link's parameters are".to_string()
                } else {
                    format!("{} are", names.join(", "))
                }
            )
        }
        ModesError::InvalidParameter {
            field,
            value,
            reason,
        } => format!(
            "{} = {}: {reason}",
            chain_name(link, field),
            flexarm_modes::shown(*value)
        ),
        other => other.to_string(),
    }
}
