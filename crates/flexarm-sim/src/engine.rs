//! The sampled-data simulation loop of §5: the controller is evaluated every T_s and its
//! torque held until the next sample, while the plant is integrated in between.

use crate::integrator::{Held, Integrator};
use crate::observer::{Flow, Observer};
use crate::record::{Layout, tip_x_ref};
use crate::sample::{ArmSample, Sample};
use crate::sensor::{GaussianNoise, ModalTruncation, Sensor};
use crate::{
    Dop853, Dopri5, Exponential, Record, Rk4, Settings, SimError, Simulation, Solver, Stats,
    Termination,
};
use flexarm_control::{Controller, Trajectory};
use flexarm_dynamics::{FlexibleArm, Plant, Scalar, cast, to_f64};
use nalgebra::RowDVector;
use std::cell::{Cell, RefCell};

/// A simulation being set up: the plant, the controller and the reference are given to
/// [`Simulation::builder`]; everything else has a default.
///
/// ```
/// use flexarm_control::{Cycloidal, Gains, InversionOptions, JointInversion};
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_sim::{Settings, Simulation};
/// let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
/// let mut law = JointInversion::closed_loop(&model, Gains::de_luca_siciliano_1989(), InversionOptions::default())?;
/// let reference = Cycloidal::de_luca_siciliano_1989();
/// let sim = Simulation::builder(&model, &mut law, &reference)
///     .settings(Settings { duration: 0.5, ..Settings::default() })
///     .run()?;
/// assert_eq!(sim.stats.samples, 501);
/// assert!(sim.metrics().max_joint_error_deg < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct SimulationBuilder<'a, T: Scalar> {
    plant: &'a dyn Plant<T>,
    controller: &'a mut dyn Controller<T>,
    trajectory: &'a dyn Trajectory<T>,
    initial_state: Option<Vec<T>>,
    output_eta: Option<f64>,
    settings: Settings,
    sensor: Option<&'a mut dyn Sensor<T>>,
    observers: Vec<&'a mut dyn Observer<T>>,
    torque_noise: Option<(f64, u64)>,
    record_measurements: bool,
}

impl<'a, T: Scalar> SimulationBuilder<'a, T> {
    /// The builder of [`Simulation::builder`].
    pub(crate) fn new(
        plant: &'a dyn Plant<T>,
        controller: &'a mut dyn Controller<T>,
        trajectory: &'a dyn Trajectory<T>,
    ) -> Self {
        Self {
            plant,
            controller,
            trajectory,
            initial_state: None,
            output_eta: None,
            settings: Settings::default(),
            sensor: None,
            observers: Vec::new(),
            torque_noise: None,
            record_measurements: false,
        }
    }

    /// The state at t = 0 (default: at rest, with x₀ = y_d(0), i.e. θ(0) on the reference).
    pub fn initial_state(mut self, x0: &[T]) -> Self {
        self.initial_state = Some(x0.to_vec());
        self
    }
    /// η of the recorded output y(η) (default: the controller's [`Controller::output_eta`]).
    pub fn output_eta(mut self, eta: f64) -> Self {
        self.output_eta = Some(eta);
        self
    }
    /// Duration, sample time, solver, bounds (default [`Settings::default`], the paper's).
    pub fn settings(mut self, settings: Settings) -> Self {
        self.settings = settings;
        self
    }
    /// The integrator (shorthand for a field of the settings).
    pub fn solver(mut self, solver: Solver) -> Self {
        self.settings.solver = solver;
        self
    }
    /// What the controller measures. Default: for an arm plant its (θ, δ, θ̇, δ̇), in the
    /// controller's number of modes when the controller's model has fewer than the plant (and
    /// without further states such as a motor's); for another plant the whole state.
    pub fn sensor(mut self, sensor: &'a mut dyn Sensor<T>) -> Self {
        self.sensor = Some(sensor);
        self
    }
    /// A torque disturbance: w_k ~ N(0, `std`²), drawn once per sample from a stream seeded
    /// with `seed` (SplitMix64, Box–Muller, as [`crate::sensor::GaussianNoise`]), is added to
    /// the torque the plant receives over [t_k, t_{k+1}): the plant is integrated with
    /// u_k + w_k held, [`crate::Record::torque_applied`] records what it received and
    /// [`crate::Record::torque`] the command u_k. The process noise a Kalman filter assumes
    /// (its σ_w, [`flexarm_estimate::Kalman`]). Default: none.
    pub fn torque_noise(mut self, std: f64, seed: u64) -> Self {
        self.torque_noise = Some((std, seed));
        self
    }
    /// Records what the controller was given, y_k, in [`crate::Record::measurement`] (the
    /// `y_1 … y_p` columns of `trajectory.csv`): for a sensor of a rig's readings, whose
    /// output is not the state. Default: not recorded (the state is).
    pub fn record_measurements(mut self) -> Self {
        self.record_measurements = true;
        self
    }
    /// Adds an observer, called at every sample instant, in the order added.
    pub fn observer(mut self, observer: &'a mut dyn Observer<T>) -> Self {
        self.observers.push(observer);
        self
    }

