//! The exponential integrator (`Solver::Exponential`) against independent computations: the
//! analytic modal solution of the undamped linear arm (a symmetric generalized eigenproblem,
//! not the integrator's complex modal form), the matrix exponential of the damped linear arm
//! (nalgebra's Padé), energy conservation, its order of convergence on the non-linear arm, and
//! Dop853 at tight tolerances on closed loops, wrappers and a payload change.

use flexarm_control::{
    Controller, Cycloidal, Gains, InversionOptions, JointInversion, Pd, Reference,
};
use flexarm_dynamics::wrappers::{
    FirstOrderActuator, HubFriction, PayloadChange, TorqueSaturation,
};
use flexarm_dynamics::{Arm, FlexibleArm, Plant};
use flexarm_sim::{Settings, SimError, Simulation, Solver};
use nalgebra::{DMatrix, DVector};

/// The benchmark arm with m modes, its payload scaled by `payload` and modal damping c.
fn arm(m: usize, payload: f64, damping: f64) -> FlexibleArm<f64> {
    let base = Arm::de_luca_siciliano_1989().unwrap();
    let beam = base.beam().with_payload_scaled(payload).unwrap();
    let arm = base
        .with_beam(beam)
        .with_modes(m)
        .with_modal_damping(damping)
        .unwrap();
    FlexibleArm::new(&arm).unwrap()
}

/// A constant torque (ft·lb).
struct Constant(f64);
impl Controller<f64> for Constant {
    fn torque(&mut self, _t: f64, _x: &[f64], _r: &Reference<f64>) -> f64 {
        self.0
    }
}

fn exponential(nodes: usize, substeps: usize) -> Solver {
    Solver::Exponential { nodes, substeps }
}

/// The state at the end of a run of `plant` with zero torque from x0.
fn free_run(plant: &dyn Plant<f64>, x0: &[f64], settings: Settings) -> Vec<f64> {
    let mut none = ();
    let sim = Simulation::builder(plant, &mut none, &Cycloidal::de_luca_siciliano_1989())
        .initial_state(x0)
        .settings(settings)
        .run()
        .unwrap();
    sim.record.state_at(sim.record.len() - 1).unwrap().to_vec()
}

/// A state with every mode excited (amplitudes falling like 1/i², velocities like 1/i).
fn excited_state(m: usize) -> Vec<f64> {
    let mut x = vec![0.0; 2 * m + 2];
    x[0] = 0.3;
    x[m + 1] = -0.7;
    for i in 0..m {
        let f = (i + 1) as f64;
        x[1 + i] = 0.02 / (f * f) * if i % 2 == 0 { 1.0 } else { -1.0 };
        x[m + 2 + i] = 0.5 / f;
    }
    x
}

