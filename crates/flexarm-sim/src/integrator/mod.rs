//! The integrator between two samples: the [`Integrator`] trait, the held-input plant it
//! integrates ([`Held`]), the part of a hold interval it is asked to cover ([`Segment`]) and the
//! work counters ([`Stats`]). The simulator's own integrators (RK4, Dormand–Prince 5(4),
//! ode_solvers' Dop853 here; the exponential integrator in its own module) implement it like any
//! user's would.
//!
//! This module depends on nothing else of the crate (only on the plant of `flexarm-dynamics`
//! and on [`crate::Solver`] for [`Integrator::solver`]), so the simulation loop, the integrators
//! and the record do not import each other in a circle.

pub(crate) mod dop853;
pub(crate) mod dopri5;
pub(crate) mod rk4;

use crate::Solver;
use flexarm_dynamics::{Plant, Scalar, cast, to_f64};
use std::cell::{Cell, RefCell};

/// Counters of work done by a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Sample instants processed (controller evaluations), including a diverged run's
    /// offending sample.
    pub samples: usize,
    /// Plant right-hand-side evaluations (counted by [`Held`]).
    pub rhs_evaluations: u64,
    /// Accepted integration steps (substeps for RK4), counted by the integrator.
    pub solver_steps: u64,
    /// Rejected steps (adaptive integrators), counted by the integrator.
    pub rejected_steps: u64,
}

/// The plant with its input held at u over one hold interval (the zero-order hold), the
/// right-hand side ẋ = f(t, x, u) an [`Integrator`] integrates. Every evaluation through
/// [`Held::rhs`] or [`Held::hub_torque`] is counted against the run's work budget
/// ([`crate::Settings::max_rhs_evaluations`]) and, with [`crate::Settings::log_rhs`], logged.
#[derive(Clone, Copy)]
pub struct Held<'a, T: Scalar> {
    plant: &'a dyn Plant<T>,
    u: T,
    evals: &'a Cell<u64>,
    log: Option<&'a RefCell<Vec<(f64, f64)>>>,
    period: f64,
}

impl<'a, T: Scalar> Held<'a, T> {
    /// `plant` with its input held at `u` over hold intervals of length `period` (T_s, s),
    /// counting its evaluations in `evaluations` (for testing an integrator outside the
    /// simulator; the simulator builds its own).
    ///
    /// ```
    /// use flexarm_dynamics::Plant;
    /// use flexarm_sim::Held;
    /// use std::cell::Cell;
    /// struct Decay;
    /// impl Plant<f64> for Decay {
    ///     fn state_dim(&self) -> usize { 1 }
    ///     fn rhs(&self, _t: f64, x: &[f64], u: f64, dx: &mut [f64]) { dx[0] = u - x[0]; }
    /// }
    /// let evaluations = Cell::new(0);
    /// let held = Held::new(&Decay, 2.0, 1e-3, &evaluations);
    /// let mut dx = [0.0];
    /// held.rhs(0.0, &[0.5], &mut dx);
    /// assert_eq!((dx[0], evaluations.get()), (1.5, 1));
    /// ```
    pub fn new(plant: &'a dyn Plant<T>, u: T, period: f64, evaluations: &'a Cell<u64>) -> Self {
        Self {
            plant,
            u,
            evals: evaluations,
            log: None,
            period,
        }
    }

    /// The same, logging every evaluation's (t, u) into `log`.
    pub(crate) fn logging(mut self, log: Option<&'a RefCell<Vec<(f64, f64)>>>) -> Self {
        self.log = log;
        self
    }

    /// ẋ = f(t, x, u) with the held u, into `dx` (counted, and logged with
    /// [`crate::Settings::log_rhs`]).
    #[inline]
    pub fn rhs(&self, t: f64, x: &[T], dx: &mut [T]) {
        self.evals.set(self.evals.get() + 1);
        if let Some(log) = self.log {
            log.borrow_mut().push((t, to_f64(self.u)));
        }
        self.plant.rhs(cast(t), x, self.u, dx);
    }

    /// The torque that reaches the hub of a plant that is an arm driven at the hub
    /// ([`Plant::hub_torque`] with the held u), counted as one evaluation (for integrators
    /// that propagate [`Plant::hub_driven_arm`] themselves, as the exponential one does).
    #[inline]
    pub fn hub_torque(&self, t: f64, theta: T, theta_dot: T) -> T {
        self.evals.set(self.evals.get() + 1);
        self.plant.hub_torque(cast(t), theta, theta_dot, self.u)
    }

    /// Counts `n` evaluations of the plant made by other means than [`Held::rhs`] (an
    /// integrator that keeps its own closure over [`Held::plant`], such as an adapter of an ODE
    /// solver crate), so that they count against the work budget.
    pub fn count_evaluations(&self, n: u64) {
        self.evals.set(self.evals.get() + n);
    }

    /// The plant.
    pub fn plant(&self) -> &'a dyn Plant<T> {
        self.plant
    }

    /// The held input u.
    pub fn input(&self) -> T {
        self.u
    }

    /// The nominal length T_s of a hold interval (s).
    pub fn period(&self) -> f64 {
        self.period
    }
}

/// The part [start, end] of a hold interval [t_k, t_k + T_s] that one call of
/// [`Integrator::advance`] covers: the whole interval, or a piece of it between the plant's
/// breakpoints ([`Plant::breakpoints`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
    /// Whether it is the whole hold interval; then its nominal length is [`Held::period`]
    /// (end − start may differ from T_s in the last bits, since t_k = k·T_s).
    pub whole: bool,
}

impl Segment {
    /// The nominal length: [`Held::period`] for a whole interval, end − start otherwise.
    pub fn length(&self, period: f64) -> f64 {
        if self.whole {
            period
        } else {
            self.end - self.start
        }
    }
}

