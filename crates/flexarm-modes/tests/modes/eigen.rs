//! Properties of the eigenproblem checked by independent means: quadrature instead of the
//! closed forms, boundary conditions, node counts and eigenvalue interlacing.

use flexarm_modes::quadrature::{gauss_legendre_rule, panels_for_beta};
use flexarm_modes::{ModeShapes, ShapeValues, frequency_equation_scaled, frequency_roots};
use proptest::prelude::*;

/// Composite Gauss–Legendre nodes and weights on [0, 1] fine enough for modes up to `beta`.
fn nodes(beta: f64) -> Vec<(f64, f64)> {
    let panels = 2 * panels_for_beta(beta);
    let h = 1.0 / panels as f64;
    let mut out = Vec::new();
    for p in 0..panels {
        for &(x, w) in gauss_legendre_rule() {
            out.push(((p as f64 + 0.5 + 0.5 * x) * h, 0.5 * h * w));
        }
    }
    out
}

fn sampled(s: &ModeShapes, pts: &[(f64, f64)]) -> Vec<Vec<ShapeValues>> {
    s.shapes()
        .iter()
        .map(|sh| pts.iter().map(|&(x, _)| sh.eval(x).unwrap()).collect())
        .collect()
}

fn check_orthogonality(m: f64, j: f64, n: usize) {
    let s = ModeShapes::new(n, m, j).unwrap();
    let pts = nodes(s.betas()[n - 1]);
    let v = sampled(&s, &pts);
    let (phi, dphi) = (s.tip_values(), s.tip_slopes());
    let mass = |a: usize, b: usize| {
        pts.iter()
            .enumerate()
            .map(|(q, &(_, w))| w * v[a][q].value * v[b][q].value)
            .sum::<f64>()
            + m * phi[a] * phi[b]
            + j * dphi[a] * dphi[b]
    };
    let stiff = |a: usize, b: usize| {
        pts.iter()
            .enumerate()
            .map(|(q, &(_, w))| w * v[a][q].curvature * v[b][q].curvature)
            .sum::<f64>()
    };
    let md: Vec<f64> = (0..n).map(|a| mass(a, a)).collect();
    let kd: Vec<f64> = (0..n).map(|a| stiff(a, a)).collect();
    for a in 0..n {
        // Quadrature agrees with the closed forms the crate uses.
        let norm: f64 = pts
            .iter()
            .enumerate()
            .map(|(q, &(_, w))| w * v[a][q].value.powi(2))
            .sum();
        assert!(
            (norm - 1.0).abs() < 1e-11,
            "M={m} J={j} mode {}: ∫φ² = {norm}",
            a + 1
        );
        assert!(
            (kd[a] / s.curvature_integrals()[a] - 1.0).abs() < 1e-10,
            "∫φ''² mode {}",
            a + 1
        );
        let mom: f64 = pts
            .iter()
            .enumerate()
            .map(|(q, &(x, w))| w * x * v[a][q].value)
            .sum();
        assert!(
            (mom - s.first_moments()[a]).abs() < 1e-11,
            "∫ξφ mode {}: {mom} vs {}",
            a + 1,
            s.first_moments()[a]
        );
        for b in 0..a {
            let mo = mass(a, b) / (md[a] * md[b]).sqrt();
            let ko = stiff(a, b) / (kd[a] * kd[b]).sqrt();
            assert!(
                mo.abs() < 1e-9,
                "M={m} J={j}: mass orthogonality ({}, {}) = {mo}",
                a + 1,
                b + 1
            );
            assert!(
                ko.abs() < 1e-9,
                "M={m} J={j}: stiffness orthogonality ({}, {}) = {ko}",
                a + 1,
                b + 1
            );
            let gram: f64 = pts
                .iter()
                .enumerate()
                .map(|(q, &(_, w))| w * v[a][q].value * v[b][q].value)
                .sum();
            assert!(
                (gram - s.mass_integral(a, b)).abs() < 1e-10,
                "∫φφ ({}, {})",
                a + 1,
                b + 1
            );
        }
    }
}

