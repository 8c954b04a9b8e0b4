//! Fast shortest round-trip decimal text for the trajectory CSV.
//!
//! Rust's `{}` for `f64` writes the shortest digit string that parses back to the same number
//! (Grisu with a Dragon4 fallback), laid out positionally (never with an exponent). It is
//! correct but slow: formatting the 4001 × 14 numbers of the paper's run took about a third of
//! the CPU time of a whole `flexarm run`. [`push_shortest`] takes the shortest digits from
//! `zmij` (Schubfach/yy, already in the dependency tree through `serde_json`, several times
//! faster) and lays them out exactly as `{}` does, so the files keep their form: `zmij` writes
//! numbers from 10⁻⁵ to 10¹⁶ positionally already (`4.0`, `0.001`) and others as `D.DDDe±N`.
//!
//! The one difference: when two digit strings of the shortest length are equally close to the
//! number (an exact tie, e.g. 730048651755878.25 to 16 digits), `zmij` rounds the last digit to
//! even where `std` rounds it up. Both parse back to the same `f64`; the test compares the two
//! on random numbers of every magnitude.

use std::fmt::Write as _;

/// Appends `v` in shortest round-trip form, laid out like Rust's `{}`: `0`, `-0`, `4`,
/// `0.001`, `0.0000000012919275573322275`, `10000000000000000`, `NaN`, `inf`, `-inf`.
///
/// The digits are the shortest that parse back to `v` (Steele & White's criterion, as in
/// Adams, *Ryū*, PLDI 2018); the decimal point is placed positionally without an exponent.
///
/// ```
/// let mut s = String::new();
/// flexarm_sim::io::push_shortest(&mut s, 1.2919275573322275e-9);
/// s.push(',');
/// flexarm_sim::io::push_shortest(&mut s, 4.0);
/// assert_eq!(s, "0.0000000012919275573322275,4");
/// ```
pub fn push_shortest(out: &mut String, v: f64) {
    if !v.is_finite() {
        let _ = write!(out, "{v}");
        return;
    }
    let mut zmij_buffer = zmij::Buffer::new();
    let text = zmij_buffer.format_finite(v);
    // The exponent, if any, is in the last five bytes (`e-324`); searching from the end is
    // cheaper than a forward `find`.
    let Some(e) = text.bytes().rposition(|c| c == b'e') else {
        // Positional already (`4.0`, `0.001`, `123456.789`, `1000000000000000.0`): the same
        // text as `{}` once a `.0` without further digits is dropped.
        out.push_str(text.strip_suffix(".0").unwrap_or(text));
        return;
    };
    // `[-]D[.DDD]e±N` with D ≠ 0: value = D.DDD × 10^N.
    let (mantissa, exponent) = (&text[..e], &text[e + 1..]);
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(rest) => ("-", rest),
        None => ("", mantissa),
    };
    let (lead, rest) = mantissa.split_at(1);
    let rest = rest.strip_prefix('.').unwrap_or(rest);
    let digits = lead.len() + rest.len();
    out.push_str(sign);
    if exponent < 0 {
        out.push_str("0.");
        push_zeros(out, (-exponent - 1) as usize);
        out.push_str(lead);
        out.push_str(rest);
    } else if (exponent as usize) < rest.len() {
        let (int, frac) = rest.split_at(exponent as usize);
        out.push_str(lead);
        out.push_str(int);
        out.push('.');
        out.push_str(frac);
    } else {
        out.push_str(lead);
        out.push_str(rest);
        push_zeros(out, exponent as usize + 1 - digits);
    }
}

/// Appends `count` zeros (`count` ≤ 330 for any finite `f64`).
fn push_zeros(out: &mut String, count: usize) {
    const ZEROS: &str = "0000000000000000000000000000000000000000000000000000000000000000";
    let mut left = count;
    while left > 0 {
        let k = left.min(ZEROS.len());
        out.push_str(&ZEROS[..k]);
        left -= k;
    }
}