/// An integrator of the plant between two samples: over each hold interval the input is
/// constant ([`Held`]) and the integrator advances the state from the interval's start to its
/// end, piece by piece between the plant's breakpoints. The simulator calls, for every run,
/// [`Integrator::reset`] once, then for every segment (every hold interval, split at the
/// plant's breakpoints) [`Integrator::restart`] at its start and [`Integrator::advance`] over
/// it. One required method; the built-in ones are [`crate::Rk4`], [`crate::Dopri5`],
/// [`crate::Dop853`] and [`crate::Exponential`], and
/// [`crate::SimulationBuilder::run_with`] runs any other.
///
/// An explicit Euler integrator with n equal steps per hold interval,
/// x ← x + h f(t, x, u), h = T_s / n:
///
/// ```
/// use flexarm_dynamics::Scalar;
/// use flexarm_sim::{Held, Integrator, Segment, Stats};
///
/// struct Euler { steps: usize, dx: Vec<f64> }
/// impl Integrator<f64> for Euler {
///     fn advance(&mut self, held: &Held<'_, f64>, x: &mut [f64], segment: Segment,
///                stats: &mut Stats) -> Result<(), String> {
///         self.dx.resize(x.len(), 0.0);
///         let h = segment.length(held.period()) / self.steps as f64;
///         for s in 0..self.steps {
///             held.rhs(segment.start + s as f64 * h, x, &mut self.dx);
///             for (xi, di) in x.iter_mut().zip(&self.dx) {
///                 *xi += h * di;
///             }
///         }
///         stats.solver_steps += self.steps as u64;
///         Ok(())
///     }
/// }
/// ```
pub trait Integrator<T: Scalar> {
    /// Advances `x` in place from `segment.start` to `segment.end` under the held input.
    /// Counts its accepted steps in [`Stats::solver_steps`] and rejected ones in
    /// [`Stats::rejected_steps`] (the plant evaluations are counted by `held`).
    ///
    /// # Errors
    /// The reason the integrator could not reach `segment.end` (step-size underflow,
    /// stiffness, too many steps, …); the simulator ends the run with
    /// [`crate::Termination::SolverFailed`].
    fn advance(
        &mut self,
        held: &Held<'_, T>,
        x: &mut [T],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String>;

    /// Called at the start `t` of every segment, before its [`Integrator::advance`], with the
    /// state x there: the right-hand side may have jumped at t (a new held input at a sample
    /// instant, or a breakpoint of the plant), so whatever the integrator carries about it from
    /// the previous segment (a first-same-as-last stage, a multistep history) is stale. The
    /// default does nothing.
    ///
    /// # Errors
    /// As [`Integrator::advance`].
    fn restart(&mut self, held: &Held<'_, T>, t: f64, x: &[T]) -> Result<(), String> {
        let _ = (held, t, x);
        Ok(())
    }

    /// Called once at the start of every run: forget everything of a previous run (step sizes,
    /// compensations, caches). The default does nothing.
    fn reset(&mut self) {}

    /// The built-in [`Solver`] this integrator is, if it is one ([`crate::Simulation::solver`]).
    /// The default: `None`, a user's integrator.
    fn solver(&self) -> Option<Solver> {
        None
    }
}

/// Advances `x` over the hold interval [t, t1] under `held`: segment by segment between the
/// plant's breakpoints ([`Plant::breakpoints`] of [`Held::plant`]), each entered
/// ([`Plant::enter_segment`]), restarted and advanced — the step of every sampled-data loop of
/// the crate (one link, chains).
///
/// # Errors
/// The integrator's, from the first segment that fails.
pub(crate) fn advance_hold<T: Scalar, I: Integrator<T> + ?Sized>(
    integrator: &mut I,
    held: &Held<'_, T>,
    x: &mut [T],
    (t, t1): (f64, f64),
    stats: &mut Stats,
) -> Result<(), String> {
    let plant = held.plant();
    let mut a = t;
    for &bp in plant
        .breakpoints()
        .iter()
        .filter(|&&bp| bp > t && bp < t1)
        .chain(std::iter::once(&t1))
    {
        plant.enter_segment(a);
        let segment = Segment {
            start: a,
            end: bp,
            whole: a == t && bp == t1,
        };
        integrator.restart(held, a, x)?;
        integrator.advance(held, x, segment, stats)?;
        a = bp;
    }
    Ok(())
}

impl<T: Scalar, I: Integrator<T> + ?Sized> Integrator<T> for &mut I {
    fn advance(
        &mut self,
        held: &Held<'_, T>,
        x: &mut [T],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        (**self).advance(held, x, segment, stats)
    }
    fn restart(&mut self, held: &Held<'_, T>, t: f64, x: &[T]) -> Result<(), String> {
        (**self).restart(held, t, x)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn solver(&self) -> Option<Solver> {
        (**self).solver()
    }
}

/// An integration error in ode_solvers' words, for its Dop853 and for our Dopri5 alike, the
/// time through [`flexarm_dynamics::modes::shown`] (below 1e-4 s its fixed form printed a
/// hundred digits).
pub(crate) fn solver_message(e: ode_solvers::dop_shared::IntegrationError) -> String {
    use ode_solvers::dop_shared::IntegrationError as E;
    let at = flexarm_dynamics::modes::shown;
    match e {
        E::MaxNumStepReached { x, n_step } => {
            format!("Stopped at x = {}. Need more than {n_step} steps.", at(x))
        }
        E::StepSizeUnderflow { x } => format!("Stopped at x = {}. Step size underflow.", at(x)),
        E::StiffnessDetected { x } => {
            format!("The problem seems to become stiff at x = {}.", at(x))
        }
    }
}
