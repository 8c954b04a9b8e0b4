//! The Riccati solvers against SciPy's generalized-Schur solutions (fixtures from
//! scripts/riccati_fixtures.py), a brute-force iteration of the Riccati difference equation,
//! closed forms and their own equations.

use flexarm_estimate::{EstimateError, solve_care, solve_dare};
use nalgebra::{DMatrix, dmatrix};

fn matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let g = (r + b.transpose() * x * b)
        .lu()
        .solve(&(b.transpose() * x * a))
        .unwrap();
    (a.transpose() * x * a - x - a.transpose() * x * b * g + q).norm() / x.norm()
}

#[test]
fn solutions_agree_with_scipy_and_satisfy_their_equations() {
    let text = include_str!("fixtures/riccati.json");
    let fixtures: serde_json::Value = serde_json::from_str(text).unwrap();
    let cases = fixtures["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 5);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let [a, b, q, r, x_ref] = ["a", "b", "q", "r", "x"].map(|k| matrix(&case[k]));
        let (x, residual) = if case["kind"] == "dare" {
            let s = solve_dare(&a, &b, &q, &r).unwrap_or_else(|e| panic!("{name}: {e}"));
            // The reported residual is the residual (recomputed here independently).
            let again = dare_residual(&a, &b, &q, &r, &s.x);
            assert!((s.residual - again).abs() <= 1e-3 * again + 1e-16, "{name}");
            (s.x, again)
        } else {
            let s = solve_care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("{name}: {e}"));
            let g = r.clone().lu().solve(&(b.transpose() * &s.x)).unwrap();
            let res = (a.transpose() * &s.x + &s.x * &a - &s.x * &b * g + &q).norm() / s.x.norm();
            (s.x, res)
        };
        assert!(residual < 1e-10, "{name}: residual {residual:e}");
        let diff = (&x - &x_ref).norm() / x_ref.norm();
        // SciPy's own residuals reach 7.6e-12 on the ill-conditioned filter case (cond 4e5).
        assert!(diff < 1e-8, "{name}: {diff:e} from SciPy");
        assert!(
            (&x - x.transpose()).norm() <= 1e-14 * x.norm(),
            "{name}: not symmetric"
        );
    }
}

#[test]
fn the_difference_equation_iterated_by_brute_force_reaches_the_same_solution() {
    // A lightly damped oscillator and an integrator sampled at 10 ms, one input.
    let (w, z, ts) = (20.0_f64, 0.01_f64, 0.01_f64);
    let ac = dmatrix![0.0, 0.0, 1.0, 0.0; 0.0, 0.0, 0.0, 1.0; 0.0, 0.0, 0.0, 0.0; 0.0, -w * w, 0.0, -2.0 * z * w];
    let bc = dmatrix![0.0; 0.0; 1.0; -0.6];
    let mut aug = DMatrix::zeros(5, 5);
    aug.view_mut((0, 0), (4, 4)).copy_from(&ac);
    aug.view_mut((0, 4), (4, 1)).copy_from(&bc);
    let e = (aug * ts).exp();
    let a = e.view((0, 0), (4, 4)).into_owned();
    let b = e.view((0, 4), (4, 1)).into_owned();
    let q = DMatrix::from_diagonal(&nalgebra::dvector![100.0, 10.0, 1.0, 0.1]);
    let r = dmatrix![0.5];
    let s = solve_dare(&a, &b, &q, &r).unwrap();
    // X_{k+1} = AᵀX_kA − AᵀX_kB(R + BᵀX_kB)⁻¹BᵀX_kA + Q from X_0 = 0: linear convergence at
    // the closed loop's rate, so many steps.
    let mut x = DMatrix::<f64>::zeros(4, 4);
    for _ in 0..200_000 {
        let g = (&r + b.transpose() * &x * &b)
            .lu()
            .solve(&(b.transpose() * &x * &a))
            .unwrap();
        let next = a.transpose() * &x * &a - a.transpose() * &x * &b * g + &q;
        x = (&next + next.transpose()) * 0.5;
    }
    let diff = (&x - &s.x).norm() / s.x.norm();
    assert!(diff < 1e-9, "{diff:e}");
    // And the gain stabilizes.
    let closed = &a - &b * &s.k;
    assert!(closed.complex_eigenvalues().iter().all(|l| l.norm() < 1.0));
    assert!(s.iterations < 40, "{}", s.iterations);
}

#[test]
fn scalar_equations_match_their_closed_forms() {
    // x = a²x − a²b²x²/(r + b²x) + q ⇔ b²x² + (r(1 − a²) − qb²)x − qr = 0.
    for (a, b, q, r) in [
        (1.5_f64, 1.0_f64, 1.0_f64, 1.0_f64),
        (0.5, 2.0, 3.0, 0.1),
        (1.0, 0.1, 1e-4, 1.0),
    ] {
        let (aa, bb, cc) = (b * b, r * (1.0 - a * a) - q * b * b, -q * r);
        let x = (-bb + (bb * bb - 4.0 * aa * cc).sqrt()) / (2.0 * aa);
        let s = solve_dare(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r]).unwrap();
        assert!(
            (s.x[(0, 0)] - x).abs() <= 1e-12 * x,
            "{a} {b} {q} {r}: {} vs {x}",
            s.x[(0, 0)]
        );
        // Continuous: 2ax − b²x²/r + q = 0 ⇒ x = r(a + √(a² + b²q/r))/b².
        let xc = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        let c = solve_care(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r]).unwrap();
        assert!(
            (c.x[(0, 0)] - xc).abs() <= 1e-12 * xc,
            "{} vs {xc}",
            c.x[(0, 0)]
        );
    }
}

