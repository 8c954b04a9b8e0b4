//! `io::push_shortest` against the standard library's `{}`: the same text, except where two
//! shortest digit strings are equally close (then both must be shortest and parse back to the
//! number), on random numbers of every magnitude and on the special values.

use flexarm_sim::io::push_shortest;

fn ours(v: f64) -> String {
    let mut s = String::new();
    push_shortest(&mut s, v);
    s
}

/// Digits of a positional decimal string, without sign, point and leading/trailing zeros.
fn significant(s: &str) -> String {
    let d: String = s.chars().filter(|c| c.is_ascii_digit()).collect();
    d.trim_start_matches('0').trim_end_matches('0').to_string()
}

/// Checks one number; returns whether the text differs from std's (a rounding tie).
fn check(v: f64) -> bool {
    let (a, b) = (ours(v), format!("{v}"));
    if a == b {
        return false;
    }
    let back: f64 = a
        .parse()
        .unwrap_or_else(|e| panic!("{a} ({v:e}) does not parse: {e}"));
    assert_eq!(back.to_bits(), v.to_bits(), "{a} is not {b}");
    assert_eq!(
        significant(&a).len(),
        significant(&b).len(),
        "{a} is not as short as {b}"
    );
    assert!(!a.contains('e'), "{a} has an exponent");
    true
}

#[test]
fn special_values_are_laid_out_like_std() {
    for v in [
        0.0,
        -0.0,
        1.0,
        -4.0,
        0.001,
        1e-5,
        1.2919275573322275e-9,
        1e15,
        1e16,
        1.5e16,
        1e22,
        123456789012345680.0,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        -2.5e-7,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        assert_eq!(ours(v), format!("{v}"), "{v:e}");
    }
}

#[test]
fn random_numbers_of_every_magnitude_round_trip_in_shortest_form() {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut ties = 0;
    let n = 400_000;
    for i in 0..n {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        // Half raw bit patterns (every exponent, subnormals, NaNs), half numbers in 1e-20..1e20
        // with full 53-bit mantissas (the range of a trajectory).
        let v = if i % 2 == 0 {
            f64::from_bits(x)
        } else {
            (x >> 11) as f64 / (1u64 << 53) as f64 * 10f64.powi(i % 40 - 20)
        };
        if v.is_nan() {
            assert_eq!(ours(v), "NaN");
            continue;
        }
        if check(v) {
            ties += 1;
        }
    }
    // Exact ties are rare (about 0.2 % of these numbers): a layout bug would show everywhere.
    assert!(ties < n / 100, "{ties} of {n} differ from std");
}
