//! Bad inputs of the control laws: wrong-size states panic with a clear message (hot
//! per-sample paths), non-finite times are refused or give NaN, and the open-loop generator
//! integrates long horizons (checked against an independent RK4 integration) or fails with a
//! structured error.

use flexarm_control::{
    ControlError, Controller, Cycloidal, DeflectionGenerator, Gains, InversionOptions,
    JointInversion, Pd, PointInversion, Reference, Trajectory,
};
use flexarm_dynamics::{Arm, FlexibleArm};
use nalgebra::DMatrix;

fn model() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

fn reference() -> Reference<f64> {
    Cycloidal::de_luca_siciliano_1989().sample(0.5)
}

fn open_loop(horizon: f64) -> JointInversion<f64> {
    JointInversion::open_loop(
        &model(),
        Gains::de_luca_siciliano_1989(),
        &Cycloidal::de_luca_siciliano_1989(),
        &[0.0, 0.0],
        &[0.0, 0.0],
        horizon,
        InversionOptions::default(),
    )
    .unwrap()
}

#[test]
#[should_panic(
    expected = "Pd::torque: expected a state of 2m + 2 entries (an even number >= 2), got 1"
)]
fn pd_panics_on_a_one_entry_state() {
    let mut pd = Pd::new(&model(), Gains::de_luca_siciliano_1989());
    pd.torque(0.0, &[0.0], &reference());
}

#[test]
#[should_panic(
    expected = "Pd::torque: expected a state of 2m + 2 entries (an even number >= 2), got 0"
)]
fn pd_panics_on_an_empty_state() {
    let mut pd = Pd::with_feedforward(&model(), Gains::de_luca_siciliano_1989());
    pd.torque(0.0, &[], &reference());
}

#[test]
#[should_panic(expected = "got 5")]
fn pd_panics_on_an_odd_state() {
    let mut pd = Pd::new(&model(), Gains::de_luca_siciliano_1989());
    pd.torque(0.0, &[0.0; 5], &reference());
}

#[test]
fn pd_still_runs_on_any_number_of_modes() {
    // PD reads θ and θ̇ only: x = (θ, θ̇) and x = (θ, δ₁..δ₄, θ̇, δ̇₁..δ̇₄) are both fine.
    let mut pd = Pd::new(&model(), Gains::de_luca_siciliano_1989());
    let r = reference();
    let u2 = pd.torque(0.0, &[0.1, 0.2], &r);
    let mut x = vec![0.0; 10];
    x[0] = 0.1;
    x[5] = 0.2;
    assert_eq!(pd.torque(0.0, &x, &r), u2);
    let want = pd.b_hat() * (2500.0 * (r.y - 0.1) + 100.0 * (r.y_dot - 0.2));
    assert!((u2 - want).abs() < 1e-12 * want.abs());
}

#[test]
#[should_panic(
    expected = "JointInversion::torque: expected a state of 2m + 2 = 6 entries (m = 2), got 3"
)]
fn closed_loop_joint_inversion_panics_on_a_short_state() {
    let mut law = JointInversion::closed_loop(
        &model(),
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap();
    law.torque(0.0, &[0.0; 3], &reference());
}

#[test]
#[should_panic(
    expected = "JointInversion::torque: expected a state of 2m + 2 = 6 entries (m = 2), got 8"
)]
fn open_loop_joint_inversion_panics_on_a_long_state() {
    let mut law = open_loop(4.0);
    law.torque(0.0, &[0.0; 8], &reference());
}

fn point_law() -> PointInversion<f64> {
    let model = model();
    let eta = 0.5 * model.eta_star().unwrap().unwrap();
    PointInversion::new(
        &model,
        eta,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap()
}

#[test]
#[should_panic(
    expected = "PointInversion::torque: expected a state of 2m + 2 = 6 entries (m = 2), got 2"
)]
fn point_inversion_torque_panics_on_a_short_state() {
    point_law().torque(0.0, &[0.0; 2], &reference());
}

#[test]
#[should_panic(
    expected = "PointInversion::output: expected a state of 2m + 2 = 6 entries (m = 2), got 0"
)]
fn point_inversion_output_panics_on_an_empty_state() {
    point_law().output(&[]);
}