#[test]
fn equations_without_a_stabilizing_solution_and_bad_inputs_are_refused() {
    // An unstable mode the input does not reach.
    let e = solve_dare(
        &dmatrix![2.0, 0.0; 0.0, 0.5],
        &dmatrix![0.0; 1.0],
        &DMatrix::identity(2, 2),
        &dmatrix![1.0],
    );
    assert!(
        matches!(e, Err(EstimateError::NoStabilizingSolution { .. })),
        "{e:?}"
    );
    let e = solve_care(
        &dmatrix![1.0, 0.0; 0.0, -1.0],
        &dmatrix![0.0; 1.0],
        &DMatrix::identity(2, 2),
        &dmatrix![1.0],
    );
    assert!(
        matches!(e, Err(EstimateError::NoStabilizingSolution { .. })),
        "{e:?}"
    );
    let e = solve_dare(
        &dmatrix![1.0],
        &dmatrix![1.0, 1.0],
        &dmatrix![1.0],
        &dmatrix![1.0],
    )
    .unwrap_err();
    assert!(matches!(e, EstimateError::Shape { what: "r", .. }), "{e}");
    let e = solve_dare(
        &dmatrix![1.0, 0.0; 0.0, 1.0],
        &dmatrix![1.0; 0.0],
        &dmatrix![1.0, 1.0; 0.0, 1.0],
        &dmatrix![1.0],
    )
    .unwrap_err();
    assert!(
        matches!(e, EstimateError::NotSymmetric { what: "q" }),
        "{e}"
    );
    let e = solve_dare(
        &dmatrix![1.0],
        &dmatrix![1.0],
        &dmatrix![1.0],
        &dmatrix![0.0],
    )
    .unwrap_err();
    assert!(
        matches!(e, EstimateError::NotPositiveDefinite { what: "r" }),
        "{e}"
    );
    let e = solve_dare(
        &dmatrix![f64::NAN],
        &dmatrix![1.0],
        &dmatrix![1.0],
        &dmatrix![1.0],
    )
    .unwrap_err();
    assert!(matches!(e, EstimateError::NonFinite { what: "a" }), "{e}");
}

#[test]
fn the_filter_equation_of_a_six_mode_arm_is_solved_to_1e_10() {
    // The Kalman filter's equation for the paper's arm with six modes, read by an encoder and
    // a strain gauge 1.0 ft from the hub (a 14-state model whose fastest mode is 25 times the
    // first): the doubling alone left a relative residual of 9.5e-9 here; its Newton
    // refinement must reach 1e-10, and the Riccati difference equation iterated by brute
    // force from Q must reach about the same P, with a larger residual.
    use flexarm_dynamics::{Arm, FlexibleArm};
    use flexarm_estimate::{Kalman, Measurement, SampledModel};
    let arm =
        FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap().with_modes(6)).unwrap();
    let sensors = [
        Measurement::encoder(Some(4096)),
        Measurement::strain(1.0).noise_std(1e-4),
    ];
    let kf = Kalman::new(SampledModel::new(&arm, &sensors, 1e-3).unwrap(), 0.1).unwrap();
    let m = kf.model();
    let (phi, c) = (&m.phi, &m.c);
    let (q, r) = (kf.process_covariance(), kf.measurement_covariance());
    let p = kf.prior_covariance();
    let residual = dare_residual(&phi.transpose(), &c.transpose(), q, r, p);
    assert!(residual < 1e-10, "residual {residual:e}");
    // P_{k+1} = Φ P_k Φᵀ − Φ P_k Cᵀ (C P_k Cᵀ + R)⁻¹ C P_k Φᵀ + Q.
    let mut x = q.clone();
    for _ in 0..40_000 {
        let s = c * &x * c.transpose() + r;
        let g = s.lu().solve(&(c * &x * phi.transpose())).unwrap();
        let next = phi * &x * phi.transpose() - phi * &x * c.transpose() * g + q;
        x = (&next + next.transpose()) * 0.5;
    }
    // The iteration's fixed point is only as good as its rounding lets it be: its residual
    // (5e-9) is above the solver's, and it differs from the solver's P in the entries of the
    // sixth mode, which the readings barely see (1.2 % of δ₆'s variance, 1.8e-4 of ‖P‖). SciPy's
    // solve_discrete_are on the same matrices agrees with the solver to 1.4e-11.
    let diff = (&x - p).norm() / p.norm();
    let brute = dare_residual(&phi.transpose(), &c.transpose(), q, r, &x);
    assert!(diff < 1e-3, "{diff:e} from the difference equation");
    assert!(brute > residual, "{brute:e} <= {residual:e}");
}
