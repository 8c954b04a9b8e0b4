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
//! record every sample, count their work and compute the paper's metrics; every run that starts
//! returns its [`Simulation`], whose [`Termination`] says how it ended (completed, stopped by an
//! observer, diverged, solver failed, budget exceeded) with the record up to then, while
//! [`SimError`] is for runs that cannot be set up. The integrator is open: anything that
//! implements [`Integrator`] runs through [`SimulationBuilder::run_with`].
//! Scenarios are TOML files ([`Scenario`]); [`Simulation::builder`] is the library entry.

#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

pub mod chain;
mod decimal;
mod engine;
mod error;
mod exponential;
pub mod feedback;
mod integrator;
pub mod io;
mod metrics;
mod observer;
mod record;
mod sample;
pub mod scenario;
pub mod sensitivity;
pub mod sensor;
pub mod settings;
mod simulation;
pub mod sweep;
mod termination;

pub use engine::{SimulationBuilder, simulate};
pub use error::SimError;
pub use exponential::Exponential;
pub use integrator::dop853::Dop853;
pub use integrator::dopri5::Dopri5;
pub use integrator::rk4::Rk4;
pub use integrator::{Held, Integrator, Segment, Stats};
pub use metrics::{EstimationErrors, Metrics, Peak};
pub use observer::{Flow, Observer};
pub use record::{Layout, Record};
pub use sample::{ArmSample, Sample};
pub use scenario::{Scenario, ScenarioError};
pub use sensitivity::{MetricSensitivity, SENSITIVITY_METRICS, Sensitivity};
pub use sensor::Sensor;
pub use settings::{AUTO_EXPONENTIAL_OMEGA_TS, Settings, Solver};
pub use simulation::Simulation;
pub use sweep::{Sweep, SweepParameter, SweepRow};
pub use termination::Termination;
