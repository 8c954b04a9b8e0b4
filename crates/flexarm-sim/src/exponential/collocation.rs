//! The quadrature of exponential collocation: Gauss–Legendre nodes on [0, 1], their Lagrange
//! basis, and the integrals ∫₀^c e^{μ(c−σ)} σʳ dσ for complex μ, evaluated without cancellation
//! for every |μ| (the φ-functions of exponential integrators in another normalization:
//! ∫₀^c e^{μ(c−σ)} σʳ dσ = r! c^{r+1} φ_{r+1}(μc), Hochbruck & Ostermann, *Exponential
//! integrators*, Acta Numerica 19, 2010, §2).
//!
//! Written here rather than taken from a crate: no maintained Rust crate provides φ-functions
//! of complex arguments, and the few lines below (a Taylor series and integration by parts,
//! each used where it is accurate) are tested against each other and against quadrature.

use nalgebra::Complex;

type C64 = Complex<f64>;

/// The p Gauss–Legendre nodes on [0, 1], increasing (Newton on the Legendre polynomial P_p,
/// started from the classical cosine estimates).
pub(crate) fn gauss_nodes(p: usize) -> Vec<f64> {
    let mut nodes: Vec<f64> = (0..p)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (p as f64 + 0.5)).cos();
            for _ in 0..100 {
                // P_p(x) and P_p'(x) by the three-term recurrence.
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=p {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let (pp, dp) = if p == 0 {
                    (1.0, 0.0)
                } else if p == 1 {
                    (x, 1.0)
                } else {
                    (p1, p as f64 * (x * p1 - p0) / (x * x - 1.0))
                };
                let dx = pp / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            0.5 * (1.0 - x)
        })
        .collect();
    nodes.sort_by(f64::total_cmp);
    nodes
}

/// The monomial coefficients L[j][r] of the Lagrange basis ℓ_j(σ) = Σ_r L[j][r] σʳ of the
/// nodes (ℓ_j(c_i) = δ_ij).
pub(crate) fn lagrange_coefficients(nodes: &[f64]) -> Vec<Vec<f64>> {
    let p = nodes.len();
    (0..p)
        .map(|j| {
            let mut poly = vec![1.0];
            for (q, &cq) in nodes.iter().enumerate() {
                if q == j {
                    continue;
                }
                let scale = 1.0 / (nodes[j] - cq);
                let mut next = vec![0.0; poly.len() + 1];
                for (r, &a) in poly.iter().enumerate() {
                    next[r + 1] += a * scale;
                    next[r] -= a * cq * scale;
                }
                poly = next;
            }
            poly
        })
        .collect()
}

/// Below this |μc| the Taylor series is used, above it integration by parts.
const SWITCH: f64 = 2.0;

/// J_r(μ, c) = ∫₀^c e^{μ(c−σ)} σʳ dσ for r = 0 … out.len() − 1, c ≥ 0.
///
/// * |μc| < 2: the series J_r = r! Σₙ μⁿ c^{n+r+1} / (n+r+1)! (terms fall like 2ⁿ/n!; for
///   Re μ < 0 they alternate and cancel by at most a factor e²);
/// * otherwise r-fold integration by parts,
///   J_r = r! e^{μc} / μ^{r+1} − Σ_{q=0}^{r} r!/(r−q)! c^{r−q} / μ^{q+1}, exact in the limit
///   |μ| → ∞ (the fast modes) and cancelling by at most about r!/2ʳ near |μc| = 2 (a factor
///   ~20 for r = 5, the highest power of the 6-node rule).
///
/// The tests check both branches against composite quadrature to 1e-11 and against each
/// other across the switch.
pub(crate) fn exp_moments(mu: C64, c: f64, out: &mut [C64]) {
    if (mu * c).norm() < SWITCH {
        taylor_moments(mu, c, out);
    } else {
        parts_moments(mu, c, out);
    }
}

