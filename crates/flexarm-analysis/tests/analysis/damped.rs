//! The Kelvin–Voigt-damped exact link: its poles against the closed form of proportional
//! damping, its zeros as roots of the transfer function, no root missed (argument principle),
//! and its frequency response against the m-mode model with stiffness-proportional damping.

use flexarm_analysis::response::{frequency_response, log_grid, modal_transfer};
use flexarm_analysis::{AnalysisError, ExactArm, Output};
use flexarm_dynamics::{Arm, FlexibleArm};
use nalgebra::Complex;

use crate::common::winding;

type C = Complex<f64>;

/// Kelvin–Voigt coefficient of the tests (s): modal damping ratios cω/2 of 1.4 % at the first
/// free-hub mode and 26 % at the fourth.
const KV: f64 = 1e-3;

fn damped() -> ExactArm {
    ExactArm::de_luca_siciliano_1989()
        .unwrap()
        .with_kelvin_voigt(KV)
        .unwrap()
}

#[test]
fn undamped_roots_are_the_axis_scans() {
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let poles = arm.damped_poles(600.0).unwrap();
    let axis = arm.poles(600.0).unwrap();
    assert_eq!(poles.len(), 2 * axis.len());
    for (pair, w) in poles.chunks(2).zip(&axis) {
        assert_eq!(pair[0], C::new(0.0, -w));
        assert_eq!(pair[1], C::new(0.0, *w));
    }
    let zeros = arm.damped_zeros(Output::Point(0.9), 2000.0).unwrap();
    let axis = arm.zeros(Output::Point(0.9), 2000.0).unwrap();
    assert_eq!(
        zeros.len(),
        2 * (axis.imaginary_axis.len() + axis.real_axis.len())
    );
}

/// The poles of the damped link (mapped from the undamped ones by s² + cω²s + ω² = 0) are
/// poles of the damped transfer function: |1/G| collapses at each, relative to a nearby point.
#[test]
fn damped_poles_are_poles_of_the_transfer_function() {
    let arm = damped();
    let undamped = ExactArm::de_luca_siciliano_1989()
        .unwrap()
        .poles(900.0)
        .unwrap();
    let poles = arm.damped_poles(900.0).unwrap();
    assert_eq!(poles.len(), 2 * undamped.len());
    for p in &poles {
        let g0 = arm.transfer(Output::Hub, *p).unwrap().inv().norm();
        let g1 = arm
            .transfer(Output::Hub, p * (1.0 + 1e-3))
            .unwrap()
            .inv()
            .norm();
        assert!(g0 < 1e-8 * g1, "{p}: {g0:e} vs {g1:e}");
        // Underdamped here (cω/2 < 1): |s| = ω, Re s = −cω²/2.
        let w = p.norm();
        assert!((p.re + KV * w * w / 2.0).abs() < 1e-9 * w, "{p}");
    }
}

#[test]
fn damped_zeros_are_roots_and_none_is_missed() {
    let arm = damped();
    for output in [Output::Point(0.9), Output::Tip, Output::Hub] {
        let zeros = arm.damped_zeros(output, 990.0).unwrap();
        let poles = arm.damped_poles(990.0).unwrap();
        for z in &zeros {
            // A root of the numerator: |G| collapses at z relative to a nearby point.
            let g0 = arm.transfer(output, *z).unwrap().norm();
            let g1 = arm.transfer(output, z * (1.0 + 1e-3)).unwrap().norm();
            assert!(g0 < 1e-8 * g1, "{output:?} at {z}: {g0:e} vs {g1:e}");
        }
        // Argument principle on circles between the roots: winding = zeros − poles − 2 (the
        // double rigid-body pole at 0).
        for target in [40.0, 400.0, 900.0] {
            // A circle that passes no root closely: the first of target·(1 + k/100).
            let r = (0..10)
                .map(|k| target * (1.0 + 0.01 * k as f64))
                .find(|r| {
                    !zeros
                        .iter()
                        .chain(&poles)
                        .any(|p| (p.norm() / r - 1.0).abs() < 0.005)
                })
                .expect("a radius between the roots");
            let w = winding(|s| arm.transfer(output, s).unwrap(), r);
            let inside = |v: &[C]| v.iter().filter(|p| p.norm() < r).count() as f64;
            assert!(
                (w - (inside(&zeros) - inside(&poles) - 2.0)).abs() < 1e-6,
                "{output:?}, r = {r}: winding {w}, {} zeros and {} poles inside",
                inside(&zeros),
                inside(&poles)
            );
        }
    }
}

