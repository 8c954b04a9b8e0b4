//! Scenario files: the `[arm]` table (the controller's model) and optional `[plant]`,
//! `[trajectory]`, `[controller]`, `[simulation]`, `[initial]` and `[sensor]` tables. Every key
//! and default is listed in the README; the defaults are the paper's §5 set-up, so an empty file
//! is a valid scenario (the paper's closed-loop joint inversion).
//!
//! ```toml
//! [arm]                      # optional: the benchmark arm if absent
//! length = 4.0
//! mass_per_length = 0.0053
//! flexural_rigidity = 28.6
//! [plant]                    # optional overrides for the true plant
//! payload_scale = 2.0
//! torque_limit = 2.5         # saturation (ft·lb)
//! [trajectory]
//! kind = "cycloidal"         # or "polynomial"
//! shaper = "zvd"             # optional input shaper: "zv", "zvd" or "ei"
//! [controller]
//! kind = "point-inversion"
//! eta = 0.9
//! [simulation]
//! solver = "dop853"
//! ```

mod build;
mod chain;
mod check;
mod estimation;
mod file;
mod parse;
mod shaping;

pub use chain::{
    ChainControllerKind, ChainMotion, ChainScenario, is_chain_text, parse_chain, read_chain,
};
pub use estimation::{DEFAULT_OBSERVER_RADIUS, DEFAULT_PROCESS_NOISE};
pub use file::{
    ArmTable, MAX_DATA_BYTES, MAX_INPUT_BYTES, MAX_TABLE_MODES, parse_arm, read, read_arm,
    read_bytes, read_text, shorten,
};
pub(crate) use file::{Ctx, ScenarioFile, SweepTable};

use crate::{Observer, Settings, SimError, Simulation};
use flexarm_control::{
    Controller, Cycloidal, Gains, InversionOptions, RestToRest, StableInversion, Trajectory,
};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_estimate::Measurement;
use std::path::Path;

/// The error of building a model of the `[arm]` of file `path`, naming the `arm.*` keys to blame
/// (for commands that build models from an arm file).
pub fn arm_model_error(path: &str, e: flexarm_dynamics::DynamicsError) -> ScenarioError {
    Ctx { path }.dynamics("arm", e)
}

/// The most modes a simulated model may have (controller's or plant's): the dynamics' own
/// [`flexarm_dynamics::MAX_MODEL_MODES`].
pub const MAX_SIMULATION_MODES: usize = flexarm_dynamics::MAX_MODEL_MODES;

/// Errors of reading a scenario or arm file; each names the file and, where one is to blame,
/// the `table.key` and the value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is larger than its limit ([`MAX_INPUT_BYTES`] or [`MAX_DATA_BYTES`]).
    #[error("`{path}` is larger than the limit of {limit} bytes for this input file")]
    TooLarge {
        /// The file.
        path: String,
        /// The limit (bytes).
        limit: u64,
    },
    /// The path is not a regular file (a directory, a FIFO, a device other than `/dev/null`):
    /// refused before anything is read.
    #[error("cannot read `{path}`: it is {kind}, not a regular file")]
    NotAFile {
        /// The file.
        path: String,
        /// What it is (`"a directory"`, `"a FIFO (named pipe)"`, ...).
        kind: &'static str,
    },
    /// TOML syntax, unknown key, missing key or wrong type: `path: line N: `key`: message`,
    /// the line and the key where known.
    #[error("{path}: {}{}{message}", line.map_or(String::new(), |l| format!("line {l}: ")), key.as_ref().map_or(String::new(), |k| format!("`{k}`: ")))]
    Parse {
        /// The file.
        path: String,
        /// The `table.key` concerned, if known.
        key: Option<String>,
        /// The line in the user's file, if known.
        line: Option<usize>,
        /// What the decoder reported.
        message: String,
    },
    /// A key has a value outside its admissible range.
    #[error("{path}: invalid value for `{key}` = {value}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// The key, e.g. `controller.eta`.
        key: String,
        /// The value as given (shortened).
        value: String,
        /// What it must satisfy.
        reason: String,
    },
}

