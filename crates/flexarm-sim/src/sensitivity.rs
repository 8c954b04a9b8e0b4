//! Sensitivities of a scenario's metrics to the plant's physical parameters, by forward-mode
//! dual numbers through the whole sampled-data run.

use crate::scenario::Scenario;
use crate::{Metrics, SimError, Simulation, Solver};
use flexarm_control::{Reference, Trajectory};
use flexarm_dynamics::{ArmParameters, FlexibleArm, Parameter, Scalar, cast, to_f64};
use nalgebra::{Const, U1};
use num_dual::DualSVec64;

/// The metrics whose sensitivities [`Scenario::sensitivity`] computes, in its output order:
/// those of [`crate::Metrics`] of these names (defined there).
pub const SENSITIVITY_METRICS: [&str; 4] = [
    "max_joint_error_deg",
    "max_tip_x_error",
    "max_tip_deflection_after",
    "max_abs_torque",
];

/// One metric of a run with its derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricSensitivity {
    /// The metric's name (one of [`SENSITIVITY_METRICS`]).
    pub name: &'static str,
    /// Its value (of the RK4 run the derivatives belong to).
    pub value: f64,
    /// ∂value/∂p for each parameter of [`Sensitivity::parameters`], in the same order.
    pub derivatives: Vec<f64>,
    /// The time (s) of the maximising sample: the metric is a maximum over the samples, and
    /// its derivative is that of this sample (the maximum is differentiable where the
    /// maximiser is unique, which almost every run has).
    pub at_time: f64,
}

/// The sensitivities of a scenario's metrics (see [`Scenario::sensitivity`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// The plant parameters differentiated with respect to.
    pub parameters: Vec<Parameter>,
    /// One entry per metric of [`SENSITIVITY_METRICS`].
    pub metrics: Vec<MetricSensitivity>,
    /// The solver of the differentiated runs.
    pub solver: Solver,
}

/// A reference that does not depend on the parameters, in any scalar type.
struct Lifted<'a>(&'a dyn Trajectory<f64>);

impl<T: Scalar> Trajectory<T> for Lifted<'_> {
    fn sample(&self, t: T) -> Reference<T> {
        let r = self.0.sample(to_f64(t));
        Reference {
            y: cast(r.y),
            y_dot: cast(r.y_dot),
            y_ddot: cast(r.y_ddot),
        }
    }
}

impl Scenario {
    /// The RK4 solver of the differentiated runs: the scenario's own when it is RK4, else RK4
    /// with the fewest substeps that keep h·ω_max ≤ 0.05 for the plant's fastest mode (the
    /// adaptive solvers are f64-only; at that step RK4's relative error per step is about
    /// (hω)⁵/120 ≈ 3e-9).
    ///
    /// # Errors
    ///
    /// [`SimError::Dynamics`] when the plant model cannot be built ([`Scenario::models`]); never
    /// when the scenario's solver is RK4.
    pub fn sensitivity_solver(&self) -> Result<Solver, SimError> {
        if let Solver::Rk4 { .. } = self.settings.solver {
            return Ok(self.settings.solver);
        }
        let (_, plant) = self.models()?;
        let w = plant.fastest_mode_frequency();
        let substeps = ((w * self.settings.sample_time / 0.05).ceil() as usize).max(1);
        Ok(Solver::Rk4 { substeps })
    }

    /// The metrics of the scenario's run with the plant's parameters `p` (f64), by the solver
    /// of [`Scenario::sensitivity_solver`]: the values whose derivatives
    /// [`Scenario::sensitivity`] computes (a finite-difference check runs this at perturbed
    /// parameters).
    ///
    /// # Errors
    ///
    /// Those of [`Scenario::sensitivity_solver`], and: [`SimError::Refused`] for a scenario with a
    /// `[sensor]` table, for a law without a form in every scalar type
    /// (`joint-inversion-open-loop`, `stable-inversion`) and for a run that ends before the
    /// trajectory does (the metrics after it are then undefined); [`SimError::Dynamics`] when the
    /// controller's model, or the plant with parameters `p` or its wrappers, cannot be built;
    /// [`SimError::Control`] when the law cannot be designed; those of
    /// [`crate::SimulationBuilder::run`] for a run that cannot start (e.g. [`SimError::Budget`]
    /// when the RK4 substeps exceed the work budget); and, unlike [`Scenario::run`],
    /// [`SimError::Incomplete`] with its [`crate::Termination`] for a run that starts but does not
    /// complete (diverged, solver failed or budget exceeded).
    pub fn sensitivity_metrics(&self, p: &ArmParameters<f64>) -> Result<Vec<(f64, f64)>, SimError> {
        self.metrics_in(p, self.sensitivity_solver()?)
    }

