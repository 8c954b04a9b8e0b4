//! Roots and modal values against literature and an independent high-precision computation.
//!
//! The mpmath values come from `scripts/crosscheck_modes.py`, which solves the 4 × 4
//! boundary-value determinant in textbook form at 40+ significant digits and integrates with
//! mpmath's adaptive quadrature (no use of the printed frequency equation or of this crate).

#![allow(clippy::excessive_precision)] // mpmath reference values, printed to 17 digits

use flexarm_modes::{ModeShapes, frequency_equation, frequency_equation_scaled, frequency_roots};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn clamped_free_roots_match_literature() {
    // Cantilever βL (e.g. Blevins, Formulas for natural frequency and mode shape, Table 8-1).
    let lit = [1.875104, 4.694091, 7.854757, 10.995541, 14.137168];
    let roots = frequency_roots(5, 0.0, 0.0).unwrap();
    for (r, l) in roots.iter().zip(lit) {
        assert!((r - l).abs() < 1e-6, "{r} vs {l}");
    }
}

#[test]
fn clamped_free_roots_approach_odd_multiples_of_half_pi() {
    // cos β = −1/cosh β, so β_n − (2n−1)π/2 = O(e^{−β_n}); beyond n = 15 it is below 1e-15·β.
    let roots = frequency_roots(400, 0.0, 0.0).unwrap();
    for (i, r) in roots.iter().enumerate().skip(15) {
        let asym = (2.0 * (i + 1) as f64 - 1.0) * PI / 2.0;
        assert!(
            (r - asym).abs() < 4.0 * f64::EPSILON * asym,
            "n = {}: {r} vs {asym}",
            i + 1
        );
    }
}

/// mpmath reference: (M, J, [(n, β, φ_e, φ'_e, ∫ξφ, ∫φ''², φ''(0))]).
#[allow(clippy::type_complexity)]
const MPMATH: &[(f64, f64, &[(usize, [f64; 6])])] = &[
    (
        0.0,
        0.0,
        &[
            (
                1,
                [
                    1.8751040687119612,
                    2.0,
                    2.7530109693450696,
                    0.56882574370991074,
                    12.36236336832619,
                    7.0320305370003024,
                ],
            ),
            (
                2,
                [
                    4.6940911329741746,
                    2.0,
                    9.561556820423268,
                    -0.090766786886386966,
                    485.51881851337104,
                    -44.06898312933354,
                ],
            ),
            (
                5,
                [
                    14.137168391046471,
                    2.0,
                    28.274295787376616,
                    0.010007028430573936,
                    39943.831778509467,
                    399.71906023360691,
                ],
            ),
        ],
    ),
    (
        1.0,
        0.0,
        &[
            (
                1,
                [
                    1.2479174096064695,
                    2.0483144203966891,
                    3.0247270160823982,
                    0.56691203762395462,
                    12.600228204240177,
                    6.3423860842127282,
                ],
            ),
            (
                2,
                [
                    4.0311394367149595,
                    0.31444332038043355,
                    6.6748900857315711,
                    -0.44200141514949968,
                    290.17461582012104,
                    -33.683662436118338,
                ],
            ),
            (
                3,
                [
                    7.1341322409397458,
                    0.18747014019134176,
                    10.855835768758623,
                    -0.14765967173036106,
                    2681.4261006916552,
                    103.12451269981741,
                ],
            ),
        ],
    ),
    (
        0.5,
        0.1,
        &[
            (
                1,
                [
                    1.3255282031911181,
                    2.0868259142361572,
                    3.3268348277209083,
                    0.56559742366612931,
                    13.225924909566083,
                    5.9942747979167059,
                ],
            ),
            (
                2,
                [
                    2.5350421823107291,
                    0.76847547246949473,
                    -5.1302453075673188,
                    0.55543923925012646,
                    162.19067365740796,
                    17.620369019689338,
                ],
            ),
            (
                3,
                [
                    5.0724639929509574,
                    0.55841160257657303,
                    -0.84233150586903286,
                    -0.27777205183743484,
                    812.2174446860185,
                    -54.815463048560363,
                ],
            ),
            (
                4,
                [
                    8.0681740244672415,
                    0.40038715453962977,
                    -0.31544280441149227,
                    -0.13697804968551189,
                    4619.2290785683074,
                    134.20422654511109,
                ],
            ),
        ],
    ),
];