/// The control law of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerKind {
    /// `none`: u = 0 (free motion).
    None,
    /// `pd`.
    Pd,
    /// `pd-feedforward`.
    PdFeedforward,
    /// `joint-inversion` (closed loop).
    JointInversion,
    /// `joint-inversion-open-loop`.
    JointInversionOpenLoop,
    /// `point-inversion` at η.
    PointInversion {
        /// The output point.
        eta: f64,
    },
    /// `lqr`: u_k = J ÿ_d − K_lqr (x_k − x_d,k) ([`flexarm_estimate::LqrLaw`]), its weights in
    /// [`Scenario::lqr`].
    Lqr,
    /// `stable-inversion` at η (non-causal: the run starts at −t_pre).
    StableInversion {
        /// The output point.
        eta: f64,
        /// Pre-actuation (s); None: from the slowest unstable zero.
        preactuation: Option<f64>,
        /// Post-actuation (s); None: as long as the pre-actuation.
        postactuation: Option<f64>,
    },
}

impl ControllerKind {
    /// Whether the law has a joint PD, so that `controller.kp` and `controller.kv` (and a sweep
    /// over them) act on it: every law but `none` and `lqr` (whose gain comes from its weights).
    pub(crate) fn has_joint_pd(&self) -> bool {
        !matches!(self, ControllerKind::None | ControllerKind::Lqr)
    }

    /// The TOML spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            ControllerKind::None => "none",
            ControllerKind::Pd => "pd",
            ControllerKind::PdFeedforward => "pd-feedforward",
            ControllerKind::JointInversion => "joint-inversion",
            ControllerKind::JointInversionOpenLoop => "joint-inversion-open-loop",
            ControllerKind::PointInversion { .. } => "point-inversion",
            ControllerKind::Lqr => "lqr",
            ControllerKind::StableInversion { .. } => "stable-inversion",
        }
    }
}

/// The reference of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioTrajectory {
    /// `kind = "cycloidal"`.
    Cycloidal(Cycloidal),
    /// `kind = "polynomial"`.
    Polynomial(RestToRest),
    /// Either, convolved with an input shaper (`shaper = "zv" | "zvd" | "ei"`).
    Shaped(Box<flexarm_control::Shaped<ScenarioTrajectory>>),
}

impl Trajectory<f64> for ScenarioTrajectory {
    fn sample(&self, t: f64) -> flexarm_control::Reference<f64> {
        match self {
            ScenarioTrajectory::Cycloidal(c) => c.sample(t),
            ScenarioTrajectory::Polynomial(p) => p.sample(t),
            ScenarioTrajectory::Shaped(s) => s.sample(t),
        }
    }
    fn duration(&self) -> Option<f64> {
        match self {
            ScenarioTrajectory::Cycloidal(c) => Trajectory::<f64>::duration(c),
            ScenarioTrajectory::Polynomial(p) => Trajectory::<f64>::duration(p),
            ScenarioTrajectory::Shaped(s) => s.duration(),
        }
    }
}

/// The `[plant]` wrappers of a scenario (each off when `None`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOptions {
    /// Torque saturation u_max (ft·lb).
    pub torque_limit: Option<f64>,
    /// Hub friction (viscous b, Coulomb τ_c, regularization velocity v_s).
    pub friction: Option<(f64, f64, f64)>,
    /// First-order actuator time constant T_a (s).
    pub actuator_time_constant: Option<f64>,
}

/// The `[sensor]` table of a scenario.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorOptions {
    /// Encoder counts per revolution (quantization of θ).
    pub encoder_counts_per_rev: Option<u64>,
    /// Gaussian noise σ (one for all channels, or one per channel) and its seed.
    pub noise: Option<(Vec<f64>, u64)>,
    /// Measurement delay in samples.
    pub delay_samples: usize,
}

/// The weights of the LQR law (`[controller] kind = "lqr"`): x_kᵀ diag(q) x_k + r u_k².
#[derive(Debug, Clone, PartialEq)]
pub struct LqrWeights {
    /// The state weights, 2m + 2 entries in the state order (θ, δ, θ̇, δ̇).
    pub q: Vec<f64>,
    /// The torque weight r (> 0).
    pub r: f64,
}

/// The estimator of `[estimator]`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum EstimatorKind {
    /// `kalman`: the steady-state Kalman filter ([`flexarm_estimate::Kalman`]) with σ_w.
    Kalman {
        /// σ_w (ft·lb), `estimator.process_noise`.
        process_noise: f64,
    },
    /// `ekf`: the extended Kalman filter ([`flexarm_estimate::Ekf`]) with σ_w.
    Ekf {
        /// σ_w (ft·lb).
        process_noise: f64,
    },
    /// `luenberger`: the observer of [`flexarm_estimate::Luenberger`].
    Luenberger {
        /// The error eigenvalues' bound ρ, `estimator.radius`.
        radius: f64,
    },
}

