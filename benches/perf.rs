//! Benchmarks of the performance targets; targets, results and the machine in BENCHMARKS.md.
//!
//! Run with `cargo bench --bench perf`.

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, black_box, criterion_group, criterion_main};
use flexarm::control::{Controller, Cycloidal, Gains, InversionOptions, JointInversion, Reference};
use flexarm::dynamics::{Arm, FlexibleArm, Plant};
use flexarm::modes::{Beam, ModalQuantities, ModalTargets, ModeBasis, ModeShapes, identify};
use flexarm::sim::{Settings, Solver, simulate};

fn model(m: usize) -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap().with_modes(m)).unwrap()
}

fn state(m: usize) -> Vec<f64> {
    (0..2 * m + 2)
        .map(|i| 1e-3 * (1.0 + 0.37 * i as f64).sin() / (1 + i % (m + 1)) as f64)
        .collect()
}

fn torque(c: &mut Criterion) {
    let mut g = c.benchmark_group("joint_inversion_torque");
    for m in [2, 128] {
        let plant = model(m);
        let mut law = JointInversion::closed_loop(
            &plant,
            Gains::de_luca_siciliano_1989(),
            InversionOptions::default(),
        )
        .unwrap();
        let x = state(m);
        let r = Reference {
            y: 0.3,
            y_dot: 0.5,
            y_ddot: 1.0,
        };
        g.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter(|| law.torque(black_box(0.5), black_box(&x), black_box(&r)))
        });
    }
    g.finish();
}

fn forward_dynamics(c: &mut Criterion) {
    let mut g = c.benchmark_group("forward_dynamics_structured");
    for m in [2, 16, 128] {
        let plant = model(m);
        let x = state(m);
        let mut dx = vec![0.0; x.len()];
        g.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter(|| plant.rhs(0.0, black_box(&x), black_box(0.7), &mut dx))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("forward_dynamics_dense");
    for m in [16, 128] {
        let plant = model(m);
        let x = state(m);
        g.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter(|| {
                plant
                    .forward_dynamics_dense(black_box(&x), black_box(0.7))
                    .unwrap()
            })
        });
    }
    g.finish();
}

fn paper_run(c: &mut Criterion) {
    let plant = model(2);
    let traj = Cycloidal::de_luca_siciliano_1989();
    let mut g = c.benchmark_group("paper_closed_loop_run");
    g.sample_size(20);
    for (name, solver) in [
        (
            "dopri5_rtol1e-9",
            Solver::Dopri5 {
                rtol: 1e-9,
                atol: 1e-12,
            },
        ),
        ("rk4_1_substep", Solver::Rk4 { substeps: 1 }),
        ("exponential_3_nodes", Solver::DEFAULT_EXPONENTIAL),
    ] {
        let settings = Settings {
            solver,
            ..Settings::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut law = JointInversion::closed_loop(
                    &plant,
                    Gains::de_luca_siciliano_1989(),
                    InversionOptions::default(),
                )
                .unwrap();
                simulate(&plant, &mut law, &traj, &[0.0; 6], 0.0, &settings).unwrap()
            })
        });
    }
    g.finish();
}

/// The 4 s closed-loop joint inversion of an m-mode plant, under the paper's two-mode law
/// (`law_modes` = 2) or an m-mode one, with the default exponential integrator. Each
/// iteration builds the solver's modal form afresh (it is part of the run).
fn many_modes_run(c: &mut Criterion) {
    let traj = Cycloidal::de_luca_siciliano_1989();
    let mut g = c.benchmark_group("many_modes_run");
    g.sample_size(10);
    for (m, law_modes) in [(50, 2), (50, 50), (200, 2), (200, 200)] {
        let plant = model(m);
        let nominal = model(law_modes);
        let settings = Settings {
            solver: Solver::DEFAULT_EXPONENTIAL,
            ..Settings::default()
        };
        let x0 = vec![0.0; 2 * m + 2];
        g.bench_function(format!("m{m}_law{law_modes}_exponential"), |b| {
            b.iter(|| {
                let mut law = JointInversion::closed_loop(
                    &nominal,
                    Gains::de_luca_siciliano_1989(),
                    InversionOptions::default(),
                )
                .unwrap();
                simulate(&plant, &mut law, &traj, &x0, 0.0, &settings).unwrap()
            })
        });
    }
    g.finish();
}

