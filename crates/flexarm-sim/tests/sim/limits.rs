//! Resource budgets and hostile inputs of the simulator and the scenario reader: refused before
//! anything is allocated, or stopped with the partial trajectory, with errors that name the key.

use flexarm_control::{Cycloidal, Gains, Pd};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::scenario::{MAX_INPUT_BYTES, ScenarioError, read};
use flexarm_sim::settings::{MAX_RECORDED_VALUES, MAX_SAMPLES};
use flexarm_sim::{Scenario, Settings, SimError, Simulation, Solver, Sweep, Termination};
use std::time::Instant;

fn model() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

fn err_of(text: &str) -> String {
    Scenario::from_toml(text, "s.toml").unwrap_err().to_string()
}

#[test]
fn sample_and_memory_budgets_are_checked_before_allocating() {
    // A real long run fits: 60 s at 0.1 ms with 200 modes (state 402).
    let long = Settings {
        duration: 60.0,
        sample_time: 1e-4,
        ..Settings::default()
    };
    long.validate_for(402).unwrap();
    const { assert!(600_001.0 * 414.0 < MAX_RECORDED_VALUES) };
    for (duration, sample_time) in [(1e9, 1e-3), (4.0, 1e-12), (1e20, 1.0), (1e16, 1e-3)] {
        let s = Settings {
            duration,
            sample_time,
            ..Settings::default()
        };
        let start = Instant::now();
        match s.validate_for(6) {
            Err(SimError::Budget {
                requested, limit, ..
            }) => {
                assert!(requested > limit && limit == MAX_SAMPLES)
            }
            other => panic!("{duration}/{sample_time}: {other:?}"),
        }
        assert!(start.elapsed().as_secs_f64() < 0.1);
    }
    // 10⁷ samples of a 402-state plant are too many values to record, every 100th is not.
    let big = Settings {
        duration: 1000.0,
        sample_time: 1e-4,
        ..Settings::default()
    };
    assert!(matches!(
        big.validate_for(402),
        Err(SimError::Budget { .. })
    ));
    Settings {
        record_every: 100,
        ..big
    }
    .validate_for(402)
    .unwrap();
}

#[test]
fn scenario_budget_errors_name_the_key_and_the_limit() {
    let e = err_of("[simulation]\nsample_time = 1e-12\n");
    assert!(
        e.contains("simulation.duration / simulation.sample_time") && e.contains("1e7"),
        "{e}"
    );
    // Both keys make the count, and the error names both with their values (the default
    // duration, 4 s).
    assert!(
        e.contains("`simulation.duration, simulation.sample_time` = 4 / 1e-12"),
        "{e}"
    );
    let e = err_of("[simulation]\nduration = 1e9\n");
    assert!(
        e.contains("simulation.duration") && e.contains("1e12"),
        "{e}"
    );
    let e = err_of("[simulation]\nsolver = \"rk4\"\nsubsteps = 1000000\n");
    assert!(
        e.contains("simulation.substeps") && e.contains("max_rhs_evaluations"),
        "{e}"
    );
    let e = err_of(
        "[simulation]\nduration = 1000\nsample_time = 1e-4\n[arm]\nlength = 4.0\nmass_per_length = 0.005\nflexural_rigidity = 28.0\nmodes = 400\n",
    );
    assert!(e.contains("simulation.record_every"), "{e}");
    let e = err_of(
        "[arm]\nlength = 4.0\nmass_per_length = 0.005\nflexural_rigidity = 28.0\nmodes = 100000\n",
    );
    assert!(e.contains("arm.modes") && e.contains("1000"), "{e}");
    // The documented maximum of modes is refused for an explicit adaptive solver before it
    // starts (its fastest mode would need ~10⁴ steps per sample), naming the key and the budget.
    let start = Instant::now();
    let e = err_of(
        "[arm]\nlength = 4.0\nmass_per_length = 0.005\nflexural_rigidity = 28.0\nmodes = 1000\n",
    );
    assert!(
        e.contains("simulation.solver") && e.contains("max_rhs_evaluations"),
        "{e}"
    );
    assert!(start.elapsed().as_secs_f64() < 5.0);
    // The default budget scales with the state size.
    let d = Settings::default();
    assert_eq!(d.rhs_budget(6), 41_666_666);
    assert_eq!(d.rhs_budget(2002), 124_875);
    assert_eq!(
        Settings {
            max_rhs_evaluations: Some(7),
            ..d
        }
        .rhs_budget(6),
        7
    );
    let e = err_of("[simulation]\nrtol = 1e-300\n");
    assert!(e.contains("simulation.rtol"), "{e}");
    let e = err_of("[simulation]\nmax_rhs_evaluations = 0\n");
    assert!(e.contains("simulation.max_rhs_evaluations"), "{e}");
}