/// The series branch of [`exp_moments`].
fn taylor_moments(mu: C64, c: f64, out: &mut [C64]) {
    let z = mu * c;
    for (r, o) in out.iter_mut().enumerate() {
        // r! c^{r+1} Σₙ zⁿ / (n+r+1)!
        let mut term = C64::new(1.0 / factorial(r + 1), 0.0);
        let mut sum = term;
        for n in 1..80 {
            term *= z / (n + r + 1) as f64;
            sum += term;
            if term.norm() < 1e-18 * sum.norm() {
                break;
            }
        }
        *o = sum * factorial(r) * c.powi(r as i32 + 1);
    }
}

/// The integration-by-parts branch of [`exp_moments`] (μ ≠ 0).
fn parts_moments(mu: C64, c: f64, out: &mut [C64]) {
    let e = (mu * c).exp();
    for (r, o) in out.iter_mut().enumerate() {
        let fr = factorial(r);
        let mut acc = e * fr / mu.powu(r as u32 + 1);
        for q in 0..=r {
            acc -= C64::new(fr / factorial(r - q) * c.powi((r - q) as i32), 0.0)
                / mu.powu(q as u32 + 1);
        }
        *o = acc;
    }
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

/// ∫₀^c e^{μ(c−σ)} ℓ_j(σ) dσ for every basis polynomial j (L from
/// [`lagrange_coefficients`]).
pub(crate) fn basis_integrals(mu: C64, c: f64, lagrange: &[Vec<f64>], out: &mut [C64]) {
    let p = lagrange.len();
    let mut moments = [C64::new(0.0, 0.0); 16];
    exp_moments(mu, c, &mut moments[..p]);
    for (o, l) in out.iter_mut().zip(lagrange) {
        *o = l
            .iter()
            .zip(&moments)
            .fold(C64::new(0.0, 0.0), |acc, (a, m)| acc + *m * *a);
    }
}

/// ∫₀^c ℓ_j(σ) dσ and ∫₀^c (c − σ) ℓ_j(σ) dσ for every j (the rigid mode's single and double
/// integrals, μ = 0).
pub(crate) fn rigid_integrals(c: f64, lagrange: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let single = lagrange
        .iter()
        .map(|l| {
            l.iter()
                .enumerate()
                .map(|(r, a)| a * c.powi(r as i32 + 1) / (r + 1) as f64)
                .sum()
        })
        .collect();
    let double = lagrange
        .iter()
        .map(|l| {
            l.iter()
                .enumerate()
                .map(|(r, a)| a * c.powi(r as i32 + 2) / ((r + 1) * (r + 2)) as f64)
                .sum()
        })
        .collect();
    (single, double)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫₀^c e^{μ(c−σ)} σʳ dσ by composite Gauss–Legendre quadrature (an independent method,
    /// accurate for moderate |μ|).
    fn quadrature(mu: C64, c: f64, r: usize) -> C64 {
        let nodes = gauss_nodes(8);
        let weights: Vec<f64> = lagrange_coefficients(&nodes)
            .iter()
            .map(|l| l.iter().enumerate().map(|(k, a)| a / (k + 1) as f64).sum())
            .collect();
        let panels = 400;
        let w = c / panels as f64;
        let mut sum = C64::new(0.0, 0.0);
        for k in 0..panels {
            for (x, wt) in nodes.iter().zip(&weights) {
                let s = (k as f64 + x) * w;
                sum += (mu * (c - s)).exp() * s.powi(r as i32) * (wt * w);
            }
        }
        sum
    }

    #[test]
    fn nodes_are_gauss_legendre() {
        // Literature values: 2 nodes (1 ∓ 1/√3)/2, 3 nodes 1/2 and (1 ∓ √(3/5))/2.
        let n2 = gauss_nodes(2);
        assert!((n2[0] - (1.0 - 1.0 / 3f64.sqrt()) / 2.0).abs() < 1e-15);
        let n3 = gauss_nodes(3);
        assert!((n3[1] - 0.5).abs() < 1e-15);
        assert!((n3[2] - (1.0 + 0.6f64.sqrt()) / 2.0).abs() < 1e-15);
        // p nodes integrate degree 2p − 1 exactly.
        for p in 1..=8 {
            let nodes = gauss_nodes(p);
            let weights: Vec<f64> = lagrange_coefficients(&nodes)
                .iter()
                .map(|l| l.iter().enumerate().map(|(k, a)| a / (k + 1) as f64).sum())
                .collect();
            let deg = 2 * p - 1;
            let q: f64 = nodes
                .iter()
                .zip(&weights)
                .map(|(x, w)| w * x.powi(deg as i32))
                .sum();
            assert!((q - 1.0 / (deg + 1) as f64).abs() < 1e-13, "p = {p}: {q}");
        }
    }

    #[test]
    fn lagrange_basis_interpolates() {
        let nodes = gauss_nodes(5);
        let l = lagrange_coefficients(&nodes);
        for (j, lj) in l.iter().enumerate() {
            for (i, &c) in nodes.iter().enumerate() {
                let v: f64 = lj
                    .iter()
                    .enumerate()
                    .map(|(r, a)| a * c.powi(r as i32))
                    .sum();
                assert!((v - f64::from(u8::from(i == j))).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn moments_match_quadrature_on_both_branches() {
        let mut out = [C64::new(0.0, 0.0); 6];
        for &(re, im) in &[
            (0.0, 0.0),
            (-0.3, 0.2),
            (-1.9, 0.0),
            (-2.1, 0.3),
            (0.0, 2.5),
            (-3.0, 7.0),
            (-7.0, -1.0),
            (1.5, 1.5),
            (0.0, -40.0),
        ] {
            let mu = C64::new(re, im);
            for &c in &[0.2, 0.7, 1.0] {
                exp_moments(mu, c, &mut out);
                for (r, o) in out.iter().enumerate() {
                    let q = quadrature(mu, c, r);
                    let err = (*o - q).norm() / q.norm().max(1e-300);
                    assert!(
                        err < 1e-11,
                        "mu = {mu}, c = {c}, r = {r}: {o} vs {q} ({err:e})"
                    );
                }
            }
        }
    }

    #[test]
    fn branches_agree_around_the_switch() {
        // On 1 ≤ |μc| ≤ 4 both formulas are usable: they must give the same values.
        let mut series = [C64::new(0.0, 0.0); 6];
        let mut parts = [C64::new(0.0, 0.0); 6];
        for radius in [1.0, SWITCH, 4.0] {
            for k in 0..16 {
                let arg = std::f64::consts::TAU * k as f64 / 16.0;
                let mu = C64::new(arg.cos(), arg.sin()) * radius;
                taylor_moments(mu, 1.0, &mut series);
                parts_moments(mu, 1.0, &mut parts);
                for (a, b) in series.iter().zip(&parts) {
                    let err = (*a - *b).norm() / a.norm();
                    assert!(err < 1e-11, "mu = {mu}: {a} vs {b} ({err:e})");
                }
            }
        }
    }

    #[test]
    fn large_arguments_are_exact_limits() {
        // For a strongly damped mode (μ → −∞) J_r → c^r / |μ| (the integrand lives at σ = c).
        let mut out = [C64::new(0.0, 0.0); 3];
        let mu = C64::new(-1e8, 0.0);
        exp_moments(mu, 0.5, &mut out);
        for (r, o) in out.iter().enumerate() {
            let approx = 0.5f64.powi(r as i32) / 1e8;
            assert!((o.re - approx).abs() < 1e-6 * approx, "r = {r}: {o}");
        }
        // Undamped fast mode: J_0 = (e^{iωc} − 1)/(iω) exactly.
        let mu = C64::new(0.0, 1.8e3);
        exp_moments(mu, 1.0, &mut out);
        let exact = ((mu).exp() - 1.0) / mu;
        assert!((out[0] - exact).norm() < 1e-16);
    }
}