    /// Runs the simulation with the integrator of [`Settings::solver`].
    ///
    /// At each t_k = k·T_s, k = 0 … N (N = duration/T_s): the sensor measures x(t_k); the
    /// controller computes u_k from the measurement and the reference at t_k; the sample is
    /// recorded and shown to the observers; the plant is integrated over [t_k, t_{k+1}] with
    /// u ≡ u_k by the chosen [`Solver`] (split at the plant's breakpoints). Every run that
    /// starts returns `Ok`, with [`Simulation::termination`] telling how it ended:
    /// [`Termination::Completed`]; [`Termination::StoppedByObserver`] when an observer returns
    /// [`Flow::Stop`]; [`Termination::Diverged`] for a non-finite torque or state, a state norm
    /// above [`Settings::max_state_norm`] or a tip deflection beyond
    /// [`Settings::max_tip_deflection_ratio`]·L (the record ends with the offending state
    /// itself when it is still finite); [`Termination::SolverFailed`] and
    /// [`Termination::BudgetExceeded`]. The record holds every sample up to the end.
    ///
    /// # Errors
    /// Only for a run that cannot start: [`SimError::InvalidSetting`] and
    /// [`SimError::Budget`] for the settings, [`SimError::DimensionMismatch`] and
    /// [`SimError::InvalidInitialState`] for the state sizes and x₀,
    /// [`SimError::UnsupportedSolver`] and [`SimError::SolverNotApplicable`] for a solver that
    /// cannot run this plant in this scalar, and the model's errors.
    pub fn run(self) -> Result<Simulation<T>, SimError> {
        let engine = Engine::new(self, true)?;
        Ok(match engine.b.settings.solver {
            Solver::Rk4 { substeps } => engine.run_with(&mut Rk4::new(substeps)?),
            Solver::Dop853 { rtol, atol } => engine.run_with(&mut Dop853::new(rtol, atol)?),
            Solver::Exponential { nodes, substeps } => {
                engine.run_with(&mut Exponential::new(nodes, substeps)?)
            }
            Solver::Dopri5 { rtol, atol } => engine.run_with(&mut Dopri5::new(rtol, atol)?),
            // Resolved in `Engine::new`.
            Solver::Auto => engine.run_with(&mut Dopri5::new(1e-9, 1e-12)?),
        })
    }

    /// Runs the simulation as [`SimulationBuilder::run`] does, with `integrator` between the
    /// samples instead of [`Settings::solver`] (which is then ignored, as are the checks that
    /// belong to the built-in solvers). The integrator is [`Integrator::reset`] first; a
    /// failure of its `advance` or `restart` ends the run with [`Termination::SolverFailed`].
    ///
    /// ```
    /// use flexarm_control::{Cycloidal, Gains, Pd};
    /// use flexarm_dynamics::{Arm, FlexibleArm};
    /// use flexarm_sim::{Rk4, Settings, Simulation, Solver};
    /// let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    /// let mut law = Pd::new(&arm, Gains::de_luca_siciliano_1989());
    /// let reference = Cycloidal::de_luca_siciliano_1989();
    /// let settings = Settings { duration: 0.2, ..Settings::default() };
    /// let sim = Simulation::builder(&arm, &mut law, &reference)
    ///     .settings(settings)
    ///     .run_with(&mut Rk4::new(2)?)?;
    /// assert!(sim.termination.is_completed());
    /// assert_eq!(sim.solver, Some(Solver::Rk4 { substeps: 2 }));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// As [`SimulationBuilder::run`], for a run that cannot start.
    pub fn run_with<I: Integrator<T> + ?Sized>(
        self,
        integrator: &mut I,
    ) -> Result<Simulation<T>, SimError> {
        Ok(Engine::new(self, false)?.run_with(integrator))
    }
}