    /// ∂metric/∂p of the metrics of [`SENSITIVITY_METRICS`] for the plant parameters `wrt`:
    /// the run is repeated once with the plant built from vector-dual parameters (one
    /// derivative slot per parameter, all directions in one forward-mode pass), the controller and its model held at the nominal arm (the sensitivity of a
    /// fixed design to the true arm), the plant in the controller's mode shapes as in
    /// [`Scenario::run`] (the basis does not move with the parameters).
    ///
    /// Supported: the laws `none`, `pd`, `pd-feedforward`, `joint-inversion` and
    /// `point-inversion`, the plant wrappers, no `[sensor]` table; others are refused with
    /// [`SimError::Refused`]. A run that does not complete is an error,
    /// [`SimError::Incomplete`] with its [`crate::Termination`]. With
    /// a torque limit the metrics are only piecewise smooth (the derivative is that of the
    /// current saturation pattern).
    ///
    /// # Errors
    ///
    /// Those of [`Scenario::sensitivity_metrics`] (for the f64 run and for the dual run), and
    /// [`SimError::Refused`] when a parameter is named twice in `wrt`.
    ///
    /// ```
    /// use flexarm_dynamics::Parameter;
    /// use flexarm_sim::Scenario;
    /// let s = Scenario::from_toml("[controller]\nkind = \"pd\"\n[simulation]\nduration = 2.5\n", "pd")?;
    /// let d = s.sensitivity(&[Parameter::PayloadMass])?;
    /// let joint = &d.metrics[0];
    /// println!("{} = {} deg, d/dM_L = {} deg/slug", joint.name, joint.value, joint.derivatives[0]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn sensitivity(&self, wrt: &[Parameter]) -> Result<Sensitivity, SimError> {
        let solver = self.sensitivity_solver()?;
        let base = ArmParameters::of(&self.plant_arm);
        let values = self.metrics_in(&base, solver)?;
        let mut metrics: Vec<MetricSensitivity> = SENSITIVITY_METRICS
            .iter()
            .zip(&values)
            .map(|(&name, &(value, at_time))| MetricSensitivity {
                name,
                value,
                derivatives: Vec::with_capacity(wrt.len()),
                at_time,
            })
            .collect();
        for (i, p) in wrt.iter().enumerate() {
            if wrt[..i].contains(p) {
                return Err(SimError::Refused {
                    reason: format!("`{p}` is named twice among the parameters to differentiate"),
                });
            }
        }
        // All directions in one pass of a vector dual. Two slot counts serve one to seven
        // parameters: each count is a monomorphization of the whole sampled-data loop (the
        // bulk of this crate's compile time), and an unseeded slot costs arithmetic, not
        // accuracy (dual arithmetic is slot-wise: its derivative part stays zero and the seeded
        // ones are computed exactly as without it).
        let derivatives: Vec<Vec<f64>> = match wrt.len() {
            0 => Vec::new(),
            1 | 2 => self.pass::<2>(&base, wrt, solver)?,
            _ => self.pass::<7>(&base, wrt, solver)?,
        };
        for (m, d) in metrics.iter_mut().zip(derivatives) {
            m.derivatives = d;
        }
        Ok(Sensitivity {
            parameters: wrt.to_vec(),
            metrics,
            solver,
        })
    }

    /// The derivatives of the metrics with respect to `wrt` (at most N distinct parameters):
    /// one run in a vector dual of N slots, `wrt[k]` seeded in slot k, the other slots not.
    fn pass<const N: usize>(
        &self,
        base: &ArmParameters<f64>,
        wrt: &[Parameter],
        solver: Solver,
    ) -> Result<Vec<Vec<f64>>, SimError> {
        let mut p = base.map(DualSVec64::<N>::from_re);
        for (k, &d) in wrt.iter().enumerate() {
            let mut eps = nalgebra::SVector::<f64, N>::zeros();
            eps[k] = 1.0;
            let v = p.get(d);
            p.set(d, DualSVec64::new(v.re, num_dual::Derivative::some(eps)));
        }
        Ok(self
            .metrics_in(&p, solver)?
            .into_iter()
            .map(|(v, _)| {
                let e = v.eps.unwrap_generic(Const::<N>, U1);
                e.iter().take(wrt.len()).copied().collect::<Vec<f64>>()
            })
            .collect())
    }

    /// The metrics (value, time of the maximising sample) of the run with plant parameters
    /// `p` in `T`.
    fn metrics_in<T: Scalar + Send>(
        &self,
        p: &ArmParameters<T>,
        solver: Solver,
    ) -> Result<Vec<(T, f64)>, SimError> {
        if self.sensor.encoder_counts_per_rev.is_some()
            || self.sensor.noise.is_some()
            || self.sensor.delay_samples > 0
        {
            return Err(SimError::Refused {
                reason: format!(
                    "{}: sensitivities are computed without a `[sensor]` table (quantization \
                     and noise are not differentiable); remove it",
                    self.path
                ),
            });
        }
        if self.estimation.is_some() || self.torque_noise.is_some() {
            return Err(SimError::Refused {
                reason: format!(
                    "{}: sensitivities are computed without [[measurement]], [estimator] and \
                     plant.torque_noise_std (noise and quantization are not differentiable); \
                     remove them",
                    self.path
                ),
            });
        }
        let nominal = FlexibleArm::<f64>::new(&self.nominal)?;
        let design = nominal.map(cast::<T>);
        let mut law = self.generic_law_on(&design)?;
        let shapes = self.plant_shapes(&nominal)?;
        let arm = FlexibleArm::with_parameters_in_shapes(p, self.plant_arm.basis(), shapes)?;
        let plant = self.plant_on(arm)?;
        let mut settings = self.settings;
        settings.solver = solver;
        let x0: Vec<T> = self.initial_state.iter().map(|&x| cast(x)).collect();
        let reference = Lifted(&self.trajectory);
        let sim: Simulation<T> = Simulation::builder(plant.as_ref(), law.as_mut(), &reference)
            .initial_state(&x0)
            .settings(settings)
            .run()?;
        if !sim.termination.is_completed() {
            return Err(SimError::Incomplete(sim.termination));
        }
        let end = Trajectory::<f64>::duration(&self.trajectory);
        let peaks = Metrics::peaks(&sim.record, end);
        SENSITIVITY_METRICS
            .iter()
            .map(|name| match peaks.get(name) {
                Some(Some(p)) => Ok((p.value, p.time)),
                _ => Err(SimError::Refused {
                    reason: format!(
                        "{}: the run ends before the trajectory does (at {} s), so `{name}` is \
                         undefined: lengthen `simulation.duration`",
                        self.path,
                        end.unwrap_or(0.0)
                    ),
                }),
            })
            .collect()
    }
}