/// The m-mode model with stiffness-proportional damping F = cK (its Kelvin–Voigt equivalent:
/// the velocity block of A is c times the stiffness block, A₂₂ = c A₂₁) converges to the
/// damped exact transfer function.
#[test]
fn damped_frequency_response_matches_the_m_mode_model() {
    let eta = 2.0;
    let exact = damped();
    let mut model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap().with_modes(16))
        .unwrap()
        .linearize(eta)
        .unwrap();
    let n = model.a.nrows() / 2;
    for i in n..2 * n {
        for j in n..2 * n {
            assert_eq!(model.a[(i, j)], 0.0, "the benchmark model is undamped");
            model.a[(i, j)] = KV * model.a[(i, j - n)];
        }
    }
    let omegas = log_grid(1.0, 300.0, 60).unwrap();
    let e = frequency_response(&omegas, |s| exact.transfer(Output::Point(eta), s)).unwrap();
    let m = frequency_response(&omegas, |s| modal_transfer(&model, s)).unwrap();
    for (a, b) in e.iter().zip(&m) {
        assert!(
            (a.magnitude_db - b.magnitude_db).abs() < 2e-3,
            "{a:?} vs {b:?}"
        );
        assert!((a.phase_deg - b.phase_deg).abs() < 0.05, "{a:?} vs {b:?}");
    }
    // The damping bounds the resonance: finite peaks at every pole.
    let undamped = ExactArm::de_luca_siciliano_1989().unwrap();
    let at = C::new(0.0, 89.062029);
    assert!(
        exact.transfer(Output::Point(eta), at).unwrap().norm()
            < 1e-3 * undamped.transfer(Output::Point(eta), at).unwrap().norm()
    );
}

#[test]
fn bad_damping_and_axis_scans_of_a_damped_link_are_errors() {
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    for c in [-1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            arm.with_kelvin_voigt(c),
            Err(AnalysisError::KelvinVoigt { .. })
        ));
    }
    let d = damped();
    assert!(matches!(d.poles(100.0), Err(AnalysisError::Damped { .. })));
    assert!(matches!(
        d.zeros(Output::Tip, 100.0),
        Err(AnalysisError::Damped { .. })
    ));
    assert!(d.damped_zeros(Output::Point(9.0), 100.0).is_err());
    assert!(d.damped_poles(-1.0).is_err());
    // At and beyond 1/c the roots accumulate (at −1/c): refused.
    assert!(matches!(
        d.damped_poles(1000.0),
        Err(AnalysisError::AccumulationPoint { .. })
    ));
}

/// The damped zeros scan the undamped real axis beyond the bound R, to σ = R/√(1 − cR): where
/// that passes the real-axis scan's f64 range L, the error names R and the largest R accepted,
/// the root of R/√(1 − cR) = L, not the internal reach. Just below that R the zeros are
/// computed; the hub output (no real axis) is not limited by it.
#[test]
fn the_damped_real_axis_reach_is_refused_in_terms_of_the_bound() {
    let c = 1e-4;
    let arm = ExactArm::de_luca_siciliano_1989()
        .unwrap()
        .with_kelvin_voigt(c)
        .unwrap();
    let undamped = ExactArm::de_luca_siciliano_1989().unwrap();
    // L from the undamped scan's own refusal at the tip.
    let Err(AnalysisError::ScanRange { limit: real, .. }) = undamped.zeros(Output::Tip, 1e9) else {
        panic!("the undamped tip scan accepts 1e9 rad/s");
    };
    let Err(AnalysisError::ScanRange { value, limit, .. }) =
        arm.damped_zeros(Output::Tip, 0.999_999_9 / c)
    else {
        panic!("accepted");
    };
    assert_eq!(value, 0.999_999_9 / c);
    // The accepted bound reaches exactly L (an independent check of the quadratic's root).
    let reach = limit / (1.0 - c * limit).sqrt();
    assert!(
        (reach / real - 1.0).abs() < 1e-9,
        "{limit}: reach {reach} vs {real}"
    );
    assert!(limit < 1.0 / c);
    assert!(arm.damped_zeros(Output::Tip, 0.999 * limit).is_ok());
    assert!(arm.damped_zeros(Output::Hub, 0.999_999_9 / c).is_ok());
}
