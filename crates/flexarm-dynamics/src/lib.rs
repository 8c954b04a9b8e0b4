//! # flexarm-dynamics
//!
//! The non-linear m-mode assumed-mode model of a one-link flexible arm of §2 of De Luca &
//! Siciliano (1989):
//!
//! B(δ) [θ̈; δ̈] + [n₁(θ̇, δ, δ̇); n₂(θ̇, δ)] + [0; Kδ + Fδ̇] = [u; 0],
//!
//! generic over the scalar type ([`Scalar`]: f32, f64, dual numbers), with
//! * the inertia blocks b₁₁(δ), B₁₂, B₂₂ and the inverse-inertia blocks d₁₁, D₁₂, D₂₂, Δ, by an
//!   O(m) structured path (B₂₂ is diagonal plus rank two) and a dense path for cross-checks;
//! * forward dynamics, energy and its balance, the [`Plant`] trait;
//! * the link-point output y(η), Γ(η), its zeros and η* (§4), the angular-acceleration
//!   distribution of Fig. 14;
//! * zero dynamics, linearization about rest and transmission zeros (f64, with faer).
//!
//! ```
//! use flexarm_dynamics::{Arm, FlexibleArm};
//! let arm = Arm::de_luca_siciliano_1989()?;
//! let model = FlexibleArm::<f64>::new(&arm)?;
//! let eta_star = model.eta_star()?.expect("Gamma has a zero on the link");
//! assert!(eta_star > 1.0 && eta_star < 3.0);
//! # Ok::<(), flexarm_dynamics::DynamicsError>(())
//! ```

#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

mod analysis;
mod arm;
mod error;
mod inverse;
pub mod linalg;
mod model;
mod multi;
mod output;
mod plant;
pub mod wrappers;

pub use analysis::{LinearModel, Stability, ZeroDynamics};
pub use arm::{Arm, ArmParameters, Parameter};
pub use error::DynamicsError;
pub use flexarm_modes as modes;
pub use inverse::{Accelerations, InverseInertia};
pub use model::FlexibleArm;
pub use model::MAX_MODEL_MODES;
pub use multi::{ChainKinematics, MultiPlant, SingleInput};
pub use nalgebra;
pub use output::LinkPoint;
pub use plant::{ArmKinematics, ArmState};
pub use plant::{Plant, PlantWrapper};

pub use flexarm_modes::{Scalar, cast, to_f64};