#[test]
fn roots_and_modal_values_match_mpmath() {
    for &(m, j, rows) in MPMATH {
        let n = rows.iter().map(|r| r.0).max().unwrap();
        let s = ModeShapes::new(n, m, j).unwrap();
        for &(k, [beta, tip, slope, moment, curv2, curv0]) in rows {
            let i = k - 1;
            let shape = &s.shapes()[i];
            let ctx = format!("M = {m}, J = {j}, mode {k}");
            assert!(
                rel(shape.beta(), beta) < 1e-14,
                "{ctx}: beta {}",
                shape.beta()
            );
            assert!(
                rel(s.tip_values()[i], tip) < 1e-12,
                "{ctx}: tip {}",
                s.tip_values()[i]
            );
            assert!(rel(s.tip_slopes()[i], slope) < 1e-12, "{ctx}: slope");
            assert!(
                rel(s.first_moments()[i], moment) < 1e-11,
                "{ctx}: moment {}",
                s.first_moments()[i]
            );
            assert!(
                rel(s.curvature_integrals()[i], curv2) < 1e-12,
                "{ctx}: curvature"
            );
            assert!(
                rel(shape.root().curvature, curv0) < 1e-12,
                "{ctx}: root curvature"
            );
        }
    }
}

#[test]
fn blevins_tip_mass_table() {
    // Cantilever with tip mass equal to the beam mass (M = 1): βL = 1.24792, 4.03114, 7.13413
    // (Blevins, Table 8-8, to the printed digits).
    let r = frequency_roots(3, 1.0, 0.0).unwrap();
    for (a, b) in r.iter().zip([1.24792, 4.03114, 7.13413]) {
        assert!((a - b).abs() < 6e-6, "{a} vs {b}");
    }
}

#[test]
fn scaled_equation_is_printed_equation_over_positive_factor() {
    for &(m, j) in &[
        (0.0, 0.0),
        (0.3, 0.0),
        (0.0, 2.0),
        (7.0, 0.05),
        (100.0, 100.0),
    ] {
        for i in 1..400 {
            let b = 0.1 * i as f64;
            let factor = b.cosh() * (1.0 + m * b + j * b.powi(3) + m * j * b.powi(4));
            let printed = frequency_equation(b, m, j);
            let scaled = frequency_equation_scaled(b, m, j);
            // Relative to the size of the terms being summed (the printed form cancels).
            assert!(
                (printed / factor - scaled).abs() < 1e-12,
                "M = {m}, J = {j}, beta = {b}: {} vs {scaled}",
                printed / factor
            );
        }
    }
}

#[test]
fn no_overflow_for_thousands_of_modes() {
    let r = frequency_roots(2000, 3.0, 0.7).unwrap();
    assert!(r.iter().all(|b| b.is_finite()));
    assert!(r[1999] > 710.0);
    let s = ModeShapes::new(300, 3.0, 0.7).unwrap();
    for sh in s.shapes() {
        let v = sh.tip();
        assert!(
            v.value.is_finite()
                && v.slope.is_finite()
                && v.curvature.is_finite()
                && v.shear.is_finite()
        );
    }
}

#[test]
fn high_modes_are_as_accurate_as_low_ones() {
    // mpmath at ~β/2 + 40 digits (scripts/crosscheck_modes.py, `high_mode`): (M, J, mode,
    // β, φ(1), φ'(1), φ''(0)). The textbook sin − sinh form would have no correct digit here.
    let rows = [
        (
            0.5,
            0.1,
            100,
            [
                309.4532981362675,
                0.012843149370573037,
                -0.00020885476456650843,
                191528.61077907853,
            ],
        ),
        (
            0.0,
            0.0,
            100,
            [
                312.58846903218443,
                2.0,
                625.17693806436885,
                -195423.10194376985,
            ],
        ),
        (
            100.0,
            100.0,
            33,
            [
                98.960269638840793,
                0.00020208119670177268,
                -2.0422500864427185e-6,
                -19586.299929011749,
            ],
        ),
    ];
    for (m, j, k, [beta, tip, slope, curv0]) in rows {
        let s = ModeShapes::new(k, m, j).unwrap();
        let sh = &s.shapes()[k - 1];
        let (t, r) = (sh.tip(), sh.root());
        let ctx = format!("M = {m}, J = {j}, mode {k}");
        assert!(rel(sh.beta(), beta) < 1e-15, "{ctx}: beta {}", sh.beta());
        // Each derivative against its natural size β^k (∫φ² = 1), as for mode 1.
        assert!(
            (t.value - tip).abs() < 1e-13,
            "{ctx}: tip {} vs {tip}",
            t.value
        );
        assert!(
            (t.slope - slope).abs() < 1e-13 * beta,
            "{ctx}: slope {} vs {slope}",
            t.slope
        );
        assert!(
            (r.curvature - curv0).abs() < 1e-13 * beta * beta,
            "{ctx}: root curvature {}",
            r.curvature
        );
    }
}
