//! The extended Kalman filter: its one-sample map against the sampled linear model and finite
//! differences, and its estimates against the linear filter's near rest.

use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_estimate::{Ekf, Estimator, Kalman, Measurement, SampledModel};
use nalgebra::DVector;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

fn arm() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

#[test]
fn the_transition_jacobian_is_that_of_the_one_sample_map() {
    // Two modes (the one-pass vector-dual path) and three (a pass per direction).
    for modes in [2, 3] {
        transition_check(modes);
    }
}

fn transition_check(modes: usize) {
    let a = Arm::de_luca_siciliano_1989().unwrap();
    let arm = FlexibleArm::new(&a.with_modes(modes)).unwrap();
    let n = 2 * modes + 2;
    let sensors = [
        Measurement::encoder(Some(4096)),
        Measurement::tip_accelerometer().noise_std(0.01),
    ];
    let ekf = Ekf::new(&arm, &sensors, 1e-3, 0.1).unwrap();
    assert!(ekf.substeps() >= 1);
    // Far from rest (θ̇ = 2 rad/s, deflected): the non-linear terms matter.
    let positions = [0.4, 0.01, -0.002, 0.001];
    let rates = [2.0, 0.3, -0.05, 0.02];
    let x = DVector::from_fn(n, |i, _| {
        if i <= modes {
            positions[i]
        } else {
            rates[i - modes - 1]
        }
    });
    let u = 0.8;
    let (f, a, g) = ekf.transition(&x, u);
    let h = 1e-6;
    for j in 0..n {
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[j] += h;
        xm[j] -= h;
        let fd = (ekf.transition(&xp, u).0 - ekf.transition(&xm, u).0) / (2.0 * h);
        let diff = (&fd - a.column(j)).norm();
        assert!(diff <= 1e-6 * fd.norm().max(1e-3), "column {j}: {diff:e}");
    }
    let fd = (ekf.transition(&x, u + h).0 - ekf.transition(&x, u - h).0) / (2.0 * h);
    assert!((&fd - &g).norm() <= 1e-6 * fd.norm());
    // At rest the map is the zero-order-hold model to RK4's accuracy: its error per step is
    // (ω h)⁵/120 of the fastest mode's amplitude, and the largest entries of Φ (velocity per
    // displacement) scale with ω, so ten times ω·(ω h)⁵/120 per step bounds each entry's error.
    let lin = SampledModel::new(&arm, &sensors, 1e-3).unwrap();
    let (f0, a0, g0) = ekf.transition(&DVector::zeros(n), 0.0);
    assert_eq!(f0.norm(), 0.0);
    let steps = ekf.substeps() as f64;
    let omega = arm.fastest_mode_frequency();
    let tol = 10.0 * steps * omega * (omega * 1e-3 / steps).powi(5) / 120.0;
    let err = (&a0 - &lin.phi).abs().max();
    assert!(err <= tol, "{modes} modes: {err:e} beyond {tol:e}");
    assert!((&g0 - &lin.gamma).abs().max() <= tol * lin.gamma.abs().max());
    assert!(f.iter().all(|v| v.is_finite()));
}