#[test]
fn orthogonality_at_corners_of_the_payload_range() {
    for &(m, j) in &[
        (0.0, 0.0),
        (100.0, 0.0),
        (0.0, 100.0),
        (100.0, 100.0),
        (1e-4, 1e-4),
    ] {
        check_orthogonality(m, j, 50);
    }
}

fn check_boundary_conditions(m: f64, j: f64, n: usize) {
    let s = ModeShapes::new(n, m, j).unwrap();
    for (i, sh) in s.shapes().iter().enumerate() {
        let b = sh.beta();
        let (r, t) = (sh.root(), sh.tip());
        let ctx = format!("M={m} J={j} mode {}", i + 1);
        // Each derivative is compared with its natural size β^k (∫φ² = 1).
        assert!(r.value.abs() < 1e-13, "{ctx}: φ(0) = {}", r.value);
        assert!(r.slope.abs() < 1e-13 * b, "{ctx}: φ'(0) = {}", r.slope);
        let b4 = b.powi(4);
        // φ' and φ are only known to ε·β and ε absolutely, so the payload terms are measured
        // against Jβ⁴·β and Mβ⁴ (their natural sizes), not against their possibly tiny values.
        let moment = (t.curvature - j * b4 * t.slope).abs();
        let nat = 1.0 + b; // natural size of one ξ-derivative (≈ β for β ≫ 1, O(1) for small β)
        let moment_scale = nat * nat + j * b4 * nat;
        // sin βξ and e^{βξ} at ξ = 1 carry the rounding of β itself, ε·β absolutely.
        let tol = 1e-14 + 4.0 * f64::EPSILON * b;
        assert!(
            moment / moment_scale < tol,
            "{ctx}: moment condition {}",
            moment / moment_scale
        );
        let shear = (t.shear + m * b4 * t.value).abs();
        let shear_scale = nat.powi(3) + m * b4;
        assert!(
            shear / shear_scale < tol,
            "{ctx}: shear condition {}",
            shear / shear_scale
        );
        // The frequency equation vanishes at the root and changes sign across it.
        let f = |x: f64| frequency_equation_scaled(x, m, j);
        assert!(f(b).abs() < 1e-12, "{ctx}: F(β) = {}", f(b));
        let d = 1e-9 * b;
        assert!(f(b - d) * f(b + d) < 0.0, "{ctx}: no sign change");
        // Sign convention.
        assert!(
            t.value > 0.0 || (t.value.abs() < 1e-12 && t.slope > 0.0),
            "{ctx}: sign"
        );
    }
}

/// Interior sign changes of mode k on a fine grid. A mode of a clamped beam with a tip mass has
/// exactly k − 1 nodes (Gantmacher–Krein oscillation theorem), so a skipped or repeated root
/// would show as a wrong count at its index. (With tip rotary inertia the theorem fails: for
/// large J the second mode tends to the node-free clamped-sliding fundamental.)
fn nodes_of(s: &ModeShapes, k: usize) -> usize {
    let sh = &s.shapes()[k];
    let samples = 40 * (k + 2);
    let mut count = 0;
    let mut last = 0.0f64;
    for q in 1..=samples {
        let v = sh.value(q as f64 / samples as f64).unwrap();
        if v.abs() <= 1e-10 {
            continue; // a node on a sample point: decided by its neighbours
        }
        if last != 0.0 && v.signum() != last.signum() {
            count += 1;
        }
        last = v;
    }
    count
}

#[test]
fn boundary_conditions_hold_for_two_hundred_modes() {
    for &(m, j) in &[
        (0.0, 0.0),
        (0.48, 0.0),
        (3.0, 0.7),
        (100.0, 100.0),
        (0.0, 100.0),
    ] {
        check_boundary_conditions(m, j, 200);
    }
}

