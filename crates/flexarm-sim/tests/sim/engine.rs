//! The simulation engine: solver order and agreement, energy, the zero-order hold, divergence.

use flexarm_control::{
    Controller, Cycloidal, Gains, InversionOptions, JointInversion, PointInversion, Reference,
};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::{Settings, SimError, Solver, Termination, simulate};

use crate::common::{benchmark, closed_loop_run};

/// Largest difference over all recorded states, relative to the largest |entry| of each
/// component.
fn max_state_diff(a: &flexarm_sim::Simulation, b: &flexarm_sim::Simulation) -> f64 {
    assert_eq!(a.record.len(), b.record.len());
    let mut worst: f64 = 0.0;
    for k in 0..a.record.len() {
        let (xa, xb) = (a.record.state_at(k).unwrap(), b.record.state_at(k).unwrap());
        for (u, v) in xa.iter().zip(xb) {
            worst = worst.max((u - v).abs());
        }
    }
    worst
}

#[test]
fn rk4_converges_at_fourth_order() {
    let reference = closed_loop_run(
        Solver::Dop853 {
            rtol: 1e-13,
            atol: 1e-15,
        },
        1.0,
    );
    let errors: Vec<f64> = [1, 2, 4]
        .iter()
        .map(|&n| {
            max_state_diff(
                &closed_loop_run(Solver::Rk4 { substeps: n }, 1.0),
                &reference,
            )
        })
        .collect();
    let (r1, r2) = (errors[0] / errors[1], errors[1] / errors[2]);
    assert!(errors[2] > 1e-13, "errors too small to measure: {errors:?}");
    assert!(
        (r1 - 16.0).abs() < 2.5 && (r2 - 16.0).abs() < 2.5,
        "error ratios {r1}, {r2} (errors {errors:?})"
    );
}

#[test]
fn dopri5_and_dop853_agree_on_the_paper_closed_loop_run() {
    let a = closed_loop_run(
        Solver::Dopri5 {
            rtol: 1e-12,
            atol: 1e-14,
        },
        4.0,
    );
    let b = closed_loop_run(
        Solver::Dop853 {
            rtol: 1e-12,
            atol: 1e-14,
        },
        4.0,
    );
    let d = max_state_diff(&a, &b);
    assert!(d < 1e-7, "max state difference {d}");
    let du = a
        .record
        .torque
        .iter()
        .zip(&b.record.torque)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(du < 1e-7, "torque difference {du}");
    assert_eq!(a.stats.samples, 4001);
    assert!(a.stats.rhs_evaluations > 4000 && a.stats.solver_steps >= 4000);
}

#[test]
fn free_undamped_motion_conserves_energy() {
    let plant = benchmark();
    let x0 = [0.0, 0.02, -0.003, 2.0, 0.1, -0.3];
    let settings = Settings {
        solver: Solver::Dop853 {
            rtol: 1e-13,
            atol: 1e-15,
        },
        ..Settings::default()
    };
    let sim = simulate(
        &plant,
        &mut (),
        &Cycloidal::de_luca_siciliano_1989(),
        &x0,
        0.0,
        &settings,
    )
    .unwrap();
    let e0 = plant.energy(&x0);
    let mut worst: f64 = 0.0;
    for k in 0..sim.record.len() {
        let e = plant.energy(sim.record.state_at(k).unwrap());
        worst = worst.max(((e - e0) / e0).abs());
    }
    assert!(worst < 1e-8, "relative energy drift {worst}");
    assert!(sim.record.torque.iter().all(|&u| u == 0.0));
}

