//! Covariance, standard deviations and identifiability against independent computations: a
//! Monte Carlo over noise seeds, closed-form regression covariances, and collinear parameters.

use flexarm_identify::{
    Evaluation, IdentifyError, LeastSquares, LevenbergMarquardt, NotIdentifiable, Summary,
    UncertaintyOptions, Variance,
};
use nalgebra::{DMatrix, DVector};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

const A: f64 = 2.0;
const B: f64 = 0.7;
const SIGMA: f64 = 0.02;

/// y = a e^(−b t) + noise on t = 0, 0.05, …, 9.95; residuals (model − y) / σ.
struct Decay {
    t: Vec<f64>,
    y: Vec<f64>,
}

impl Decay {
    fn new(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let t: Vec<f64> = (0..200).map(|k| 0.05 * k as f64).collect();
        let y = t
            .iter()
            .map(|t| A * (-B * t).exp() + SIGMA * rng.sample::<f64, _>(StandardNormal))
            .collect();
        Self { t, y }
    }
}

impl LeastSquares for Decay {
    fn parameters(&self) -> usize {
        2
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        let n = self.t.len();
        let e: Vec<f64> = self.t.iter().map(|t| (-p[1] * t).exp()).collect();
        let r = DVector::from_fn(n, |k, _| (p[0] * e[k] - self.y[k]) / SIGMA);
        let j = jacobian.then(|| {
            DMatrix::from_fn(n, 2, |k, i| match i {
                0 => e[k] / SIGMA,
                _ => -p[0] * self.t[k] * e[k] / SIGMA,
            })
        });
        Ok(Evaluation::new(r, j))
    }
}

fn std_dev(x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

#[test]
fn exponential_decay_std_matches_monte_carlo() {
    let lm = LevenbergMarquardt::new();
    let options = UncertaintyOptions::new();
    let (mut a_hat, mut b_hat) = (Vec::new(), Vec::new());
    let (mut std_a, mut std_b) = (Vec::new(), Vec::new());
    let mut covered = [0usize; 2];
    let seeds = 200;
    for seed in 0..seeds {
        let fit = lm.minimize(&mut Decay::new(seed), &[1.0, 1.0]).unwrap();
        assert!(fit.converged, "seed {seed}: {:?}", fit.termination);
        let u = options.analyze(&fit).unwrap();
        let std = [u.std[0].unwrap(), u.std[1].unwrap()];
        for (i, truth) in [A, B].into_iter().enumerate() {
            if (fit.parameters[i] - truth).abs() <= 2.0 * std[i] {
                covered[i] += 1;
            }
        }
        if seed == 0 {
            // This record: the truth lies within 2 std, and s² ≈ 1 (the residuals are divided
            // by the true σ).
            assert!((fit.parameters[0] - A).abs() < 2.0 * std[0]);
            assert!((fit.parameters[1] - B).abs() < 2.0 * std[1]);
            assert!(
                (u.variance_factor - 1.0).abs() < 0.3,
                "{}",
                u.variance_factor
            );
        }
        a_hat.push(fit.parameters[0]);
        b_hat.push(fit.parameters[1]);
        std_a.push(std[0]);
        std_b.push(std[1]);
    }
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    for (name, estimates, reported) in [("a", &a_hat, &std_a), ("b", &b_hat, &std_b)] {
        let (mc, predicted) = (std_dev(estimates), mean(reported));
        assert!(
            (predicted / mc - 1.0).abs() < 0.2,
            "{name}: reported std {predicted} vs Monte Carlo {mc}"
        );
        // Every single record's std is close to the Monte Carlo one too (s² varies ±10%).
        assert!(reported.iter().all(|s| (s / mc - 1.0).abs() < 0.3));
    }
    // About 95% of the intervals ±2 std cover the truth.
    for c in covered {
        let fraction = c as f64 / seeds as f64;
        assert!((0.9..=0.99).contains(&fraction), "coverage {fraction}");
    }
}

#[test]
fn covariance_matches_the_closed_form_at_the_optimum() {
    let fit = LevenbergMarquardt::new()
        .minimize(&mut Decay::new(42), &[1.0, 1.0])
        .unwrap();
    // Independently: the analytic Jacobian at the optimum and a plain matrix inverse.
    let (a, b) = (fit.parameters[0], fit.parameters[1]);
    let t: Vec<f64> = (0..200).map(|k| 0.05 * k as f64).collect();
    let j = DMatrix::from_fn(200, 2, |k, i| {
        let e = (-b * t[k]).exp();
        if i == 0 {
            e / SIGMA
        } else {
            -a * t[k] * e / SIGMA
        }
    });
    let inverse = (j.transpose() * &j).try_inverse().unwrap();
    let s2 = fit.residuals.norm_squared() / 198.0;
    for (variance, factor) in [
        (Variance::ReducedChiSquare, s2),
        (Variance::Known(1.0), 1.0),
    ] {
        let u = UncertaintyOptions::new()
            .variance(variance)
            .analyze(&fit)
            .unwrap();
        assert!((u.variance_factor - factor).abs() < 1e-12 * factor);
        for i in 0..2 {
            for k in 0..2 {
                let want = factor * inverse[(i, k)];
                assert!((u.covariance[(i, k)] - want).abs() < 1e-9 * want.abs());
            }
        }
        let rho = inverse[(0, 1)] / (inverse[(0, 0)] * inverse[(1, 1)]).sqrt();
        assert!((u.correlation[(0, 1)] - rho).abs() < 1e-9);
        assert_eq!(u.correlation[(0, 0)], 1.0);
        assert!(u.identifiable.iter().all(|&i| i));
    }
}

/// r_k = ((a + b) x_k + c z_k − y_k) / σ: a and b enter only as their sum.
struct Collinear {
    x: Vec<f64>,
    z: Vec<f64>,
    y: Vec<f64>,
}

const S: f64 = 0.1;

impl Collinear {
    fn new() -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let x: Vec<f64> = (0..50).map(|_| rng.random_range(-1.0..1.0)).collect();
        let z: Vec<f64> = (0..50).map(|_| rng.random_range(-1.0..1.0)).collect();
        let y = x
            .iter()
            .zip(&z)
            .map(|(x, z)| 3.0 * x - 2.0 * z + S * rng.sample::<f64, _>(StandardNormal))
            .collect();
        Self { x, z, y }
    }
}