#[test]
fn size_panics_point_at_the_caller() {
    // #[track_caller]: the reported location is this file, not the library.
    let location = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let seen = location.clone();
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if let Some(l) = info.location() {
            *seen.lock().unwrap() = l.file().to_string();
        }
    }));
    let law = point_law();
    let result = std::panic::catch_unwind(|| law.output(&[0.0; 3]));
    std::panic::set_hook(previous);
    assert!(result.is_err());
    let file = location.lock().unwrap().clone();
    assert!(file.ends_with("limits.rs"), "{file}");
}

#[test]
fn generator_sample_refuses_non_finite_times() {
    let law = open_loop(4.0);
    let generator = law.generator().unwrap();
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match generator.sample(t) {
            Err(ControlError::InvalidParameter { name, value, .. }) => {
                assert_eq!(name, "t");
                assert_eq!(value.to_bits(), t.to_bits());
            }
            other => panic!("{other:?}"),
        }
    }
    // Finite times before, inside and after the horizon still work.
    let (d0, _) = generator.sample(-1.0).unwrap();
    assert_eq!(d0, vec![0.0, 0.0]);
    let (d, dd) = generator.sample(1.0).unwrap();
    assert!(d.iter().chain(&dd).all(|v| v.is_finite() && *v != 0.0));
    assert_eq!(
        generator.sample(5.0).unwrap(),
        generator.sample(4.0).unwrap()
    );
}

#[test]
fn open_loop_torque_at_a_nan_time_is_nan_not_a_panic() {
    let mut law = open_loop(4.0);
    let r = reference();
    let u = law.torque(f64::NAN, &[0.0; 6], &r);
    assert!(u.is_nan());
    // And the law is unaffected afterwards.
    assert!(law.torque(0.5, &[0.0; 6], &r).is_finite());
}

/// δ_d(t_end) of the generator δ̈ = −B₂₂⁻¹[B₁₂θ̈_d − M_Lθ̇_d²(Φ_eᵀδ)Φ_e + Kδ] (no damping
/// compensation) by fixed-step classical RK4 with step `h`, using the dense B₂₂ inverted by LU
/// — independent of the generator's Dopri5, its structured B₂₂ solve and its step control. For
/// the two-mode arm, in fixed-size matrices (six million steps for 300 s: on the heap they
/// took ten seconds of the test suite).
fn rk4_generator(model: &FlexibleArm<f64>, t_end: f64, h: f64) -> (Vec<f64>, f64) {
    use nalgebra::{SMatrix, SVector};
    assert_eq!(
        model.modes(),
        2,
        "the reference integrator is written for two modes"
    );
    let traj = Cycloidal::de_luca_siciliano_1989();
    let b22_inv: DMatrix<f64> = model.b22().clone().lu().try_inverse().unwrap();
    let b22_inv = SMatrix::<f64, 2, 2>::from_column_slice(b22_inv.as_slice());
    let b12 = SVector::<f64, 2>::from_column_slice(model.b12().as_slice());
    let k = SVector::<f64, 2>::from_column_slice(model.stiffness().as_slice());
    let phi = SVector::<f64, 2>::from_column_slice(model.tip_values().as_slice());
    let ml = model.arm().beam().payload_mass();
    let rhs = |t: f64, z: &SVector<f64, 4>| -> SVector<f64, 4> {
        let r: Reference<f64> = traj.sample(t);
        let delta = SVector::<f64, 2>::new(z[0], z[1]);
        let w = phi.dot(&delta);
        let force = b12 * r.y_ddot - phi * (ml * r.y_dot * r.y_dot * w) + k.component_mul(&delta);
        let acc = -(b22_inv * force);
        SVector::<f64, 4>::new(z[2], z[3], acc[0], acc[1])
    };
    let steps = (t_end / h).round() as usize;
    let mut z = SVector::<f64, 4>::zeros();
    let mut scale = 0.0f64;
    for s in 0..steps {
        let t = s as f64 * h;
        let k1 = rhs(t, &z);
        let k2 = rhs(t + 0.5 * h, &(z + k1 * (0.5 * h)));
        let k3 = rhs(t + 0.5 * h, &(z + k2 * (0.5 * h)));
        let k4 = rhs(t + h, &(z + k3 * h));
        z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        if t > t_end - 1.0 {
            scale = scale.max(z[0].abs().max(z[1].abs()));
        }
    }
    (vec![z[0], z[1]], scale)
}

