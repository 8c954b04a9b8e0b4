//! # flexarm-control
//!
//! Trajectories and controllers for the one-link flexible arm of De Luca & Siciliano (1989):
//!
//! * [`Trajectory`]: desired output (y_d, ẏ_d, ÿ_d); the paper's [`Cycloidal`] profile, a
//!   [`RestToRest`] polynomial of selectable smoothness, and any closure.
//! * [`Controller`]: one required method (the torque from time, measured state and reference).
//! * The laws of the paper: [`Pd`], [`PdFeedforward`] (rigid-model design, §5),
//!   [`JointInversion`] closed loop (§3.2) and open loop with the [`DeflectionGenerator`]
//!   (§3.1), and [`PointInversion`] for y(η) (§4).
//! * Several joints (planar chains, `flexarm-chain`): [`JointTrajectory`] ([`JointCycloidal`]),
//!   [`MultiController`], and the laws [`ChainPd`] (with gravity compensation),
//!   [`ChainPdFeedforward`] (the rigid chain's computed torque) and [`ChainJointInversion`];
//!   a Cartesian tip line for two links through the rigid chain's inverse kinematics, [`TipLine`].
//!
//! The controller's model and the simulated plant are separate values: a law holds the
//! constants of its own [`flexarm_dynamics::FlexibleArm`].
//!
//! ```
//! use flexarm_control::{Controller, Cycloidal, Gains, InversionOptions, JointInversion, Trajectory};
//! use flexarm_dynamics::{Arm, FlexibleArm};
//! let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
//! let mut law = JointInversion::closed_loop(&model, Gains::de_luca_siciliano_1989(), InversionOptions::default())?;
//! let r = Cycloidal::de_luca_siciliano_1989().sample(0.5);
//! let u = law.torque(0.5, &[0.0; 6], &r);
//! assert!(u.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

mod chain_laws;
mod controller;
mod error;
mod generator;
mod inversion;
mod joints;
pub mod shaping;
pub mod stable;
mod tip_line;
mod trajectory;

pub use chain_laws::{ChainJointInversion, ChainPd, ChainPdFeedforward};
pub use controller::{Controller, Gains, Pd, PdFeedforward};
pub use error::ControlError;
pub use generator::DeflectionGenerator;
pub use inversion::{InversionOptions, JointInversion, PointInversion};
pub use joints::{JointCycloidal, JointReference, JointTrajectory, MultiController, OneJoint};
pub use shaping::{Shaped, Shaper, ShaperKind};
pub use stable::{StableInversion, StableOptions};
pub use tip_line::{Elbow, TipLine};
pub use trajectory::{Cycloidal, Reference, RestToRest, Trajectory};
