//! Levenberg–Marquardt against independent computations: closed-form linear least squares,
//! Rosenbrock's minimum, a bound-constrained optimum in closed form, failing residuals,
//! multi-start, and the errors of a broken problem.

use flexarm_identify::{
    Evaluation, FiniteDifferences, IdentifyError, LeastSquares, LevenbergMarquardt, Termination,
    Tolerances,
};
use nalgebra::{DMatrix, DVector};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// r(p) = A p − b.
struct Linear {
    a: DMatrix<f64>,
    b: DVector<f64>,
}

impl LeastSquares for Linear {
    fn parameters(&self) -> usize {
        self.a.ncols()
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        let r = &self.a * DVector::from_column_slice(p) - &self.b;
        Ok(Evaluation::new(r, jacobian.then(|| self.a.clone())))
    }
}

fn linear_problem(seed: u64, rows: usize, cols: usize) -> Linear {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a = DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0));
    let b = DVector::from_fn(rows, |_, _| rng.random_range(-5.0..5.0));
    Linear { a, b }
}

/// The normal-equation solution (AᵀA)⁻¹ Aᵀb by Cholesky: independent of LM's QR path.
fn normal_equations(a: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let ata = a.tr_mul(a);
    let atb = a.tr_mul(b);
    ata.cholesky().expect("A has full column rank").solve(&atb)
}

#[test]
fn linear_least_squares_matches_the_normal_equations() {
    for (seed, rows, cols) in [(1, 60, 4), (2, 200, 6), (3, 7, 6), (4, 20_000, 6)] {
        let mut problem = linear_problem(seed, rows, cols);
        let expected = normal_equations(&problem.a, &problem.b);
        for trial_jacobian in [true, false] {
            let fit = LevenbergMarquardt::new()
                .trial_jacobian(trial_jacobian)
                .minimize(&mut problem, &vec![0.0; cols])
                .unwrap();
            assert!(fit.converged, "{:?}", fit.termination);
            for (got, want) in fit.parameters.iter().zip(expected.iter()) {
                assert!(
                    (got - want).abs() <= 1e-10 * want.abs().max(1.0),
                    "seed {seed}: {got} vs {want} ({:?} after {} iterations)",
                    fit.termination,
                    fit.iterations
                );
            }
            let cost = 0.5 * (&problem.a * &expected - &problem.b).norm_squared();
            assert!((fit.cost - cost).abs() <= 1e-12 * cost);
        }
    }
}

/// Rosenbrock's function as residuals (10 (y − x²), 1 − x), with its analytic Jacobian.
struct Rosenbrock;

impl LeastSquares for Rosenbrock {
    fn parameters(&self) -> usize {
        2
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        let (x, y) = (p[0], p[1]);
        let r = DVector::from_vec(vec![10.0 * (y - x * x), 1.0 - x]);
        let j = DMatrix::from_row_slice(2, 2, &[-20.0 * x, 10.0, -1.0, 0.0]);
        Ok(Evaluation::new(r, jacobian.then_some(j)))
    }
}

#[test]
fn rosenbrock_converges_to_one_one() {
    for start in [[-1.2, 1.0], [0.0, 0.0], [5.0, -3.0], [-3.0, 10.0]] {
        let fit = LevenbergMarquardt::new()
            .max_iterations(500)
            .minimize(&mut Rosenbrock, &start)
            .unwrap();
        assert!(fit.converged, "from {start:?}: {:?}", fit.termination);
        assert!(
            (fit.parameters[0] - 1.0).abs() < 1e-9 && (fit.parameters[1] - 1.0).abs() < 1e-9,
            "from {start:?}: {:?}",
            fit.parameters
        );
        assert!(fit.cost < 1e-20);
    }
}

#[test]
fn finite_differences_match_the_analytic_jacobian() {
    let mut fd = FiniteDifferences::new(2, |p: &[f64]| {
        Ok(DVector::from_vec(vec![
            10.0 * (p[1] - p[0] * p[0]),
            1.0 - p[0],
        ]))
    });
    for p in [[-1.2, 1.0], [0.3, 0.0], [2.0, -7.0]] {
        let numeric = fd.evaluate(&p, true).unwrap().jacobian.unwrap();
        let exact = Rosenbrock.evaluate(&p, true).unwrap().jacobian.unwrap();
        assert!((numeric - exact).amax() < 1e-8);
    }
    let fit = LevenbergMarquardt::new()
        .max_iterations(500)
        .minimize(&mut fd, &[-1.2, 1.0])
        .unwrap();
    assert!(
        (fit.parameters[0] - 1.0).abs() < 1e-7,
        "{:?}",
        fit.parameters
    );
}