/// The undamped linear arm B₀q̈ + diag(0, K)q = 0 solved analytically: B₀ = LLᵀ,
/// L⁻¹ diag(0, K) L⁻ᵀ = QΩ²Qᵀ (symmetric eigenproblem), q(t) = L⁻ᵀQ (cos Ωt c + sin Ωt/Ω d)
/// with the rigid mode's (c + t d).
fn analytic_free_vibration(plant: &FlexibleArm<f64>, x0: &[f64], t: f64) -> Vec<f64> {
    let m = plant.modes();
    let b0 = plant.inertia(&vec![0.0; m]);
    let mut kf = DMatrix::zeros(m + 1, m + 1);
    for i in 0..m {
        kf[(i + 1, i + 1)] = plant.stiffness()[i];
    }
    let l = b0.clone().cholesky().unwrap().l();
    let linv = l.clone().try_inverse().unwrap();
    let c = &linv * &kf * linv.transpose();
    let eig = c.symmetric_eigen();
    let q0 = DVector::from_column_slice(&x0[..m + 1]);
    let v0 = DVector::from_column_slice(&x0[m + 1..]);
    // Modal coordinates η = Qᵀ Lᵀ q.
    let to_modal = eig.eigenvectors.transpose() * l.transpose();
    let (e0, ed0) = (&to_modal * q0, &to_modal * v0);
    let mut e = DVector::zeros(m + 1);
    let mut ed = DVector::zeros(m + 1);
    for k in 0..=m {
        let w2 = eig.eigenvalues[k];
        if w2.abs() < 1e-9 {
            e[k] = e0[k] + t * ed0[k];
            ed[k] = ed0[k];
        } else {
            let w = w2.sqrt();
            e[k] = e0[k] * (w * t).cos() + ed0[k] * (w * t).sin() / w;
            ed[k] = -e0[k] * w * (w * t).sin() + ed0[k] * (w * t).cos();
        }
    }
    let back = linv.transpose() * &eig.eigenvectors;
    let (q, v) = (&back * e, &back * ed);
    q.iter().chain(v.iter()).copied().collect()
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn one_step_of_any_size_reproduces_the_analytic_free_vibration() {
    // No payload: the model is linear; no damping: the analytic modal solution applies. (The
    // reference's own symmetric eigensolver is accurate to ~1e-16 ω_max² in ω², which limits
    // this comparison to m ≲ 16; larger m is checked by the semigroup property below.)
    for m in [2, 8, 16] {
        // Measured: ≤ 6e-13 for m ≤ 8, 4.3e-11 for m = 16 (the reference's eigenvalues).
        let tol = if m <= 8 { 1e-11 } else { 2e-10 };
        let plant = arm(m, 0.0, 0.0);
        let x0 = excited_state(m);
        for (t, samples) in [(1e-4, 1), (0.37, 1), (2.5, 1), (2.5, 10)] {
            let x = free_run(
                &plant,
                &x0,
                Settings {
                    duration: t,
                    sample_time: t / samples as f64,
                    solver: exponential(1, 1),
                    ..Settings::default()
                },
            );
            let exact = analytic_free_vibration(&plant, &x0, t);
            let err = max_rel_diff(&x, &exact);
            assert!(err < tol, "m = {m}, t = {t}, {samples} steps: {err:e}");
        }
    }
    // One step of 2.5 s against 2500 steps of 1 ms (the composition of exact flows), m = 64.
    let plant = arm(64, 0.0, 0.2);
    let x0 = excited_state(64);
    let run = |samples: usize| {
        free_run(
            &plant,
            &x0,
            Settings {
                duration: 2.5,
                sample_time: 2.5 / samples as f64,
                solver: exponential(1, 1),
                ..Settings::default()
            },
        )
    };
    let err = max_rel_diff(&run(1), &run(2500));
    assert!(err < 1e-11, "m = 64: one step against 2500: {err:e}");
}

/// e^{At} x0 + ∫₀ᵗ e^{As} ds b u of the damped linear arm, by nalgebra's matrix exponential of
/// the augmented matrix [A b u; 0 0].
fn matrix_exponential_solution(plant: &FlexibleArm<f64>, x0: &[f64], u: f64, t: f64) -> Vec<f64> {
    let n = plant.state_dim();
    let mut aug = DMatrix::zeros(n + 1, n + 1);
    let mut dx = vec![0.0; n];
    let zero = vec![0.0; n];
    // Columns of A by evaluating the (linear) right-hand side on unit vectors; b u likewise.
    plant.rhs(0.0, &zero, u, &mut dx);
    for i in 0..n {
        aug[(i, n)] = dx[i];
    }
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        plant.rhs(0.0, &e, 0.0, &mut dx);
        for i in 0..n {
            aug[(i, j)] = dx[i];
        }
    }
    let phi = (aug * t).exp();
    let mut x1 = vec![0.0; n];
    for (i, xi) in x1.iter_mut().enumerate() {
        *xi = (0..n).map(|j| phi[(i, j)] * x0[j]).sum::<f64>() + phi[(i, n)];
    }
    x1
}

#[test]
fn damped_linear_arm_under_constant_torque_matches_the_matrix_exponential() {
    let plant = arm(4, 0.0, 0.2);
    let x0 = excited_state(4);
    for t in [0.01, 0.3] {
        let mut law = Constant(1.5);
        let sim = Simulation::builder(&plant, &mut law, &Cycloidal::de_luca_siciliano_1989())
            .initial_state(&x0)
            .settings(Settings {
                duration: t,
                sample_time: t,
                solver: exponential(1, 1),
                ..Settings::default()
            })
            .run()
            .unwrap();
        let x = sim.record.state_at(1).unwrap();
        let exact = matrix_exponential_solution(&plant, &x0, 1.5, t);
        let err = max_rel_diff(x, &exact);
        // Padé with scaling and squaring of a matrix with ‖A‖t ≈ 10³: measured 2e-12.
        assert!(err < 1e-9, "t = {t}: {err:e}");
    }
}

