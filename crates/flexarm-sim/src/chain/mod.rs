//! Sampled-data simulation of plants with several inputs: planar chains of flexible links
//! (`flexarm-chain`) under laws with n joint torques.
//!
//! The loop is the one-link simulator's (docs/ARCHITECTURE.md, §Flow): at every t_k = k·T_s
//! the law computes the torques u_k from the state and the joints' reference, the sample is
//! recorded, and the plant is integrated over [t_k, t_{k+1}] with u ≡ u_k by any
//! [`Integrator`] (the built-in RK4, Dormand–Prince 5(4) and Dop853, or a user's), split at the
//! plant's breakpoints. The integrators see the plant with its n torques held as a one-input
//! plant whose input they never read ([`Held`] of a held-torques adapter), so every
//! integrator of the crate runs chains unchanged.

mod record;

pub use record::{
    ChainMetrics, ChainRecord, chain_csv, chain_state_names, chain_summary_json, write_chain_run,
};

use crate::integrator::{Held, Integrator};
use crate::{Dop853, Dopri5, Flow, Rk4, Settings, SimError, Solver, Stats, Termination};
use flexarm_control::{JointReference, JointTrajectory, MultiController};
use flexarm_dynamics::{MultiPlant, Plant, Scalar, cast, to_f64};
use std::cell::Cell;

/// The plant with its n inputs held at `u` over a hold interval, as the one-input plant the
/// integrators advance (its own input is never read).
///
/// It also keeps the run's budget inside the interval: once the run's evaluations (counted by
/// [`Held`] before each call) would pass `budget`, f is no longer evaluated: dx = 0 (finite and
/// cheap, so that any integrator finishes the interval in a few steps), the call is not
/// counted, and `spent` is set; the run then ends with [`Termination::BudgetExceeded`] at the
/// interval's start. (Checked only between intervals, one interval of a stiff chain of many
/// coordinates could take hours: up to ode_solvers' step limit of evaluations of a dense
/// N × N factorization each.) The count is [`Held::rhs`]'s, made before it calls this plant:
/// an integrator that calls `Held::plant` directly is held to the budget only between
/// intervals.
struct HeldInputs<'a, T: Scalar> {
    plant: &'a dyn MultiPlant<T>,
    u: &'a [T],
    evals: &'a Cell<u64>,
    budget: u64,
    spent: &'a Cell<bool>,
}

impl<T: Scalar> Plant<T> for HeldInputs<'_, T> {
    fn state_dim(&self) -> usize {
        self.plant.state_dim()
    }
    fn rhs(&self, t: T, x: &[T], _u: T, dx: &mut [T]) {
        let n = self.evals.get();
        if n > self.budget {
            self.evals.set(n.saturating_sub(1));
            self.spent.set(true);
            dx.fill(T::zero());
            return;
        }
        self.plant.rhs_inputs(t, x, self.u, dx);
    }
    fn breakpoints(&self) -> &[f64] {
        self.plant.breakpoints()
    }
    fn enter_segment(&self, t: f64) {
        self.plant.enter_segment(t);
    }
}

/// What a [`ChainObserver`] sees at a sample instant t_k: the state, the joints' reference and
/// the torques u_k the law computed (held over [t_k, t_{k+1})).
#[derive(Debug, Clone, Copy)]
pub struct ChainSample<'a, T: Scalar> {
    /// The sample's index k.
    pub k: usize,
    /// t_k (s).
    pub t: f64,
    /// x(t_k).
    pub state: &'a [T],
    /// θ_d, θ̇_d, θ̈_d at t_k.
    pub reference: &'a JointReference<T>,
    /// u_k.
    pub torques: &'a [T],
}