#[test]
fn near_rest_it_estimates_as_the_linear_filter_does() {
    // Small motions of the linear sampled model, read by an encoder and a tip accelerometer:
    // the EKF (non-linear model, RK4, time-varying covariance from the steady one) and the
    // steady-state Kalman filter agree to a small fraction of the estimation error (3e-5 σ
    // observed).
    let arm = arm();
    let sensors = [
        Measurement::encoder(None).noise_std(1e-5),
        Measurement::tip_accelerometer().noise_std(1e-3),
    ];
    let model = SampledModel::new(&arm, &sensors, 1e-3).unwrap();
    let mut kf = Kalman::new(model.clone(), 1e-3).unwrap();
    let mut ekf = Ekf::new(&arm, &sensors, 1e-3, 1e-3).unwrap();
    kf.reset(&[0.0; 6]);
    ekf.reset(&[0.0; 6]);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut normal = move || -> f64 { rng.sample(StandardNormal) };
    let mut x = DVector::<f64>::zeros(6);
    let mut u_prev = 0.0;
    let mut worst: f64 = 0.0;
    let sd = kf.posterior_covariance().map_diagonal(f64::sqrt);
    for k in 0..3000 {
        let y: Vec<f64> = (0..2)
            .map(|i| {
                model.c.row(i).dot(&x.transpose())
                    + model.d[i] * u_prev
                    + [1e-5, 1e-3][i] * normal()
            })
            .collect();
        let a = kf.update(&y, u_prev).to_vec();
        let b = ekf.update(&y, u_prev).to_vec();
        if k > 500 {
            for i in 0..6 {
                worst = worst.max((a[i] - b[i]).abs() / sd[i]);
            }
        }
        let u = 1e-3 * (k as f64 * 1e-3 * 5.0).sin();
        x = &model.phi * &x + &model.gamma * (u + 1e-3 * normal());
        u_prev = u;
    }
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn an_update_is_the_textbook_batch_update() {
    // Two modes (readings processed one at a time in fixed-size matrices) and three (the batch
    // update in dynamic matrices), against the batch EKF written out here: P⁻ = A P Aᵀ +
    // σ_w² g gᵀ, S = H P⁻ Hᵀ + R, K = P⁻ Hᵀ S⁻¹, x̂ = x̂⁻ + K (y − H x̂⁻),
    // P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ, for linear readings (H = C of the sampled model).
    use nalgebra::DMatrix;
    for modes in [2, 3] {
        let a = Arm::de_luca_siciliano_1989().unwrap();
        let arm = FlexibleArm::new(&a.with_modes(modes)).unwrap();
        let n = 2 * modes + 2;
        let sigma_w = 0.2;
        let sensors = [
            Measurement::encoder(Some(4096)),
            Measurement::strain(0.3).noise_std(1e-4),
            Measurement::tachometer().noise_std(1e-3),
        ];
        let model = SampledModel::new(&arm, &sensors, 1e-3).unwrap();
        let c = model.c.clone();
        let p0 = Kalman::new(model, sigma_w)
            .unwrap()
            .prior_covariance()
            .clone();
        let r = DMatrix::from_diagonal(&DVector::from_iterator(
            3,
            sensors.iter().map(Measurement::variance),
        ));
        let batch = |x_minus: &DVector<f64>, p_minus: &DMatrix<f64>, y: &[f64]| {
            let s = &c * p_minus * c.transpose() + &r;
            let k = p_minus * c.transpose() * s.try_inverse().unwrap();
            let x = x_minus + &k * (DVector::from_column_slice(y) - &c * x_minus);
            let i_kh = DMatrix::identity(n, n) - &k * &c;
            let p = &i_kh * p_minus * i_kh.transpose() + &k * &r * k.transpose();
            (x, p)
        };
        let close = |a: &[f64], b: &[f64]| {
            let d: f64 = a
                .iter()
                .zip(b)
                .map(|(u, v)| (u - v).powi(2))
                .sum::<f64>()
                .sqrt();
            d <= 1e-12 * b.iter().map(|v| v * v).sum::<f64>().sqrt()
        };
        let mut ekf = Ekf::new(&arm, &sensors, 1e-3, sigma_w).unwrap();
        let mut x0 = DVector::zeros(n);
        x0[0] = 0.3;
        x0[1] = 0.01;
        x0[modes + 1] = 0.5;
        ekf.reset(x0.as_slice());
        // The first update corrects the initial estimate, without a prediction.
        let y1 = [0.3001, 0.002, 0.49];
        let x1 = DVector::from_column_slice(ekf.update(&y1, 0.0));
        let p1 = ekf.covariance().clone();
        let (bx1, bp1) = batch(&x0, &p0, &y1);
        assert!(close(x1.as_slice(), bx1.as_slice()), "{modes} modes: x1");
        assert!(close(p1.as_slice(), bp1.as_slice()), "{modes} modes: P1");
        // The second predicts over one sample under u = 1.5 ft·lb, then corrects.
        let u = 1.5;
        let (x_minus, a_map, g) = ekf.transition(&x1, u);
        let p_minus = &a_map * &p1 * a_map.transpose() + &g * g.transpose() * (sigma_w * sigma_w);
        let y2 = [0.3012, 0.004, 0.52];
        let x2 = DVector::from_column_slice(ekf.update(&y2, u));
        let (bx2, bp2) = batch(&x_minus, &p_minus, &y2);
        assert!(close(x2.as_slice(), bx2.as_slice()), "{modes} modes: x2");
        assert!(
            close(ekf.covariance().as_slice(), bp2.as_slice()),
            "{modes} modes: P2"
        );
    }
}
