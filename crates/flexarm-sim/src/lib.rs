//! # flexarm-sim
//!
//! Sampled-data simulation of the one-link flexible arm as in §5 of De Luca & Siciliano (1989):
//! the controller runs every T_s (1 ms by default) and holds its torque, any [`flexarm_dynamics::Plant`]
//! is integrated in between by a Dormand–Prince 5(4) stepper that keeps its step size across
//! the samples (any scalar), ode_solvers' Dop853 (f64), RK4 with fixed substeps (any scalar) or,
//! for many modes, an exponential integrator that propagates the arm's linear modal part exactly
//! (f64; [`Solver::Exponential`], picked by the default [`Solver::Auto`] when the fastest mode
//! would limit an explicit solver).
//! Sensors shape what the controller measures, observers watch (and may stop) the run. Runs
//! record every sample, count their work, stop with a structured error that keeps the partial
//! trajectory when they diverge or exhaust their budget, and compute the paper's metrics.
//! Scenarios are TOML files ([`Scenario`]); [`Simulation::builder`] is the library entry.

mod decimal;
mod engine;
mod error;
mod exponential;
pub mod io;
mod observer;
mod record;
pub mod scenario;
pub mod sensitivity;
pub mod sensor;
pub mod settings;
mod stepper;
pub mod sweep;

pub use engine::{simulate, Simulation, SimulationBuilder, Stats};
pub use error::SimError;
pub use observer::{Flow, Observer};
pub use record::{ArmSample, Layout, Metrics, Record, Sample};
pub use scenario::{Scenario, ScenarioError};
pub use sensitivity::{MetricSensitivity, Sensitivity, SENSITIVITY_METRICS};
pub use sensor::Sensor;
pub use settings::{Settings, Solver, AUTO_EXPONENTIAL_OMEGA_TS};
pub use sweep::{Sweep, SweepParameter, SweepRow};
