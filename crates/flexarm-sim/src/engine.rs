//! The sampled-data simulation loop of §5: the controller is evaluated every T_s and its
//! torque held until the next sample, while the plant is integrated in between.

use crate::exponential::ExponentialStepper;
use crate::observer::{Flow, Observer};
use crate::record::{tip_x_ref, ArmSample, Layout, Sample};
use crate::sensor::{ModalTruncation, Sensor};
use crate::stepper::{advance, Dopri5Stepper, Held, Rk4Work, Stepper};
use crate::{Metrics, Record, Settings, SimError, Solver};
use flexarm_control::{Controller, Trajectory};
use flexarm_dynamics::{cast, to_f64, FlexibleArm, Plant, Scalar};
use nalgebra::RowDVector;
use std::cell::{Cell, RefCell};

/// Counters of work done.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Sample instants processed (controller evaluations), including a diverged run's
    /// offending sample.
    pub samples: usize,
    /// Plant right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Accepted integration steps (substeps for RK4).
    pub solver_steps: u64,
    /// Rejected steps (adaptive solvers).
    pub rejected_steps: u64,
}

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
    /// (t, u) at every right-hand-side evaluation, if [`Settings::log_rhs`].
    pub rhs_log: Vec<(f64, f64)>,
    /// Time of the sample after which an [`Observer`] stopped the run (a normal end).
    pub stopped_early: Option<f64>,
    /// The integrator the run used ([`Solver::Auto`] resolved for the plant).
    pub solver: Solver,
}

impl<T: Scalar> std::fmt::Debug for Simulation<T> {
    /// A summary (samples, time span, counters), not the whole record.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("samples", &self.record.len())
            .field("t_last", &self.record.t.last())
            .field("stats", &self.stats)
            .field("stopped_early", &self.stopped_early)
            .finish_non_exhaustive()
    }
}

impl Simulation<f64> {
    /// The metrics of the run (over the recorded samples).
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
        SimulationBuilder {
            plant,
            controller,
            trajectory,
            initial_state: None,
            output_eta: None,
            settings: Settings::default(),
            sensor: None,
            observers: Vec::new(),
        }
    }

    /// The same run with every value converted to f64 (real parts of dual numbers).
    pub fn to_f64(&self) -> Simulation<f64> {
        Simulation {
            record: self.record.to_f64(),
            stats: self.stats,
            output_eta: self.output_eta,
            trajectory_end: self.trajectory_end,
            rhs_log: self.rhs_log.clone(),
            stopped_early: self.stopped_early,
            solver: self.solver,
        }
    }
}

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
}

impl<'a, T: Scalar> SimulationBuilder<'a, T> {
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
    /// Adds an observer, called at every sample instant, in the order added.
    pub fn observer(mut self, observer: &'a mut dyn Observer<T>) -> Self {
        self.observers.push(observer);
        self
    }

    /// Runs the simulation.
    ///
    /// At each t_k = k·T_s, k = 0 … N (N = duration/T_s): the sensor measures x(t_k); the
    /// controller computes u_k from the measurement and the reference at t_k; the sample is
    /// recorded and shown to the observers; the plant is integrated over [t_k, t_{k+1}] with
    /// u ≡ u_k by the chosen [`Solver`] (split at the plant's breakpoints). A non-finite
    /// torque or state, a state norm above [`Settings::max_state_norm`] or a tip deflection
    /// beyond [`Settings::max_tip_deflection_ratio`]·L stops the run with
    /// [`SimError::Diverged`], which keeps the samples recorded so far — including the
    /// offending state itself when it is still finite, as the last sample; a solver failure
    /// gives [`SimError::SolverFailed`] and an exhausted work budget
    /// [`SimError::BudgetExceeded`], both with the partial record. An observer returning
    /// [`Flow::Stop`] ends the run normally ([`Simulation::stopped_early`]).
    pub fn run(self) -> Result<Simulation<T>, SimError> {
        Engine::new(self)?.run()
    }
}

/// Simulates `plant` under `controller` tracking `trajectory` from `x0`, recording y(η) at
/// `output_eta`: a thin wrapper over [`Simulation::builder`] kept for existing code.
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
}