/// Simulates `plant` under `controller` tracking `trajectory` from `x0`, recording y(η) at
/// `output_eta`: a thin wrapper over [`Simulation::builder`] kept for existing code.
///
/// # Errors
///
/// Only for a run that cannot start; a run that starts is `Ok` however it ends (one that diverges
/// is `Ok` with [`Termination::Diverged`] in [`Simulation::termination`], likewise
/// [`Termination::SolverFailed`] and [`Termination::BudgetExceeded`]). [`SimError::InvalidSetting`]
/// for a field of `settings` out of range ([`Settings::validate`]); [`SimError::Budget`] when the
/// run would exceed a limit (samples, recorded values, RK4 or exponential-integrator work);
/// [`SimError::DimensionMismatch`] when `x0` does not have the plant's 2m + 2 entries or the
/// controller expects a state size the plant cannot give (a model with more modes than `plant`);
/// [`SimError::InvalidInitialState`] for a non-finite entry of `x0`; [`SimError::Dynamics`] when
/// `output_eta` lies outside [0, L].
pub fn simulate(
    plant: &FlexibleArm<f64>,
    controller: &mut dyn Controller<f64>,
    trajectory: &dyn Trajectory<f64>,
    x0: &[f64],
    output_eta: f64,
    settings: &Settings,
) -> Result<Simulation, SimError> {
    Simulation::builder(plant, controller, trajectory)
        .initial_state(x0)
        .output_eta(output_eta)
        .settings(*settings)
        .run()
}

/// The arm quantities of the recorded plant, precomputed once.
struct ArmRows<T: Scalar> {
    m: usize,
    length: f64,
    /// L in T (a dual model's length carries ∂/∂L into the tip position).
    length_t: T,
    tip: RowDVector<T>,
    output: RowDVector<T>,
}

impl<T: Scalar> ArmRows<T> {
    fn dot(row: &RowDVector<T>, delta: &[T]) -> T {
        row.iter()
            .zip(delta)
            .fold(T::zero(), |s, (r, d)| s + *r * *d)
    }
    fn tip_deflection(&self, x: &[T]) -> T {
        Self::dot(&self.tip, &x[1..self.m + 1])
    }
}

struct Engine<'a, T: Scalar> {
    b: SimulationBuilder<'a, T>,
    n: usize,
    arm: Option<ArmRows<T>>,
    eta: f64,
    truncation: Option<ModalTruncation>,
    /// The torque disturbance of [`SimulationBuilder::torque_noise`].
    disturbance: Option<GaussianNoise>,
    /// The size of what the controller is given.
    measured: usize,
}

impl<'a, T: Scalar> Engine<'a, T> {
    /// The checks of a run; with `builtin`, the resolution of [`Solver::Auto`] and the checks of
    /// the built-in solver.
    fn new(mut b: SimulationBuilder<'a, T>, builtin: bool) -> Result<Self, SimError> {
        let n = b.plant.state_dim();
        b.settings.validate_for(n)?;
        if builtin {
            Self::check_solver(&mut b, n)?;
        }
        Self::finish_new(b, n)
    }