#[test]
fn mode_k_has_k_minus_one_nodes() {
    for &(m, j) in &[(0.0, 0.0), (100.0, 0.0), (0.01, 0.0), (1.7, 0.0)] {
        let s = ModeShapes::new(60, m, j).unwrap();
        for k in 0..60 {
            assert_eq!(
                nodes_of(&s, k),
                k,
                "M={m} J={j}: mode {} has wrong node count",
                k + 1
            );
        }
    }
}

/// All sign changes of the scaled equation on a uniform grid of step `h` below `beta_max`.
fn brute_force_roots(m: f64, j: f64, h: f64, beta_max: f64) -> Vec<f64> {
    let f = |x: f64| frequency_equation_scaled(x, m, j);
    let mut out = Vec::new();
    let mut a = 1e-4;
    let mut fa = f(a);
    while a < beta_max {
        let b = a + h;
        let fb = f(b);
        if fa.signum() != fb.signum() {
            out.push(0.5 * (a + b));
        }
        a = b;
        fa = fb;
    }
    out
}

#[test]
fn no_root_missed_against_a_brute_force_scan() {
    // A scan 25 times finer than the crate's grid finds exactly the same roots.
    for &(m, j) in &[
        (0.0, 100.0),
        (100.0, 100.0),
        (0.3, 0.02),
        (0.0, 1e-3),
        (5.0, 50.0),
    ] {
        let r = frequency_roots(40, m, j).unwrap();
        let top = r[39] + 0.5 * (r[39] - r[38]);
        let brute = brute_force_roots(m, j, 2e-3, top);
        assert_eq!(brute.len(), 40, "M={m} J={j}");
        for (a, b) in r.iter().zip(&brute) {
            assert!((a - b).abs() < 1.01e-3, "M={m} J={j}: {a} vs {b}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn orthogonality_for_random_payloads(m in 0.0f64..100.0, j in 0.0f64..100.0, log in proptest::bool::ANY) {
        // Half the draws log-uniform, so that small payloads are exercised too.
        let (m, j) = if log { (10f64.powf(m / 25.0 - 2.0) - 0.01, 10f64.powf(j / 25.0 - 2.0) - 0.01) } else { (m, j) };
        check_orthogonality(m.max(0.0), j.max(0.0), 50);
    }

    #[test]
    fn boundary_conditions_for_random_payloads(m in 0.0f64..100.0, j in 0.0f64..100.0) {
        check_boundary_conditions(m, j, 120);
    }

    #[test]
    fn roots_interlace_and_decrease_with_payload(m in 0.0f64..100.0, j in 0.0f64..100.0, dm in 0.0f64..5.0, dj in 0.0f64..5.0) {
        // Adding payload lowers every eigenvalue (Rayleigh quotient); the limit M, J → ∞ is
        // the clamped-clamped beam (cos β cosh β = 1) plus two zero modes, so
        // β_{n−2}^{clamped-clamped} ≤ β_n(M, J) ≤ β_n^{clamped-free}.
        let n = 80;
        let r = frequency_roots(n, m, j).unwrap();
        let heavier = frequency_roots(n, m + dm, j + dj).unwrap();
        let free = frequency_roots(n, 0.0, 0.0).unwrap();
        // Clamped-clamped roots (limit of the scaled equation: its MJβ⁴ term dominates).
        let cc = frequency_roots(n, 1e12, 1e12).unwrap();
        for i in 0..n {
            prop_assert!(r[i] <= free[i] * (1.0 + 1e-14), "mode {}: {} > clamped-free {}", i + 1, r[i], free[i]);
            prop_assert!(heavier[i] <= r[i] * (1.0 + 1e-14), "mode {}: heavier payload raised β", i + 1);
            if i >= 2 {
                prop_assert!(r[i] >= cc[i] * (1.0 - 1e-9), "mode {}: {} below clamped-clamped bound {}", i + 1, r[i], cc[i]);
            }
            if i > 0 {
                prop_assert!(r[i] - r[i - 1] > 1e-3, "modes {} and {} coincide", i, i + 1);
            }
        }
    }
}
