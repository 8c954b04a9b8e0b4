//! The Kalman filter on its own model: Monte Carlo consistency of the predicted covariance,
//! white innovations, and the observers' eigenvalues.

use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_estimate::{
    EstimateError, Estimator, Kalman, Lqr, LqrLaw, Luenberger, Measurement, SampledModel,
};
use nalgebra::DVector;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

fn model(sensors: &[Measurement]) -> SampledModel {
    let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    SampledModel::new(&arm, sensors, 1e-3).unwrap()
}

/// Runs the filter's own model driven by the noise it assumes, x_{k+1} = Φx + Γ(u + w),
/// y = Cx + v, over `samples` samples; checks the errors' variances against diag((I − KC)P)
/// within 15 % and the innovations' normalized autocorrelation at lags 1–10 within ±3/√N.
/// Returns, per state, the ratio of the empirical variance to the *prior* variance P_ii.
fn consistency(stds: [f64; 2], sigma_w: f64, seed: u64) -> Vec<f64> {
    let sensors = [
        Measurement::encoder(None).noise_std(stds[0]),
        Measurement::strain(0.2).noise_std(stds[1]),
    ];
    let m = model(&sensors);
    let mut kf = Kalman::new(m.clone(), sigma_w).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut normal = move || -> f64 { rng.sample(StandardNormal) };
    let n = 6;
    let samples = 400_000;
    let burn = 5_000;
    let mut x = DVector::<f64>::zeros(n);
    kf.reset(&[0.0; 6]);
    let mut u_prev = 0.0;
    let mut sq = vec![0.0; n];
    let mut innovations: Vec<Vec<f64>> = vec![Vec::new(); 2];
    for k in 0..samples {
        let y: Vec<f64> = (0..2)
            .map(|i| m.c.row(i).dot(&x.transpose()) + stds[i] * normal())
            .collect();
        let x_hat = kf.update(&y, u_prev).to_vec();
        if k >= burn {
            for i in 0..n {
                sq[i] += (x_hat[i] - x[i]).powi(2);
            }
            for (i, v) in kf.innovation().iter().enumerate() {
                innovations[i].push(*v);
            }
        }
        // A deterministic input (the filter knows it) plus the disturbance it does not.
        let u = 0.2 * (k as f64 * 1e-3 * 3.0).sin();
        x = &m.phi * &x + &m.gamma * (u + sigma_w * normal());
        u_prev = u;
    }
    let count = (samples - burn) as f64;
    let predicted = kf.posterior_covariance();
    let mut prior_ratios = Vec::new();
    for i in 0..n {
        let empirical = sq[i] / count;
        let ratio = empirical / predicted[(i, i)];
        assert!(
            (ratio - 1.0).abs() < 0.15,
            "{stds:?}, state {i}: empirical {empirical:e}, predicted {:e}",
            predicted[(i, i)]
        );
        prior_ratios.push(empirical / kf.prior_covariance()[(i, i)]);
    }
    let bound = 3.0 / count.sqrt();
    for (i, e) in innovations.iter().enumerate() {
        for lag in 1..=10 {
            let r = flexarm_estimate::normalized_autocorrelation(e, lag);
            assert!(
                r.abs() < bound,
                "{stds:?}, innovation {i}, lag {lag}: {r} beyond {bound}"
            );
        }
    }
    prior_ratios
}

#[test]
fn the_error_covariance_and_the_innovations_are_those_predicted() {
    // The slowest estimator eigenvalues have 1 − |λ| ≈ 0.0026 (first case) and 0.0041
    // (second): the errors are correlated over some 400 and 250 samples, and a sample variance
    // over N samples of such an error has a relative standard deviation of about
    // √(2(1 + ρ²)/(N(1 − ρ²))), 4.4 % and 3.5 % at N = 4·10⁵, so that the 15 % tolerance is
    // some 3.5σ (over 20 000 samples it would be 20 %: too few for lightly damped modes).
    consistency([1e-4, 2e-4], 0.5, 7);
    // Precise sensors: the update then matters (the posterior variance of θ is 0.28 of the
    // prior one), so the check tells the two covariances apart.
    let prior = consistency([1e-6, 1e-6], 0.5, 8);
    assert!(prior[0] < 0.5, "{prior:?}");
}

#[test]
fn estimators_are_stable_and_the_luenberger_poles_lie_inside_their_radius() {
    let m = model(&[
        Measurement::encoder(Some(4096)),
        Measurement::strain(0.1).noise_std(1e-4),
    ]);
    let kf = Kalman::new(m.clone(), 0.1).unwrap();
    assert!(
        kf.estimator_eigenvalues()
            .unwrap()
            .iter()
            .all(|l| l.norm() < 1.0)
    );
    // The gain is P Cᵀ (C P Cᵀ + R)⁻¹.
    let p = kf.prior_covariance();
    let s = &m.c * p * m.c.transpose() + kf.measurement_covariance();
    let k = p * m.c.transpose() * s.try_inverse().unwrap();
    assert!((&k - kf.gain()).norm() <= 1e-9 * k.norm());
    for radius in [0.999, 0.99, 0.9] {
        let obs = Luenberger::new(&m, radius).unwrap();
        let worst = obs
            .estimator_eigenvalues()
            .unwrap()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        assert!(worst < radius, "{radius}: {worst}");
    }
    // A strain gauge alone does not see θ (the rigid mode): no stabilizing filter.
    let e = Kalman::new(model(&[Measurement::strain(0.1).noise_std(1e-4)]), 0.1).unwrap_err();
    assert!(
        matches!(e, EstimateError::NoStabilizingSolution { .. }),
        "{e}"
    );
    // A noiseless, unquantized sensor has no R.
    let e = Kalman::new(model(&[Measurement::tachometer()]), 0.1).unwrap_err();
    assert!(
        matches!(e, EstimateError::NotPositiveDefinite { .. }),
        "{e}"
    );
}

