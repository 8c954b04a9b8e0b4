//! The control laws against the dynamics they invert.

use crate::common::{arm_draw, state};
use flexarm_control::{
    ControlError, Controller, Cycloidal, Gains, InversionOptions, JointInversion, Pd,
    PointInversion, Reference, Trajectory,
};
use flexarm_dynamics::{Arm, FlexibleArm, Plant};
use proptest::prelude::*;

fn accel_scale(model: &FlexibleArm<f64>, x: &[f64], a: f64) -> f64 {
    // Size of the terms that cancel in θ̈ = a: a itself and d11 times each torque term.
    let m = model.modes();
    let d11 = model.d11(&x[1..m + 1]);
    let k: f64 = (0..m)
        .map(|i| (model.stiffness()[i] * x[1 + i]).abs())
        .sum();
    a.abs() + d11 * k + 1e-12
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn closed_loop_joint_inversion_gives_theta_ddot_equal_a(
        draw in arm_draw(6),
        seed in proptest::collection::vec(-1.0f64..1.0, 4),
        r in (-1.0f64..1.0, -2.0f64..2.0, -50.0f64..50.0),
        compensate in proptest::bool::ANY,
    ) {
        // The exact model is both plant and controller model (mismatch = 1 in its own basis
        // would be needed for "exact": use the draw's plant for both).
        let model: FlexibleArm<f64> = draw.model();
        let plant = if compensate { model.clone() } else {
            // Without compensation the law is exact only on an undamped plant.
            let arm = model.arm().with_modal_damping(0.0).unwrap();
            FlexibleArm::with_shapes(&arm, model.shapes().clone()).unwrap()
        };
        let gains = Gains::de_luca_siciliano_1989();
        let mut law = JointInversion::closed_loop(&plant, gains, InversionOptions { compensate_damping: compensate, allow_unstable: false }).unwrap();
        let x = state(plant.modes(), draw.length, &seed);
        let m = plant.modes();
        let reference = Reference { y: r.0, y_dot: r.1, y_ddot: r.2 };
        let u = law.torque(0.3, &x, &reference);
        let a = r.2 + 100.0 * (r.1 - x[m + 1]) + 2500.0 * (r.0 - x[0]);
        let acc = plant.forward_dynamics(&x, u);
        prop_assert!((acc.theta_ddot - a).abs() <= 1e-12 * accel_scale(&plant, &x, a), "θ̈ {} vs a {}", acc.theta_ddot, a);
    }

    #[test]
    fn point_inversion_gives_y_ddot_equal_a(
        draw in arm_draw(6),
        seed in proptest::collection::vec(-1.0f64..1.0, 4),
        frac in 0.02f64..1.0,
        r in (-1.0f64..1.0, -2.0f64..2.0, -50.0f64..50.0),
    ) {
        let model: FlexibleArm<f64> = draw.model();
        prop_assume!(model.modes() > 0);
        let eta = frac * draw.length;
        prop_assume!(model.gamma(eta).unwrap().abs() > 1e-3);
        let options = InversionOptions { compensate_damping: true, allow_unstable: true };
        let mut law = PointInversion::new(&model, eta, Gains::de_luca_siciliano_1989(), options).unwrap();
        let x = state(model.modes(), draw.length, &seed);
        let reference = Reference { y: r.0, y_dot: r.1, y_ddot: r.2 };
        let u = law.torque(0.3, &x, &reference);
        let point = model.link_point(eta).unwrap();
        let y = model.output(&point, &x);
        let yd = model.output_rate(&point, &x);
        let a = r.2 + 100.0 * (r.1 - yd) + 2500.0 * (r.0 - y);
        let acc = model.forward_dynamics(&x, u);
        let y_ddot = acc.theta_ddot + point.phi_over_eta().dot(&acc.delta_ddot);
        let gamma = model.gamma(eta).unwrap().abs();
        prop_assert!((y_ddot - a).abs() <= 1e-11 * accel_scale(&model, &x, a) / gamma, "ÿ {} vs a {}", y_ddot, a);
    }

    #[test]
    fn rigid_arm_joint_inversion_is_pd_feedforward(
        seed in proptest::collection::vec(-1.0f64..1.0, 2),
        r in (-1.0f64..1.0, -2.0f64..2.0, -50.0f64..50.0),
        hub in 0.0f64..3.0,
    ) {
        let arm = Arm::de_luca_siciliano_1989().unwrap().with_modes(0);
        let arm = Arm::new(*arm.beam(), hub, 0, arm.basis(), 0.0).unwrap();
        let model = FlexibleArm::<f64>::new(&arm).unwrap();
        let gains = Gains::de_luca_siciliano_1989();
        let mut ji = JointInversion::closed_loop(&model, gains, InversionOptions::default()).unwrap();
        let mut ff = Pd::with_feedforward(&model, gains);
        let x = [seed[0], 3.0 * seed[1]];
        let reference = Reference { y: r.0, y_dot: r.1, y_ddot: r.2 };
        let (a, b) = (ji.torque(0.0, &x, &reference), ff.torque(0.0, &x, &reference));
        prop_assert!((a - b).abs() <= 1e-13 * (a.abs() + b.abs() + 1.0), "{} vs {}", a, b);
    }
}

