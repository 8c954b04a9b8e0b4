//! A run's result ([`Simulation`]): its record, work counters and how it ended.

use crate::engine::SimulationBuilder;
use crate::{Metrics, Record, Solver, Stats, Termination};
use flexarm_control::{Controller, Trajectory};
use flexarm_dynamics::{Plant, Scalar};

/// A completed (or partial) run, in the scalar type of the simulation (f64 by default).
#[derive(Clone, PartialEq)]
pub struct Simulation<T: Scalar = f64> {
    /// Everything recorded at the sample instants.
    pub record: Record<T>,
    /// Work counters.
    pub stats: Stats,
    /// η of the recorded output y(η) (0 = joint angle).
    pub output_eta: f64,
    /// End of the reference trajectory (s), for the "after T" metrics.
    pub trajectory_end: Option<f64>,
    /// (t, u) at every right-hand-side evaluation, if [`crate::Settings::log_rhs`].
    pub rhs_log: Vec<(f64, f64)>,
    /// How the run ended: completed, stopped by an [`crate::Observer`], diverged, its
    /// integrator failed or its budget ran out; the record holds everything up to then.
    pub termination: Termination,
    /// The built-in integrator the run used ([`Solver::Auto`] resolved for the plant); `None`
    /// for a user's integrator ([`SimulationBuilder::run_with`]).
    pub solver: Option<Solver>,
}

impl<T: Scalar> std::fmt::Debug for Simulation<T> {
    /// A summary (samples, time span, counters), not the whole record.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("samples", &self.record.len())
            .field("t_last", &self.record.t.last())
            .field("stats", &self.stats)
            .field("termination", &self.termination)
            .finish_non_exhaustive()
    }
}

impl Simulation<f64> {
    /// The metrics of the run (over the recorded samples; of the partial record for a run that
    /// ended early).
    pub fn metrics(&self) -> Metrics {
        Metrics::of(&self.record, self.trajectory_end)
    }
}

impl<T: Scalar> Simulation<T> {
    /// Starts building a simulation of `plant` under `controller` tracking `trajectory`;
    /// see [`SimulationBuilder`].
    pub fn builder<'a>(
        plant: &'a dyn Plant<T>,
        controller: &'a mut dyn Controller<T>,
        trajectory: &'a dyn Trajectory<T>,
    ) -> SimulationBuilder<'a, T> {
        SimulationBuilder::new(plant, controller, trajectory)
    }

    /// The same run with every value converted to f64 (real parts of dual numbers).
    pub fn to_f64(&self) -> Simulation<f64> {
        Simulation {
            record: self.record.to_f64(),
            stats: self.stats,
            output_eta: self.output_eta,
            trajectory_end: self.trajectory_end,
            rhs_log: self.rhs_log.clone(),
            termination: self.termination.clone(),
            solver: self.solver,
        }
    }
}
