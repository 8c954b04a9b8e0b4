//! Link-point output, Γ(η), Fig. 14 and the zero dynamics against the linearized model's
//! transmission zeros.

use crate::common::{arm_draw, state};
use flexarm_dynamics::modes::ModeBasis;
use flexarm_dynamics::{Arm, DynamicsError, FlexibleArm, Stability};
use nalgebra::Complex;
use proptest::prelude::*;

fn benchmark() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

#[test]
fn gamma_tends_to_one_at_the_joint() {
    let model = benchmark();
    assert_eq!(model.gamma(0.0).unwrap(), 1.0);
    // Γ(η) = 1 − Σ φ_i(η/L) g_i/η ≈ 1 − η Σ φ_i''(0) g_i/(2L²) near the clamp.
    let slope: f64 = model
        .shapes()
        .shapes()
        .iter()
        .zip(model.b22_inv_b12().iter())
        .map(|(s, g)| s.root().curvature * g)
        .sum::<f64>()
        / (2.0 * 16.0);
    for eta in [1e-12, 1e-9, 1e-6, 1e-4] {
        let g = model.gamma(eta).unwrap();
        assert!(
            (g - (1.0 - slope * eta)).abs() < 1e-3 * slope * eta + 1e-15,
            "eta {eta}: {g}"
        );
    }
    // The small-η series and the direct quotient agree where they meet (β ξ = 0.05).
    let b2 = model.shapes().betas()[1];
    let eta = 0.05 / b2 * 4.0;
    // A jump between the two forms would make the step across the switch differ from the
    // equal step just beyond it.
    let g = |f: f64| model.gamma(eta * f).unwrap();
    let across = g(1.0 + 1e-9) - g(1.0 - 1e-9);
    let beyond = g(1.0 + 3e-9) - g(1.0 + 1e-9);
    assert!(
        (across - beyond).abs() < 1e-14,
        "across {across}, beyond {beyond}"
    );
}

#[test]
fn output_is_theta_plus_deflection_over_eta() {
    let model = benchmark();
    let x = [0.4, 0.02, -0.003, 1.0, 0.1, -0.2];
    for eta in [0.5, 0.9, 2.0, 4.0] {
        let p = model.link_point(eta).unwrap();
        let w = model.shapes().deflection(eta / 4.0, &x[1..3]).unwrap();
        assert!((model.output(&p, &x) - (0.4 + w.value / eta)).abs() < 1e-15);
        let wd = model.shapes().deflection(eta / 4.0, &x[4..6]).unwrap();
        assert!((model.output_rate(&p, &x) - (1.0 + wd.value / eta)).abs() < 1e-14);
    }
    let p0 = model.link_point(0.0).unwrap();
    assert_eq!(model.output(&p0, &x), 0.4);
    // Tip position: p = R(θ)[L, w_e].
    let (px, py) = model.tip_position(&x);
    let we = model.shapes().deflection(1.0, &x[1..3]).unwrap().value;
    assert!((px - (4.0 * 0.4f64.cos() - we * 0.4f64.sin())).abs() < 1e-15);
    assert!((py - (4.0 * 0.4f64.sin() + we * 0.4f64.cos())).abs() < 1e-15);
}

#[test]
fn fig14_acceleration_changes_sign_exactly_at_the_zeros_of_gamma() {
    let model = benchmark();
    let zeros = model.gamma_zeros().unwrap();
    assert_eq!(zeros.len(), 2, "{zeros:?}");
    let u = 1.0;
    let etas: Vec<f64> = (1..=4000).map(|i| 4.0 * i as f64 / 4000.0).collect();
    let acc = model.angular_acceleration_distribution(u, &etas).unwrap();
    let d11 = model.d11(&[0.0, 0.0]);
    for (eta, a) in etas.iter().zip(&acc) {
        // Independent path (forward dynamics) against u·d11·Γ(η).
        let g = model.gamma(*eta).unwrap();
        assert!((a - u * d11 * g).abs() < 1e-12 * d11, "eta {eta}");
    }
    // Sign changes of the distribution sit within one grid step of each zero of Γ.
    let changes: Vec<f64> = etas
        .windows(2)
        .zip(acc.windows(2))
        .filter(|(_, a)| a[0].signum() != a[1].signum())
        .map(|(e, _)| e[0])
        .collect();
    assert_eq!(changes.len(), zeros.len());
    for (c, z) in changes.iter().zip(&zeros) {
        assert!(
            *z >= *c && *z <= c + 1e-3,
            "sign change at {c}, zero at {z}"
        );
    }
    // Just inside and outside each zero, Γ has opposite signs.
    for z in &zeros {
        assert!(model.gamma(z - 1e-9).unwrap() * model.gamma(z + 1e-9).unwrap() < 0.0);
    }
}

