//! The open integrator (a user's integrator through the public trait, the built-ins through
//! `run_with`) and every way a run can end (`Termination`).

use flexarm_control::{Cycloidal, Gains, Pd, Reference};
use flexarm_dynamics::{Arm, FlexibleArm, Plant};
use flexarm_sim::{
    Dopri5, Exponential, Flow, Held, Integrator, Rk4, Sample, Segment, Settings, Simulation,
    Solver, Stats, Termination,
};

fn arm() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

fn short(duration: f64) -> Settings {
    Settings {
        duration,
        ..Settings::default()
    }
}

/// Explicit Euler with `steps` equal steps per hold interval, x ← x + h f(t, x, u): a user's
/// integrator, written against the public trait only.
struct Euler {
    steps: usize,
    dx: Vec<f64>,
}

impl Integrator<f64> for Euler {
    fn advance(
        &mut self,
        held: &Held<'_, f64>,
        x: &mut [f64],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        self.dx.resize(x.len(), 0.0);
        let h = segment.length(held.period()) / self.steps as f64;
        for s in 0..self.steps {
            held.rhs(segment.start + s as f64 * h, x, &mut self.dx);
            for (xi, di) in x.iter_mut().zip(&self.dx) {
                *xi += h * di;
            }
        }
        stats.solver_steps += self.steps as u64;
        Ok(())
    }
}

/// The PD run of `duration` s on the benchmark arm with `integrator`.
fn pd_run(duration: f64, integrator: &mut dyn Integrator<f64>) -> Simulation {
    let plant = arm();
    let mut law = Pd::new(&plant, Gains::de_luca_siciliano_1989());
    let reference = Cycloidal::de_luca_siciliano_1989();
    Simulation::builder(&plant, &mut law, &reference)
        .settings(short(duration))
        .run_with(integrator)
        .unwrap()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_user_integrator_plugs_in_and_converges_to_rk4_at_its_order() {
    let duration = 0.2;
    let reference = pd_run(duration, &mut Rk4::new(4).unwrap());
    assert_eq!(reference.solver, Some(Solver::Rk4 { substeps: 4 }));
    let mut errors = Vec::new();
    for steps in [8, 16, 32] {
        let mut euler = Euler {
            steps,
            dx: Vec::new(),
        };
        let sim = pd_run(duration, &mut euler);
        assert!(sim.termination.is_completed(), "{:?}", sim.termination);
        assert_eq!(
            sim.solver, None,
            "a user's integrator is no built-in solver"
        );
        let periods = 200;
        assert_eq!(sim.stats.samples, periods + 1);
        assert_eq!(sim.stats.solver_steps, (periods * steps) as u64);
        assert_eq!(sim.stats.rhs_evaluations, (periods * steps) as u64);
        errors.push(
            max_diff(&sim.record.theta, &reference.record.theta)
                .max(max_diff(&sim.record.tip_x, &reference.record.tip_x)),
        );
    }
    // First order: halving the step halves the error.
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((1.8..2.2).contains(&ratio), "errors {errors:?}");
    }
    assert!(errors[2] < 1e-4, "{errors:?}");
}

#[test]
fn run_with_a_builtin_integrator_is_run_and_resets_between_runs() {
    let plant = arm();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let settings = Settings {
        duration: 0.3,
        solver: Solver::DEFAULT_DOPRI5,
        ..Settings::default()
    };
    let mut law = Pd::new(&plant, Gains::de_luca_siciliano_1989());
    let builtin = Simulation::builder(&plant, &mut law, &reference)
        .settings(settings)
        .run()
        .unwrap();
    let mut dopri5 = Dopri5::new(1e-9, 1e-12).unwrap();
    for _ in 0..2 {
        let mut law = Pd::new(&plant, Gains::de_luca_siciliano_1989());
        let sim = Simulation::builder(&plant, &mut law, &reference)
            .settings(settings)
            .run_with(&mut dopri5)
            .unwrap();
        assert!(sim == builtin, "run_with(Dopri5) differs from run()");
    }
}

#[test]
fn a_completed_run() {
    let sim = pd_run(0.05, &mut Rk4::new(1).unwrap());
    assert_eq!(sim.termination, Termination::Completed);
    assert!(sim.termination.is_completed() && !sim.termination.is_failure());
    assert_eq!(sim.termination.time(), None);
    assert_eq!(sim.record.len(), 51);
}

#[test]
fn a_run_stopped_by_an_observer() {
    let plant = arm();
    let mut law = Pd::new(&plant, Gains::de_luca_siciliano_1989());
    let reference = Cycloidal::de_luca_siciliano_1989();
    let mut at_ten = |s: &Sample<'_, f64>| {
        if s.k == 10 {
            Flow::Stop
        } else {
            Flow::Continue
        }
    };
    let sim = Simulation::builder(&plant, &mut law, &reference)
        .settings(short(0.05))
        .observer(&mut at_ten)
        .run()
        .unwrap();
    assert_eq!(
        sim.termination,
        Termination::StoppedByObserver { time: 0.01 }
    );
    assert!(!sim.termination.is_completed() && !sim.termination.is_failure());
    assert_eq!(sim.record.len(), 11);
    let json = flexarm_sim::io::summary_json(&sim);
    assert_eq!(json["stopped_early"], 0.01);
    assert_eq!(json["diverged"], false);
}