/// Watches a chain run sample by sample, and may stop it (as [`crate::Observer`] does for one
/// link): called at every t_k after the law and before the plant is integrated. One required
/// method; any `FnMut(&ChainSample<T>) -> Flow` closure is one.
///
/// ```
/// use flexarm_sim::Flow;
/// use flexarm_sim::chain::{ChainObserver, ChainSample};
/// // Stop when the elbow passes 45°.
/// let mut elbow = |s: &ChainSample<'_, f64>| {
///     if s.state[1] > std::f64::consts::FRAC_PI_4 { Flow::Stop } else { Flow::Continue }
/// };
/// # let _ = &mut elbow as &mut dyn ChainObserver<f64>;
/// ```
pub trait ChainObserver<T: Scalar> {
    /// Sees one sample; returns whether to go on.
    fn observe(&mut self, sample: &ChainSample<'_, T>) -> Flow;
}

impl<T: Scalar, F: FnMut(&ChainSample<'_, T>) -> Flow> ChainObserver<T> for F {
    fn observe(&mut self, sample: &ChainSample<'_, T>) -> Flow {
        self(sample)
    }
}

/// A run of a plant with several inputs: its record, work counters and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSimulation<T: Scalar = f64> {
    /// Everything recorded at the sample instants.
    pub record: ChainRecord<T>,
    /// Work counters.
    pub stats: Stats,
    /// End of the reference motion (s), for the "after T" metrics.
    pub trajectory_end: Option<f64>,
    /// How the run ended (as for one link: completed, diverged, solver failed, budget).
    pub termination: Termination,
    /// The built-in integrator, `None` for a user's.
    pub solver: Option<Solver>,
}

impl ChainSimulation<f64> {
    /// The metrics of the run ([`ChainMetrics`], over the recorded samples).
    pub fn metrics(&self) -> ChainMetrics {
        ChainMetrics::of(&self.record, self.trajectory_end)
    }
}

impl<T: Scalar> ChainSimulation<T> {
    /// Starts building a run of `plant` under `controller` tracking `trajectory`.
    ///
    /// ```
    /// use flexarm_chain::{Chain, FlexibleChain};
    /// use flexarm_control::{ChainJointInversion, Gains, JointCycloidal};
    /// use flexarm_sim::Settings;
    /// use flexarm_sim::chain::ChainSimulation;
    /// let model = FlexibleChain::<f64>::new(&Chain::two_link_benchmark()?)?;
    /// let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
    /// // Both joints 0 → 0.5 rad in 8 s (the benchmark's first locked mode is 0.44 Hz).
    /// let motion = JointCycloidal::new(&[0.0, 0.0], &[0.5, 0.5], 8.0)?;
    /// let sim = ChainSimulation::builder(&model, &mut law, &motion)
    ///     .settings(Settings { duration: 1.0, ..Settings::default() })
    ///     .run()?;
    /// assert!(sim.termination.is_completed());
    /// // The sample-and-hold error of joint inversion (REPORT.md: 4e-3° over a whole 8 s move
    /// // of both joints to 90°).
    /// assert!(sim.metrics().max_joint_error_deg < 1e-2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn builder<'a>(
        plant: &'a dyn MultiPlant<T>,
        controller: &'a mut dyn MultiController<T>,
        trajectory: &'a dyn JointTrajectory<T>,
    ) -> ChainSimulationBuilder<'a, T> {
        ChainSimulationBuilder {
            plant,
            controller,
            trajectory,
            initial_state: None,
            settings: Settings::default(),
            observers: Vec::new(),
        }
    }
}

/// A run being set up ([`ChainSimulation::builder`]).
pub struct ChainSimulationBuilder<'a, T: Scalar> {
    plant: &'a dyn MultiPlant<T>,
    controller: &'a mut dyn MultiController<T>,
    trajectory: &'a dyn JointTrajectory<T>,
    initial_state: Option<Vec<T>>,
    settings: Settings,
    observers: Vec<&'a mut dyn ChainObserver<T>>,
}

impl<'a, T: Scalar> ChainSimulationBuilder<'a, T> {
    /// Adds an observer, called at every sample instant in the order added; one that returns
    /// [`Flow::Stop`] ends the run with [`Termination::StoppedByObserver`] after that sample.
    pub fn observer(mut self, observer: &'a mut dyn ChainObserver<T>) -> Self {
        self.observers.push(observer);
        self
    }
    /// The state at t = 0 (default: at rest with every joint on its reference θ_d(0), when the
    /// plant has [`MultiPlant::kinematics`]; the zero state otherwise).
    pub fn initial_state(mut self, x0: &[T]) -> Self {
        self.initial_state = Some(x0.to_vec());
        self
    }
    /// Duration, sample time, solver, bounds ([`Settings`]; `max_tip_deflection_ratio` bounds
    /// every link's tip deflection relative to its length).
    pub fn settings(mut self, settings: Settings) -> Self {
        self.settings = settings;
        self
    }