/// Matches each zero-dynamics eigenvalue with a transmission zero.
/// `a_norm` is ‖A‖ of the linearization: both eigenproblems are badly scaled for very stiff,
/// light arms (‖A‖ ≫ |λ|²), where agreement is limited to about 1e-5 relative; ε‖A‖ bounds
/// the pencil's backward error.
fn assert_same_set(a: &[Complex<f64>], b: &[Complex<f64>], a_norm: f64, ctx: &str) {
    assert_eq!(a.len(), b.len(), "{ctx}: {a:?} vs {b:?}");
    let scale = a.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let tol = 1e-5 * scale + (f64::EPSILON * a_norm).sqrt();
    for z in a {
        let best = b
            .iter()
            .map(|w| (z - w).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < tol,
            "{ctx}: {z} has no partner in {b:?} (tolerance {tol:e})"
        );
    }
}

fn check_phase_change(model: &FlexibleArm<f64>, ctx: &str) {
    let l = model.arm().beam().length();
    let Some(eta_star) = model.eta_star().unwrap() else {
        // No zero of Γ: every point is minimum phase.
        for k in 1..=8 {
            let z = model
                .linearize(l * k as f64 / 8.0)
                .unwrap()
                .transmission_zeros()
                .unwrap();
            assert!(
                Stability::of(&z).is_stable(),
                "{ctx}: no Γ zero but RHP zero {z:?}"
            );
        }
        return;
    };
    let next = model.gamma_zeros().unwrap().get(1).copied().unwrap_or(l);
    let below: Vec<f64> = (1..=6).map(|k| eta_star * k as f64 / 7.0).collect();
    for eta in below {
        let zd = model.zero_dynamics(eta).unwrap();
        let lin = model.linearize(eta).unwrap();
        let tz = lin.transmission_zeros().unwrap();
        assert_same_set(
            &zd.eigenvalues,
            &tz,
            lin.a.norm(),
            &format!("{ctx} eta {eta}"),
        );
        assert!(
            Stability::of(&tz).is_stable(),
            "{ctx}: RHP zero below eta* at {eta}: {tz:?}"
        );
        assert!(zd.stability.is_stable());
    }
    let beyond = eta_star + 0.5 * (next - eta_star);
    let zd = model.zero_dynamics(beyond).unwrap();
    let lin = model.linearize(beyond).unwrap();
    let tz = lin.transmission_zeros().unwrap();
    assert_same_set(
        &zd.eigenvalues,
        &tz,
        lin.a.norm(),
        &format!("{ctx} eta {beyond}"),
    );
    assert_eq!(
        Stability::of(&tz),
        Stability::Unstable,
        "{ctx}: minimum phase beyond eta* at {beyond}: {tz:?}"
    );
    assert_eq!(zd.stability, Stability::Unstable);
}

#[test]
fn benchmark_arm_is_minimum_phase_exactly_below_eta_star() {
    let model = benchmark();
    let zeros = model.gamma_zeros().unwrap();
    // docs/ARCHITECTURE.md, §Benchmark arm: the first zero lies near 1.9 ft (the paper's 0.934 ft
    // is not reproduced) and the second near 3.64 ft (paper: 3.650 ft).
    assert!((zeros[0] - 1.9).abs() < 0.05, "{zeros:?}");
    assert!((zeros[1] - 3.64).abs() < 0.02, "{zeros:?}");
    check_phase_change(&model, "benchmark");
    // Joint output (η = 0): undamped zero dynamics on the imaginary axis, at the
    // clamped-arm frequencies √(k_i/b_ii).
    let zd = model.zero_dynamics(0.0).unwrap();
    assert_eq!(zd.stability, Stability::MarginallyStable);
    let w1 = (model.stiffness()[0] / model.b22()[(0, 0)]).sqrt();
    assert!(
        zd.eigenvalues
            .iter()
            .any(|z| (z.im - w1).abs() < 1e-9 * w1 && z.re.abs() < 1e-9 * w1)
    );
    // With damping the joint zero dynamics become asymptotically stable (§3.2).
    let damped = FlexibleArm::<f64>::new(
        &Arm::de_luca_siciliano_1989()
            .unwrap()
            .with_modal_damping(0.2)
            .unwrap(),
    )
    .unwrap();
    assert_eq!(
        damped.zero_dynamics(0.0).unwrap().stability,
        Stability::AsymptoticallyStable
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]
    #[test]
    fn transmission_zeros_change_phase_at_eta_star(draw in arm_draw(4)) {
        let model: FlexibleArm<f64> = draw.model();
        check_phase_change(&model, &format!("{draw:?}"));
    }
}

#[test]
fn clamped_free_basis_gives_nearby_zeros() {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let free = FlexibleArm::<f64>::new(&arm.with_basis(ModeBasis::ClampedFree)).unwrap();
    let zeros = free.gamma_zeros().unwrap();
    assert_eq!(zeros.len(), 2);
    assert!(
        (zeros[0] - 1.9).abs() < 0.15 && (zeros[1] - 3.64).abs() < 0.1,
        "{zeros:?}"
    );
}

