//! The m-mode model's zeros of y(η) against the exact ones: the zero
//! dynamics of the assumed-mode model (the reduced eigenproblem of flexarm-dynamics,
//! M(η) δ̈ = −Kδ with M(η) = B₂₂ − B₁₂Φᵀ(η)/η) converge to the zeros of the exact transfer
//! function; the real pair ±σ that makes every η > 0 non-minimum phase appears in the truncated
//! model only once its modes reach σ.

use flexarm_analysis::{ExactArm, Output};
use flexarm_dynamics::{Arm, FlexibleArm};

/// The m-mode model's zeros of y(η): (smallest positive real one, smallest positive imaginary
/// one) of the zero dynamics' eigenvalues.
fn truncated_zeros(m: usize, eta: f64) -> (Option<f64>, Option<f64>) {
    let arm = Arm::de_luca_siciliano_1989().unwrap().with_modes(m);
    let model = FlexibleArm::<f64>::new(&arm).unwrap();
    let zd = model.zero_dynamics(eta).unwrap();
    let real = zd
        .eigenvalues
        .iter()
        .filter(|z| z.re > 0.0 && z.im.abs() <= 1e-9 * z.re)
        .map(|z| z.re)
        .fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.min(v))));
    let imag = zd
        .eigenvalues
        .iter()
        // Undamped: the zeros are on the axes; the eigensolver leaves round-off real parts of
        // about 1e-16 × the largest eigenvalue (graded: ~1e-8 relative at the lowest zero for
        // m = 32).
        .filter(|z| z.im > 0.0 && z.re.abs() <= 1e-6 * z.im)
        .map(|z| z.im)
        .fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.min(v))));
    (real, imag)
}

#[test]
fn truncated_zeros_converge_to_the_exact_ones() {
    // Measured (relative errors of the m = 32 model): real zero 1.0e-4 (η = 0.9 ft), 3.8e-7
    // (2 ft), 5.0e-8 (3 ft); lowest imaginary zero 1.8e-10, 3.7e-9, 6.4e-8.
    let exact = ExactArm::de_luca_siciliano_1989().unwrap();
    for eta in [0.9, 2.0, 3.0] {
        let z = exact.zeros(Output::Point(eta), 2e4).unwrap();
        let sigma = z.real_axis[0];
        let omega = z.imaginary_axis[0];
        let mut real_errors = Vec::new();
        let mut imag_errors = Vec::new();
        for m in [2, 4, 8, 16, 32] {
            let (real, imag) = truncated_zeros(m, eta);
            eprintln!(
                "| {eta} | {m} | {} | {sigma:.4} | {} | {omega:.6} |",
                real.map_or("none".to_string(), |r| format!("{r:.4}")),
                imag.map_or("none".to_string(), |r| format!("{r:.6}")),
            );
            real_errors.push(real.map(|r| (r - sigma).abs() / sigma));
            imag_errors.push(imag.map(|w| (w - omega).abs() / omega));
        }
        let real32 = real_errors[4].expect("32 modes have the real zero");
        assert!(real32 < 1e-3, "eta = {eta}: {real_errors:?}");
        let (r16, r8) = (real_errors[3].unwrap(), real_errors[2].unwrap());
        assert!(
            real32 < r16 && r16 < r8,
            "eta = {eta}: not converging: {real_errors:?}"
        );
        for e in &imag_errors[3..] {
            assert!(e.unwrap() < 1e-6, "eta = {eta}: {imag_errors:?}");
        }
    }
}

#[test]
fn truncation_hides_the_non_minimum_phase_zero_at_the_papers_eta() {
    // The exact y(0.9 ft) has a real zero pair ±1819.67 1/s (non-minimum phase), but the 2- and
    // 4-mode models have none (their highest modes, 89 and 513 rad/s, lie far below it): they
    // look minimum phase, as the paper's η* = 0.934 ft > 0.9 ft says of a 4-mode model. From
    // 8 modes (ω_8 ≈ 2500 rad/s) on the model has it.
    let exact = ExactArm::de_luca_siciliano_1989().unwrap();
    let z = exact.zeros(Output::Point(0.9), 2e4).unwrap();
    assert!((z.real_axis[0] - 1819.668352).abs() < 1e-3);
    assert_eq!(truncated_zeros(2, 0.9).0, None);
    assert_eq!(truncated_zeros(4, 0.9).0, None);
    assert!(truncated_zeros(8, 0.9).0.is_some());
    // And for every η the exact model has one: the smallest shrinks like 1/η², so the tip is
    // the least non-minimum-phase point and no η > 0 is minimum phase.
    // (4e6 rad/s: within the real-axis scan's f64 range at the tip, about 4.4e6 rad/s.)
    for eta in [0.05, 0.3, 0.9, 1.885, 3.0, 4.0] {
        let z = exact.zeros(Output::Point(eta), 4e6).unwrap();
        assert!(!z.real_axis.is_empty(), "eta = {eta}: no real zero");
    }
}

