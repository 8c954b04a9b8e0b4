//! # flexarm
//!
//! Modelling, analysis and trajectory control of one-link flexible arms, after A. De Luca and
//! B. Siciliano, *Trajectory control of a non-linear one-link flexible arm*, Int. J. Control
//! (1989). This facade re-exports the library crates of the workspace and nothing else (no
//! command line, no plotting: those are the crates `flexarm-cli` and `flexarm-plot`):
//! [`modes`] (the beam eigenproblem), [`dynamics`] (the m-mode model, generic over the scalar),
//! [`control`] (trajectories and laws), [`sim`] (sampled-data simulation, scenario files,
//! sweeps), [`analysis`] (the exact beam's transfer functions, poles, zeros and frequency
//! responses, and the sampled-data stability of the linearized closed loops), [`estimate`]
//! (measurement models, Riccati equations, Kalman filter, LQR), [`identify`] (parameter
//! identification from records) and [`chain`] (planar chains of flexible links). [`prelude`] holds the types the examples name.
//!
//! ```
//! use flexarm::prelude::*;
//!
//! let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
//! let mut law = JointInversion::closed_loop(
//!     &arm,
//!     Gains::de_luca_siciliano_1989(),
//!     InversionOptions::default(),
//! )?;
//! let sim = Simulation::builder(&arm, &mut law, &Cycloidal::de_luca_siciliano_1989()).run()?;
//! assert!(sim.termination.is_completed());
//! assert!(sim.metrics().max_joint_error_deg < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub use flexarm_analysis as analysis;
pub use flexarm_chain as chain;
pub use flexarm_control as control;
pub use flexarm_dynamics as dynamics;
pub use flexarm_estimate as estimate;
pub use flexarm_identify as identify;
pub use flexarm_modes as modes;
pub use flexarm_sim as sim;

/// The types a user names in a first program: the arm and its model, the state, the paper's
/// trajectory and laws, the simulator with its settings and termination, observers and
/// scenario files.
///
/// `use flexarm::prelude::*;` brings them in; everything else is under the crate modules
/// ([`crate::dynamics`], [`crate::control`], [`crate::sim`], ...).
pub mod prelude {
    pub use flexarm_control::{
        Controller, Cycloidal, Gains, InversionOptions, JointInversion, Pd, PdFeedforward,
        PointInversion, Reference, Shaped, Shaper, StableInversion, Trajectory,
    };
    pub use flexarm_dynamics::wrappers::{HubFriction, TorqueSaturation};
    pub use flexarm_dynamics::{Arm, ArmState, FlexibleArm, Plant, PlantWrapper, Scalar};
    pub use flexarm_sim::{
        Flow, Integrator, Metrics, Observer, Sample, Scenario, Sensor, Settings, SimError,
        Simulation, Solver, Sweep, Termination, simulate,
    };
}
