//! # flexarm
//!
//! Modelling, analysis and trajectory control of one-link flexible arms, after A. De Luca and
//! B. Siciliano, *Trajectory control of a non-linear one-link flexible arm*, Int. J. Control
//! (1989). This facade re-exports the workspace crates: [`modes`] (beam eigenproblem),
//! [`dynamics`] (the m-mode model), [`control`] (trajectories and laws), [`sim`]
//! (simulation and scenario files) and [`analysis`] (the exact beam's transfer functions,
//! poles, zeros and frequency responses, and the sampled-data stability of the linearized
//! closed loops).

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod animate;
pub mod beyond;
pub mod compare;
pub mod exit;
pub mod figures;
pub mod heatmap;
pub mod outdir;
pub mod paper;
pub mod plot;
pub mod progress;

pub use flexarm_analysis as analysis;
pub use flexarm_control as control;
pub use flexarm_dynamics as dynamics;
pub use flexarm_modes as modes;
pub use flexarm_sim as sim;