#[test]
fn frequency_responses_of_the_m_mode_and_exact_models_agree() {
    use flexarm_analysis::response::{frequency_response, log_grid, modal_transfer};
    let exact = ExactArm::de_luca_siciliano_1989().unwrap();
    let eta = 2.0;
    let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap().with_modes(16))
        .unwrap()
        .linearize(eta)
        .unwrap();
    // Between and away from the poles (14.4, 89.1, 256.6 rad/s) and zeros (24.9 rad/s ...).
    let omegas = log_grid(1.0, 60.0, 50).unwrap();
    let e = frequency_response(&omegas, |s| exact.transfer(Output::Point(eta), s)).unwrap();
    let m = frequency_response(&omegas, |s| modal_transfer(&model, s)).unwrap();
    for (a, b) in e.iter().zip(&m) {
        if [14.400334, 24.919264]
            .iter()
            .any(|w| (a.omega / w - 1.0).abs() < 0.05)
        {
            continue;
        }
        assert!(
            (a.magnitude_db - b.magnitude_db).abs() < 1e-4,
            "{a:?} vs {b:?}"
        );
        assert!(
            ((a.phase_deg - b.phase_deg) / 360.0).fract().abs() < 1e-6,
            "{a:?} vs {b:?}"
        );
    }
    // The rigid-body limit: −40 dB/decade and −180° at low frequency (0.01 to 0.1 rad/s, far
    // below the first pole at 14.4 rad/s).
    let low = frequency_response(&[0.01, 0.1], |s| exact.transfer(Output::Point(eta), s)).unwrap();
    assert!((low[0].phase_deg.abs() - 180.0).abs() < 1e-6);
    let slope = low[1].magnitude_db - low[0].magnitude_db;
    assert!((slope + 40.0).abs() < 1e-3, "{slope}");
}

#[test]
fn phase_is_unwrapped_continuously() {
    use flexarm_analysis::response::{frequency_response, log_grid};
    use nalgebra::Complex;
    // A damped triple pole 1/(s² + 0.6 s + 1)³: the phase falls smoothly from 0 to −540°,
    // through the ±180° wrap of the principal value.
    let omegas = log_grid(1e-2, 1e2, 400).unwrap();
    let r = frequency_response(&omegas, |s| {
        Ok(Complex::new(1.0, 0.0) / (s * s + s * 0.6 + 1.0).powi(3))
    })
    .unwrap();
    assert!((r[0].phase_deg + 1.0314).abs() < 1e-3, "{:?}", r[0]); // −3 atan(0.006/0.9999)
    // −540° + 3 atan(60/9999) at ω = 100.
    assert!(
        (r.last().unwrap().phase_deg + 538.9686).abs() < 1e-3,
        "{:?}",
        r.last()
    );
    for w in r.windows(2) {
        assert!(w[1].phase_deg <= w[0].phase_deg + 1e-9);
        assert!(w[0].phase_deg - w[1].phase_deg < 30.0);
    }
    assert!(log_grid(0.0, 1.0, 10).is_err() && log_grid(2.0, 1.0, 10).is_err());
}

#[test]
fn pencil_and_zero_dynamics_zeros_against_the_exact_ones() {
    // Two ways to the m-mode model's zeros of y(η): the Rosenbrock pencil [A B; C 0] (faer's
    // QZ, `LinearModel::transmission_zeros`) and the reduced zero-dynamics eigenproblem
    // (`FlexibleArm::zero_dynamics`). The lowest pairs must agree with each other and with the
    // exact zeros; for many modes the pencil's high zeros lose accuracy first (a known
    // weakness of the pencil), so only the zeros below 500 rad/s are compared.
    let exact = ExactArm::de_luca_siciliano_1989().unwrap();
    let eta = 2.0;
    let z = exact.zeros(Output::Point(eta), 500.0).unwrap();
    let mut exact_low: Vec<f64> = z.imaginary_axis.clone();
    exact_low.extend(z.real_axis.iter().copied());
    exact_low.sort_by(f64::total_cmp);
    for m in [8, 12, 16] {
        let arm = Arm::de_luca_siciliano_1989().unwrap().with_modes(m);
        let model = FlexibleArm::<f64>::new(&arm).unwrap();
        let pencil = model.linearize(eta).unwrap().transmission_zeros().unwrap();
        let reduced = model.zero_dynamics(eta).unwrap().eigenvalues;
        let low = |v: &[nalgebra::Complex<f64>]| {
            let mut w: Vec<f64> = v
                .iter()
                // One of each ± pair: the upper imaginary axis and the positive real axis
                // (round-off moves the undamped zeros off the axes by ~1e-8 relative).
                .filter(|z| {
                    let tol = 1e-6 * z.norm();
                    z.norm() < 500.0 && (z.im > tol || (z.im.abs() <= tol && z.re > tol))
                })
                .map(|z| z.norm())
                .collect();
            w.sort_by(f64::total_cmp);
            w
        };
        let (p, r) = (low(&pencil), low(&reduced));
        assert_eq!(
            p.len(),
            exact_low.len(),
            "m = {m}: pencil {p:?} vs exact {exact_low:?}"
        );
        assert_eq!(
            r.len(),
            exact_low.len(),
            "m = {m}: reduced {r:?} vs exact {exact_low:?}"
        );
        for ((a, b), e) in p.iter().zip(&r).zip(&exact_low) {
            assert!(
                (a - b).abs() < 1e-6 * e,
                "m = {m}: pencil {a} vs reduced {b}"
            );
            // Truncation error of the m-mode model (measured ≤ 7e-4 relative at m = 8).
            assert!((b - e).abs() < 2e-3 * e, "m = {m}: {b} vs exact {e}");
        }
    }
}