#[test]
fn torque_is_held_constant_within_each_sample_period() {
    let plant = benchmark();
    let mut law = JointInversion::closed_loop(
        &plant,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap();
    for solver in [
        Solver::Dopri5 {
            rtol: 1e-9,
            atol: 1e-12,
        },
        Solver::Rk4 { substeps: 3 },
    ] {
        let settings = Settings {
            duration: 0.5,
            solver,
            log_rhs: true,
            ..Settings::default()
        };
        let sim = simulate(
            &plant,
            &mut law,
            &Cycloidal::de_luca_siciliano_1989(),
            &[0.0; 6],
            0.0,
            &settings,
        )
        .unwrap();
        let ts = settings.sample_time;
        assert!(sim.rhs_log.len() as u64 == sim.stats.rhs_evaluations);
        for &(t, u) in &sim.rhs_log {
            // The evaluation at time t belongs to period k = floor(t/T_s) (its right end t_{k+1}
            // still belongs to period k); its torque must be the one recorded at t_k.
            let mut k = (t / ts).floor() as usize;
            if k > 0 && (t - k as f64 * ts).abs() < 1e-12 && sim.record.torque[k] != u {
                k -= 1;
            }
            assert_eq!(u, sim.record.torque[k], "{solver:?}: t = {t}, period {k}");
        }
        // And the torque really changes from period to period (the check is not vacuous).
        let changes = sim
            .record
            .torque
            .windows(2)
            .filter(|w| w[0] != w[1])
            .count();
        assert!(changes > 400, "{changes}");
    }
}

#[test]
fn diverging_run_keeps_its_partial_trajectory() {
    let plant = benchmark();
    let options = InversionOptions {
        allow_unstable: true,
        ..InversionOptions::default()
    };
    let mut law =
        PointInversion::new(&plant, 2.0, Gains::de_luca_siciliano_1989(), options).unwrap();
    let settings = Settings {
        duration: 0.1,
        ..Settings::default()
    };
    let partial = simulate(
        &plant,
        &mut law,
        &Cycloidal::de_luca_siciliano_1989(),
        &[0.0; 6],
        2.0,
        &settings,
    )
    .unwrap();
    match partial.termination.clone() {
        Termination::Diverged { time: t, reason } => {
            assert!(t > 0.0 && t < 0.1, "t = {t}");
            assert!(!partial.record.is_empty());
            // Samples up to and including the (finite) offending state at the divergence time.
            let last = *partial.record.t.last().unwrap();
            assert_eq!(last, t, "last sample {last}, divergence {t}");
            assert_eq!(partial.record.len(), (t / 1e-3).round() as usize + 1);
            assert!(partial.record.theta.iter().all(|v| v.is_finite()));
            assert_eq!(partial.stats.samples, partial.record.len());
            assert!(!reason.is_empty());
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}

#[test]
fn non_finite_torque_stops_the_run() {
    struct Bad;
    impl Controller<f64> for Bad {
        fn torque(&mut self, t: f64, _x: &[f64], _r: &Reference<f64>) -> f64 {
            if t > 0.0105 { f64::NAN } else { 1.0 }
        }
    }
    let plant = benchmark();
    let partial = simulate(
        &plant,
        &mut Bad,
        &Cycloidal::de_luca_siciliano_1989(),
        &[0.0; 6],
        0.0,
        &Settings::default(),
    )
    .unwrap();
    match &partial.termination {
        Termination::Diverged { time: t, reason } => {
            assert!((t - 0.011).abs() < 1e-12, "{t}");
            // The samples up to 0.010 s: not the one whose torque is NaN.
            assert_eq!(partial.record.len(), 11);
            assert!(partial.record.torque.iter().all(|u| u.is_finite()));
            assert!(reason.starts_with("non-finite torque"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_settings_and_sizes_are_errors() {
    let plant = benchmark();
    let traj = Cycloidal::de_luca_siciliano_1989();
    for s in [
        Settings {
            sample_time: 0.0,
            ..Settings::default()
        },
        Settings {
            duration: -1.0,
            ..Settings::default()
        },
        Settings {
            sample_time: 10.0,
            ..Settings::default()
        },
        Settings {
            solver: Solver::Rk4 { substeps: 0 },
            ..Settings::default()
        },
        Settings {
            solver: Solver::Dopri5 {
                rtol: f64::NAN,
                atol: 1e-9,
            },
            ..Settings::default()
        },
    ] {
        assert!(
            matches!(
                simulate(&plant, &mut (), &traj, &[0.0; 6], 0.0, &s),
                Err(SimError::InvalidSetting { .. })
            ),
            "{s:?}"
        );
    }
    assert!(matches!(
        simulate(&plant, &mut (), &traj, &[0.0; 4], 0.0, &Settings::default()),
        Err(SimError::DimensionMismatch { .. })
    ));
    let three =
        FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap().with_modes(3)).unwrap();
    let mut law = JointInversion::closed_loop(
        &three,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap();
    assert!(matches!(
        simulate(
            &plant,
            &mut law,
            &traj,
            &[0.0; 6],
            0.0,
            &Settings::default()
        ),
        Err(SimError::DimensionMismatch {
            controller: 8,
            plant: 6
        })
    ));
    assert!(simulate(&plant, &mut (), &traj, &[0.0; 6], 5.0, &Settings::default()).is_err());
}
