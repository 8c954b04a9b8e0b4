//! # flexarm-modes
//!
//! The clamped-mass Euler–Bernoulli beam of §2 of De Luca & Siciliano (1989), *Trajectory
//! control of a non-linear one-link flexible arm*: a uniform link of length L, mass per length
//! ρA and flexural rigidity EI, clamped at the hub (ξ = 0) and carrying a tip payload of mass
//! M_L and inertia J_L (ξ = 1).
//!
//! * [`frequency_equation`] and [`frequency_roots`]: the frequency equation of §2 and its roots
//!   β_1 < β_2 < …, robust for thousands of modes (scaled form, no overflow).
//! * [`ModeShape`]: normalized shapes φ_i(ξ) with derivatives to the third, evaluated in a
//!   numerically stable form (mode 100 as accurate as mode 1).
//! * [`ModeShapes`] and [`ModalQuantities`]: a basis (clamped-mass or clamped-free) and its
//!   modal integrals, k_i, σ_i, φ_ie, φ'_ie, ∫φ_iφ_j, ω_i.
//! * [`identify`]: EI, ρA, M_L, J_L from stated frequencies and stiffnesses; the paper's arm is
//!   [`Beam::de_luca_siciliano_1989`].
//!
//! ```
//! use flexarm_modes::{Beam, ModalQuantities, ModeBasis};
//! let beam = Beam::de_luca_siciliano_1989()?;
//! let q = ModalQuantities::for_beam(&beam, ModeBasis::ClampedMass, 2)?;
//! // Within the identification residual (about 1 %) of the paper's 2.12 Hz.
//! assert!((q.frequency_hz[0] / 2.12 - 1.0).abs() < 0.015);
//! # Ok::<(), flexarm_modes::ModesError>(())
//! ```
//!
//! Units are the caller's, consistent. ξ = η/L, and φ' denotes dφ/dξ throughout.

#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

mod basis;
mod beam;
mod error;
mod frequency;
mod identify;
mod lift;
mod modal;
pub mod quadrature;
mod shape;

pub use basis::{ModeBasis, ModeShapes, UnknownBasis};
pub use beam::{Beam, BeamParameters};
pub use error::ModesError;
pub use frequency::{
    MAX_MODES, find_root_bracketed, frequency_equation, frequency_equation_scaled, frequency_roots,
};
pub use identify::{Candidate, Identification, ModalTargets, identify};
pub use lift::{frequency_equation_beta_derivative, lift_root};
pub use modal::ModalQuantities;
pub use shape::{EXPONENTIAL_FORM_MIN_BETA, ModeShape, ShapeValues};

/// The one scalar bound of the workspace: any real field that is `Copy` (f32, f64, num-dual's
/// dual numbers, …). Blanket-implemented; re-exported by `flexarm-dynamics`.
///
/// The eigenproblem is solved in f64 (root scans and brackets need an ordered, exact type);
/// a [`ModeShapes`] in another scalar type carries the f64 roots lifted to that type by the
/// implicit-function theorem ([`lift_root`]), so that dual numbers give the derivatives of every
/// modal quantity with respect to the payload ratios.
pub trait Scalar: nalgebra::RealField + Copy {}

impl<T: nalgebra::RealField + Copy> Scalar for T {}

/// Converts an f64 constant into any [`Scalar`] (f32 rounds; a dual number gets a zero
/// derivative). The one conversion helper of the workspace (nalgebra's `convert`, through
/// `SupersetOf<f64>`, which every `RealField` implements).
pub fn cast<T: Scalar>(x: f64) -> T {
    nalgebra::convert(x)
}

/// The f64 value of a [`Scalar`] (the real part of a dual number).
pub fn to_f64<T: Scalar>(x: T) -> f64 {
    x.to_subset_unchecked()
}

/// A number as the workspace's error messages print it: Rust's shortest round-trip form
/// (`0.001`, `2.5`, `12345`) between 1e-4 and 1e16 in magnitude and for 0, and
/// scientific notation outside (`1e-300`, `6.02e23`), where the fixed form would print
/// hundreds of digits. Non-finite values print as Rust prints them (`NaN`, `inf`).
///
/// ```
/// use flexarm_modes::shown;
/// assert_eq!(shown(0.001), "0.001");
/// assert_eq!(shown(4.0), "4");
/// assert_eq!(shown(1e-300), "1e-300");
/// assert_eq!(shown(-2.5e300), "-2.5e300");
/// assert_eq!(shown(f64::NAN), "NaN");
/// ```
pub fn shown(x: f64) -> String {
    if x.is_finite() && x != 0.0 && (x.abs() < 1e-4 || x.abs() >= 1e16) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}