#[test]
fn the_lqr_gain_stabilizes_and_solves_its_riccati_equation() {
    let m = model(&[Measurement::encoder(None)]);
    let q = [1e4, 1e5, 1e5, 1.0, 1.0, 1.0];
    let lqr = Lqr::new(&m, &q, 1.0).unwrap();
    assert!(
        lqr.closed_loop_eigenvalues()
            .unwrap()
            .iter()
            .all(|l| l.norm() < 1.0)
    );
    // K = (r + ΓᵀSΓ)⁻¹ ΓᵀSΦ.
    let s = lqr.s();
    let denom = 1.0 + (m.gamma.transpose() * s * &m.gamma)[(0, 0)];
    let k = (m.gamma.transpose() * s * &m.phi) / denom;
    assert!((&k - lqr.gain()).norm() <= 1e-10 * k.norm());
    let e = Lqr::new(&m, &q[..5], 1.0).unwrap_err();
    assert!(matches!(e, EstimateError::Shape { what: "q", .. }), "{e}");
}

#[test]
fn the_lqr_law_is_feedforward_plus_state_feedback_about_the_reference() {
    use flexarm_control::{Controller, Reference};
    let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let m = model(&[Measurement::encoder(None)]);
    let lqr = Lqr::new(&m, &LqrLaw::DEFAULT_Q, LqrLaw::DEFAULT_R).unwrap();
    let mut law = LqrLaw::new(&arm, &lqr);
    let r = Reference {
        y: 0.7,
        y_dot: 0.3,
        y_ddot: -2.0,
    };
    // On the desired state: the rigid feedforward J ÿ_d, J = I₀ + ρAL³/3 + M_L L² + J_L.
    let p = Arm::de_luca_siciliano_1989().unwrap();
    let b = p.beam();
    let j = p.hub_inertia()
        + b.mass_per_length() * b.length().powi(3) / 3.0
        + b.payload_mass() * b.length().powi(2)
        + b.payload_inertia();
    let u = law.torque(0.0, &[0.7, 0.0, 0.0, 0.3, 0.0, 0.0], &r);
    assert!(
        (u - j * -2.0).abs() <= 1e-12 * j * 2.0,
        "{u} vs {}",
        j * -2.0
    );
    // Off it: minus the gain times the deviation.
    let x = [0.71, 0.002, -0.001, 0.25, 0.01, 0.0];
    let dx = [0.01, 0.002, -0.001, -0.05, 0.01, 0.0];
    let fb: f64 = lqr.gain().iter().zip(&dx).map(|(k, d)| k * d).sum();
    assert!((law.torque(0.0, &x, &r) - (j * -2.0 - fb)).abs() <= 1e-12 * fb.abs().max(1.0));
}

#[test]
fn a_multi_rate_filter_predicts_its_own_error() {
    // The encoder at every sample, the strain gauge at every fifth (NaN in between): the
    // time-varying filter's P⁺_k, averaged over the run, against the errors' mean squares, on
    // the filter's own model driven by the noise it assumes.
    let sigma_w = 0.5;
    let stds = [1e-4, 2e-4];
    let sensors = [
        Measurement::encoder(None).noise_std(stds[0]),
        Measurement::strain(0.2).noise_std(stds[1]),
    ];
    let m = model(&sensors);
    let mut kf = Kalman::new(m.clone(), sigma_w).unwrap();
    let steady = kf.posterior_covariance();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut normal = move || -> f64 { rng.sample(StandardNormal) };
    let (samples, burn) = (400_000, 5_000);
    let mut x = DVector::<f64>::zeros(6);
    kf.reset(&[0.0; 6]);
    let (mut sq, mut predicted) = ([0.0; 6], [0.0; 6]);
    for k in 0..samples {
        let mut y: Vec<f64> = (0..2)
            .map(|i| m.c.row(i).dot(&x.transpose()) + stds[i] * normal())
            .collect();
        if k % 5 != 0 {
            y[1] = f64::NAN;
        }
        let x_hat = kf.update(&y, 0.0).to_vec();
        if k >= burn {
            let p = kf.posterior_covariance();
            for i in 0..6 {
                sq[i] += (x_hat[i] - x[i]).powi(2);
                predicted[i] += p[(i, i)];
            }
        }
        x = &m.phi * &x + &m.gamma * (sigma_w * normal());
    }
    for i in 0..6 {
        let ratio = sq[i] / predicted[i];
        assert!((ratio - 1.0).abs() < 0.15, "state {i}: ratio {ratio}");
    }
    // Reading the gauge a fifth as often costs accuracy in the modes it sees.
    let mean = |i: usize| predicted[i] / (samples - burn) as f64;
    assert!(
        mean(1) > 1.2 * steady[(1, 1)],
        "{} vs {}",
        mean(1),
        steady[(1, 1)]
    );
}