fn modes(c: &mut Criterion) {
    let beam = Beam::de_luca_siciliano_1989().unwrap();
    c.bench_function("modes_100_with_integrals", |b| {
        b.iter(|| {
            let shapes =
                ModeShapes::for_beam(black_box(&beam), ModeBasis::ClampedMass, 100).unwrap();
            let q = ModalQuantities::new(&beam, &shapes);
            let gram: f64 = (0..100)
                .flat_map(|i| (0..100).map(move |j| (i, j)))
                .map(|(i, j)| shapes.mass_integral(i, j))
                .sum();
            (q, gram)
        })
    });
}

/// The identification of the benchmark arm from the paper's f₁, f₂, k₁, k₂ (what every command
/// without `--arm` runs once at start-up; `identify` itself, not the per-process copy).
fn identification(c: &mut Criterion) {
    let targets = ModalTargets::de_luca_siciliano_1989();
    c.bench_function("identify_benchmark_arm", |b| {
        b.iter(|| identify(black_box(&targets)).unwrap())
    });
}

/// One estimator update (m = 2, an encoder and a strain gauge), and the paper's 4 s
/// closed-loop joint inversion run from the EKF's estimate against the full-state run.
fn estimation(c: &mut Criterion) {
    use flexarm::estimate::{Ekf, Estimator, Kalman, Measurement, SampledModel};
    use flexarm::sim::Simulation;
    use flexarm::sim::feedback::{Estimated, MeasurementSensor};
    let arm = model(2);
    let sensors = [
        Measurement::encoder(Some(4096)),
        Measurement::strain(0.1).noise_std(1e-4),
    ];
    let mut g = c.benchmark_group("estimator_update_m2");
    let mut kf = Kalman::new(SampledModel::new(&arm, &sensors, 1e-3).unwrap(), 0.1).unwrap();
    let mut ekf = Ekf::new(&arm, &sensors, 1e-3, 0.1).unwrap();
    kf.reset(&state(2));
    ekf.reset(&state(2));
    let y = [1e-3, 2e-4];
    g.bench_function("kalman", |b| {
        b.iter(|| kf.update(black_box(&y), black_box(0.3))[0])
    });
    g.bench_function("ekf", |b| {
        b.iter(|| ekf.update(black_box(&y), black_box(0.3))[0])
    });
    let x0 = nalgebra::DVector::from_column_slice(&state(2));
    g.bench_function("ekf_transition", |b| {
        b.iter(|| ekf.transition(black_box(&x0), black_box(0.3)).0[0])
    });
    g.finish();
    let traj = Cycloidal::de_luca_siciliano_1989();
    let law = || {
        JointInversion::closed_loop(
            &arm,
            Gains::de_luca_siciliano_1989(),
            InversionOptions::default(),
        )
        .unwrap()
    };
    let mut g = c.benchmark_group("paper_run_from_estimates");
    g.sample_size(20);
    g.bench_function("full_state", |b| {
        b.iter(|| {
            let mut l = law();
            Simulation::builder(&arm, &mut l, &traj).run().unwrap()
        })
    });
    g.bench_function("ekf", |b| {
        b.iter(|| {
            let mut sensor = MeasurementSensor::new(&arm, &sensors, 11).unwrap();
            let ekf = Ekf::new(&arm, &sensors, 1e-3, 0.1).unwrap();
            let mut c = Estimated::new(ekf, law(), vec![0.0; 6]);
            Simulation::builder(&arm, &mut c, &traj)
                .sensor(&mut sensor)
                .run()
                .unwrap()
        })
    });
    g.finish();
}

