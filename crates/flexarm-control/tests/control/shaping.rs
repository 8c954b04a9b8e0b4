//! Input shapers: impulse sums, the residual-vibration formula at and around the design, and
//! that formula against a simulated linear oscillator driven by the shaped cycloid.

use flexarm_control::{ControlError, Cycloidal, Shaper, ShaperKind, Trajectory};

const W: f64 = 13.457; // rad/s, the clamped-mass first mode of the benchmark arm

fn kinds() -> [ShaperKind; 3] {
    [
        ShaperKind::Zv,
        ShaperKind::Zvd,
        ShaperKind::Ei { vtol: 0.05 },
    ]
}

#[test]
fn impulses_sum_to_one_and_start_at_zero() {
    for kind in kinds() {
        for modes in [vec![(W, 0.0)], vec![(W, 0.0), (88.8, 0.0)]] {
            let s = Shaper::for_modes(kind, &modes).unwrap();
            let sum: f64 = s.impulses().iter().map(|i| i.1).sum();
            assert!((sum - 1.0).abs() < 1e-15, "{kind:?}: {sum}");
            assert_eq!(s.impulses()[0].0, 0.0);
            assert!(s.impulses().windows(2).all(|w| w[1].0 > w[0].0));
            assert!(s.impulses().iter().all(|i| i.1 > 0.0));
        }
    }
    // Two modes, ZVD: 3 × 3 impulses (no coinciding times for these frequencies).
    let s = Shaper::for_modes(ShaperKind::Zvd, &[(W, 0.0), (88.8, 0.0)]).unwrap();
    assert_eq!(s.impulses().len(), 9);
    // The lengths: ZV half a period, ZVD and EI one period.
    let period = 2.0 * std::f64::consts::PI / W;
    let zv = Shaper::new(ShaperKind::Zv, W, 0.0).unwrap();
    assert!((zv.length() - period / 2.0).abs() < 1e-15);
    assert!((Shaper::new(ShaperKind::Zvd, W, 0.0).unwrap().length() - period).abs() < 1e-15);
}

#[test]
fn residual_vibration_at_and_around_the_design() {
    for zeta in [0.0, 0.05, 0.3] {
        for kind in [ShaperKind::Zv, ShaperKind::Zvd] {
            let s = Shaper::new(kind, W, zeta).unwrap();
            assert!(s.residual_vibration(W, zeta) < 1e-14, "{kind:?} ζ = {zeta}");
        }
        // ZVD is flat at the design: ∂V/∂ω = 0 (central difference).
        let s = Shaper::new(ShaperKind::Zvd, W, zeta).unwrap();
        let h = 1e-4 * W;
        let d = (s.residual_vibration(W + h, zeta) - s.residual_vibration(W - h, zeta)) / (2.0 * h);
        assert!(d.abs() < 1e-7, "ζ = {zeta}: {d}");
    }
    // Undamped ZVD: V(r) = cos²(πr/2); at ±10 %, 2.45 %.
    let zvd = Shaper::new(ShaperKind::Zvd, W, 0.0).unwrap();
    for r in [0.9, 1.1, 0.5, 1.7] {
        let want = (std::f64::consts::FRAC_PI_2 * r).cos().powi(2);
        assert!(
            (zvd.residual_vibration(r * W, 0.0) - want).abs() < 1e-14,
            "{r}"
        );
    }
    // EI: V = V_tol at the design with a zero slope, and zero vibration on both sides.
    let ei = Shaper::new(ShaperKind::Ei { vtol: 0.05 }, W, 0.0).unwrap();
    assert!((ei.residual_vibration(W, 0.0) - 0.05).abs() < 1e-14);
    let h = 1e-4 * W;
    assert!((ei.residual_vibration(W + h, 0.0) - ei.residual_vibration(W - h, 0.0)).abs() < 1e-9);
    let below = (0..200)
        .map(|i| 0.7 + 0.0015 * i as f64)
        .map(|r| ei.residual_vibration(r * W, 0.0));
    assert!(below.fold(1.0, f64::min) < 1e-3);
    // EI tolerates more frequency error than ZVD at ±20 %.
    for r in [0.8, 1.2] {
        assert!(ei.residual_vibration(r * W, 0.0) < zvd.residual_vibration(r * W, 0.0));
    }
}

/// The residual vibration amplitude of q̈ + 2ζωq̇ + ω²q = ω²y_d(t) after the reference ends
/// (RK4, 20 000 steps per second), measured at `t_end`: √(e² + ((ė + ζωe)/ω_d)²),
/// e = q − y_final.
fn residual(trajectory: &dyn Trajectory<f64>, omega: f64, zeta: f64, t_end: f64) -> f64 {
    let h = 5e-5;
    let f = |t: f64, x: [f64; 2]| {
        let y = trajectory.sample(t).y;
        [x[1], omega * omega * (y - x[0]) - 2.0 * zeta * omega * x[1]]
    };
    let mut x = [0.0, 0.0];
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let k1 = f(t, x);
        let k2 = f(
            t + h / 2.0,
            [x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]],
        );
        let k3 = f(
            t + h / 2.0,
            [x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]],
        );
        let k4 = f(t + h, [x[0] + h * k3[0], x[1] + h * k3[1]]);
        for i in 0..2 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let e = x[0] - trajectory.sample(t_end).y;
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    e.hypot((x[1] + zeta * omega * e) / wd)
}

#[test]
fn simulated_oscillator_keeps_the_predicted_fraction_of_its_vibration() {
    // A fast move (0.3 s, shorter than the 0.47 s period) so that the unshaped one rings.
    let move_ = Cycloidal::new(0.0, 1.0, 0.3).unwrap();
    for (kind, zeta) in [
        (ShaperKind::Zv, 0.0),
        (ShaperKind::Zvd, 0.0),
        (ShaperKind::Zvd, 0.05),
        (ShaperKind::Ei { vtol: 0.05 }, 0.0),
    ] {
        let shaper = Shaper::new(kind, W, zeta).unwrap();
        let shaped = shaper.clone().shape(move_);
        assert_eq!(shaped.duration(), Some(0.3 + shaper.length()));
        let t_end = 2.0;
        for r in [0.9, 1.0, 1.1] {
            let plain = residual(&move_, r * W, zeta, t_end);
            let with = residual(&shaped, r * W, zeta, t_end);
            let want = shaper.residual_vibration(r * W, zeta);
            assert!(
                (with / plain - want).abs() < 1e-6,
                "{kind:?} ζ = {zeta}, r = {r}: simulated {} vs V = {want}",
                with / plain
            );
        }
        // The shaped reference still ends at rest, at the same place.
        let end = shaped.sample(0.3 + shaper.length() + 1e-9);
        assert!((end.y - 1.0).abs() < 1e-12 && end.y_dot.abs() < 1e-9 && end.y_ddot.abs() < 1e-6);
    }
}

#[test]
fn bad_shapers_are_errors() {
    for (kind, omega, zeta) in [
        (ShaperKind::Zv, 0.0, 0.0),
        (ShaperKind::Zv, f64::NAN, 0.0),
        (ShaperKind::Zvd, W, 1.0),
        (ShaperKind::Zvd, W, -0.1),
        (ShaperKind::Ei { vtol: 0.05 }, W, 0.1),
        (ShaperKind::Ei { vtol: 0.0 }, W, 0.0),
    ] {
        assert!(
            matches!(
                Shaper::new(kind, omega, zeta),
                Err(ControlError::InvalidParameter { .. })
            ),
            "{kind:?} {omega} {zeta}"
        );
    }
    assert!(Shaper::for_modes(ShaperKind::Zv, &[]).is_err());
}