    /// Runs with the integrator of [`Settings::solver`]: RK4, Dopri5 or Dop853 (f64);
    /// [`Solver::Auto`] is Dopri5 at rtol 1e-9, atol 1e-12.
    ///
    /// # Errors
    /// As [`ChainSimulationBuilder::run_with`], and [`SimError::SolverNotApplicable`] for the
    /// exponential integrator (one link only), [`SimError::UnsupportedSolver`] for Dop853 in
    /// another scalar than f64.
    pub fn run(self) -> Result<ChainSimulation<T>, SimError> {
        let is_f64 = std::any::TypeId::of::<T>() == std::any::TypeId::of::<f64>();
        match self.settings.solver {
            Solver::Rk4 { substeps } => self.run_with(&mut Rk4::new(substeps)?),
            Solver::Dopri5 { rtol, atol } => self.run_with(&mut Dopri5::new(rtol, atol)?),
            Solver::Dop853 { .. } if !is_f64 => Err(SimError::UnsupportedSolver {
                solver: "dop853",
                scalar: std::any::type_name::<T>(),
            }),
            Solver::Dop853 { rtol, atol } => self.run_with(&mut Dop853::new(rtol, atol)?),
            Solver::Exponential { .. } => Err(SimError::SolverNotApplicable {
                solver: "exponential",
                reason: "it propagates a one-link arm's modal part; a chain's is configuration-dependent",
            }),
            Solver::Auto => self.run_with(&mut Dopri5::new(1e-9, 1e-12)?),
        }
    }