#[test]
fn the_work_budget_stops_a_run_with_its_partial_trajectory() {
    let m = model();
    let mut law = Pd::new(&m, Gains::de_luca_siciliano_1989());
    let reference = Cycloidal::de_luca_siciliano_1989();
    let partial = Simulation::builder(&m, &mut law, &reference)
        .settings(Settings {
            max_rhs_evaluations: Some(5_000),
            ..Settings::default()
        })
        .run()
        .unwrap();
    match &partial.termination {
        Termination::BudgetExceeded { time: t, limit } => {
            assert_eq!(*limit, 5_000);
            assert!(*t > 0.1 && *t < 1.0, "{t}");
            assert!(partial.stats.rhs_evaluations > 5_000);
            assert_eq!(*partial.record.t.last().unwrap(), *t);
        }
        other => panic!("{other:?}"),
    }
    assert!(partial.termination.is_failure());
    assert!(
        partial
            .termination
            .to_string()
            .contains("max_rhs_evaluations")
    );
}

#[test]
fn invalid_initial_states_are_errors() {
    let m = model();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let mut law = Pd::new(&m, Gains::de_luca_siciliano_1989());
    let mut x0 = [0.0; 6];
    x0[4] = f64::NAN;
    let e = Simulation::builder(&m, &mut law, &reference)
        .initial_state(&x0)
        .run()
        .unwrap_err();
    assert!(
        matches!(e, SimError::InvalidInitialState { index: 4, .. }),
        "{e:?}"
    );
    let e = Simulation::builder(&m, &mut law, &reference)
        .initial_state(&[0.0; 4])
        .run()
        .unwrap_err();
    assert!(matches!(e, SimError::DimensionMismatch { .. }), "{e:?}");
}