impl LeastSquares for Collinear {
    fn parameters(&self) -> usize {
        3
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        let n = self.x.len();
        let r = DVector::from_fn(n, |k, _| {
            ((p[0] + p[1]) * self.x[k] + p[2] * self.z[k] - self.y[k]) / S
        });
        let j = jacobian
            .then(|| DMatrix::from_fn(n, 3, |k, i| if i < 2 { self.x[k] } else { self.z[k] } / S));
        Ok(Evaluation::new(r, j))
    }
}

#[test]
fn collinear_parameters_are_not_identifiable() {
    let mut problem = Collinear::new();
    let fit = LevenbergMarquardt::new()
        .minimize(&mut problem, &[1.0, 0.5, 0.0])
        .unwrap();
    assert!(fit.converged, "{:?}", fit.termination);
    let u = UncertaintyOptions::new()
        .variance(Variance::Known(1.0))
        .analyze(&fit)
        .unwrap();
    assert_eq!(u.identifiable, [false, false, true]);
    assert_eq!(u.std[0], None);
    assert_eq!(u.std[1], None);
    assert_eq!(u.reasons[0], Some(NotIdentifiable::NullSpace));
    assert!(u.correlation[(0, 2)].is_nan() && u.covariance[(1, 1)].is_nan());
    assert!(u.singular_values[2] < 1e-8 * u.singular_values[0]);

    // Independently: the regression of y on [x, z] has the same c and the same std of c, and
    // its slope on x is the sum a + b.
    let n = problem.x.len();
    let m = DMatrix::from_fn(
        n,
        2,
        |k, i| if i == 0 { problem.x[k] } else { problem.z[k] } / S,
    );
    let y = DVector::from_fn(n, |k, _| problem.y[k] / S);
    let inverse = (m.transpose() * &m).try_inverse().unwrap();
    let beta = &inverse * m.transpose() * y;
    assert!((fit.parameters[0] + fit.parameters[1] - beta[0]).abs() < 1e-9);
    assert!((fit.parameters[2] - beta[1]).abs() < 1e-9);
    let std_c = u.std[2].unwrap();
    assert!((std_c - inverse[(1, 1)].sqrt()).abs() < 1e-9 * std_c);
    assert!((u.correlation[(2, 2)] - 1.0).abs() < 1e-12);

    // The summary reports them the same way, with nulls in the JSON.
    let summary = Summary::new(&["a", "b", "c"], &fit, &u).unwrap();
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["parameters"]["a"]["std"], serde_json::Value::Null);
    assert_eq!(json["parameters"]["a"]["identifiable"], false);
    assert_eq!(json["parameters"]["c"]["identifiable"], true);
    assert_eq!(json["correlation"][0][2], serde_json::Value::Null);
    assert_eq!(json["correlation"][2][2], 1.0);
}

