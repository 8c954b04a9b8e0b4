//! Simulation settings and the resource limits every run is checked against.

use crate::SimError;

/// The largest number of sample periods duration/sample_time of one run (10⁷: a 2.8 h run at
/// 1 ms, or 1000 s at 0.1 ms).
pub const MAX_SAMPLES: f64 = 1e7;

/// The largest number of recorded values (samples/record_every × (state size + 12 columns)),
/// about 3.2 GB of f64: a 60 s run at 0.1 ms with 200 modes records 2.5·10⁸.
pub const MAX_RECORDED_VALUES: f64 = 4e8;

/// The default work budget of a run, in plant evaluations × state size: 2.5·10⁸, a few seconds
/// on one core whatever the number of modes (about 4·10⁷ evaluations of the two-mode arm, which
/// a 1000 s paper-like run with Dopri5 does not reach; 1.2·10⁵ evaluations at 1000 modes). See
/// [`Settings::rhs_budget`].
pub const DEFAULT_WORK: f64 = 2.5e8;

/// The largest value [`Settings::max_rhs_evaluations`] accepts (10¹²).
pub const MAX_RHS_EVALUATIONS_LIMIT: u64 = 1_000_000_000_000;
const MAX_RHS_EVALUATIONS_EXCLUSIVE: u64 = MAX_RHS_EVALUATIONS_LIMIT + 1;

/// The most Gauss–Legendre nodes of the exponential integrator ([`Solver::Exponential`]).
pub(crate) const MAX_EXPONENTIAL_NODES: usize = 6;

/// The integrator used between two samples (the torque is held constant there).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Solver {
    /// Dormand–Prince 5(4), adaptive, with ode_solvers' tableau and error control, its step size
    /// kept from one sample period to the next (only the first stage restarts at each change of
    /// the held torque); runs in any scalar.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// ode_solvers' Dormand–Prince 8(5,3), adaptive.
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Classical fourth-order Runge–Kutta with a fixed number of equal substeps per sample
    /// (written here to run without allocation).
    Rk4 {
        /// Substeps per sample period (≥ 1).
        substeps: usize,
    },
    /// The exponential integrator for many modes (f64; plants with
    /// [`flexarm_dynamics::Plant::hub_driven_arm`]): the linear part of the arm in complex
    /// modal form, propagated exactly for any step (no stability limit from the fast modes,
    /// no numerical damping), and the non-linear hub terms (payload terms n₁, n₂, M_L w² θ̈,
    /// hub friction) by exponential collocation at `nodes` Gauss–Legendre nodes per step
    /// (Hochbruck & Ostermann, Acta Numerica 2010, §2.3). O(m) per step, plus one O(m²)
    /// transformation to the arm's coordinates per sample. See the crate's `exponential`
    /// module.
    Exponential {
        /// Gauss–Legendre nodes per step, 1 ..= 6 (default 3).
        nodes: usize,
        /// Equal steps per sample period (≥ 1; default 1). A step whose collocation does not
        /// converge is halved automatically.
        substeps: usize,
    },
    /// Chosen from the plant at the start of a run ([`Solver::resolve`]): the exponential
    /// integrator for an f64 arm whose fastest mode would force an explicit solver below its
    /// stability limit (ω_max T_s > [`AUTO_EXPONENTIAL_OMEGA_TS`]), [`Solver::DEFAULT_DOPRI5`]
    /// otherwise. The default.
    #[default]
    Auto,
}

/// [`Solver::Auto`] picks the exponential integrator above this ω_max·T_s (rad). Dopri5 needs
/// about ω_max T_s / 3.3 steps per sample for stability alone; from about one such step per
/// sample on (8–10 modes of the benchmark arm at 1 ms), the exponential integrator (O(m) per
/// step, O(m²) per sample, no stability limit) is as fast or faster at equal or better
/// accuracy (BENCHMARKS.md, "Many modes"). Below it the choice is Dopri5, which keeps the
/// paper's runs on the integrator their published numbers were computed with.
pub const AUTO_EXPONENTIAL_OMEGA_TS: f64 = 3.0;

impl Solver {
    /// Dopri5 at rtol 1e-9, atol 1e-12 (the paper runs' setting).
    pub const DEFAULT_DOPRI5: Solver = Solver::Dopri5 {
        rtol: 1e-9,
        atol: 1e-12,
    };
    /// The exponential integrator's default: 3 nodes, one step per sample.
    pub const DEFAULT_EXPONENTIAL: Solver = Solver::Exponential {
        nodes: 3,
        substeps: 1,
    };