#[test]
fn the_undamped_linear_arm_keeps_its_energy_with_200_modes() {
    // 4000 steps of 1 ms with modes up to ~1.8e6 rad/s (h ω ≈ 1800): no numerical damping.
    let m = 200;
    let plant = arm(m, 0.0, 0.0);
    let x0 = excited_state(m);
    let e0 = plant.energy(&x0);
    let x = free_run(
        &plant,
        &x0,
        Settings {
            duration: 4.0,
            solver: exponential(2, 1),
            ..Settings::default()
        },
    );
    let e1 = plant.energy(&x);
    let drift = (e1 / e0 - 1.0).abs();
    // Measured 3e-14 (round-off of the modal transformations, which do not accumulate: the
    // modal state itself is propagated by |e^{iωh}| = 1 exactly).
    assert!(drift < 1e-10, "relative energy change {drift:e}");
    // A dissipative explicit method on the same problem would need thousands of steps per
    // sample; the exponential one took one per sample.
}

/// Max |θ| and |tip x| differences between two runs' records.
fn record_diff(a: &Simulation, b: &Simulation) -> (f64, f64) {
    let d = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    assert_eq!(a.record.len(), b.record.len());
    (
        d(&a.record.theta, &b.record.theta),
        d(&a.record.tip_x, &b.record.tip_x),
    )
}

fn reference_solver() -> Solver {
    Solver::Dop853 {
        rtol: 1e-13,
        atol: 1e-15,
    }
}

#[test]
fn order_of_convergence_on_the_nonlinear_arm() {
    // A heavy payload (10×) and a constant torque spinning the arm up: the payload terms
    // n₁, n₂ and M_L w² θ̈ are what the collocation approximates. One 0.4 s sample, split into
    // 2^k steps; the error against Dop853 at rtol 1e-13 falls like h^order.
    let plant = arm(3, 10.0, 0.0);
    let mut x0 = vec![0.0; 8];
    x0[1] = 0.05;
    x0[4] = 3.0;
    let run = |solver: Solver| {
        let mut law = Constant(2.0);
        let sim = Simulation::builder(&plant, &mut law, &Cycloidal::de_luca_siciliano_1989())
            .initial_state(&x0)
            .settings(Settings {
                duration: 0.4,
                sample_time: 0.4,
                solver,
                max_rhs_evaluations: Some(1_000_000_000),
                ..Settings::default()
            })
            .run()
            .unwrap();
        sim.record.state_at(1).unwrap().to_vec()
    };
    let exact = run(reference_solver());
    // Measured (max abs error): nodes = 1: 4.0e-5, 1.0e-5 at 64, 128 steps (order 2);
    // nodes = 2: 1.4e-7, 7.1e-9, 4.2e-10 at 32, 64, 128 (order 4). With fewer, longer steps
    // (h ω₃ ≳ 1) the error is not yet in its asymptotic regime and is not monotone.
    for (nodes, order, steps) in [(1usize, 2.0, [64usize, 128, 256]), (2, 4.0, [32, 64, 128])] {
        let errors: Vec<f64> = steps
            .iter()
            .map(|&n| max_rel_diff(&run(exponential(nodes, n)), &exact))
            .collect();
        for w in errors.windows(2) {
            let observed = (w[0] / w[1]).log2();
            assert!(
                (observed - order).abs() < 0.6,
                "nodes = {nodes}: errors {errors:?}, observed order {observed}"
            );
        }
    }
}

#[test]
fn agrees_with_dop853_on_the_paper_closed_loop() {
    let run = |solver| crate::common::closed_loop_run(solver, 4.0);
    let reference = run(reference_solver());
    let sim = run(Solver::DEFAULT_EXPONENTIAL);
    let (theta, tip) = record_diff(&sim, &reference);
    // Measured 1.8e-15 rad and 4e-14 ft (the targets: 1e-9 rad, 1e-8 ft).
    assert!(
        theta < 1e-11 && tip < 1e-10,
        "theta {theta:e} rad, tip {tip:e} ft"
    );
    assert_eq!(sim.solver, Some(Solver::DEFAULT_EXPONENTIAL));
}