    /// Runs with `integrator` between the samples ([`Settings::solver`] ignored).
    ///
    /// # Errors
    /// Only for a run that cannot start: [`SimError::InvalidSetting`] and [`SimError::Budget`]
    /// for the settings, [`SimError::DimensionMismatch`] when the law's state size, the
    /// reference's joints or x₀ do not fit the plant, [`SimError::InvalidInitialState`] for a
    /// non-finite x₀, [`SimError::KinematicsMismatch`] for a plant whose kinematics disagree
    /// with themselves at x₀. A run that starts is `Ok` however it ends
    /// ([`ChainSimulation::termination`]).
    pub fn run_with<I: Integrator<T> + ?Sized>(
        mut self,
        integrator: &mut I,
    ) -> Result<ChainSimulation<T>, SimError> {
        let plant = self.plant;
        let (ns, nu) = (plant.state_dim(), plant.inputs());
        let settings = self.settings;
        settings.validate_for_work(ns, plant.evaluation_work())?;
        for (wanted, got) in [
            (self.controller.state_dim(), ns),
            (Some(self.trajectory.joints()), nu),
        ] {
            if let Some(w) = wanted
                && w != got
            {
                return Err(SimError::DimensionMismatch {
                    controller: w,
                    plant: got,
                });
            }
        }
        let kin = plant.kinematics();
        let lengths = kin.map(|k| k.link_lengths()).unwrap_or_default();
        let mut r = JointReference::zeros(nu);
        self.trajectory.sample_joints(T::zero(), &mut r);
        let mut x = match self.initial_state.take() {
            Some(x0) => {
                if x0.len() != ns {
                    return Err(SimError::DimensionMismatch {
                        controller: x0.len(),
                        plant: ns,
                    });
                }
                if let Some((index, v)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(SimError::InvalidInitialState {
                        index,
                        value: to_f64(*v),
                        reason: "must be finite",
                    });
                }
                x0
            }
            None => {
                let mut x0 = vec![T::zero(); ns];
                if kin.is_some() {
                    x0[..nu].copy_from_slice(&r.theta);
                }
                x0
            }
        };
        if let Some(k) = kin {
            let (points, deflections) = (k.joint_positions(&x).len(), k.tip_deflections(&x).len());
            if points != lengths.len() + 1 || deflections != lengths.len() {
                return Err(SimError::KinematicsMismatch {
                    lengths: lengths.len(),
                    points,
                    deflections,
                });
            }
        }
        let periods = settings.periods();
        let (ts, every) = (settings.sample_time, settings.record_every);
        let budget = settings.rhs_budget_for_work(plant.evaluation_work());
        self.controller.reset();
        integrator.reset();
        let mut sim = ChainSimulation {
            record: ChainRecord::new(ns, nu, lengths.clone(), periods / every + 2),
            stats: Stats::default(),
            trajectory_end: self.trajectory.duration(),
            termination: Termination::Completed,
            solver: integrator.solver(),
        };
        let evals = Cell::new(0u64);
        let spent = Cell::new(false);
        // The state at the start of the current interval (restored if its budget runs out).
        let mut x_start = x.clone();
        let mut u = vec![T::zero(); nu];
        // Each link's tip deflection at the current state (kinematics only), reused per sample.
        let mut deflections = vec![T::zero(); lengths.len()];
        for k in 0..=periods {
            let t = k as f64 * ts;
            self.trajectory.sample_joints(cast(t), &mut r);
            self.controller.torques(cast(t), &x, &r, &mut u);
            sim.stats.samples += 1;
            let finite = u.iter().all(|v| v.is_finite());
            let sample = ChainSample {
                k,
                t,
                state: &x,
                reference: &r,
                torques: &u,
            };
            let mut stop = false;
            for o in self.observers.iter_mut() {
                stop |= o.observe(&sample) == Flow::Stop;
            }
            // Not a sample whose torques are not all finite (as for one link).
            if (k % every == 0 || k == periods || stop) && finite {
                sim.record.push(t, &x, &u, &r.theta, kin, &mut deflections);
            }
            if !finite {
                let bad = u.iter().find(|v| !v.is_finite()).copied().unwrap_or(u[0]);
                sim.termination = Termination::Diverged {
                    time: t,
                    reason: format!("non-finite torque u = {}", to_f64(bad)),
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
            x_start.copy_from_slice(&x);
            let steps_before = (sim.stats.solver_steps, sim.stats.rejected_steps);
            let adapter = HeldInputs {
                plant,
                u: &u,
                evals: &evals,
                budget,
                spent: &spent,
            };
            let held = Held::new(&adapter, T::zero(), ts, &evals);
            let step =
                crate::integrator::advance_hold(integrator, &held, &mut x, (t, t1), &mut sim.stats);
            if spent.get() {
                // The budget ran out inside the interval: the run ends at its start, where the
                // record has (or now gets) the last sample the plant really reached.
                x.copy_from_slice(&x_start);
                (sim.stats.solver_steps, sim.stats.rejected_steps) = steps_before;
                if k % every != 0 {
                    sim.record.push(t, &x, &u, &r.theta, kin, &mut deflections);
                }
                sim.termination = Termination::BudgetExceeded {
                    time: t,
                    limit: budget,
                };
                break;
            }
            if let Err(reason) = step {
                sim.termination = Termination::SolverFailed { time: t, reason };
                break;
            }
            // A run that stops here keeps the state reached at t1 as its last sample (when it
            // is still finite), with the torques the law would apply there.
            let end = check_state(&x, &settings, kin, &lengths, &mut deflections)
                .map(|reason| Termination::Diverged { time: t1, reason });
            if let Some(end) = end {
                if x.iter().all(|v| v.is_finite()) {
                    self.trajectory.sample_joints(cast(t1), &mut r);
                    self.controller.torques(cast(t1), &x, &r, &mut u);
                    sim.stats.samples += 1;
                    // Only with finite torques (the record keeps finite samples).
                    if u.iter().all(|v| v.is_finite()) {
                        sim.record.push(t1, &x, &u, &r.theta, kin, &mut deflections);
                    }
                }
                sim.termination = end;
                break;
            }
        }
        sim.stats.rhs_evaluations = evals.get();
        Ok(sim)
    }
}

/// Why the state x ends a run as diverged, if it does: not finite, a norm above
/// [`Settings::max_state_norm`], or a link's tip deflection beyond
/// [`Settings::max_tip_deflection_ratio`] times its length.
fn check_state<T: Scalar>(
    x: &[T],
    settings: &Settings,
    kin: Option<&dyn flexarm_dynamics::ChainKinematics<T>>,
    lengths: &[f64],
    deflections: &mut [T],
) -> Option<String> {
    if let Some(reason) = crate::settings::state_divergence(x, settings) {
        return Some(reason);
    }
    if let Some(k) = kin {
        k.tip_deflections_into(x, deflections);
        for (i, (w, l)) in deflections.iter().zip(lengths).enumerate() {
            let w = to_f64(*w);
            if w.abs() > settings.max_tip_deflection_ratio * l {
                return Some(format!(
                    "tip deflection of link {} {w:e} exceeds {} x its length",
                    i + 1,
                    settings.max_tip_deflection_ratio
                ));
            }
        }
    }
    None
}