    /// The solver a run uses: itself, or for [`Solver::Auto`] the choice for this plant,
    /// scalar and sample time T_s (s). `omega_max` is the plant's fastest modal frequency
    /// (rad/s) if it is an f64 arm the exponential integrator accepts, else `None`.
    pub fn resolve(self, omega_max: Option<f64>, sample_time: f64) -> Solver {
        match (self, omega_max) {
            (Solver::Auto, Some(w)) if w * sample_time > AUTO_EXPONENTIAL_OMEGA_TS => {
                Solver::DEFAULT_EXPONENTIAL
            }
            (Solver::Auto, _) => Solver::DEFAULT_DOPRI5,
            (s, _) => s,
        }
    }

    /// Checks the solver's own parameters: rtol in [1e-14, 1] and atol > 0 (adaptive ones),
    /// substeps ≥ 1 (RK4, exponential), nodes in 1..=6 (exponential).
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] naming the parameter.
    pub fn validate(&self) -> Result<(), SimError> {
        match *self {
            Solver::Dopri5 { rtol, atol } | Solver::Dop853 { rtol, atol } => {
                positive("rtol", rtol)?;
                positive("atol", atol)?;
                if !(1e-14..=1.0).contains(&rtol) {
                    return Err(SimError::InvalidSetting {
                        name: "rtol",
                        value: rtol,
                        reason: "must lie in [1e-14, 1] (below 1e-14 the step control works on round-off)",
                    });
                }
            }
            Solver::Rk4 { substeps } | Solver::Exponential { substeps, .. } => {
                if substeps == 0 {
                    return Err(SimError::InvalidSetting {
                        name: "substeps",
                        value: 0.0,
                        reason: "must be at least 1",
                    });
                }
            }
            Solver::Auto => {}
        }
        if let Solver::Exponential { nodes, .. } = *self {
            if !(1..=MAX_EXPONENTIAL_NODES).contains(&nodes) {
                return Err(SimError::InvalidSetting {
                    name: "nodes",
                    value: nodes as f64,
                    reason: "must be in 1..=6",
                });
            }
        }
        Ok(())
    }

    /// The solver's name as in a scenario's `simulation.solver`.
    pub fn name(&self) -> &'static str {
        match self {
            Solver::Dopri5 { .. } => "dopri5",
            Solver::Dop853 { .. } => "dop853",
            Solver::Rk4 { .. } => "rk4",
            Solver::Exponential { .. } => "exponential",
            Solver::Auto => "auto",
        }
    }
}

/// h ω_max on the imaginary axis up to which Dopri5 is stable (about 3.3).
const DOPRI5_STABILITY: f64 = 3.3;
/// h ω_max on the imaginary axis up to which Dop853 is stable (about 6).
const DOP853_STABILITY: f64 = 6.0;

/// What [`Settings::plan`] says of a run before it starts: the solver it takes and the least
/// work it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SolverPlan {
    /// The solver, with [`Solver::Auto`] resolved.
    pub solver: Solver,
    /// Steps per sample period at least: for the adaptive explicit solvers those their
    /// stability limit alone needs, for RK4 and the exponential integrator their substeps.
    pub steps_per_sample: f64,
    /// Plant evaluations (or, for the exponential integrator, evaluation equivalents) the run
    /// needs at least, in the unit of [`Settings::max_rhs_evaluations`].
    pub evaluations: f64,
}