/// y = a e^(−b t) on t = 0, 0.05, …, 9.95, weighted residuals (model − y) / σ.
struct Decay {
    t: Vec<f64>,
    y: Vec<f64>,
    sigma: f64,
}

impl Decay {
    fn new(a: f64, b: f64, sigma: f64, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let t: Vec<f64> = (0..200).map(|k| 0.05 * k as f64).collect();
        let y = t
            .iter()
            .map(|t| a * (-b * t).exp() + sigma * rng.sample::<f64, _>(rand_distr::StandardNormal))
            .collect();
        Self { t, y, sigma }
    }
}

impl LeastSquares for Decay {
    fn parameters(&self) -> usize {
        2
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        let n = self.t.len();
        let e: Vec<f64> = self.t.iter().map(|t| (-p[1] * t).exp()).collect();
        let r = DVector::from_fn(n, |k, _| (p[0] * e[k] - self.y[k]) / self.sigma);
        let j = jacobian.then(|| {
            DMatrix::from_fn(n, 2, |k, i| match i {
                0 => e[k] / self.sigma,
                _ => -p[0] * self.t[k] * e[k] / self.sigma,
            })
        });
        Ok(Evaluation::new(r, j))
    }
}

#[test]
fn an_upper_bound_active_at_the_optimum() {
    // The true b = 0.7 lies above the bound b ≤ 0.5, so the optimum has b = 0.5 and a the
    // 1-D least-squares value for that b: a* = Σ y_k e_k / Σ e_k², e_k = e^(−0.5 t_k).
    let mut problem = Decay::new(2.0, 0.7, 0.02, 11);
    let fit = LevenbergMarquardt::new()
        .lower_bounds(vec![0.0, 0.0])
        .upper_bounds(vec![f64::INFINITY, 0.5])
        .minimize(&mut problem, &[1.0, 0.1])
        .unwrap();
    assert!(fit.converged, "{:?}", fit.termination);
    assert_eq!(fit.parameters[1], 0.5);
    assert_eq!(fit.at_bound, [false, true]);
    let e: Vec<f64> = problem.t.iter().map(|t| (-0.5 * t).exp()).collect();
    let a_star = e.iter().zip(&problem.y).map(|(e, y)| e * y).sum::<f64>()
        / e.iter().map(|e| e * e).sum::<f64>();
    assert!(
        (fit.parameters[0] - a_star).abs() < 1e-9 * a_star,
        "{} vs {a_star}",
        fit.parameters[0]
    );
    // KKT: the cost would fall if b could grow.
    let g = fit.jacobian.tr_mul(&fit.residuals);
    assert!(g[1] < 0.0 && g[0].abs() < 1e-6 * g[1].abs());
}

#[test]
fn a_start_outside_the_bounds_is_projected() {
    let mut problem = linear_problem(5, 30, 2);
    let fit = LevenbergMarquardt::new()
        .lower_bounds(vec![-0.1, -0.1])
        .upper_bounds(vec![0.1, 0.1])
        .minimize(&mut problem, &[10.0, -10.0])
        .unwrap();
    assert!(fit.parameters.iter().all(|p| (-0.1..=0.1).contains(p)));
    assert!(fit.converged);
}

/// r = 1/p − 1/2 (minimum at p = 2); the evaluation fails for p ≤ 0, like a simulation that
/// diverges for a non-physical parameter. From p = 10 the Gauss–Newton step lands at p ≈ −30.
struct Reciprocal {
    failures: usize,
}

impl LeastSquares for Reciprocal {
    fn parameters(&self) -> usize {
        1
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        if p[0] <= 0.0 {
            self.failures += 1;
            return Err(IdentifyError::evaluation(format!(
                "diverged at p = {}",
                p[0]
            )));
        }
        let r = DVector::from_vec(vec![1.0 / p[0] - 0.5]);
        let j = jacobian.then(|| DMatrix::from_element(1, 1, -1.0 / (p[0] * p[0])));
        Ok(Evaluation::new(r, j))
    }
}