/// The two-link benchmark chain: its right-hand side, joint inversion's torques, and the
/// 4 s two-joint move at 1 ms with Dopri5 under each law.
fn chain(c: &mut Criterion) {
    use flexarm::chain::{Chain, FlexibleChain};
    use flexarm::control::{
        ChainJointInversion, ChainPdFeedforward, JointCycloidal, JointReference, MultiController,
    };
    use flexarm::sim::chain::ChainSimulation;
    let chain = Chain::two_link_benchmark().unwrap();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let x: Vec<f64> = (0..12)
        .map(|i| 1e-2 * (1.0 + 0.37 * i as f64).sin())
        .collect();
    let mut g = c.benchmark_group("chain_two_link");
    g.bench_function("rhs", |b| {
        let mut dx = vec![0.0; 12];
        b.iter(|| model.rhs(black_box(&x), black_box(&[0.3, -0.1]), &mut dx))
    });
    let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
    let mut r = JointReference::zeros(2);
    r.theta = vec![0.1, 0.2];
    g.bench_function("joint_inversion_torques", |b| {
        let mut u = [0.0; 2];
        b.iter(|| law.torques(0.0, black_box(&x), &r, &mut u))
    });
    let motion = JointCycloidal::new(&[0.0, 0.0], &[std::f64::consts::FRAC_PI_2; 2], 2.0).unwrap();
    let settings = Settings {
        solver: Solver::Dopri5 {
            rtol: 1e-9,
            atol: 1e-12,
        },
        ..Settings::default()
    };
    g.sample_size(20);
    g.bench_function("run_4s_joint_inversion", |b| {
        b.iter(|| {
            let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
            ChainSimulation::builder(&model, &mut law, &motion)
                .settings(settings)
                .run()
                .unwrap()
        })
    });
    // The same law and trajectory family within the model's range: the first 4 s of the 8 s
    // move (link 1's tip deflects to 3 % of its length; the 2 s move above takes it to 99 %,
    // where B is nearly singular, see REPORT.md "Two links").
    let slow = JointCycloidal::new(&[0.0, 0.0], &[std::f64::consts::FRAC_PI_2; 2], 8.0).unwrap();
    g.bench_function("run_4s_joint_inversion_8s_move", |b| {
        b.iter(|| {
            let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
            ChainSimulation::builder(&model, &mut law, &slow)
                .settings(settings)
                .run()
                .unwrap()
        })
    });
    // The same two runs at looser tolerances, for what the tolerance costs (the accuracy of
    // each against a tight reference: `cargo run --release --example chain_tolerance`).
    for (name, trajectory, rtol, atol) in [
        (
            "run_4s_joint_inversion_rtol1e-8_atol1e-8",
            &motion,
            1e-8,
            1e-8,
        ),
        (
            "run_4s_joint_inversion_8s_move_atol1e-10",
            &slow,
            1e-9,
            1e-10,
        ),
    ] {
        let loose = Settings {
            solver: Solver::Dopri5 { rtol, atol },
            ..settings
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut law =
                    ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
                ChainSimulation::builder(&model, &mut law, trajectory)
                    .settings(loose)
                    .run()
                    .unwrap()
            })
        });
    }
    // PD + the rigid computed torque with the rate loop stable (T_s = 20 µs is 50 times the
    // samples of the 1 ms run; the 1 ms run diverges, see REPORT.md): for the law's cost.
    g.bench_function("run_4s_pd_feedforward_1ms_until_divergence", |b| {
        b.iter(|| {
            let mut law: Box<dyn MultiController<f64>> =
                Box::new(ChainPdFeedforward::new(&chain, Gains::de_luca_siciliano_1989()).unwrap());
            ChainSimulation::builder(&model, law.as_mut(), &motion)
                .settings(settings)
                .run()
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    chain,
    torque,
    forward_dynamics,
    paper_run,
    many_modes_run,
    modes,
    identification,
    estimation
);
criterion_main!(benches);