#[test]
fn a_diverged_run() {
    let plant = arm();
    let mut law = Pd::new(&plant, Gains::de_luca_siciliano_1989());
    let reference = Cycloidal::de_luca_siciliano_1989();
    let sim = Simulation::builder(&plant, &mut law, &reference)
        .settings(Settings {
            max_state_norm: 1e-3,
            ..short(1.0)
        })
        .run()
        .unwrap();
    let Termination::Diverged { time, reason } = &sim.termination else {
        panic!("{:?}", sim.termination);
    };
    assert!(reason.contains("state norm"), "{reason}");
    assert!(sim.termination.is_failure());
    // The offending (finite) state is the last sample.
    assert_eq!(sim.record.t.last(), Some(time));
    assert_eq!(
        sim.termination.to_string(),
        format!("simulation diverged at t = {time} s: {reason}")
    );
    let json = flexarm_sim::io::summary_json(&sim);
    assert_eq!(json["diverged"], true);
    assert_eq!(json["divergence_time"], *time);
}

/// An integrator that gives up at `fail_at` (s): RK4 before.
struct GivesUp {
    rk4: Rk4<f64>,
    fail_at: f64,
}

impl Integrator<f64> for GivesUp {
    fn advance(
        &mut self,
        held: &Held<'_, f64>,
        x: &mut [f64],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        if segment.start >= self.fail_at {
            return Err("gave up".into());
        }
        self.rk4.advance(held, x, segment, stats)
    }
}

#[test]
fn a_run_whose_solver_failed() {
    let mut gives_up = GivesUp {
        rk4: Rk4::new(1).unwrap(),
        fail_at: 0.0095,
    };
    let sim = pd_run(0.05, &mut gives_up);
    assert_eq!(
        sim.termination,
        Termination::SolverFailed {
            time: 0.01,
            reason: "gave up".into()
        }
    );
    assert!(sim.termination.is_failure());
    // The record ends with the last completed sample.
    assert_eq!(sim.record.len(), 11);
    assert_eq!(sim.record.t.last(), Some(&0.01));
    let json = flexarm_sim::io::summary_json(&sim);
    assert_eq!(json["solver_failed"], true);
    assert_eq!(json["stop_reason"], "gave up");
    assert_eq!(json["solver"], "custom");

    // A built-in integrator handed a plant it cannot integrate fails the same way (run_with
    // skips the built-in solvers' set-up checks).
    struct Decay;
    impl Plant<f64> for Decay {
        fn state_dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], u: f64, dx: &mut [f64]) {
            dx[0] = u - x[0];
        }
    }
    let zero = |_t: f64| Reference {
        y: 0.0,
        y_dot: 0.0,
        y_ddot: 0.0,
    };
    let sim = Simulation::builder(&Decay, &mut (), &zero)
        .settings(short(0.01))
        .run_with(&mut Exponential::new(3, 1).unwrap())
        .unwrap();
    match &sim.termination {
        Termination::SolverFailed { time, reason } => {
            assert_eq!(*time, 0.0);
            assert!(reason.contains("hub"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(sim.record.len(), 1);
}

#[test]
fn a_run_that_exceeded_its_budget() {
    let plant = arm();
    let mut law = Pd::new(&plant, Gains::de_luca_siciliano_1989());
    let reference = Cycloidal::de_luca_siciliano_1989();
    let sim = Simulation::builder(&plant, &mut law, &reference)
        .settings(Settings {
            max_rhs_evaluations: Some(400),
            ..short(1.0)
        })
        .run_with(&mut Rk4::new(1).unwrap())
        .unwrap();
    // 4 evaluations per period: the budget is exceeded after the 101st period.
    assert_eq!(
        sim.termination,
        Termination::BudgetExceeded {
            time: 0.101,
            limit: 400
        }
    );
    assert!(sim.termination.is_failure());
    assert_eq!(sim.stats.rhs_evaluations, 404);
    assert_eq!(sim.record.t.last(), Some(&0.101));
    let json = flexarm_sim::io::summary_json(&sim);
    assert_eq!(json["solver_failed"], true);
    assert_eq!(json["stop_reason"], sim.termination.to_string());
}

#[test]
fn errors_of_the_lower_crates_convert_into_sim_errors() {
    fn build(length: f64) -> Result<FlexibleArm<f64>, flexarm_sim::SimError> {
        let beam = flexarm_dynamics::modes::Beam::new(flexarm_dynamics::modes::BeamParameters {
            length,
            mass_per_length: 0.005,
            flexural_rigidity: 28.0,
            payload_mass: 0.0025,
            payload_inertia: 0.0,
        })?; // ModesError
        let _ = beam;
        let _ = flexarm_sim::Scenario::from_toml("[simulation]\nduration = 1\n", "a.toml")?; // ScenarioError
        Ok(FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?) // DynamicsError
    }
    if let Err(e) = build(4.0) {
        panic!("{e}");
    }
    // A beam error also reaches control code with `?`, through the dynamics layer.
    fn law_beam(length: f64) -> Result<(), flexarm_control::ControlError> {
        flexarm_dynamics::modes::Beam::new(flexarm_dynamics::modes::BeamParameters {
            length,
            mass_per_length: 0.005,
            flexural_rigidity: 28.0,
            payload_mass: 0.0025,
            payload_inertia: 0.0,
        })?;
        Ok(())
    }
    assert!(law_beam(4.0).is_ok());
    assert!(matches!(
        law_beam(-1.0),
        Err(flexarm_control::ControlError::Dynamics(
            flexarm_dynamics::DynamicsError::Modes(_)
        ))
    ));
    assert!(matches!(
        build(-1.0),
        Err(flexarm_sim::SimError::Dynamics(
            flexarm_dynamics::DynamicsError::Modes(_)
        ))
    ));
}