/// Output feedback: the readings of `[[measurement]]` (taken from the plant, every mode it has)
/// and the estimator of `[estimator]` (on the controller's model) whose x̂ the law reads.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimation {
    /// The readings, in the order of the entries (the CSV's `y_1 … y_p`).
    pub measurements: Vec<Measurement>,
    /// The seed of each reading's noise (`measurement.noise_seed`, default its index).
    pub noise_seeds: Vec<u64>,
    /// The estimator.
    pub estimator: EstimatorKind,
}

/// A validated scenario: the controller's model, the plant, the reference, the law, the sensor
/// and the settings, ready to [`Scenario::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The file it came from (for messages).
    pub path: String,
    /// The controller's arm.
    pub nominal: Arm,
    /// The true plant's arm (physical overrides applied; the controller's shapes are kept and
    /// extended to its number of modes).
    pub plant_arm: Arm,
    /// The plant wrappers.
    pub plant_options: PlantOptions,
    /// The sensor.
    pub sensor: SensorOptions,
    /// Output feedback (`[[measurement]]` and `[estimator]`), if any.
    pub estimation: Option<Estimation>,
    /// The torque disturbance w_k ~ N(0, σ²) of `[plant] torque_noise_std` and its seed.
    pub torque_noise: Option<(f64, u64)>,
    /// The LQR weights (for [`ControllerKind::Lqr`] only).
    pub lqr: Option<LqrWeights>,
    /// The law.
    pub controller_kind: ControllerKind,
    /// Gains.
    pub gains: Gains,
    /// Options of the inversion laws.
    pub options: InversionOptions,
    /// The reference trajectory.
    pub trajectory: ScenarioTrajectory,
    /// Start angle (rad): θ(0) unless `[initial] theta` is given.
    pub start: f64,
    /// The initial plant state (θ, δ, θ̇, δ̇ with the plant's modes, then 0 for the actuator).
    pub initial_state: Vec<f64>,
    /// Simulation settings.
    pub settings: Settings,
    /// `plant.payload_scale` as given (for messages).
    pub payload_scale: Option<f64>,
}

impl Scenario {
    /// Reads and validates a scenario file (at most [`MAX_INPUT_BYTES`]).
    ///
    /// # Errors
    ///
    /// Those of [`crate::scenario::read`] ([`ScenarioError::Io`], [`ScenarioError::NotAFile`],
    /// [`ScenarioError::TooLarge`], and [`ScenarioError::Parse`] for text that is not UTF-8), then
    /// those of [`Scenario::from_toml`].
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let text = read(path)?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates scenario text; `path` is used in messages. Builds the models and
    /// the controller once, so that an η beyond η* or an unstable open-loop generator is
    /// reported here, naming the key.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Parse`] when `text` is not valid TOML or has a table or key that is
    /// unknown, missing where required (`length`, `mass_per_length` and `flexural_rigidity` of an
    /// `[arm]` table) or of the wrong type, with the `table.key` and the line where known;
    /// [`ScenarioError::Invalid`], naming the `table.key`, for everything else: a value out of its
    /// range, a key not allowed with the others (e.g. `controller.eta` for a joint law), an unknown
    /// `kind`, `solver` or `shaper`, settings beyond a run's limits (samples, recorded values,
    /// solver work), a `[sweep]` table (it belongs in a sweep file, [`crate::Sweep`]), and a model,
    /// plant, sensor or law that cannot be built (an η beyond η* without `allow_unstable`, an
    /// unstable open-loop generator).
    pub fn from_toml(text: &str, path: &str) -> Result<Self, ScenarioError> {
        let ctx = Ctx { path };
        ctx.one_link_only(text)?;
        let file: ScenarioFile = ctx.parse(text)?;
        if file.sweep.is_some() {
            return Err(ctx.invalid(
                "sweep",
                "(a table)",
                "a [sweep] table belongs in a sweep file (flexarm sweep), not in a scenario",
            ));
        }
        Self::from_file(file, &ctx)
    }

    /// Runs the scenario from its initial state.
    ///
    /// # Errors
    ///
    /// Only for a run that cannot be set up: those of [`Scenario::models`],
    /// [`Scenario::controller`], [`Scenario::plant_on`] and [`Scenario::sensor_chain`], and those
    /// of [`crate::SimulationBuilder::run`] (settings, budgets, state sizes). A run that starts is
    /// `Ok` however it ends: one that diverges is `Ok` with [`crate::Termination::Diverged`] in
    /// [`Simulation::termination`], likewise [`crate::Termination::SolverFailed`] and
    /// [`crate::Termination::BudgetExceeded`].
    pub fn run(&self) -> Result<Simulation, SimError> {
        self.run_observed(&mut [])
    }