/// RK4 of the plant under a continuous-time law (torque re-evaluated at each stage).
fn integrate_continuous(
    plant: &FlexibleArm<f64>,
    law: &mut dyn Controller<f64>,
    traj: &dyn Trajectory<f64>,
    x: &mut [f64],
    t_end: f64,
    h: f64,
    mut each: impl FnMut(f64, &[f64]),
) {
    let n = x.len();
    let steps = (t_end / h).round() as usize;
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let f = |t: f64, x: &[f64], out: &mut [f64], law: &mut dyn Controller<f64>| {
        let u = law.torque(t, x, &traj.sample(t));
        plant.rhs(t, x, u, out);
    };
    for s in 0..steps {
        let t = s as f64 * h;
        each(t, x);
        f(t, x, &mut k1, law);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        f(t + 0.5 * h, &tmp, &mut k2, law);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        f(t + 0.5 * h, &tmp, &mut k3, law);
        for i in 0..n {
            tmp[i] = x[i] + h * k3[i];
        }
        f(t + h, &tmp, &mut k4, law);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

#[test]
fn open_loop_torque_equals_closed_loop_torque_along_the_desired_motion() {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let plant = FlexibleArm::<f64>::new(&arm).unwrap();
    let traj = Cycloidal::de_luca_siciliano_1989();
    let gains = Gains::de_luca_siciliano_1989();
    let mut cl = JointInversion::closed_loop(&plant, gains, InversionOptions::default()).unwrap();
    let mut ol = JointInversion::open_loop(
        &plant,
        gains,
        &traj,
        &[0.0, 0.0],
        &[0.0, 0.0],
        4.0,
        InversionOptions::default(),
    )
    .unwrap();
    let mut x = vec![0.0; plant.state_dim()];
    let (mut worst, mut biggest, mut worst_theta) = (0.0f64, 0.0f64, 0.0f64);
    let mut cl2 = cl.clone();
    integrate_continuous(&plant, &mut cl, &traj, &mut x, 3.0, 2e-4, |t, x| {
        let r = traj.sample(t);
        let u_cl = cl2.torque(t, x, &r);
        let u_ol = ol.torque(t, x, &r);
        worst = worst.max((u_cl - u_ol).abs());
        biggest = biggest.max(u_cl.abs());
        worst_theta = worst_theta.max((x[0] - r.y).abs());
    });
    // The closed loop tracks exactly from matched initial conditions, and then the generator's
    // δ_d is the plant's δ: both laws give the same torque.
    assert!(worst_theta < 1e-9, "θ − θ_d = {worst_theta}");
    assert!(biggest > 0.1, "trivial motion");
    assert!(
        worst < 1e-7 * biggest,
        "|u_OL − u_CL| = {worst} (max |u| = {biggest})"
    );
    // And the generator's δ_d is the plant's δ at the end.
    let (d, _) = ol.generator().unwrap().sample(3.0).unwrap();
    assert!(
        (d[0] - x[1]).abs() < 1e-6 * x[1].abs().max(1e-3),
        "{} vs {}",
        d[0],
        x[1]
    );
}

#[test]
fn constructors_reject_bad_input() {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let model = FlexibleArm::<f64>::new(&arm).unwrap();
    for (kp, kv, name) in [
        (-1.0, 100.0, "kp"),
        (2500.0, f64::NAN, "kv"),
        (f64::INFINITY, 1.0, "kp"),
    ] {
        match Gains::new(kp, kv) {
            Err(ControlError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{other:?}"),
        }
    }
    let gains = Gains::de_luca_siciliano_1989();
    let opt = InversionOptions::default();
    for eta in [0.0, -1.0, 4.0001, f64::NAN] {
        assert!(
            matches!(
                PointInversion::new(&model, eta, gains, opt),
                Err(ControlError::InvalidEta { .. })
            ),
            "{eta}"
        );
    }
    let eta_star = model.eta_star().unwrap().unwrap();
    match PointInversion::new(&model, 2.0, gains, opt) {
        Err(e @ ControlError::UnstableDesign { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("eta = 2") && msg.contains(&format!("{eta_star}")),
                "{msg}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(PointInversion::new(&model, 0.9, gains, opt).is_ok());
    let unstable = InversionOptions {
        allow_unstable: true,
        ..opt
    };
    assert!(PointInversion::new(&model, 2.0, gains, unstable).is_ok());
    assert!(matches!(
        PointInversion::new(&model, eta_star, gains, unstable),
        Err(ControlError::InvalidParameter { name: "eta", .. })
    ));
    let traj = Cycloidal::de_luca_siciliano_1989();
    assert!(matches!(
        JointInversion::open_loop(&model, gains, &traj, &[0.0], &[0.0, 0.0], 4.0, opt),
        Err(ControlError::DimensionMismatch {
            what: "delta0",
            expected: 2,
            got: 1
        })
    ));
    assert!(
        JointInversion::open_loop(&model, gains, &traj, &[0.0, 0.0], &[0.0, 0.0], -1.0, opt)
            .is_err()
    );
    // u* is a hot accessor: a wrong size is a panic naming the argument.
    let ju = JointInversion::closed_loop(&model, gains, opt).unwrap();
    let e = std::panic::catch_unwind(|| ju.u_star(0.0, 0.0, &[0.0], &[0.0, 0.0])).unwrap_err();
    let msg = e.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(
        msg.contains("JointInversion::u_star") && msg.contains("`delta`"),
        "{msg}"
    );
    assert!(ju.u_star(0.0, 0.0, &[0.0, 0.0], &[0.0, 0.0]).is_finite());
    // A motion so fast that centrifugal softening destroys the generator's stiffness.
    let fast = Cycloidal::new(0.0, 2000.0, 1.0).unwrap();
    assert!(matches!(
        JointInversion::open_loop(&model, gains, &fast, &[0.0, 0.0], &[0.0, 0.0], 2.0, opt),
        Err(ControlError::UnstableGenerator { .. })
    ));
    assert!(Cycloidal::new(0.0, 1.0, 0.0).is_err());
    assert!(Cycloidal::new(f64::NAN, 1.0, 1.0).is_err());
    assert!(flexarm_control::RestToRest::new(0.0, 1.0, 1.0, 0).is_err());
    assert!(flexarm_control::RestToRest::new(0.0, 1.0, 1.0, 9).is_err());
}

#[test]
fn pd_feedforward_is_its_own_law() {
    use flexarm_control::PdFeedforward;
    let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let gains = Gains::de_luca_siciliano_1989();
    let r = flexarm_control::Reference {
        y: 0.3,
        y_dot: 0.7,
        y_ddot: 1.9,
    };
    let x = [0.25, 0.01, -0.002, 0.6, 0.1, 0.0];
    let mut pd = Pd::new(&model, gains);
    let mut ff = PdFeedforward::new(&model, gains);
    let b_hat = model.b11(&[0.0, 0.0]);
    // u_FF − u_PD = b̂ ÿ_d, and u_PD = b̂ (k_v ė + k_p e) by hand.
    let u_pd = pd.torque(0.0, &x, &r);
    assert!((u_pd - b_hat * (100.0 * (0.7 - 0.6) + 2500.0 * (0.3 - 0.25))).abs() < 1e-12);
    assert!((ff.torque(0.0, &x, &r) - u_pd - b_hat * 1.9).abs() < 1e-12);
    assert_eq!(ff.b_hat(), b_hat);
}