/// How to run a simulation. Defaults are the paper's (§5): 4 s, 1 ms sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Final time (s).
    pub duration: f64,
    /// Sample period T_s of the controller (s).
    pub sample_time: f64,
    /// The integrator.
    pub solver: Solver,
    /// Stop as diverged when the Euclidean norm of the state exceeds this.
    pub max_state_norm: f64,
    /// Stop as diverged when |w(L)| exceeds this multiple of L.
    pub max_tip_deflection_ratio: f64,
    /// Record every right-hand-side evaluation as (t, u) in [`crate::Simulation::rhs_log`]
    /// (for checking the zero-order hold; off by default).
    pub log_rhs: bool,
    /// Record every k-th sample (and always the first and the last; default 1: every sample).
    pub record_every: usize,
    /// End the run with [`crate::Termination::BudgetExceeded`] (keeping the partial trajectory)
    /// after this many plant evaluations (a one-link run at the first sample past them; a
    /// chain run, `ChainSimulation`, before it evaluates the plant once more, at the start of
    /// that hold interval); fixed-step runs that would need more are refused before they start.
    /// `None` (the default): [`DEFAULT_WORK`] / state size ([`Settings::rhs_budget`]), for a
    /// chain run [`DEFAULT_WORK`] / the plant's `MultiPlant::evaluation_work`
    /// ([`Settings::rhs_budget_for_work`]).
    pub max_rhs_evaluations: Option<u64>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            duration: 4.0,
            sample_time: 1e-3,
            solver: Solver::default(),
            max_state_norm: 1e6,
            max_tip_deflection_ratio: 1.0,
            log_rhs: false,
            record_every: 1,
            max_rhs_evaluations: None,
        }
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidSetting {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Why the state `x` ends a run as diverged by the settings' state bounds, if it does: a
/// non-finite entry or norm, or a norm above [`Settings::max_state_norm`] (each loop adds its
/// plant's own checks, such as a tip deflection).
pub(crate) fn state_divergence<T: flexarm_dynamics::Scalar>(
    x: &[T],
    settings: &Settings,
) -> Option<String> {
    let norm = x
        .iter()
        .map(|v| {
            let v = flexarm_dynamics::to_f64(*v);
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
    None
}

impl Settings {
    /// The plant-evaluation budget of a run of a plant with `state_dim` states:
    /// [`Settings::max_rhs_evaluations`], or [`DEFAULT_WORK`] / `state_dim`.
    pub fn rhs_budget(&self, state_dim: usize) -> u64 {
        self.rhs_budget_for_work(state_dim as f64)
    }

    /// The plant-evaluation budget of a run of a plant whose evaluation costs `work` units
    /// (`MultiPlant::evaluation_work`; the state size for a plain right-hand side):
    /// [`Settings::max_rhs_evaluations`], or [`DEFAULT_WORK`] / `work`, at least 1.
    ///
    /// ```
    /// let s = flexarm_sim::Settings::default();
    /// assert_eq!(s.rhs_budget_for_work(12.0), s.rhs_budget(12));
    /// assert_eq!(s.rhs_budget_for_work(2.5e6), 100);
    /// ```
    pub fn rhs_budget_for_work(&self, work: f64) -> u64 {
        self.max_rhs_evaluations
            .unwrap_or((DEFAULT_WORK / work.max(1.0)) as u64)
            .max(1)
    }

    /// Checks every field, and the budgets for a plant of `state_dim` states: the number of
    /// samples ([`MAX_SAMPLES`]), the recorded values ([`MAX_RECORDED_VALUES`]) and, for the
    /// fixed-step solver, its plant evaluations ([`Settings::max_rhs_evaluations`]).
    ///
    /// # Errors
    ///
    /// Those of [`Settings::validate`], and [`SimError::Budget`] when the recorded values exceed
    /// [`MAX_RECORDED_VALUES`] or, for [`Solver::Rk4`], its plant evaluations (four per substep)
    /// exceed [`Settings::rhs_budget`].
    pub fn validate_for(&self, state_dim: usize) -> Result<(), SimError> {
        self.validate_for_work(state_dim, state_dim as f64)
    }

    /// [`Settings::validate_for`] for a plant whose evaluation costs `work` units of the budget
    /// (`MultiPlant::evaluation_work`): RK4's evaluations are checked against
    /// [`Settings::rhs_budget_for_work`].
    ///
    /// # Errors
    ///
    /// As [`Settings::validate_for`].
    pub fn validate_for_work(&self, state_dim: usize, work: f64) -> Result<(), SimError> {
        self.validate()?;
        let samples = self.duration / self.sample_time;
        let recorded = (samples / self.record_every as f64).ceil() + 2.0;
        let values = recorded * (state_dim as f64 + 12.0);
        if values > MAX_RECORDED_VALUES {
            return Err(SimError::Budget {
                setting: "record_every",
                what: "recorded values (duration / sample_time / record_every x (states + 12))",
                requested: values,
                limit: MAX_RECORDED_VALUES,
                hint: "record fewer samples with record_every, or shorten the run",
            });
        }
        if let Solver::Rk4 { .. } = self.solver {
            let evals = self.plan(None, false, state_dim).evaluations;
            let budget = self.rhs_budget_for_work(work) as f64;
            if evals > budget {
                return Err(SimError::Budget {
                    setting: "substeps",
                    what: "RK4 evaluations (duration / sample_time x substeps x 4)",
                    requested: evals,
                    limit: budget,
                    hint: "use fewer substeps or an adaptive solver, or raise max_rhs_evaluations",
                });
            }
        }
        Ok(())
    }

    /// Checks every field and the number of samples (not the state-size-dependent budgets:
    /// see [`Settings::validate_for`]).
    ///
    /// # Errors
    ///
    /// [`SimError::InvalidSetting`] naming the field: `duration`, `sample_time`, `max_state_norm`
    /// or `max_tip_deflection_ratio` not finite and > 0, `sample_time` above `duration`,
    /// `record_every` 0, `max_rhs_evaluations` outside 1..=10¹², or a solver parameter out of range
    /// ([`Solver::validate`]); [`SimError::Budget`] when duration / sample_time exceeds
    /// [`MAX_SAMPLES`].
    pub fn validate(&self) -> Result<(), SimError> {
        positive("duration", self.duration)?;
        positive("sample_time", self.sample_time)?;
        if self.sample_time > self.duration {
            return Err(SimError::InvalidSetting {
                name: "sample_time",
                value: self.sample_time,
                reason: "must not exceed the duration",
            });
        }
        let samples = self.duration / self.sample_time;
        if samples > MAX_SAMPLES {
            return Err(SimError::Budget {
                setting: "duration",
                what: "duration / sample_time (samples)",
                requested: samples,
                limit: MAX_SAMPLES,
                hint: "shorten the run or sample less often",
            });
        }
        positive("max_state_norm", self.max_state_norm)?;
        positive("max_tip_deflection_ratio", self.max_tip_deflection_ratio)?;
        if self.record_every == 0 {
            return Err(SimError::InvalidSetting {
                name: "record_every",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if let Some(n @ (0 | MAX_RHS_EVALUATIONS_EXCLUSIVE..)) = self.max_rhs_evaluations {
            return Err(SimError::InvalidSetting {
                name: "max_rhs_evaluations",
                value: n as f64,
                reason: "must be in 1..=1e12",
            });
        }
        self.solver.validate()
    }

    /// The solver a run of these settings takes on a plant and the least plant work it needs:
    /// the one place where [`Solver::Auto`] is resolved and the up-front work is estimated,
    /// used by the simulator ([`crate::SimulationBuilder::run`]) and by scenario validation
    /// ([`crate::Scenario::from_toml`]).
    ///
    /// `omega_max` is the plant's fastest modal frequency (rad/s; the arm model's
    /// [`flexarm_dynamics::FlexibleArm::fastest_mode_frequency`]) when the plant is an arm,
    /// `exponential_applicable` whether the exponential integrator accepts the plant (an f64 arm
    /// driven at the hub whose state is the arm's, see [`Solver::resolve`]) and `state_dim`
    /// the plant's state size n. With P = [`Settings::periods`] and T_s the sample time, the
    /// work in plant evaluations ([`SolverPlan::evaluations`]) is:
    /// - Dopri5: P · max(1, ω_max T_s / 3.3) · 6 and Dop853: P · max(1, ω_max T_s / 6) · 12,
    ///   the stability limit on the imaginary axis alone (h ω_max ≲ 3.3, ≲ 6) whatever the
    ///   tolerance: a lower bound;
    /// - RK4: P · substeps · 4, exact;
    /// - the exponential integrator: its eigendecomposition and per-sample products in
    ///   evaluation equivalents (measured: about 1 ns · n³ once and 0.1 ns · n² + 0.1 µs per
    ///   sample, one evaluation of the arm being about 4.4 ns · n; BENCHMARKS.md, "Many
    ///   modes").
    ///
    /// # Examples
    ///
    /// ```
    /// use flexarm_sim::{Settings, Solver};
    /// // A stiff arm (ω_max T_s = 5 > 3): `auto` takes the exponential integrator.
    /// let plan = Settings::default().plan(Some(5000.0), true, 6);
    /// assert!(matches!(plan.solver, Solver::Exponential { .. }));
    /// // Not applicable (e.g. an actuator state): Dopri5, at least 5000 / 3.3 steps a sample.
    /// let plan = Settings::default().plan(Some(5000.0), false, 7);
    /// assert_eq!(plan.solver, Solver::DEFAULT_DOPRI5);
    /// assert!(plan.evaluations >= 4000.0 * 6.0 * 5.0 / 3.3);
    /// ```
    pub fn plan(
        &self,
        omega_max: Option<f64>,
        exponential_applicable: bool,
        state_dim: usize,
    ) -> SolverPlan {
        let solver = self.solver.resolve(
            omega_max.filter(|_| exponential_applicable),
            self.sample_time,
        );
        let periods = self.periods() as f64;
        // Steps per sample an explicit method needs for stability alone.
        let stability = |bound: f64| (self.sample_time * omega_max.unwrap_or(0.0) / bound).max(1.0);
        let (steps_per_sample, evaluations) = match solver {
            Solver::Dopri5 { .. } | Solver::Auto => {
                let steps = stability(DOPRI5_STABILITY);
                (steps, periods * steps * 6.0)
            }
            Solver::Dop853 { .. } => {
                let steps = stability(DOP853_STABILITY);
                (steps, periods * steps * 12.0)
            }
            Solver::Rk4 { substeps } => {
                let steps = substeps as f64;
                (steps, (periods * steps * 4.0).max(4.0))
            }
            Solver::Exponential { substeps, .. } => (
                substeps as f64,
                crate::exponential::work_estimate(state_dim, self.periods()),
            ),
        };
        SolverPlan {
            solver,
            steps_per_sample,
            evaluations,
        }
    }

    /// Number of sample periods, round(duration / sample_time), at least 1 (saturating: call
    /// [`Settings::validate`] first for a bounded count).
    pub fn periods(&self) -> usize {
        let n = (self.duration / self.sample_time).round();
        if n.is_nan() {
            1
        } else {
            n.clamp(1.0, usize::MAX as f64) as usize
        }
    }
}
