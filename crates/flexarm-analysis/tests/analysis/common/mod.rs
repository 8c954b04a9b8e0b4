//! Helpers shared by the tests of this crate.

use nalgebra::Complex;

/// The winding number of s ↦ g(s) along |s| = r (argument principle: zeros − poles inside),
/// with adaptive sampling (phase steps below 0.3 rad).
pub fn winding(g: impl Fn(Complex<f64>) -> Complex<f64>, r: f64) -> f64 {
    let tau = 2.0 * std::f64::consts::PI;
    let at = |t: f64| g(Complex::from_polar(r, t));
    let mut total = 0.0;
    let mut t = 0.0;
    let mut v = at(0.0);
    let mut h = tau / 2000.0;
    while t < tau {
        let step = h.min(tau - t);
        let w = at(t + step);
        let d = (w / v).arg();
        if d.abs() > 0.3 && step > 1e-12 {
            h = step / 4.0;
            continue;
        }
        total += d;
        t += step;
        v = w;
        h = (h * 2.0).min(tau / 2000.0);
    }
    total / tau
}