    /// Resolves [`Solver::Auto`] for the plant and checks that the solver can run it.
    fn check_solver(b: &mut SimulationBuilder<'a, T>, n: usize) -> Result<(), SimError> {
        let is_f64 = std::any::TypeId::of::<T>() == std::any::TypeId::of::<f64>();
        // The arm the exponential integrator would propagate: an f64 hub-driven arm whose
        // state is exactly the arm's.
        let modal_arm = b
            .plant
            .hub_driven_arm()
            .filter(|a| is_f64 && a.state_dim() == n);
        let plan = b.settings.plan(
            modal_arm.map(FlexibleArm::fastest_mode_frequency),
            modal_arm.is_some(),
            n,
        );
        b.settings.solver = plan.solver;
        match b.settings.solver {
            Solver::Dop853 { .. } | Solver::Exponential { .. } if !is_f64 => {
                return Err(SimError::UnsupportedSolver {
                    solver: b.settings.solver.name(),
                    scalar: std::any::type_name::<T>(),
                });
            }
            Solver::Exponential { .. } if modal_arm.is_none() => {
                return Err(SimError::SolverNotApplicable {
                    solver: "exponential",
                    reason: "it needs a plant that is an m-mode arm driven at the hub (Plant::hub_driven_arm, e.g. FlexibleArm with torque saturation, hub friction or a payload change, but not an actuator with its own state)",
                });
            }
            // An explicit run over budget ends with Termination::BudgetExceeded when its
            // evaluations run out; the exponential integrator's work comes before its first
            // step (the eigendecomposition), so it is refused here.
            Solver::Exponential { .. } => {
                let evals = plan.evaluations;
                let budget = b.settings.rhs_budget(n) as f64;
                if evals > budget {
                    return Err(SimError::Budget {
                        setting: "max_rhs_evaluations",
                        what: "exponential-integrator work (a dense 2m x 2m eigendecomposition, then one 2m x 2m product per sample), in plant-evaluation equivalents",
                        requested: evals,
                        limit: budget,
                        hint: "use fewer modes or a shorter run, or raise max_rhs_evaluations",
                    });
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The rest of [`Engine::new`]: the recorded arm quantities and the measurement's size.
    fn finish_new(b: SimulationBuilder<'a, T>, n: usize) -> Result<Self, SimError> {
        let eta = b.output_eta.unwrap_or_else(|| b.controller.output_eta());
        let arm = match b.plant.kinematics() {
            Some(k) => {
                let m = k.modes();
                if 2 * m + 2 > n {
                    return Err(SimError::DimensionMismatch {
                        controller: 2 * m + 2,
                        plant: n,
                    });
                }
                let length = k.length();
                Some(ArmRows {
                    m,
                    length,
                    length_t: k.length_in_scalar(),
                    tip: k.deflection_row(length)?.transpose(),
                    output: k.output_row(eta)?.transpose(),
                })
            }
            None => None,
        };
        // What the controller sees, and whether it fits its model. By default: for an arm, its
        // (θ, δ, θ̇, δ̇) in the controller's number of modes (a plant's further states, e.g. a
        // motor's, are not measured); for another plant, the whole state.
        let mut truncation = None;
        let measured = match (&b.sensor, &arm) {
            (Some(s), _) => s.output_dim(n),
            (None, Some(a)) => {
                let m = match b.controller.state_dim() {
                    Some(d) if d >= 2 && d % 2 == 0 && d / 2 - 1 <= a.m => d / 2 - 1,
                    _ => a.m,
                };
                if 2 * m + 2 != n {
                    truncation = Some(ModalTruncation::new(a.m, m)?);
                }
                2 * m + 2
            }
            (None, None) => n,
        };
        if let Some(d) = b.controller.state_dim() {
            if d != measured {
                return Err(SimError::DimensionMismatch {
                    controller: d,
                    plant: measured,
                });
            }
        }
        if let Some(x0) = &b.initial_state {
            if x0.len() != n {
                return Err(SimError::DimensionMismatch {
                    controller: x0.len(),
                    plant: n,
                });
            }
            if let Some((index, v)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(SimError::InvalidInitialState {
                    index,
                    value: to_f64(*v),
                    reason: "must be finite",
                });
            }
        }
        let disturbance = match b.torque_noise {
            Some((std, _)) if !(std.is_finite() && std >= 0.0) => {
                return Err(SimError::InvalidSetting {
                    name: "torque_noise_std",
                    value: std,
                    reason: "must be finite and >= 0",
                });
            }
            Some((std, seed)) => Some(GaussianNoise::new(vec![std], seed)?),
            None => None,
        };
        Ok(Self {
            b,
            n,
            arm,
            eta,
            truncation,
            disturbance,
            measured,
        })
    }

    /// The sample of state x at t with reference r and torque u (measurement `y`).
    #[allow(clippy::too_many_arguments)]
    fn sample<'s>(
        &'s self,
        k: usize,
        t: f64,
        x: &'s [T],
        y: &'s [T],
        r: flexarm_control::Reference<T>,
        (u, u_plant): (T, T),
    ) -> Sample<'s, T> {
        let (output, arm) = match &self.arm {
            Some(a) => {
                let w = a.tip_deflection(x);
                let (s, c) = (x[0].sin(), x[0].cos());
                let out = x[0] + ArmRows::dot(&a.output, &x[1..a.m + 1]);
                (
                    out,
                    Some(ArmSample {
                        tip_x: a.length_t * c - w * s,
                        tip_x_ref: tip_x_ref(a.length_t, r.y),
                        tip_deflection: w,
                    }),
                )
            }
            None => (x[0], None),
        };
        Sample {
            k,
            t,
            state: x,
            measurement: y,
            estimate: self.b.controller.estimate(),
            reference: r,
            output,
            torque: u,
            torque_applied: self.b.plant.applied_torque(cast(t), x, u_plant),
            arm,
        }
    }

    /// The sampled-data loop of [`SimulationBuilder::run`] with `integrator` between the
    /// samples (generic, so that the built-in integrators are called without dynamic dispatch).
    fn run_with<I: Integrator<T> + ?Sized>(mut self, integrator: &mut I) -> Simulation<T> {
        let settings = self.b.settings;
        let n = self.n;
        let periods = settings.periods();
        let ts = settings.sample_time;
        let every = settings.record_every;
        let budget = settings.rhs_budget(n);
        self.b.controller.reset();
        let layout = Layout {
            state_dim: n,
            modes: self.arm.as_ref().map(|a| a.m),
            torque_applied: self.b.plant.transforms_torque() || self.disturbance.is_some(),
            measurement_dim: if self.b.record_measurements {
                self.measured
            } else {
                0
            },
            estimate_dim: self.b.controller.estimate().map_or(0, <[T]>::len),
        };
        let mut sim = Simulation {
            record: Record::new(layout, periods / every + 2),
            stats: Stats::default(),
            output_eta: self.eta,
            trajectory_end: self.b.trajectory.duration(),
            rhs_log: Vec::new(),
            termination: Termination::Completed,
            solver: integrator.solver(),
        };
        let mut x = match self.b.initial_state.take() {
            Some(x0) => x0,
            None => {
                let mut x0 = vec![T::zero(); n];
                if n > 0 {
                    x0[0] = self.b.trajectory.sample(T::zero()).y;
                }
                x0
            }
        };
        let mut own_sensor = self.truncation;
        let mut identity = ();
        let sensor: &mut dyn Sensor<T> = match self.b.sensor.take() {
            Some(s) => s,
            None => match own_sensor.as_mut() {
                Some(t) => t,
                None => &mut identity,
            },
        };
        sensor.reset();
        integrator.reset();
        let mut observers = std::mem::take(&mut self.b.observers);
        let evals = Cell::new(0u64);
        let log = RefCell::new(Vec::new());
        let mut y = Vec::with_capacity(n);
        // The command held over the sample before (none before the first sample).
        let mut held_command: Option<T> = None;
        if let Some(noise) = self.disturbance.as_mut() {
            Sensor::<T>::reset(noise);
        }
        for k in 0..=periods {
            let t = k as f64 * ts;
            let r = self.b.trajectory.sample(cast(t));
            let u_prev = self.torque_before(t, &x, held_command);
            sensor.measure_with_torque(t, &x, u_prev, &mut y);
            let u = self.b.controller.torque(cast(t), &y, &r);
            // What the plant receives over [t, t1): the command, disturbed if asked.
            let u_plant = match self.disturbance.as_mut() {
                Some(noise) => noise.disturb(0, u),
                None => u,
            };
            held_command = Some(u_plant);
            sim.stats.samples += 1;
            let sample = self.sample(k, t, &x, &y, r, (u, u_plant));
            let mut stop = false;
            for o in observers.iter_mut() {
                stop |= o.observe(&sample) == Flow::Stop;
            }
            // Every `every`-th sample, the last one, and the one a run stops at; not one whose
            // torque is not finite (the run ends there, and the record keeps the finite ones:
            // the termination's reason carries the torque).
            if (k % every == 0 || k == periods || stop) && u.is_finite() {
                sim.record.push(&sample);
            }
            if !u.is_finite() {
                sim.termination = Termination::Diverged {
                    time: t,
                    reason: format!("non-finite torque u = {}", to_f64(u)),
                };
                break;
            }
            if stop {
                sim.termination = Termination::StoppedByObserver { time: t };
                break;
            }
            if k == periods {
                break;
            }
            let t1 = (k + 1) as f64 * ts;
            let held = Held::new(self.b.plant, u_plant, ts, &evals)
                .logging(settings.log_rhs.then_some(&log));
            let step_result =
                crate::integrator::advance_hold(integrator, &held, &mut x, (t, t1), &mut sim.stats);
            if let Err(reason) = step_result {
                sim.termination = Termination::SolverFailed { time: t, reason };
                break;
            }
            let reason = self.check_state(&x, &settings);
            if let Some(reason) = reason {
                // Keep the offending state as the last sample when it is still finite, with
                // the torque the controller would apply there.
                if x.iter().all(|v| v.is_finite()) {
                    self.record_last(&mut sim, sensor, (k + 1, t1), &x, u_plant, &mut y);
                }
                sim.termination = Termination::Diverged { time: t1, reason };
                break;
            }
            if evals.get() > budget {
                // The state reached at t1 belongs in the partial record.
                self.record_last(&mut sim, sensor, (k + 1, t1), &x, u_plant, &mut y);
                sim.termination = Termination::BudgetExceeded {
                    time: t1,
                    limit: budget,
                };
                break;
            }
        }
        sim.stats.rhs_evaluations = evals.get();
        sim.rhs_log = log.take();
        sim
    }

    /// Records the state x reached at t (sample k) with the torque the controller would apply
    /// there: the last sample of a run that stops before its end (not recorded if that torque
    /// is not finite: the record keeps finite samples). `held` is what the plant
    /// received over the sample before (the command, disturbed if the run has a torque noise),
    /// which a sensor with a torque feedthrough reads.
    fn record_last(
        &mut self,
        sim: &mut Simulation<T>,
        sensor: &mut dyn Sensor<T>,
        (k, t): (usize, f64),
        x: &[T],
        held: T,
        y: &mut Vec<T>,
    ) {
        let r = self.b.trajectory.sample(cast(t));
        let u_prev = self.torque_before(t, x, Some(held));
        sensor.measure_with_torque(t, x, u_prev, y);
        let u = self.b.controller.torque(cast(t), y, &r);
        sim.stats.samples += 1;
        if u.is_finite() {
            let s = self.sample(k, t, x, y, r, (u, u));
            sim.record.push(&s);
        }
    }

    /// The torque acting on the plant just before t in state x under the command `held` over
    /// the sample before (0 before the first sample): what a sensor with a torque feedthrough
    /// reads ([`Sensor::measure_with_torque`]).
    fn torque_before(&self, t: f64, x: &[T], held: Option<T>) -> T {
        held.map_or(T::zero(), |u| self.b.plant.applied_torque(cast(t), x, u))
    }

    /// Why the state x ends a run as diverged, if it does.
    fn check_state(&self, x: &[T], settings: &Settings) -> Option<String> {
        if let Some(reason) = crate::settings::state_divergence(x, settings) {
            return Some(reason);
        }
        if let Some(a) = &self.arm {
            let w = to_f64(a.tip_deflection(x));
            if w.abs() > settings.max_tip_deflection_ratio * a.length {
                return Some(format!(
                    "tip deflection {w:e} exceeds {} x L",
                    settings.max_tip_deflection_ratio
                ));
            }
        }
        None
    }
}
