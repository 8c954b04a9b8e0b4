//! Checks of the exact transfer functions against independent computations.

use crate::common::winding;
use flexarm_analysis::{AnalysisError, ExactArm, Output};
use flexarm_modes::{
    Beam, BeamParameters, find_root_bracketed, frequency_equation, frequency_roots,
};
use nalgebra::Complex;

fn benchmark_beam() -> Beam {
    Beam::de_luca_siciliano_1989().unwrap()
}

fn no_payload(beam: &Beam) -> Beam {
    Beam::new(BeamParameters {
        payload_mass: 0.0,
        payload_inertia: 0.0,
        ..beam.parameters()
    })
    .unwrap()
}

#[test]
fn huge_hub_inertia_gives_the_clamped_mass_frequencies() {
    let beam = benchmark_beam();
    let arm = ExactArm::new(beam, 1e12).unwrap();
    let w0 = beam.frequency_scale();
    let betas = frequency_roots(5, beam.mass_ratio(), beam.inertia_ratio()).unwrap();
    let poles = arm.poles(1.01 * betas[4] * betas[4] * w0).unwrap();
    assert_eq!(poles.len(), 5, "{poles:?}");
    for (p, b) in poles.iter().zip(&betas) {
        let w = b * b * w0;
        let rel = (p / w - 1.0).abs();
        println!("clamped: pole {p:.10} vs beta^2 w0 {w:.10}, rel {rel:.2e}");
        assert!(rel < 1e-6, "{p} vs {w}");
    }
}

#[test]
fn zero_hub_inertia_no_payload_gives_pinned_free_frequencies() {
    let beam = no_payload(&benchmark_beam());
    let arm = ExactArm::new(beam, 0.0).unwrap();
    let w0 = beam.frequency_scale();
    let poles = arm.poles(11.0 * 11.0 * w0).unwrap();
    // Independent: roots of tan x − tanh x, i.e. sin x cosh x − cos x sinh x (scaled).
    let f = |x: f64| x.sin() - x.cos() * x.tanh();
    let literature = [3.9266, 7.0686, 10.2102];
    assert_eq!(poles.len(), 3, "{poles:?}");
    for (i, p) in poles.iter().enumerate() {
        let lam = (p / w0).sqrt();
        let guess = literature[i];
        let exact = find_root_bracketed(f, guess - 0.01, guess + 0.01).unwrap();
        println!("pinned-free: lambda {lam:.10}, tan = tanh root {exact:.10}, literature {guess}");
        assert!((lam - exact).abs() < 1e-9 * exact, "{lam} vs {exact}");
        assert!((lam - guess).abs() < 1e-4, "{lam} vs {guess}");
    }
}

#[test]
fn low_frequency_limit_is_the_rigid_body() {
    for arm in [
        ExactArm::de_luca_siciliano_1989().unwrap(),
        ExactArm::new(benchmark_beam(), 0.0).unwrap(),
    ] {
        let jt = arm.total_inertia();
        let w0 = arm.beam().frequency_scale();
        for dir in [
            Complex::new(0.0, 1.0),
            Complex::new(1.0, 0.0),
            Complex::new(0.6, 0.8),
        ] {
            let s = dir * (1e-4 * w0);
            let g = arm.transfer(Output::Hub, s).unwrap();
            let rel = (g * jt * s * s - 1.0).norm();
            println!("low frequency: s = {s}, |G J_tot s^2 - 1| = {rel:.2e}");
            assert!(rel < 1e-6, "{rel}");
        }
    }
}