#[test]
fn ten_minute_open_loop_generator_matches_rk4() {
    let model = model();
    let horizon = 600.0;
    // Beyond ode_solvers' default budget of 100 000 steps (~90 s for this arm).
    assert!(DeflectionGenerator::max_steps(&model, horizon) > 500_000);
    let rss = || -> Option<f64> {
        let s = std::fs::read_to_string("/proc/self/status").ok()?;
        let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
        line.split_whitespace().nth(1)?.parse::<f64>().ok()
    };
    let before = rss();
    let start = std::time::Instant::now();
    let law = open_loop(horizon);
    let elapsed = start.elapsed().as_secs_f64();
    let generator = law.generator().unwrap();
    println!(
        "600 s generator: {elapsed:.2} s, {} steps, {} rhs evaluations, RSS +{:.0} MB",
        generator.steps,
        generator.rhs_evaluations,
        rss()
            .zip(before)
            .map_or(f64::NAN, |(a, b)| (a - b) / 1024.0)
    );
    assert!(generator.steps > 100_000, "{}", generator.steps);
    assert_eq!(generator.horizon(), horizon);
    let (d, _) = generator.sample(300.0).unwrap();
    // RK4 with h = 5e-5 s: phase error ~(ω₂h)⁵/120 per step, ~1e-7 after 300 s. The
    // comparison is relative to the amplitude of δ over the last second.
    let (want, scale) = rk4_generator(&model, 300.0, 5e-5);
    assert!(scale > 1e-4, "trivial residual vibration: {scale}");
    println!("delta_d(300) = {d:?}, RK4 {want:?}, scale {scale:e}");
    for i in 0..2 {
        assert!(
            (d[i] - want[i]).abs() < 1e-6 * scale,
            "delta_{i}(300) = {} vs RK4 {} (scale {scale})",
            d[i],
            want[i]
        );
    }
    // The end of the horizon is reached, and the held state after it is the last one.
    assert_eq!(
        generator.sample(601.0).unwrap(),
        generator.sample(600.0).unwrap()
    );
}

#[test]
fn generator_failure_is_structured() {
    // A reference whose acceleration becomes NaN at t = 1 s: the solver cannot proceed.
    let traj = |t: f64| Reference {
        y: 0.0,
        y_dot: 0.0,
        y_ddot: if t < 1.0 { t } else { f64::NAN },
    };
    let model = model();
    let err =
        DeflectionGenerator::new(&model, &traj, &[0.0; 2], &[0.0; 2], 5.0, false).unwrap_err();
    match &err {
        ControlError::GeneratorFailed {
            horizon,
            max_steps,
            stopped_at,
            reason,
        } => {
            assert_eq!(*horizon, 5.0);
            assert_eq!(*max_steps, DeflectionGenerator::max_steps(&model, 5.0));
            assert!(stopped_at.is_none_or(|t| (0.9..=1.0).contains(&t)), "{err}");
            assert!(!reason.is_empty());
        }
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("horizon of 5 s"), "{msg}");
    assert!(msg.contains(&format!("{} steps", 100_000)), "{msg}");
}

#[test]
fn step_budget_grows_with_the_horizon_and_stays_bounded() {
    let model = model();
    // Short horizons keep ode_solvers' default budget (so they integrate as before).
    assert_eq!(DeflectionGenerator::max_steps(&model, 4.0), 100_000);
    let mut last = 0;
    for horizon in [10.0, 100.0, 300.0, 600.0, 3600.0, 1e9] {
        let n = DeflectionGenerator::max_steps(&model, horizon);
        assert!(n >= last && n >= 100_000, "{horizon}: {n}");
        last = n;
    }
    // The paper's arm needs ~1100 steps per second: ten minutes fit with a margin.
    assert!(DeflectionGenerator::max_steps(&model, 600.0) as f64 > 2.0 * 1100.0 * 600.0);
    // Memory bound: a huge horizon of a 200-mode model keeps the dense output (at least
    // 5 vectors of 2m f64 per step) far below 2 GiB.
    let big = FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap().with_modes(200)).unwrap();
    let n = DeflectionGenerator::max_steps(&big, 1e9) as f64;
    assert!(n >= 100_000.0);
    assert!(n * 5.0 * 2.0 * 200.0 * 8.0 < 2.0 * 1024.0f64.powi(3), "{n}");
}
