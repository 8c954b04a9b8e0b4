//! The model against the Lagrangian it comes from: Coriolis/centrifugal terms from the
//! Christoffel symbols of B(δ) (dual numbers), and the energy balance dE/dt = uθ̇ − δ̇ᵀFδ̇.

use crate::common::{arm_draw, state};
use flexarm_dynamics::{Arm, FlexibleArm, Plant};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;
use proptest::prelude::*;

/// ∂B/∂q_k at q by forward-mode differentiation of the whole inertia matrix (θ, δ_1..δ_m).
fn inertia_gradient(model: &FlexibleArm<Dual64>, delta: &[f64], k: usize) -> DMatrix<f64> {
    let d: Vec<Dual64> = delta
        .iter()
        .enumerate()
        .map(|(i, &v)| Dual64::new(v, if i + 1 == k { 1.0 } else { 0.0 }))
        .collect();
    // B does not depend on θ (k = 0): the seed then touches nothing.
    model.inertia(&d).map(|x| x.eps)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn coriolis_terms_are_the_christoffel_terms_of_b(draw in arm_draw(6), seed in proptest::collection::vec(-1.0f64..1.0, 4)) {
        // Lagrange: n = Ḃ q̇ − ½ ∂(q̇ᵀBq̇)/∂q, with Ḃ = Σ_k ∂B/∂q_k q̇_k.
        let dual: FlexibleArm<Dual64> = draw.model();
        let model: FlexibleArm<f64> = draw.model();
        let m = model.modes();
        let x = state(m, draw.length, &seed);
        let (delta, qd) = (&x[1..m + 1], DVector::from_column_slice(&x[m + 1..]));
        let grads: Vec<DMatrix<f64>> = (0..=m).map(|k| inertia_gradient(&dual, delta, k)).collect();
        let mut bdot = DMatrix::zeros(m + 1, m + 1);
        for k in 0..=m {
            bdot += &grads[k] * qd[k];
        }
        let mut n = &bdot * &qd;
        for k in 0..=m {
            n[k] -= 0.5 * qd.dot(&(&grads[k] * &qd));
        }
        let n1 = model.n1(x[m + 1], delta, &x[m + 2..]);
        let n2 = model.n2(x[m + 1], delta);
        let scale = n.amax().max(1e-300);
        prop_assert!((n[0] - n1).abs() <= 1e-12 * scale, "n1 {} vs {}", n1, n[0]);
        for i in 0..m {
            prop_assert!((n[i + 1] - n2[i]).abs() <= 1e-12 * scale, "n2[{}] {} vs {}", i, n2[i], n[i + 1]);
        }
    }

    #[test]
    fn energy_rate_equals_power(draw in arm_draw(6), seed in proptest::collection::vec(-1.0f64..1.0, 4), u in -10.0f64..10.0) {
        // dE/dt along ẋ = f(x, u), by a dual-number directional derivative of E.
        let dual: FlexibleArm<Dual64> = draw.model();
        let model: FlexibleArm<f64> = draw.model();
        let x = state(model.modes(), draw.length, &seed);
        let mut dx = vec![0.0; x.len()];
        model.rhs(0.0, &x, u, &mut dx);
        let xd: Vec<Dual64> = x.iter().zip(&dx).map(|(&a, &b)| Dual64::new(a, b)).collect();
        let rate = dual.energy(&xd).eps;
        let power = model.power(&x, u);
        // Scale: the size of the individual terms of dE/dt = q̇ᵀBq̈ + ½q̇ᵀḂq̇ + δ̇ᵀKδ.
        let m = model.modes();
        let b = model.inertia(&x[1..m + 1]).abs();
        let qd = DVector::from_column_slice(&x[m + 1..]).abs();
        let qdd = DVector::from_column_slice(&dx[m + 1..]).abs();
        let scale = qd.dot(&(&b * &qdd))
            + (u * x[m + 1]).abs()
            + (0..m).map(|i| (model.damping()[i] * x[m + 2 + i].powi(2)).abs()).sum::<f64>()
            + (0..m).map(|i| (model.stiffness()[i] * x[1 + i] * x[m + 2 + i]).abs()).sum::<f64>()
            + 1e-300;
        prop_assert!((rate - power).abs() <= 1e-11 * scale, "dE/dt {} vs power {}", rate, power);
    }
}

/// Classical RK4 of the free (u = 0) arm for `steps` steps of `h`, accumulating ∫δ̇ᵀFδ̇ dt by
/// the same Runge–Kutta weights (the dissipated energy).
fn rk4_free(model: &FlexibleArm<f64>, x: &mut [f64], h: f64, steps: usize) -> f64 {
    let n = x.len();
    let m = model.modes();
    let diss = |x: &[f64]| {
        (0..m)
            .map(|i| model.damping()[i] * x[m + 2 + i].powi(2))
            .sum::<f64>()
    };
    let mut dissipated = 0.0;
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    for _ in 0..steps {
        model.rhs(0.0, x, 0.0, &mut k1);
        let d1 = diss(x);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        model.rhs(0.0, &tmp, 0.0, &mut k2);
        let d2 = diss(&tmp);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        model.rhs(0.0, &tmp, 0.0, &mut k3);
        let d3 = diss(&tmp);
        for i in 0..n {
            tmp[i] = x[i] + h * k3[i];
        }
        model.rhs(0.0, &tmp, 0.0, &mut k4);
        let d4 = diss(&tmp);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        dissipated += h / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
    }
    dissipated
}

#[test]
fn energy_is_conserved_along_a_free_undamped_motion() {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let model = FlexibleArm::<f64>::new(&arm).unwrap();
    // Spinning arm with deflection: exercises n₁ and n₂.
    let mut x = vec![0.0, 0.01, -0.002, 3.0, 0.2, 0.5];
    let e0 = model.energy(&x);
    let dissipated = rk4_free(&model, &mut x, 2e-5, 50_000); // 1 s
    assert_eq!(dissipated, 0.0);
    let e1 = model.energy(&x);
    assert!(((e1 - e0) / e0).abs() < 1e-10, "drift {}", (e1 - e0) / e0);
    // And the motion was not trivial.
    assert!(x[0].abs() > 1.0);
}

#[test]
fn damped_energy_loss_equals_dissipation() {
    let arm = Arm::de_luca_siciliano_1989()
        .unwrap()
        .with_modal_damping(0.2)
        .unwrap();
    let model = FlexibleArm::<f64>::new(&arm).unwrap();
    // Released from a deflected shape while spinning slowly: most energy is elastic.
    let mut x = vec![0.0, 0.05, -0.005, 0.0, 0.0, 0.0];
    let e0 = model.energy(&x);
    let dissipated = rk4_free(&model, &mut x, 2e-5, 50_000);
    let e1 = model.energy(&x);
    assert!(
        dissipated > 0.1 * e0,
        "damping dissipated only {dissipated} of {e0}"
    );
    assert!(
        ((e0 - e1) - dissipated).abs() < 1e-9 * e0,
        "ΔE {} vs dissipated {}",
        e0 - e1,
        dissipated
    );
}
