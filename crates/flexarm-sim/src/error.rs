//! The error type of `flexarm-sim`.

use crate::{ScenarioError, Termination};
use flexarm_control::ControlError;
use flexarm_dynamics::DynamicsError;
use flexarm_dynamics::modes::ModesError;

/// Everything that can go wrong when setting up a simulation (a run that starts always ends
/// with a [`Termination`], not an error), or an analysis that needs a complete run.
///
/// The errors of the crates below convert into it, so that `?` composes in user code:
///
/// ```
/// use flexarm_control::{Cycloidal, Gains, Pd};
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_sim::{Scenario, Settings, SimError, Simulation};
/// fn run() -> Result<usize, SimError> {
///     let beam = flexarm_dynamics::modes::Beam::de_luca_siciliano_1989()?; // ModesError
///     let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?; // DynamicsError
///     let _ = Scenario::from_toml("", "empty.toml")?; // ScenarioError
///     let mut law = Pd::new(&arm, Gains::de_luca_siciliano_1989());
///     let reference = Cycloidal::de_luca_siciliano_1989();
///     let sim = Simulation::builder(&arm, &mut law, &reference)
///         .settings(Settings { duration: 0.1, ..Settings::default() })
///         .run()?; // SimError
///     let _ = beam;
///     Ok(sim.record.len())
/// }
/// assert_eq!(run()?, 101);
/// # Ok::<(), SimError>(())
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A setting is out of range.
    #[error("invalid setting `{name}` = {value}: {reason}")]
    InvalidSetting {
        /// Its name (`sample_time`, `duration`, …).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// The controller was designed for another state size than the plant (or its sensor)
    /// gives it, or an initial state has the wrong length.
    #[error(
        "controller or initial state expects a state of {controller} entries, the plant (after its sensor) has {plant}"
    )]
    DimensionMismatch {
        /// The controller's 2m + 2.
        controller: usize,
        /// The plant's 2m + 2.
        plant: usize,
    },
    /// The initial state is invalid (wrong length is [`SimError::DimensionMismatch`]).
    #[error("invalid initial state: entry {index} = {value}: {reason}")]
    InvalidInitialState {
        /// Zero-based index into the state.
        index: usize,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// A run would exceed a resource budget (samples, recorded values or solver work); refused
    /// before anything is allocated.
    #[error("{what} = {requested:e} exceeds the limit of {limit:e}; {hint}")]
    Budget {
        /// The [`crate::Settings`] field whose value the estimate exceeds the limit by
        /// (`duration`, `record_every`, `substeps` or `max_rhs_evaluations`): what a caller
        /// names to the user (scenario files map it to their `simulation.*` key).
        setting: &'static str,
        /// What was estimated, e.g. `duration / sample_time (samples)`.
        what: &'static str,
        /// The estimate for the request.
        requested: f64,
        /// The documented limit.
        limit: f64,
        /// How to stay within it.
        hint: &'static str,
    },
    /// The solver needs another scalar type (Dop853 runs in f64 only).
    #[error(
        "solver `{solver}` runs in f64 only, not in `{scalar}`: use dopri5 or rk4, which run in any scalar"
    )]
    UnsupportedSolver {
        /// The solver.
        solver: &'static str,
        /// The scalar type asked for.
        scalar: &'static str,
    },
    /// The solver cannot integrate this plant.
    #[error("solver `{solver}` cannot integrate this plant: {reason}")]
    SolverNotApplicable {
        /// The solver.
        solver: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A plant's [`flexarm_dynamics::ChainKinematics`] disagrees with itself at the initial
    /// state: n link lengths need n + 1 joint and tip points and n tip deflections.
    #[error(
        "the plant's chain kinematics are inconsistent: {lengths} link lengths, {points} joint and tip points (expected {lengths} + 1), {deflections} tip deflections (expected {lengths})"
    )]
    KinematicsMismatch {
        /// The number of link lengths n.
        lengths: usize,
        /// The number of points `joint_positions` returns.
        points: usize,
        /// The number of entries `tip_deflections` returns.
        deflections: usize,
    },
    /// A run of a sweep could not be set up for its parameter value.
    #[error("refused: {reason}")]
    Refused {
        /// Why.
        reason: String,
    },
    /// An error of a control law.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// A measurement model or an estimator cannot be built.
    #[error(transparent)]
    Estimate(#[from] flexarm_estimate::EstimateError),
    /// An error of the dynamics model.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// An error of a scenario or arm file.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A computation that needs a complete run (a sensitivity) got one that ended early.
    #[error("{0}")]
    Incomplete(Termination),
}

/// A modes error is a dynamics error ([`DynamicsError::Modes`]) here too.
impl From<ModesError> for SimError {
    fn from(e: ModesError) -> Self {
        SimError::Dynamics(e.into())
    }
}
