//! The error type of `flexarm-modes`.

use std::fmt::Write as _;

/// `key = value, key = value` for the [`ModesError::DegenerateParameters`] message.
///
/// `flexarm-dynamics` has its own copy of this helper and of `list_keys`. They are kept
/// separate on purpose: sharing them would make a private formatting helper public API of
/// this crate, just to save eight lines.
fn list_parameters(parameters: &[(&'static str, f64)]) -> String {
    let mut s = String::new();
    for (i, (k, v)) in parameters.iter().enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(s, "{sep}`{k}` = {v:e}");
    }
    s
}

/// `` `a`, `b` `` for the [`ModesError::NonFinite`] message.
fn list_keys(keys: &[&'static str]) -> String {
    keys.iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Everything that can go wrong when building a beam, solving its eigenproblem or
/// identifying its parameters. Every variant names the offending quantity and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModesError {
    /// A physical parameter is non-finite or outside its admissible range.
    #[error("invalid parameter `{field}` = {}: {reason}", crate::shown(*value))]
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
    #[error("invalid identification target `{field}` = {}: {reason}", crate::shown(*value))]
    InvalidTarget {
        /// Which target, e.g. `frequencies_hz[1]`.
        field: String,
        /// The rejected value.
        value: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// Parameters that are each admissible but whose combination gives a derived quantity of
    /// the model (ρAL, ρAL³/3, M_L/(ρAL), J_L/(ρAL³), √(EI/(ρAL⁴)), EI/L³, ρAL²) that is not
    /// finite, or zero where it must be positive: f64 over- or underflows.
    #[error(
        "the `[arm]` parameters {} give {quantity} = {value:e}, which must be {requirement}",
        list_parameters(.parameters)
    )]
    DegenerateParameters {
        /// The derived quantity, e.g. `link mass rho_A * L`.
        quantity: &'static str,
        /// Its computed value.
        value: f64,
        /// What it must satisfy, e.g. `finite and > 0`.
        requirement: &'static str,
        /// The `[arm]` keys it is computed from, with their values.
        parameters: Vec<(&'static str, f64)>,
    },
    /// A computed β, shape coefficient, tip value or slope, modal integral or physical modal
    /// quantity is not finite: the parameters are too extreme for f64.
    #[error(
        "{quantity} = {value:e} is not finite: the `[arm]` parameters {} are too extreme \
         (dimensionless payload M_L/(rho_A L) = {mass_ratio:e}, J_L/(rho_A L^3) = {inertia_ratio:e})",
        list_keys(.keys)
    )]
    NonFinite {
        /// Which quantity, e.g. `tip slope of mode 3`.
        quantity: String,
        /// Its computed value (NaN or ±∞).
        value: f64,
        /// M = M_L/(ρAL) the shapes were computed for.
        mass_ratio: f64,
        /// J = J_L/(ρAL³) the shapes were computed for.
        inertia_ratio: f64,
        /// The `[arm]` keys to blame (`payload_mass`, `payload_inertia`, `length`, …).
        keys: Vec<&'static str>,
    },
    /// More modes were requested than [`crate::MAX_MODES`].
    #[error("{requested} modes requested; the eigenproblem accepts at most {limit}")]
    TooManyModes {
        /// Modes requested.
        requested: usize,
        /// The limit, [`crate::MAX_MODES`].
        limit: usize,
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

/// The `[arm]` keys behind the dimensionless payload (M, J) of a shape computation: the
/// payload key(s) that dominate, then `mass_per_length` and `length` (M = M_L/(ρAL),
/// J = J_L/(ρAL³)).
pub(crate) fn payload_keys(mass_ratio: f64, inertia_ratio: f64) -> Vec<&'static str> {
    let mut keys = Vec::with_capacity(4);
    let big = |x: f64| !x.is_finite() || x >= 1.0;
    let (bm, bj) = (big(mass_ratio), big(inertia_ratio));
    if bm || !bj {
        keys.push("payload_mass");
    }
    if bj || !bm {
        keys.push("payload_inertia");
    }
    keys.extend(["mass_per_length", "length"]);
    keys
}

/// [`ModesError::NonFinite`] for a shape quantity of the eigenproblem with payload (M, J).
pub(crate) fn non_finite(
    quantity: String,
    value: f64,
    mass_ratio: f64,
    inertia_ratio: f64,
) -> ModesError {
    ModesError::NonFinite {
        quantity,
        value,
        mass_ratio,
        inertia_ratio,
        keys: payload_keys(mass_ratio, inertia_ratio),
    }
}