    /// Runs the scenario with extra observers (a progress bar, an early stop, …).
    ///
    /// # Errors
    ///
    /// As [`Scenario::run`]; a run an observer stops is `Ok` with
    /// [`crate::Termination::StoppedByObserver`].
    pub fn run_observed(
        &self,
        observers: &mut [&mut dyn Observer<f64>],
    ) -> Result<Simulation, SimError> {
        let (model, arm) = self.models()?;
        let (controller, start) = self.timed_controller_on(&model)?;
        self.run_with(arm, controller, start, observers)
    }

    /// Runs the scenario under its stable-inversion `law`, as built by
    /// [`Scenario::stable_inversion`] (so that it is computed once when its convergence is
    /// also wanted).
    ///
    /// # Errors
    ///
    /// As [`Scenario::run`] (without the law's own errors: `law` is built already), and
    /// [`SimError::DimensionMismatch`] when `law` was built on a model whose state size this
    /// scenario's measurement does not give (a law of another scenario).
    pub fn run_stable_inversion(
        &self,
        law: StableInversion,
        observers: &mut [&mut dyn Observer<f64>],
    ) -> Result<Simulation, SimError> {
        let (model, arm) = self.models()?;
        let start = law.start_time();
        let law = self.estimated(&model, Box::new(LaterClock { law, offset: start }))?;
        self.run_with(arm, law, start, observers)
    }

    /// Runs the plant model `arm` under `controller`, whose clock starts at `start` (s).
    fn run_with(
        &self,
        arm: FlexibleArm<f64>,
        mut controller: Box<dyn Controller<f64> + Send>,
        start: f64,
        observers: &mut [&mut dyn Observer<f64>],
    ) -> Result<Simulation, SimError> {
        let mut readings = self.measurement_sensor(&arm)?;
        let plant = self.plant_on(arm)?;
        let mut sensor = self.sensor_chain()?;
        // A non-causal law starts at `start` < 0: the simulator's clock runs from 0, the
        // reference and the law read it shifted, and the record is shifted back at the end.
        let shifted = LaterClock {
            law: &self.trajectory,
            offset: start,
        };
        let mut settings = self.settings;
        settings.duration -= start;
        let mut b = Simulation::builder(plant.as_ref(), controller.as_mut(), &shifted)
            .initial_state(&self.initial_state)
            .settings(settings);
        if let Some(readings) = readings.as_mut() {
            b = b.sensor(readings).record_measurements();
        } else if !sensor.is_empty() {
            b = b.sensor(&mut sensor);
        }
        if let Some((std, seed)) = self.torque_noise {
            b = b.torque_noise(std, seed);
        }
        for o in observers.iter_mut() {
            b = b.observer(&mut **o);
        }
        let back = |mut sim: Simulation| {
            if start != 0.0 {
                for t in &mut sim.record.t {
                    *t += start;
                }
                sim.trajectory_end = self.trajectory.duration();
                sim.termination = sim.termination.shifted(start);
            }
            sim
        };
        b.run().map(back)
    }
}

/// A law or a reference that reads the simulator's clock t as t + `offset` (for the
/// non-causal stable inversion, whose run starts at `offset` = −t_pre).
struct LaterClock<L> {
    law: L,
    offset: f64,
}

impl<L: Controller<f64>> Controller<f64> for LaterClock<L> {
    fn torque(&mut self, t: f64, x: &[f64], reference: &flexarm_control::Reference<f64>) -> f64 {
        self.law.torque(t + self.offset, x, reference)
    }
    fn reset(&mut self) {
        self.law.reset();
    }
    fn state_dim(&self) -> Option<usize> {
        self.law.state_dim()
    }
    fn output_eta(&self) -> f64 {
        self.law.output_eta()
    }
    fn estimate(&self) -> Option<&[f64]> {
        self.law.estimate()
    }
}

impl Trajectory<f64> for LaterClock<&ScenarioTrajectory> {
    fn sample(&self, t: f64) -> flexarm_control::Reference<f64> {
        self.law.sample(t + self.offset)
    }
    fn duration(&self) -> Option<f64> {
        self.law.duration().map(|d| d - self.offset)
    }
}
