//! Composite Gauss–Legendre quadrature on [a, b], used for the modal integrals that have no
//! closed form and as an independent check of those that do.

use std::sync::OnceLock;

/// Number of nodes of the Gauss–Legendre rule used on each panel.
pub const GAUSS_ORDER: usize = 20;

/// Nodes and weights of the `GAUSS_ORDER`-point Gauss–Legendre rule on [−1, 1].
///
/// Computed once by Newton's iteration on the Legendre polynomial P_n from the Chebyshev
/// guesses cos(π(i − 1/4)/(n + 1/2)) (the classical `gauleg` routine); a handful of lines, so no
/// quadrature dependency is pulled in for it. Nodes and weights are accurate to ~1 ulp.
pub fn gauss_legendre_rule() -> &'static [(f64, f64)] {
    static RULE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    RULE.get_or_init(|| {
        let n = GAUSS_ORDER;
        let mut rule = Vec::with_capacity(n);
        for i in 1..=n {
            let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                // Three-term recurrence for P_n(x) and its derivative.
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let kf = k as f64;
                    let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            rule.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
        }
        rule
    })
}

/// ∫_a^b f(x) dx by the composite [`GAUSS_ORDER`]-point Gauss–Legendre rule on `panels` equal
/// panels (at least one).
pub fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let rule = gauss_legendre_rule();
    let panels = panels.max(1);
    let h = (b - a) / panels as f64;
    let mut total = 0.0;
    for p in 0..panels {
        let mid = a + (p as f64 + 0.5) * h;
        let mut s = 0.0;
        for &(x, w) in rule {
            s += w * f(mid + 0.5 * h * x);
        }
        total += 0.5 * h * s;
    }
    total
}

/// Panels needed on [0, 1] for a mode of parameter β: one panel per unit of β (a 20-point rule
/// integrates ≈6 half-waves per panel to machine precision), at least two.
pub fn panels_for_beta(beta: f64) -> usize {
    (beta.ceil() as usize / 2).max(2) + 1
}