#[test]
fn bad_inputs_are_errors() {
    let model = benchmark();
    assert!(matches!(
        model.link_point(-0.1),
        Err(DynamicsError::PositionOutOfRange { .. })
    ));
    assert!(matches!(
        model.link_point(4.0 + 1e-9),
        Err(DynamicsError::PositionOutOfRange { .. })
    ));
    assert!(matches!(
        model.link_point(f64::NAN),
        Err(DynamicsError::PositionOutOfRange { .. })
    ));
    let z = model.gamma_zeros().unwrap()[0];
    assert!(matches!(
        model.zero_dynamics(z),
        Err(DynamicsError::SingularZeroDynamics { .. })
    ));
    let beam = *Arm::de_luca_siciliano_1989().unwrap().beam();
    match Arm::new(beam, -1.0, 2, ModeBasis::ClampedMass, 0.0) {
        Err(DynamicsError::InvalidParameter { field, value, .. }) => {
            assert_eq!(field, "hub_inertia");
            assert_eq!(value, -1.0);
        }
        other => panic!("{other:?}"),
    }
    assert!(Arm::new(beam, 1.0, 2, ModeBasis::ClampedMass, f64::NAN).is_err());
    let shapes = flexarm_dynamics::modes::ModeShapes::new(3, 0.0, 0.0).unwrap();
    let arm = Arm::new(beam, 1.0, 2, ModeBasis::ClampedMass, 0.0).unwrap();
    assert!(matches!(
        FlexibleArm::<f64>::with_shapes(&arm, shapes),
        Err(DynamicsError::DimensionMismatch {
            what: "shapes",
            expected: 2,
            got: 3
        })
    ));
    let _ = state(2, 4.0, &[0.1]);
}

// A size mismatch in a hot accessor is the caller's bug, not a run-time condition: it panics
// (documented under `# Panics`), with the caller's location.

#[test]
#[should_panic(expected = "`delta` has 1 entries, expected 2")]
fn b11_panics_on_a_short_delta() {
    benchmark().b11(&[0.0]);
}

#[test]
#[should_panic(expected = "`state` has 5 entries, expected 6")]
fn forward_dynamics_panics_on_a_short_state() {
    benchmark().forward_dynamics(&[0.0; 5], 1.0);
}

#[test]
#[should_panic(expected = "`delta_ddot` has 3 entries, expected 2")]
fn forward_dynamics_into_panics_on_a_long_buffer() {
    benchmark().forward_dynamics_into(&[0.0; 6], 1.0, &mut [0.0; 3]);
}

#[test]
#[should_panic(expected = "`delta_dot` has 1 entries, expected 2")]
fn n1_panics_on_a_short_rate() {
    benchmark().n1(1.0, &[0.0; 2], &[0.0]);
}

#[test]
#[should_panic(expected = "`delta` has 3 entries, expected 2")]
fn n2_panics_on_a_long_delta() {
    benchmark().n2(1.0, &[0.0; 3]);
}

#[test]
#[should_panic(expected = "`v` has 1 entries, expected 2")]
fn b22_solve_panics_on_a_short_vector() {
    benchmark().b22_solve(&[1.0]);
}

#[test]
#[should_panic(expected = "`delta` has 0 entries, expected 2")]
fn d11_panics_on_an_empty_delta() {
    benchmark().d11(&[]);
}

#[test]
#[should_panic(expected = "`state` has 4 entries, expected 6")]
fn energy_panics_on_a_short_state() {
    benchmark().energy(&[0.0; 4]);
}

#[test]
#[should_panic(expected = "`link point` has 3 entries, expected 2")]
fn output_panics_on_a_link_point_of_another_model() {
    let three =
        FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap().with_modes(3)).unwrap();
    let p = three.link_point(2.0).unwrap();
    benchmark().output(&p, &[0.0; 6]);
}

#[test]
#[should_panic(expected = "`state` has 7 entries, expected 6")]
fn tip_position_panics_on_a_long_state() {
    benchmark().tip_position(&[0.0; 7]);
}

#[test]
fn a_size_panic_points_at_the_caller() {
    let model = benchmark();
    let caught = std::panic::catch_unwind(|| model.b11(&[0.0]));
    assert!(caught.is_err());
    // `#[track_caller]`: the location is this file, not the library's.
    let hook = std::panic::take_hook();
    let location = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let seen = location.clone();
    std::panic::set_hook(Box::new(move |info| {
        *seen.lock().unwrap() = info
            .location()
            .map_or(String::new(), |l| l.file().to_string());
    }));
    let _ = std::panic::catch_unwind(|| model.inertia(&[0.0; 3]));
    std::panic::set_hook(hook);
    assert!(
        location.lock().unwrap().ends_with("link_point.rs"),
        "{}",
        location.lock().unwrap()
    );
}