#[test]
fn many_mode_plant_under_the_two_mode_controller_agrees_with_dop853() {
    // A 24-mode plant (ω_max ≈ 2.5e4 rad/s) under the paper's 2-mode PD for 0.5 s.
    let nominal = crate::common::benchmark();
    let plant = arm(24, 1.0, 0.0);
    let law = || Box::new(Pd::new(&nominal, Gains::de_luca_siciliano_1989())) as Box<_>;
    let (sim, (theta, tip)) = against_dop853(&plant, &law, 0.5, Solver::Auto);
    assert_eq!(
        sim.solver,
        Some(Solver::DEFAULT_EXPONENTIAL),
        "auto picks it"
    );
    assert!(
        theta < 1e-11 && tip < 1e-10,
        "theta {theta:e} rad, tip {tip:e} ft"
    );
}

/// The run of `plant` under a law from `law` with `solver`, and its max θ (rad) and tip-x (ft)
/// differences from the same run with Dop853 at rtol 1e-12, atol 1e-14.
fn against_dop853(
    plant: &dyn Plant<f64>,
    law: &dyn Fn() -> Box<dyn Controller<f64>>,
    duration: f64,
    solver: Solver,
) -> (Simulation, (f64, f64)) {
    let run = |solver| {
        let mut law = law();
        Simulation::builder(plant, &mut *law, &Cycloidal::de_luca_siciliano_1989())
            .settings(Settings {
                duration,
                solver,
                max_rhs_evaluations: Some(1_000_000_000),
                ..Settings::default()
            })
            .run()
            .unwrap()
    };
    let reference = run(Solver::Dop853 {
        rtol: 1e-12,
        atol: 1e-14,
    });
    let sim = run(solver);
    let diff = record_diff(&sim, &reference);
    (sim, diff)
}

#[test]
fn wrappers_and_a_payload_change_agree_with_dop853() {
    let light = arm(4, 1.0, 0.2);
    let heavy_arm = {
        let a = *light.arm();
        a.with_beam(a.beam().with_payload_scaled(3.0).unwrap())
    };
    let heavy = FlexibleArm::with_shapes(&heavy_arm, light.shapes().clone()).unwrap();
    let switching = PayloadChange::new::<f64>(light.clone(), heavy, 0.8005).unwrap();
    let sat = TorqueSaturation::new(switching, 2.0).unwrap();
    let plant = HubFriction::new::<f64>(sat, 0.05, 0.1, 0.05).unwrap();
    let law = || {
        Box::new(
            JointInversion::closed_loop(
                &light,
                Gains::de_luca_siciliano_1989(),
                InversionOptions::default(),
            )
            .unwrap(),
        ) as Box<_>
    };
    let (_, (theta, tip)) = against_dop853(&plant, &law, 1.5, Solver::DEFAULT_EXPONENTIAL);
    assert!(
        theta < 1e-9 && tip < 1e-8,
        "theta {theta:e} rad, tip {tip:e} ft"
    );
}

#[test]
fn refuses_what_it_cannot_integrate() {
    let plant = crate::common::benchmark();
    let settings = Settings {
        duration: 0.01,
        solver: Solver::DEFAULT_EXPONENTIAL,
        ..Settings::default()
    };
    // An actuator state: not a hub-driven arm.
    let lagged = FirstOrderActuator::new(plant.clone(), 0.01).unwrap();
    let mut none = ();
    let e = Simulation::builder(&lagged, &mut none, &Cycloidal::de_luca_siciliano_1989())
        .settings(settings)
        .run()
        .unwrap_err();
    assert!(
        matches!(
            e,
            SimError::SolverNotApplicable {
                solver: "exponential",
                ..
            }
        ),
        "{e}"
    );
    // Another scalar.
    let plant32 = FlexibleArm::<f32>::new(plant.arm()).unwrap();
    let mut none = ();
    let e = Simulation::<f32>::builder(&plant32, &mut none, &Cycloidal::de_luca_siciliano_1989())
        .settings(settings)
        .run()
        .unwrap_err();
    assert!(
        matches!(
            e,
            SimError::UnsupportedSolver {
                solver: "exponential",
                ..
            }
        ),
        "{e}"
    );
    // Bad node counts.
    for nodes in [0, 7] {
        let e = Settings {
            solver: exponential(nodes, 1),
            ..Settings::default()
        }
        .validate()
        .unwrap_err();
        assert!(
            matches!(e, SimError::InvalidSetting { name: "nodes", .. }),
            "{e}"
        );
    }
    // Auto on the paper's two-mode arm stays with Dopri5 (ω_max T_s ≈ 0.09).
    let sim = crate::common::closed_loop_run(Solver::Auto, 0.01);
    assert_eq!(sim.solver, Some(Solver::DEFAULT_DOPRI5));
}
