//! # flexarm
//!
//! Modelling, analysis and trajectory control of one-link flexible arms, after A. De Luca and
//! B. Siciliano, *Trajectory control of a non-linear one-link flexible arm*, Int. J. Control
//! (1989). This facade re-exports the workspace crates and holds the input-file formats used
//! by the `flexarm` command.

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod arm_file;
pub use flexarm_dynamics as dynamics;
pub use flexarm_modes as modes;