#[test]
fn series_and_exponential_forms_agree_at_the_switch() {
    // |λ| = 2 is where the evaluation switches forms; just below and just above must agree.
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let w0 = arm.beam().frequency_scale();
    for k in 0..12 {
        let ang = k as f64 * std::f64::consts::PI / 6.0 + 0.1;
        for (lo, hi) in [(2.0 - 1e-9, 2.0 + 1e-9)] {
            // |λ|² = |s|/Ω₀.
            let s_lo = Complex::from_polar(lo * lo * w0, ang);
            let s_hi = Complex::from_polar(hi * hi * w0, ang);
            for out in [Output::Hub, Output::Point(1.3), Output::Tip] {
                let a = arm.transfer(out, s_lo).unwrap();
                let b = arm.transfer(out, s_hi).unwrap();
                let rel = (a - b).norm() / a.norm();
                assert!(rel < 1e-7, "{out:?} at angle {ang}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn clamped_determinant_is_half_the_frequency_equation() {
    // The zeros of G_θ on the imaginary axis are the clamped-mass frequencies: |G_θ| is tiny
    // there compared with nearby.
    let beam = benchmark_beam();
    let arm = ExactArm::new(beam, 1.0).unwrap();
    let w0 = beam.frequency_scale();
    let betas = frequency_roots(4, beam.mass_ratio(), beam.inertia_ratio()).unwrap();
    for b in betas {
        assert!(frequency_equation(b, beam.mass_ratio(), beam.inertia_ratio()).abs() < 1e-6);
        let g0 = arm
            .transfer(Output::Hub, Complex::new(0.0, b * b * w0))
            .unwrap()
            .norm();
        let g1 = arm
            .transfer(Output::Hub, Complex::new(0.0, (b * 1.01).powi(2) * w0))
            .unwrap()
            .norm();
        assert!(g0 < 1e-9 * g1, "beta {b}: {g0} vs {g1}");
    }
    let z = arm.zeros(Output::Hub, 100.0 * w0).unwrap();
    let n = z.imaginary_axis.len();
    let betas = frequency_roots(n, beam.mass_ratio(), beam.inertia_ratio()).unwrap();
    for (w, b) in z.imaginary_axis.iter().zip(betas) {
        assert!((w / (b * b * w0) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn point_output_tends_to_hub_output() {
    // φ(ξ)/ξ = 1 + φ''(0)ξ/2 + O(ξ²), and φ''(0) = −L/(EI G_θ) − ιλ⁴ follows from the hub
    // equation alone: G_y/G_θ − 1 must vanish like that first-order term.
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let beam = *arm.beam();
    let w0 = beam.frequency_scale();
    let (l, ei) = (beam.length(), beam.flexural_rigidity());
    let iota = arm.hub_inertia() / (beam.mass_per_length() * l.powi(3));
    for s in [
        Complex::new(0.0, 3.0 * w0),
        Complex::new(2.0 * w0, 0.0),
        Complex::new(30.0 * w0, 50.0 * w0),
    ] {
        let h = arm.transfer(Output::Hub, s).unwrap();
        let z = -s * s / (w0 * w0);
        let a = -l / (ei * h) - iota * z;
        for eta in [1e-2, 1e-4, 1e-6] {
            let xi = eta / l;
            let y = arm.transfer(Output::Point(eta), s).unwrap();
            let dev = y / h - 1.0;
            let first = a * xi / 2.0;
            let rel = (dev - first).norm() / first.norm();
            println!(
                "eta {eta:e}, s = {s:.3}: |G_y/G_theta - 1| = {:.2e}, rel. diff. from phi''(0) xi/2: {rel:.2e}",
                dev.norm()
            );
            assert!(rel < 50.0 * xi * (1.0 + z.norm().sqrt()), "{rel}");
            // The deviation itself is resolved to its second-order term, also at tiny η.
            assert!(rel < eta, "{rel}");
        }
    }
}

#[test]
fn tip_is_length_times_point_at_length() {
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let l = arm.beam().length();
    let s = Complex::new(1.5, 40.0);
    let t = arm.transfer(Output::Tip, s).unwrap();
    let y = arm.transfer(Output::Point(l), s).unwrap();
    assert!((t - y * l).norm() < 1e-14 * t.norm());
}

/// Number of sign changes of f on a grid of step h over [a, b].
fn sign_changes(f: impl Fn(f64) -> f64, a: f64, b: f64, h: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let n = ((b - a) / h).ceil() as usize;
    let mut x0 = a;
    let mut f0 = f(a);
    for i in 1..=n {
        let x1 = (a + i as f64 * h).min(b);
        let f1 = f(x1);
        if f0 * f1 < 0.0 || f1 == 0.0 {
            out.push(0.5 * (x0 + x1));
        }
        x0 = x1;
        f0 = f1;
    }
    out
}

#[test]
fn zeros_are_roots_and_the_scan_misses_none() {
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let beam = *arm.beam();
    let w0 = beam.frequency_scale();
    let l = beam.length();
    let max = 400.0 * w0; // λ up to 20
    let top = (max / w0).sqrt();
    let fine = flexarm_analysis::SCAN_STEP / 10.0;
    for eta in [0.5, 0.9, 1.885, 3.64, 4.0] {
        let xi = eta / l;
        let z = arm.zeros(Output::Point(eta), max).unwrap();
        let (mut worst_i, mut worst_r) = (0.0f64, 0.0f64);
        // Imaginary axis.
        let fi = |x: f64| arm.zero_function_imaginary(Some(xi), x);
        let dense = sign_changes(fi, 1e-3, top, fine);
        assert_eq!(
            dense.len(),
            z.imaginary_axis.len(),
            "eta {eta}: {dense:?} vs {z:?}"
        );
        for &w in &z.imaginary_axis {
            let lam = (w / w0).sqrt();
            let scale = [-1.0, -0.5, 0.5, 1.0]
                .iter()
                .map(|d| fi(lam + d * flexarm_analysis::SCAN_STEP).abs())
                .fold(0.0, f64::max);
            let r = fi(lam).abs() / scale;
            worst_i = worst_i.max(r);
            assert!(r <= 1e-9, "eta {eta}, omega {w}: residual {r:e}");
            // The transfer function itself is small there.
            let g = arm
                .transfer(Output::Point(eta), Complex::new(0.0, w))
                .unwrap()
                .norm();
            let g1 = arm
                .transfer(Output::Point(eta), Complex::new(0.0, w * 1.02))
                .unwrap()
                .norm();
            assert!(g < 1e-6 * g1, "eta {eta}: |G({w}i)| = {g} vs {g1}");
        }
        // Real axis.
        let fr = |k: f64| arm.zero_function_real(xi, k);
        let dense = sign_changes(fr, 1e-3, top, fine);
        assert_eq!(
            dense.len(),
            z.real_axis.len(),
            "eta {eta}: {dense:?} vs {z:?}"
        );
        for &s in &z.real_axis {
            let k = (s / w0).sqrt();
            let scale = [-1.0, -0.5, 0.5, 1.0]
                .iter()
                .map(|d| fr(k + d * flexarm_analysis::SCAN_STEP).abs())
                .fold(0.0, f64::max);
            let r = fr(k).abs() / scale;
            worst_r = worst_r.max(r);
            assert!(r <= 1e-9, "eta {eta}, sigma {s}: residual {r:e}");
            let g = arm
                .transfer(Output::Point(eta), Complex::new(s, 0.0))
                .unwrap()
                .norm();
            let g1 = arm
                .transfer(Output::Point(eta), Complex::new(s * 1.02, 0.0))
                .unwrap()
                .norm();
            assert!(g < 1e-6 * g1, "eta {eta}: |G({s})| = {g} vs {g1}");
        }
        println!(
            "eta {eta}: {} imaginary-axis, {} real-axis zeros below {max:.1} rad/s, worst residuals {worst_i:.1e}, {worst_r:.1e}",
            z.imaginary_axis.len(),
            z.real_axis.len()
        );
    }
}

#[test]
fn smallest_real_zero_scales_like_one_over_eta_squared() {
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let beam = *arm.beam();
    let c = (beam.flexural_rigidity() / beam.mass_per_length()).sqrt();
    let limit = 2.0 * std::f64::consts::PI.powi(2) * c;
    let mut last = f64::NAN;
    for eta in [4.0, 2.0, 1.0, 0.5, 0.25, 0.125, 0.0625] {
        let bound = 1.5 * limit / (eta * eta);
        let z = arm.zeros(Output::Point(eta), bound).unwrap();
        assert!(
            !z.real_axis.is_empty(),
            "eta {eta}: no real zero below {bound}"
        );
        let s1 = z.real_axis[0];
        last = s1 * eta * eta;
        println!(
            "eta {eta}: smallest real zero {s1:.6} 1/s, sigma eta^2 = {last:.6}, / (2 pi^2 sqrt(EI/rhoA)) = {:.8}",
            last / limit
        );
    }
    assert!((last / limit - 1.0).abs() < 1e-6, "{last} vs {limit}");
}

#[test]
fn errors() {
    let beam = benchmark_beam();
    assert!(matches!(
        ExactArm::new(beam, -1.0),
        Err(AnalysisError::HubInertia { .. })
    ));
    assert!(matches!(
        ExactArm::new(beam, f64::NAN),
        Err(AnalysisError::HubInertia { .. })
    ));
    let arm = ExactArm::new(beam, 1.0).unwrap();
    for eta in [0.0, -1.0, 4.0001, f64::NAN] {
        assert!(matches!(
            arm.transfer(Output::Point(eta), Complex::new(0.0, 1.0)),
            Err(AnalysisError::Point { .. })
        ));
    }
    assert!(matches!(
        arm.poles(f64::INFINITY),
        Err(AnalysisError::FrequencyBound { .. })
    ));
    assert!(matches!(
        arm.transfer(Output::Hub, Complex::new(f64::NAN, 0.0)),
        Err(AnalysisError::NonFiniteS { .. })
    ));
    assert!(matches!(
        ExactArm::from_parameters(
            BeamParameters {
                length: -1.0,
                ..beam.parameters()
            },
            1.0
        ),
        Err(AnalysisError::Beam(_))
    ));
}

/// RK4 shooting for φ'''' = zφ from ξ = 0 with state (φ, φ', φ'', φ'''); independent of both
/// closed forms of the crate.
fn shoot(z: Complex<f64>, init: [Complex<f64>; 4], xi_end: f64, n: usize) -> [Complex<f64>; 4] {
    let f = |y: [Complex<f64>; 4]| [y[1], y[2], y[3], z * y[0]];
    let h = xi_end / n as f64;
    let mut y = init;
    let add = |a: [Complex<f64>; 4], b: [Complex<f64>; 4], c: f64| {
        [
            a[0] + b[0] * c,
            a[1] + b[1] * c,
            a[2] + b[2] * c,
            a[3] + b[3] * c,
        ]
    };
    for _ in 0..n {
        let k1 = f(y);
        let k2 = f(add(y, k1, h / 2.0));
        let k3 = f(add(y, k2, h / 2.0));
        let k4 = f(add(y, k3, h));
        for i in 0..4 {
            y[i] += (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0);
        }
    }
    y
}

#[test]
fn transfer_functions_match_a_shooting_solution() {
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let beam = *arm.beam();
    let w0 = beam.frequency_scale();
    let (l, ei) = (beam.length(), beam.flexural_rigidity());
    let (m, j) = (beam.mass_ratio(), beam.inertia_ratio());
    let iota = arm.hub_inertia() / (beam.mass_per_length() * l.powi(3));
    let one = Complex::new(1.0, 0.0);
    let zero = Complex::new(0.0, 0.0);
    for s in [
        Complex::new(0.0, 0.5 * w0),
        Complex::new(0.0, 7.3 * w0),
        Complex::new(3.0 * w0, 0.0),
        Complex::new(-4.0 * w0, 9.0 * w0),
        Complex::new(10.0 * w0, -20.0 * w0),
    ] {
        let z = -s * s / (w0 * w0);
        // φ = φ_0 + a φ_a + b φ_b; tip residuals R2 = φ'' − Jzφ', R3 = φ''' + Mzφ.
        let tip = |init, xi| shoot(z, init, xi, 4000);
        let res = |y: [Complex<f64>; 4]| (y[2] - z * j * y[1], y[3] + z * m * y[0]);
        let y0 = tip([zero, one, zero, zero], 1.0);
        let ya = tip([zero, zero, one, zero], 1.0);
        let yb = tip([zero, zero, zero, one], 1.0);
        let (r0, ra, rb) = (res(y0), res(ya), res(yb));
        let det = ra.0 * rb.1 - rb.0 * ra.1;
        let a = (-r0.0 * rb.1 + rb.0 * r0.1) / det;
        let b = (-ra.0 * r0.1 + r0.0 * ra.1) / det;
        let g_hub = -(l / ei) / (iota * z + a);
        let h = arm.transfer(Output::Hub, s).unwrap();
        let rel = (h / g_hub - 1.0).norm();
        println!("shooting, s = {s:.3}: hub rel. diff. {rel:.2e}");
        assert!(rel < 1e-8, "hub at {s}: {h} vs {g_hub}");
        for eta in [0.3, 1.885, 4.0] {
            let xi = eta / l;
            let y = tip([zero, one, a, b], xi);
            let g_y = g_hub * y[0] / xi;
            let t = arm.transfer(Output::Point(eta), s).unwrap();
            let rel = (t / g_y - 1.0).norm();
            println!("shooting, s = {s:.3}, eta {eta}: rel. diff. {rel:.2e}");
            assert!(rel < 1e-8, "eta {eta} at {s}: {t} vs {g_y}");
        }
    }
}

#[test]
fn no_zeros_off_the_axes() {
    // Argument principle on |s| = r: winding of G = (zeros − poles) inside. The poles are the
    // double rigid pole at 0 and ±iω_i; if the zeros on the axes found by the scans account
    // for the whole winding number, there are no complex zeros off the axes inside the circle.
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    for r in [100.0, 700.0, 1500.0] {
        let poles = 2 + 2 * arm.poles(r).unwrap().len() as i64;
        for out in [
            Output::Hub,
            Output::Point(0.5),
            Output::Point(0.9),
            Output::Point(1.885),
            Output::Point(3.64),
            Output::Tip,
        ] {
            let z = arm.zeros(out, r).unwrap();
            let axis = 2 * (z.imaginary_axis.len() + z.real_axis.len()) as i64;
            let w = winding(|s| arm.transfer(out, s).unwrap(), r);
            println!("r = {r}: {out:?}: winding {w:.6}, axis zeros {axis}, poles {poles}");
            assert!(
                (w - (axis - poles) as f64).abs() < 1e-6,
                "{out:?} r {r}: {w} vs {axis} - {poles}"
            );
        }
    }
}

#[test]
fn doc_table_values() {
    // The table of the crate docs (src/lib.rs).
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let poles = arm.poles(1000.0).unwrap();
    let doc = [14.400334, 89.062029, 256.561765, 513.223581, 860.879177];
    assert_eq!(poles.len(), 5);
    for (p, d) in poles.iter().zip(doc) {
        assert!((p - d).abs() < 1e-6 * d + 1e-6, "{p} vs {d}");
    }
    let beam = *arm.beam();
    let asym = 2.0
        * std::f64::consts::PI.powi(2)
        * (beam.flexural_rigidity() / beam.mass_per_length()).sqrt();
    let rows = [
        (0.5, 5895.725460, Some(15.197581)),
        (0.9, 1819.668352, Some(16.947854)),
        (1.885, 414.761825, Some(23.730120)),
        (3.64, 78.747279, Some(193.113495)),
        (4.0, 52.206828, None),
    ];
    for (eta, re, im) in rows {
        let z = arm
            .zeros(Output::Point(eta), 3.0 * asym / (eta * eta))
            .unwrap();
        let r = z.real_axis[0];
        assert!((r - re).abs() < 1e-6 * re + 1e-6, "eta {eta}: {r} vs {re}");
        match im {
            Some(im) => {
                let w = z.imaginary_axis[0];
                assert!((w - im).abs() < 1e-6 * im + 1e-6, "eta {eta}: {w} vs {im}");
            }
            None => assert!(z.imaginary_axis.is_empty(), "{z:?}"),
        }
    }
}

#[test]
fn collocated_poles_and_zeros_interlace_up_to_high_modes() {
    // G_θ is collocated: on the imaginary axis its zeros (clamped-mass frequencies) and poles
    // alternate, z_1 < p_1 < z_2 < p_2 < … Checked up to λ = βL = 300 (about 95 modes), where
    // cosh λ would overflow nothing but a naive form would have lost every digit.
    for i0 in [1.0, 1e-3, 1e3] {
        let arm = ExactArm::new(benchmark_beam(), i0).unwrap();
        let w0 = arm.beam().frequency_scale();
        let max = 300.0f64.powi(2) * w0;
        let p = arm.poles(max).unwrap();
        let z = arm.zeros(Output::Hub, max).unwrap().imaginary_axis;
        assert!(p.len() >= 90, "{}", p.len());
        assert!(
            z.len() == p.len() || z.len() == p.len() + 1,
            "{} {}",
            z.len(),
            p.len()
        );
        for i in 0..p.len() {
            assert!(
                z[i] < p[i],
                "I0 {i0}, mode {i}: zero {} pole {}",
                z[i],
                p[i]
            );
            if i + 1 < z.len() {
                assert!(
                    p[i] < z[i + 1],
                    "I0 {i0}, mode {i}: pole {} zero {}",
                    p[i],
                    z[i + 1]
                );
            }
        }
        // And the transfer function is finite and nonzero between them, far out.
        for w in [0.5 * (z[80] + p[80]), 1e7 * w0] {
            let g = arm.transfer(Output::Tip, Complex::new(0.0, w)).unwrap();
            assert!(g.norm().is_finite() && g.norm() > 0.0, "{g}");
        }
        println!(
            "I0 {i0}: {} poles below {max:.0} rad/s, interlaced with {} zeros",
            p.len(),
            z.len()
        );
    }
}

/// The fixture's roots (rad/s) of one kind up to `top`.
fn fixture_roots(fixture: &serde_json::Value, kind: &str, top: f64) -> Vec<f64> {
    fixture[kind]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().parse::<f64>().unwrap())
        .filter(|&w| w <= top)
        .collect()
}

/// Every pole and every zero of y(0.9 ft)/τ of the benchmark arm up to the largest bound the
/// real-axis scan accepts (about 8.8e7 rad/s: k·ξ/√2 = 690) against an independent evaluation
/// of the characteristic determinants in 60 and more digits (`scripts/exact_zeros/`: φ in
/// cos, sin, cosh, sinh, Cramer's rule, the precision growing with λ; fixture
/// `fixtures/exact_zeros.json`): the same number of roots on each axis (none missing, none
/// spurious) and each within 1e−13 relative. Beyond the bound the real-axis function is
/// rounding noise (hundreds of spurious roots per true one in the former unbounded scan), and
/// the bound is refused.
#[test]
fn every_root_up_to_the_f64_range_agrees_with_a_60_digit_evaluation() {
    let fixture: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/exact_zeros.json")).unwrap();
    let beam = benchmark_beam();
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let xi = 0.9 / beam.length();
    let k_max = flexarm_analysis::MAX_REAL_AXIS_DECAY * std::f64::consts::SQRT_2 / xi;
    let limit = k_max * k_max * beam.frequency_scale();
    let top = 0.9999 * limit;
    assert!(top > 8.7e7 && top < 8.8e7, "{top}");
    let poles = arm.poles(top).unwrap();
    let zeros = arm.zeros(Output::Point(0.9), top).unwrap();
    for (name, ours, theirs) in [
        ("poles", poles, fixture_roots(&fixture, "poles", top)),
        (
            "imaginary-axis zeros",
            zeros.imaginary_axis,
            fixture_roots(&fixture, "zeros_imaginary", top),
        ),
        (
            "real-axis zeros",
            zeros.real_axis,
            fixture_roots(&fixture, "zeros_real", top),
        ),
    ] {
        assert!(theirs.len() > 200, "{name}: {}", theirs.len());
        assert_eq!(ours.len(), theirs.len(), "{name}: count");
        let worst = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| ((a - b) / b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-13, "{name}: relative error {worst:e}");
    }
    // Just beyond the bound: refused, naming the largest accepted.
    match arm.zeros(Output::Point(0.9), 1.001 * limit) {
        Err(AnalysisError::ScanRange { limit: l, .. }) => {
            assert!((l / limit - 1.0).abs() < 1e-12, "{l} vs {limit}")
        }
        other => panic!("expected ScanRange, got {other:?}"),
    }
    // The hub output has no real-axis zero, so only the λ bound applies to it.
    assert!(arm.zeros(Output::Hub, 1.001 * limit).is_ok());
}

/// Bounds whose scan would not end (λ ≈ 1e154 for 1e308 rad/s; any bound for ρA = 1e300,
/// whose Ω₀ is about 1e−150) are refused at once with the largest bound accepted, λ =
/// [`flexarm_analysis::MAX_SCAN_LAMBDA`].
#[test]
fn scans_beyond_their_lambda_range_are_refused_at_once() {
    let arm = ExactArm::de_luca_siciliano_1989().unwrap();
    let w0 = benchmark_beam().frequency_scale();
    let lam = flexarm_analysis::MAX_SCAN_LAMBDA;
    for bound in [1e308, 1.001 * lam * lam * w0] {
        for result in [
            arm.poles(bound).map(|_| ()),
            arm.zeros(Output::Hub, bound).map(|_| ()),
        ] {
            match result {
                Err(AnalysisError::ScanRange { limit, value, .. }) => {
                    assert_eq!(value, bound);
                    assert!((limit / (lam * lam * w0) - 1.0).abs() < 1e-12, "{limit}");
                }
                other => panic!("{bound}: expected ScanRange, got {other:?}"),
            }
        }
    }
    let heavy = Beam::new(BeamParameters {
        mass_per_length: 1e300,
        ..benchmark_beam().parameters()
    })
    .unwrap();
    let arm = ExactArm::new(heavy, 1.0).unwrap();
    assert!(matches!(
        arm.poles(1e4),
        Err(AnalysisError::ScanRange { .. })
    ));
}
