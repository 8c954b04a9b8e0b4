//! # flexarm-chain
//!
//! Planar chains of n flexible links, the step De Luca & Siciliano (1989) name as the one after
//! their one-link arm, modelled as in A. De Luca and B. Siciliano, *Closed-form dynamic model
//! of planar multilink lightweight robots*, IEEE Trans. SMC 21(4) (1991): each link an
//! Euler–Bernoulli beam with assumed clamped-mass modes, joints driven through hubs, the next
//! link's base turning with the previous link's tip slope.
//!
//! * [`Link`], [`Payload`], [`Chain`] (built by [`Chain::builder`]): the validated description,
//!   each link's clamped-mass problem ([`Chain::tip_load`], [`Chain::link_modes`]).
//! * [`FlexibleChain`]: the model B(q)q̈ + c(q, q̇) + Kδ + Fδ̇ + ∇U = Sτ, generic over the scalar
//!   (the approximation is stated on the type), its energy and kinematics.
//! * [`linearize`] and [`natural_frequencies`]: Jacobians at any state, the locked-joint and
//!   torque-free frequencies at any configuration.
//!
//! A one-link chain is the one-link model of `flexarm-dynamics` term by term (tested to
//! rounding). Units are the caller's, consistent.
//!
//! ```
//! use flexarm_chain::{Chain, FlexibleChain};
//! let model = FlexibleChain::<f64>::new(&Chain::two_link_benchmark()?)?;
//! // Both joints driven from rest, straight and undeformed.
//! let q = model.accelerations(&[0.0; 6], &[0.0; 6], &[1.0, 0.0])?;
//! assert!(q[0] > 0.0);
//! # Ok::<(), flexarm_chain::ChainError>(())
//! ```

#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

mod chain;
mod error;
mod linear;
mod model;
mod sweep;

pub use chain::{Chain, ChainBuilder, Link, MAX_LINK_MODES, MAX_LINKS, Payload};
pub use error::ChainError;
pub use flexarm_modes::{ModeBasis, Scalar};
pub use linear::{Frequencies, Linearization, joint_zero_dynamics, linearize, natural_frequencies};
pub use model::{ChainTerms, FlexibleChain};