impl<'a, T: Scalar> Engine<'a, T> {
    fn new(mut b: SimulationBuilder<'a, T>) -> Result<Self, SimError> {
        let n = b.plant.state_dim();
        b.settings.validate_for(n)?;
        let is_f64 = std::any::TypeId::of::<T>() == std::any::TypeId::of::<f64>();
        // The arm the exponential integrator would propagate: an f64 hub-driven arm whose
        // state is exactly the arm's.
        let modal_arm = b
            .plant
            .hub_driven_arm()
            .filter(|a| is_f64 && a.state_dim() == n);
        b.settings.solver = b.settings.solver.resolve(
            modal_arm.map(FlexibleArm::fastest_mode_frequency),
            b.settings.sample_time,
        );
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
            Solver::Exponential { .. } => {
                let evals = crate::exponential::work_estimate(n, b.settings.periods());
                let budget = b.settings.rhs_budget(n) as f64;
                if evals > budget {
                    return Err(SimError::Budget {
                        what: "exponential-integrator work (a dense 2m x 2m eigendecomposition, then one 2m x 2m product per sample), in plant-evaluation equivalents",
                        requested: evals,
                        limit: budget,
                        hint: "use fewer modes or a shorter run, or raise max_rhs_evaluations",
                    });
                }
            }
            _ => {}
        }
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
        Ok(Self {
            b,
            n,
            arm,
            eta,
            truncation,
        })
    }

    /// The sample of state x at t with reference r and torque u (measurement `y`).
    #[allow(clippy::too_many_arguments)]
    fn sample<'s>(
        &self,
        k: usize,
        t: f64,
        x: &'s [T],
        y: &'s [T],
        r: flexarm_control::Reference<T>,
        u: T,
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
            reference: r,
            output,
            torque: u,
            torque_applied: self.b.plant.applied_torque(cast(t), x, u),
            arm,
        }
    }

    fn run(mut self) -> Result<Simulation<T>, SimError> {
        let settings = self.b.settings;
        let n = self.n;
        let periods = settings.periods();
        let ts = settings.sample_time;
        let every = settings.record_every;
        let budget = settings.rhs_budget(n);
        let layout = Layout {
            state_dim: n,
            modes: self.arm.as_ref().map(|a| a.m),
            torque_applied: self.b.plant.transforms_torque(),
        };
        let mut sim = Simulation {
            record: Record::new(layout, periods / every + 2),
            stats: Stats::default(),
            output_eta: self.eta,
            trajectory_end: self.b.trajectory.duration(),
            rhs_log: Vec::new(),
            stopped_early: None,
            solver: settings.solver,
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
        self.b.controller.reset();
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
        let mut observers = std::mem::take(&mut self.b.observers);
        let evals = Cell::new(0u64);
        let log = RefCell::new(Vec::new());
        let mut stepper = match settings.solver {
            Solver::Rk4 { substeps } => Stepper::Rk4 {
                substeps,
                work: Rk4Work {
                    k: std::array::from_fn(|_| vec![T::zero(); n]),
                    tmp: vec![T::zero(); n],
                    carry: vec![T::zero(); n],
                },
            },
            Solver::Dopri5 { rtol, atol } => Stepper::Dopri5(Dopri5Stepper::new(n, rtol, atol)),
            Solver::Dop853 { rtol, atol } => Stepper::Dop853 { rtol, atol },
            Solver::Exponential { nodes, substeps } => {
                Stepper::Exponential(Box::new(ExponentialStepper::new(nodes, substeps)))
            }
            // Resolved in `Engine::new`.
            Solver::Auto => Stepper::Dopri5(Dopri5Stepper::new(n, 1e-9, 1e-12)),
        };
        let mut y = Vec::with_capacity(n);
        let buffers = RefCell::new((vec![T::zero(); n], vec![T::zero(); n]));
        let breakpoints: Vec<f64> = self.b.plant.breakpoints().to_vec();
        let finish = |mut sim: Simulation<T>, evals: &Cell<u64>, log: &RefCell<Vec<(f64, f64)>>| {
            sim.stats.rhs_evaluations = evals.get();
            sim.rhs_log = log.take();
            sim
        };
        for k in 0..=periods {
            let t = k as f64 * ts;
            let r = self.b.trajectory.sample(cast(t));
            sensor.measure(t, &x, &mut y);
            let u = self.b.controller.torque(cast(t), &y, &r);
            sim.stats.samples += 1;
            let sample = self.sample(k, t, &x, &y, r, u);
            let mut stop = false;
            for o in observers.iter_mut() {
                stop |= o.observe(&sample) == Flow::Stop;
            }
            // Every `every`-th sample, the last one, and the one a run ends at.
            if k % every == 0 || k == periods || stop || !u.is_finite() {
                sim.record.push(&sample);
            }
            if !u.is_finite() {
                return Err(SimError::Diverged {
                    t,
                    reason: format!("non-finite torque u = {}", to_f64(u)),
                    partial: Box::new(finish(sim, &evals, &log).to_f64()),
                });
            }
            if stop {
                sim.stopped_early = Some(t);
                break;
            }
            if k == periods {
                break;
            }
            let t1 = (k + 1) as f64 * ts;
            let held = Held {
                plant: self.b.plant,
                u,
                evals: &evals,
                log: settings.log_rhs.then_some(&log),
                buffers: &buffers,
                period: ts,
            };
            // Segments of [t, t1] between the plant's breakpoints.
            let mut a = t;
            let mut step_result = Ok(());
            for &bp in breakpoints
                .iter()
                .filter(|&&bp| bp > t && bp < t1)
                .chain(std::iter::once(&t1))
            {
                self.b.plant.enter_segment(a);
                let whole = a == t && bp == t1;
                step_result = advance(
                    &mut stepper,
                    held,
                    &mut x,
                    (a, bp),
                    whole.then_some(ts),
                    &mut sim.stats,
                );
                if step_result.is_err() {
                    break;
                }
                a = bp;
            }
            if let Err(reason) = step_result {
                return Err(SimError::SolverFailed {
                    t,
                    reason,
                    partial: Box::new(finish(sim, &evals, &log).to_f64()),
                });
            }
            let reason = self.check_state(&x, &settings);
            if let Some(reason) = reason {
                // Keep the offending state as the last sample when it is still finite, with
                // the torque the controller would apply there.
                if x.iter().all(|v| v.is_finite()) {
                    self.record_last(&mut sim, sensor, k + 1, t1, &x, &mut y);
                }
                return Err(SimError::Diverged {
                    t: t1,
                    reason,
                    partial: Box::new(finish(sim, &evals, &log).to_f64()),
                });
            }
            if evals.get() > budget {
                // The state reached at t1 belongs in the partial record.
                self.record_last(&mut sim, sensor, k + 1, t1, &x, &mut y);
                return Err(SimError::BudgetExceeded {
                    t: t1,
                    limit: budget,
                    partial: Box::new(finish(sim, &evals, &log).to_f64()),
                });
            }
        }
        Ok(finish(sim, &evals, &log))
    }

    /// Records the state x reached at t (sample k) with the torque the controller would apply
    /// there: the last sample of a run that stops before its end.
    fn record_last(
        &mut self,
        sim: &mut Simulation<T>,
        sensor: &mut dyn Sensor<T>,
        k: usize,
        t: f64,
        x: &[T],
        y: &mut Vec<T>,
    ) {
        let r = self.b.trajectory.sample(cast(t));
        sensor.measure(t, x, y);
        let u = self.b.controller.torque(cast(t), y, &r);
        sim.stats.samples += 1;
        let s = self.sample(k, t, x, y, r, u);
        sim.record.push(&s);
    }

    /// Why the state x ends a run as diverged, if it does.
    fn check_state(&self, x: &[T], settings: &Settings) -> Option<String> {
        let norm = x
            .iter()
            .map(|v| {
                let v = to_f64(*v);
                v * v
            })
            .sum::<f64>()
            .sqrt();
        if !norm.is_finite() || x.iter().any(|v| !v.is_finite()) {
            return Some("non-finite state".to_string());
        }
        if norm > settings.max_state_norm {
            return Some(format!(
                "state norm {norm:e} exceeds {:e}",
                settings.max_state_norm
            ));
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
