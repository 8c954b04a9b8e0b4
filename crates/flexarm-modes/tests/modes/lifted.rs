//! The roots and shapes lifted to dual numbers against central differences of the f64 code.

use flexarm_modes::{
    ModeShapes, frequency_equation, frequency_equation_beta_derivative, frequency_roots,
};
use num_dual::Dual64;
use proptest::prelude::*;

/// One modal quantity as a function of the payload ratios (M, J).
type Quantity<'a> = dyn Fn(f64, f64) -> f64 + 'a;

/// Richardson-extrapolated central difference of `f` at `x` (error O(h⁴)).
fn derivative(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    let d = |h: f64| (f(x + h) - f(x - h)) / (2.0 * h);
    (4.0 * d(h / 2.0) - d(h)) / 3.0
}

#[test]
fn beta_derivative_of_the_frequency_equation_matches_differences() {
    for &(m, j) in &[(0.0, 0.0), (0.5, 0.0), (0.0, 0.3), (2.0, 0.05), (10.0, 1.0)] {
        for &beta in &[0.3, 1.2, 1.9, 2.5, 4.7, 9.0, 15.0] {
            // The derivative is of F / cosh β: compare with F's derivative divided by cosh β.
            let fd = derivative(|b| frequency_equation(b, m, j), beta, 1e-4) / beta.cosh();
            let ours = frequency_equation_beta_derivative(beta, m, j);
            let scale = 1.0 + m * beta + j * beta.powi(3) + m * j * beta.powi(4);
            assert!(
                (ours - fd).abs() <= 1e-9 * scale,
                "F_beta/cosh at beta = {beta}, M = {m}, J = {j}: {ours} vs {fd}"
            );
        }
    }
}

fn check_ratios(n: usize, m: f64, j: f64) {
    let roots = |m: f64, j: f64| frequency_roots(n, m, j).unwrap();
    let shapes = |m: f64, j: f64| ModeShapes::new(n, m, j).unwrap();
    for (seed_m, seed_j) in [(1.0, 0.0), (0.0, 1.0)] {
        let dual = ModeShapes::lifted(n, Dual64::new(m, seed_m), Dual64::new(j, seed_j)).unwrap();
        let hm = 1e-4 * m.max(1e-4);
        let hj = 1e-4 * j.max(1e-4);
        // Forward from a zero ratio stays in the domain: one-sided Richardson there.
        let along = |t: f64| (m + seed_m * t, j + seed_j * t);
        let h = if seed_m == 1.0 { hm } else { hj };
        let one_sided = (seed_m == 1.0 && m == 0.0) || (seed_j == 1.0 && j == 0.0);
        // Richardson-extrapolated differences (central, or one-sided forward from a zero
        // ratio) at the steps h·10^k, k = 2 … −2; each estimate's error is its distance to both
        // neighbours, and the estimate with the smallest error is returned with that error
        // (curvature spoils large steps and round-off small ones, differently per quantity).
        let fd = |f: &dyn Fn(f64, f64) -> f64| -> (f64, f64) {
            let g = |t: f64| {
                let (a, b) = along(t);
                f(a, b)
            };
            let rich = |h: f64| {
                let d = |h: f64| {
                    if one_sided {
                        (-3.0 * g(0.0) + 4.0 * g(h) - g(2.0 * h)) / (2.0 * h)
                    } else {
                        (g(h) - g(-h)) / (2.0 * h)
                    }
                };
                (4.0 * d(h / 2.0) - d(h)) / 3.0
            };
            let x = if seed_m == 1.0 { m } else { j };
            let d: Vec<f64> = [1e2, 1e1, 1.0, 1e-1, 1e-2]
                .iter()
                .map(|k| k * h)
                .filter(|s| one_sided || *s < 0.4 * x)
                .map(rich)
                .collect();
            d.windows(3)
                .map(|w| (w[1], (w[0] - w[1]).abs().max((w[1] - w[2]).abs())))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap_or((d[0], f64::INFINITY))
        };
        for i in 0..n {
            let b = dual.betas()[i];
            assert_eq!(b.re, roots(m, j)[i], "real part is the f64 root");
            let (want, err) = fd(&|a, c| roots(a, c)[i]);
            assert!(
                (b.eps - want).abs() <= 1e-7 * want.abs() + 1e-9 + 3.0 * err,
                "d beta_{i} at M = {m}, J = {j}, seed ({seed_m}, {seed_j}): {} vs {want}",
                b.eps
            );
            let checks: [(&str, Dual64, &Quantity<'_>); 4] = [
                ("tip value", dual.tip_values()[i], &|a, c| {
                    shapes(a, c).tip_values()[i]
                }),
                ("tip slope", dual.tip_slopes()[i], &|a, c| {
                    shapes(a, c).tip_slopes()[i]
                }),
                ("first moment", dual.first_moments()[i], &|a, c| {
                    shapes(a, c).first_moments()[i]
                }),
                (
                    "curvature integral",
                    dual.curvature_integrals()[i],
                    &|a, c| shapes(a, c).curvature_integrals()[i],
                ),
            ];
            for (what, d, f) in checks {
                let (want, err) = fd(f);
                let value = f(m, j).abs().max(1.0);
                assert!(
                    (d.eps - want).abs() <= 1e-6 * want.abs() + 1e-12 * value / h + 3.0 * err
                        && err <= 1e-4 * want.abs() + 1e-9 * value / h,
                    "d {what}_{i} at M = {m}, J = {j}, seed ({seed_m}, {seed_j}): {} vs {want}",
                    d.eps
                );
            }
        }
    }
}

#[test]
fn lifted_roots_and_shapes_match_differences() {
    check_ratios(4, 0.0, 0.0);
    check_ratios(4, 0.3, 0.0);
    check_ratios(4, 0.17, 0.02);
    check_ratios(3, 5.0, 0.5);
    check_ratios(2, 200.0, 0.0);
}

#[test]
fn a_dual_position_gives_the_slope_of_the_shape() {
    let s = ModeShapes::new(3, 0.4, 0.05).unwrap();
    for shape in s.shapes() {
        let d = shape.map(Dual64::from);
        for xi in [0.0, 0.2, 0.5, 0.93, 1.0] {
            let v = d.eval_at(Dual64::new(xi, 1.0));
            let f = shape.eval(xi).unwrap();
            assert_eq!(v.value.re, f.value);
            for (what, dv, want) in [
                ("slope", v.value.eps, f.slope),
                ("curvature", v.slope.eps, f.curvature),
                ("shear", v.curvature.eps, f.shear),
            ] {
                assert!(
                    (dv - want).abs() <= 1e-12 * want.abs().max(shape.beta().powi(3)),
                    "{what} at xi = {xi}: {dv} vs {want}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn random_payloads(m in 0.0f64..20.0, j in 0.0f64..2.0, n in 1usize..5) {
        check_ratios(n, m, j);
    }
}