#[test]
fn input_files_are_capped_in_size() {
    let dir = std::env::temp_dir().join(format!("flexarm-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let big = dir.join("big.toml");
    std::fs::write(&big, vec![b'#'; MAX_INPUT_BYTES as usize + 10]).unwrap();
    assert!(matches!(read(&big), Err(ScenarioError::TooLarge { .. })));
    let start = Instant::now();
    assert!(matches!(
        read(std::path::Path::new("/dev/zero")),
        Err(ScenarioError::NotAFile { .. })
    ));
    assert!(start.elapsed().as_secs_f64() < 5.0);
    let e = read(&dir).unwrap_err().to_string();
    assert!(e.contains("directory"), "{e}");
    let bin = dir.join("bin.toml");
    std::fs::write(&bin, [0xff, 0xfe, 0x00]).unwrap();
    assert!(read(&bin).unwrap_err().to_string().contains("UTF-8"));
    std::fs::remove_dir_all(&dir).unwrap();
    // Huge values are not echoed in full.
    let long = format!("[controller]\nkind = \"{}\"\n", "x".repeat(100_000));
    assert!(err_of(&long).len() < 2_000);
}

#[test]
fn parse_errors_name_the_key_and_the_users_line() {
    let e = err_of("[trajectory]\nduration = 2.0\n\n[arm.length]\nx = 1\n");
    assert!(e.contains("arm.length") && e.contains("line 4"), "{e}");
    let e = err_of("[controller]\nkp = \"high\"\n");
    assert!(e.contains("controller.kp") && e.contains("line 2"), "{e}");
    let sweep = "[controller]\nkind = \"pd\"\n\n[sweep]\nparameter = \"kp\"\nfrom = 1.0\nto = 2.0\ncount = \"many\"\n";
    let e = Sweep::from_toml(sweep, "w.toml").unwrap_err().to_string();
    assert!(
        e.contains("w.toml") && e.contains("sweep.count") && e.contains("line 8"),
        "{e}"
    );
    let sweep = "[sweep]\nparameter = \"kp\"\nfrom = -5.0\nto = -2.0\ncount = 3\n";
    let e = Sweep::from_toml(sweep, "w.toml").unwrap_err().to_string();
    assert!(e.contains("sweep.from"), "{e}");
    // A [sweep] table does not belong in a scenario.
    assert!(
        err_of("[sweep]\nparameter = \"kp\"\nfrom = 1.0\nto = 2.0\ncount = 3\n").contains("sweep")
    );
}

#[test]
fn an_open_loop_run_of_ten_minutes_works() {
    let s = Scenario::from_toml(
        "[controller]\nkind = \"joint-inversion-open-loop\"\n[simulation]\nduration = 600\nsolver = \"rk4\"\nrecord_every = 100\n",
        "long.toml",
    )
    .unwrap();
    let sim = s.run().unwrap();
    assert_eq!(sim.stats.samples, 600_001);
    assert!(sim.metrics().max_joint_error_deg < 0.01);
    let solver = Solver::Rk4 { substeps: 1 };
    assert_eq!(s.settings.solver, solver);
}

#[test]
fn the_scenario_work_check_is_the_simulators_plan_on_the_plant_model() {
    // 40 modes under Dopri5: the fastest mode (about 7e4 rad/s) forces some 5e5 evaluations,
    // beyond a budget of 10⁵.
    let arm =
        "[arm]\nlength = 4.0\nmass_per_length = 0.005\nflexural_rigidity = 28.0\nmodes = 40\n";
    let e = err_of(&format!(
        "{arm}[simulation]\nsolver = \"dopri5\"\nmax_rhs_evaluations = 100000\n"
    ));
    // The same arm under the default solver (auto: the exponential integrator) is accepted;
    // its plant model is the one a run builds.
    let ok = Scenario::from_toml(arm, "ok.toml").unwrap();
    let (_, plant) = ok.models().unwrap();
    let omega = plant.fastest_mode_frequency();
    // Independently: the clamped-mass frequencies grow like β⁴, and β₄₀ ≈ (40 − ½)π.
    let rough = ((40.0 - 0.5) * std::f64::consts::PI).powi(2) * (28.0_f64 / (0.005 * 256.0)).sqrt();
    assert!((omega / rough - 1.0).abs() < 0.2, "{omega} vs {rough}");
    let settings = Settings {
        solver: Solver::DEFAULT_DOPRI5,
        max_rhs_evaluations: Some(100_000),
        ..Settings::default()
    };
    let plan = settings.plan(Some(omega), true, plant.state_dim());
    assert_eq!(plan.solver, Solver::DEFAULT_DOPRI5);
    assert!((plan.steps_per_sample - 1e-3 * omega / 3.3).abs() < 1e-9 * plan.steps_per_sample);
    for said in [
        format!("about {omega:.3e} rad/s"),
        format!("about {:.2e} plant evaluations", plan.evaluations),
        "simulation.solver".to_string(),
    ] {
        assert!(e.contains(&said), "{said}: {e}");
    }
    // And the simulator resolves `auto` for that plant through the same plan.
    let auto = Settings::default().plan(Some(omega), true, plant.state_dim());
    let sim = ok.run().unwrap();
    assert_eq!(sim.solver, Some(auto.solver));
    assert!(matches!(auto.solver, Solver::Exponential { .. }));
}