#[test]
fn failing_residuals_are_rejected_steps() {
    let mut problem = Reciprocal { failures: 0 };
    let fit = LevenbergMarquardt::new()
        .minimize(&mut problem, &[10.0])
        .unwrap();
    assert!(fit.converged, "{:?}", fit.termination);
    assert!(
        (fit.parameters[0] - 2.0).abs() < 1e-9,
        "{:?}",
        fit.parameters
    );
    assert!(problem.failures >= 1);
    assert_eq!(fit.failed_evaluations, problem.failures);

    // Failing at the start is an error that says where and why.
    let e = LevenbergMarquardt::new()
        .minimize(&mut problem, &[-1.0])
        .unwrap_err();
    assert!(matches!(e, IdentifyError::StartFailed { .. }));
    assert!(e.to_string().contains("diverged at p = -1"), "{e}");

    // Non-finite residuals count as failures too: r = atan(p − 2.5), whose Gauss–Newton step
    // from 0 lands at p ≈ 8.6, where the residual is NaN.
    let mut nan = FiniteDifferences::new(1, |p: &[f64]| {
        let r = if p[0] > 3.0 {
            f64::NAN
        } else {
            (p[0] - 2.5).atan()
        };
        Ok(DVector::from_vec(vec![r]))
    });
    let fit = LevenbergMarquardt::new()
        .minimize(&mut nan, &[0.0])
        .unwrap();
    assert!(
        (fit.parameters[0] - 2.5).abs() < 1e-9,
        "{:?}",
        fit.parameters
    );
    assert!(fit.failed_evaluations >= 1);

    // Finite residuals whose squares overflow (the cost ½Σr² is inf): a failure too, naming
    // the largest residual. Here r = (1e200 (p − 1), 1e160): at the start p = 0 the cost is
    // ½(1e400 + 1e320), beyond f64, so the start fails.
    let mut huge = FiniteDifferences::new(1, |p: &[f64]| {
        Ok(DVector::from_vec(vec![1e200 * (p[0] - 1.0), 1e160]))
    });
    let e = LevenbergMarquardt::new()
        .minimize(&mut huge, &[0.0])
        .unwrap_err();
    assert!(matches!(e, IdentifyError::StartFailed { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("overflows f64 (the largest, entry 0, is -1e200)"),
        "{e}"
    );
    // Just below the overflow the same problem is fitted (p = 1, where r = (0, 1e150)).
    let mut large = FiniteDifferences::new(1, |p: &[f64]| {
        Ok(DVector::from_vec(vec![1e150 * (p[0] - 1.0), 1e150]))
    });
    let fit = LevenbergMarquardt::new()
        .minimize(&mut large, &[0.0])
        .unwrap();
    assert!(
        (fit.parameters[0] - 1.0).abs() < 1e-9,
        "{:?}",
        fit.parameters
    );
}

/// r = p − 5, evaluable only at p = 1.
struct OnlyAtOne;

impl LeastSquares for OnlyAtOne {
    fn parameters(&self) -> usize {
        1
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        if p[0] != 1.0 {
            return Err(IdentifyError::evaluation("no"));
        }
        let j = DMatrix::from_element(1, 1, 1.0);
        Ok(Evaluation::new(
            DVector::from_element(1, -4.0),
            jacobian.then_some(j),
        ))
    }
}

#[test]
fn residuals_failing_everywhere_but_the_start_stop_unconverged() {
    let fit = LevenbergMarquardt::new()
        .minimize(&mut OnlyAtOne, &[1.0])
        .unwrap();
    assert_eq!(fit.termination, Termination::DampingLimit);
    assert!(!fit.converged);
    assert_eq!(fit.parameters, [1.0]);
    assert!(fit.failed_evaluations > 5);
}

#[test]
fn iteration_limit_and_tolerances() {
    let fit = LevenbergMarquardt::new()
        .max_iterations(2)
        .minimize(&mut Rosenbrock, &[-1.2, 1.0])
        .unwrap();
    assert_eq!(fit.termination, Termination::MaxIterations);
    assert!(!fit.converged);
    assert_eq!(fit.iterations, 2);

    // A zero residual at the start is converged at once.
    let fit = LevenbergMarquardt::new()
        .minimize(&mut Rosenbrock, &[1.0, 1.0])
        .unwrap();
    assert_eq!(
        (fit.termination, fit.iterations),
        (Termination::ZeroResidual, 0)
    );

    // Loose tolerances stop earlier than tight ones.
    let mut problem = Decay::new(2.0, 0.7, 0.02, 3);
    let loose = Tolerances {
        cost: 1e-3,
        step: 1e-3,
        gradient: 1e-3,
    };
    let a = LevenbergMarquardt::new()
        .tolerances(loose)
        .minimize(&mut problem, &[1.0, 0.1])
        .unwrap();
    let b = LevenbergMarquardt::new()
        .minimize(&mut problem, &[1.0, 0.1])
        .unwrap();
    assert!(a.converged && b.converged);
    assert!(
        a.iterations < b.iterations,
        "{} vs {}",
        a.iterations,
        b.iterations
    );
    assert!(b.cost <= a.cost);
}

#[test]
fn multistart_finds_the_global_minimum_and_counts_the_starts_that_reach_it() {
    // r = (p² − 1, 0.3 (p − 1)): the global minimum p = 1 (cost 0), a local one at
    // p = (−1 − √0.82)/2 ≈ −0.9528 (roots of f′ = 2(p − 1)(2p² + 2p + 0.09)/2).
    let mut problem = FiniteDifferences::new(1, |p: &[f64]| {
        Ok(DVector::from_vec(vec![
            p[0] * p[0] - 1.0,
            0.3 * (p[0] - 1.0),
        ]))
    });
    let starts = [vec![-3.0], vec![-0.5], vec![0.5], vec![3.0], vec![10.0]];
    let multi = LevenbergMarquardt::new()
        .minimize_multistart(&mut problem, &starts)
        .unwrap();
    assert!((multi.best.parameters[0] - 1.0).abs() < 1e-9);
    assert_eq!(multi.agreeing, 3);
    assert_eq!(multi.converged, 5);
    assert!([2, 3, 4].contains(&multi.best_start));
    let local = (-1.0 - 0.82f64.sqrt()) / 2.0;
    let first = multi.fits[0].as_ref().unwrap();
    assert!(
        (first.parameters[0] - local).abs() < 1e-7,
        "{:?}",
        first.parameters
    );

    // Starts that fail are kept; only when all fail is it an error.
    let mut reciprocal = Reciprocal { failures: 0 };
    let lm = LevenbergMarquardt::new();
    let multi = lm
        .minimize_multistart(&mut reciprocal, &[vec![-1.0], vec![3.0]])
        .unwrap();
    assert!(multi.fits[0].is_err());
    assert_eq!((multi.best_start, multi.agreeing), (1, 1));
    assert!(matches!(
        lm.minimize_multistart(&mut reciprocal, &[vec![-1.0], vec![-2.0]]),
        Err(IdentifyError::StartFailed { .. })
    ));
    assert_eq!(
        lm.minimize_multistart(&mut reciprocal, &[]),
        Err(IdentifyError::NoStarts)
    );
}

/// A problem that breaks the contract in a chosen way.
struct Broken(u8);

impl LeastSquares for Broken {
    fn parameters(&self) -> usize {
        2
    }
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        let n = if self.0 == 0 && p[0] != 1.0 { 4 } else { 3 };
        let r = DVector::from_element(n, p[0] + p[1] + 1.0);
        let j = match self.0 {
            1 => None,
            2 => Some(DMatrix::from_element(n, 3, 1.0)),
            _ => Some(DMatrix::from_element(n, 2, 1.0)),
        };
        Ok(Evaluation::new(r, j.filter(|_| jacobian)))
    }
}

#[test]
fn contract_violations_and_bad_settings_are_errors() {
    let lm = LevenbergMarquardt::new();
    assert!(matches!(
        lm.minimize(&mut Broken(0), &[1.0, 1.0]),
        Err(IdentifyError::DimensionMismatch {
            what: "residuals",
            expected: 3,
            got: 4
        })
    ));
    assert_eq!(
        lm.minimize(&mut Broken(1), &[1.0, 1.0]),
        Err(IdentifyError::MissingJacobian)
    );
    assert!(matches!(
        lm.minimize(&mut Broken(2), &[1.0, 1.0]),
        Err(IdentifyError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        lm.minimize(&mut Broken(3), &[1.0]),
        Err(IdentifyError::DimensionMismatch {
            what: "p0",
            expected: 2,
            got: 1
        })
    ));
    assert!(matches!(
        lm.minimize(&mut Broken(3), &[f64::NAN, 1.0]),
        Err(IdentifyError::InvalidParameter { name: "p0", .. })
    ));
    let bounded = LevenbergMarquardt::new()
        .lower_bounds(vec![0.0, 2.0])
        .upper_bounds(vec![1.0, 1.0]);
    assert!(matches!(
        bounded.minimize(&mut Broken(3), &[1.0, 1.0]),
        Err(IdentifyError::InfeasibleBounds { index: 1, .. })
    ));
    let short = LevenbergMarquardt::new().lower_bounds(vec![0.0]);
    assert!(matches!(
        short.minimize(&mut Broken(3), &[1.0, 1.0]),
        Err(IdentifyError::DimensionMismatch {
            what: "lower_bounds",
            ..
        })
    ));
    let negative = LevenbergMarquardt::new().tolerances(Tolerances {
        cost: -1.0,
        ..Tolerances::default()
    });
    assert!(matches!(
        negative.minimize(&mut Broken(3), &[1.0, 1.0]),
        Err(IdentifyError::InvalidParameter {
            name: "tolerances.cost",
            ..
        })
    ));
}