#[test]
fn no_effect_and_large_relative_std() {
    // Parameter 1 has no effect; parameters 0 and 2 are nearly collinear (columns x and
    // x + 10⁻⁶ w), so each is determined only to far more than its size.
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let x: Vec<f64> = (0..30).map(|_| rng.random_range(-1.0..1.0)).collect();
    let z: Vec<f64> = (0..30).map(|_| rng.random_range(-1.0..1.0)).collect();
    let w: Vec<f64> = (0..30).map(|_| rng.random_range(-1.0..1.0)).collect();
    let jacobian = DMatrix::from_fn(30, 4, |k, i| match i {
        0 => x[k],
        1 => 0.0,
        2 => x[k] + 1e-6 * w[k],
        _ => z[k],
    });
    let values = [1.0, 5.0, 2.0, 3.0];
    let u = UncertaintyOptions::new()
        .variance(Variance::Known(1.0))
        .analyze_jacobian(&values, &jacobian, 10.0)
        .unwrap();
    assert_eq!(u.reasons[1], Some(NotIdentifiable::NoEffect));
    assert!(matches!(
        u.reasons[0],
        Some(NotIdentifiable::LargeRelativeStd { relative_std }) if relative_std > 1e3
    ));
    assert!(matches!(
        u.reasons[2],
        Some(NotIdentifiable::LargeRelativeStd { .. })
    ));
    assert_eq!(u.identifiable, [false, false, false, true]);
    assert_eq!((u.std[0], u.std[1], u.std[2]), (None, None, None));
    // Their correlation, which explains it, is kept.
    assert!(u.correlation[(0, 2)] < -0.999);
    assert!(u.correlation[(1, 3)].is_nan());

    // A looser threshold accepts them; a value of 0 is judged by its std alone.
    let loose = UncertaintyOptions::new()
        .variance(Variance::Known(1e-20))
        .analyze_jacobian(&[1.0, 0.0, 2.0, 0.0], &jacobian, 10.0)
        .unwrap();
    assert_eq!(loose.identifiable, [true, false, true, true]);
}

#[test]
fn bad_inputs_are_errors() {
    let j = DMatrix::from_element(2, 2, 1.0);
    let options = UncertaintyOptions::new();
    assert!(matches!(
        options.analyze_jacobian(&[1.0, 2.0], &j, 1.0),
        Err(IdentifyError::TooFewResiduals {
            residuals: 2,
            parameters: 2
        })
    ));
    assert!(matches!(
        options.analyze_jacobian(&[1.0], &j, 1.0),
        Err(IdentifyError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        options
            .variance(Variance::Known(-1.0))
            .analyze_jacobian(&[1.0, 2.0], &j, 1.0),
        Err(IdentifyError::InvalidParameter {
            name: "variance",
            ..
        })
    ));
    // Fewer residuals than parameters with a known variance: the null space is what the
    // residuals cannot see.
    let wide = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let u = options
        .variance(Variance::Known(1.0))
        .analyze_jacobian(&[1.0, 2.0], &wide, 0.0)
        .unwrap();
    assert_eq!(u.identifiable, [false, false]);
}
