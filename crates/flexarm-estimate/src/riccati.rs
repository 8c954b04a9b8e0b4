//! Algebraic Riccati equations, discrete and continuous, by the structured doubling algorithm.
//!
//! Why in-house: the sizes here are small (2m + 2 ≤ about 40 states) and dense, the systems have
//! a double integrator (the rigid mode) and lightly damped modes whose eigenvalues sit close to
//! the unit circle, and no well-kept Rust crate solves the Riccati equations (nalgebra and faer
//! give the factorizations, not the equations). The structured doubling algorithm (SDA) of
//! Chu, Fan, Lin & Wang (2004), "Structure-preserving algorithms for periodic discrete-time
//! algebraic Riccati equations", and Huang, Li & Lin, *Structure-Preserving Doubling Algorithms
//! for Nonlinear Matrix Equations* (SIAM 2018), ch. 3, needs only LU solves of n × n matrices,
//! converges quadratically (the error falls like ρ^(2^k), ρ the spectral radius of the
//! closed loop) and keeps the iterates symmetric, which is what lightly damped modes need: a
//! Newton iteration started from a poor stabilizing guess is slow there, and the Schur method
//! needs an ordered real Schur form of a 2n × 2n symplectic pencil that neither crate offers.

use crate::EstimateError;
use nalgebra::DMatrix;

/// The most doubling steps; each squares the contraction factor, so 60 steps reach round-off
/// for any closed loop with spectral radius below 1 − 10⁻¹⁷ (2⁶⁰ ≈ 10¹⁸).
const MAX_DOUBLINGS: usize = 60;

/// The solution of a discrete algebraic Riccati equation ([`solve_dare`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Dare {
    /// The stabilizing solution X = Xᵀ ⪰ 0.
    pub x: DMatrix<f64>,
    /// The gain K = (R + BᵀXB)⁻¹ BᵀXA (u = −K x is the optimal regulator).
    pub k: DMatrix<f64>,
    /// The relative residual ‖AᵀXA − X − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q‖_F / max(‖X‖_F, ‖Q‖_F, 1e-300).
    pub residual: f64,
    /// The doubling steps taken.
    pub iterations: usize,
}

/// The solution of a continuous algebraic Riccati equation ([`solve_care`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Care {
    /// The stabilizing solution X = Xᵀ ⪰ 0.
    pub x: DMatrix<f64>,
    /// The gain K = R⁻¹BᵀX (u = −K x is the optimal regulator).
    pub k: DMatrix<f64>,
    /// The relative residual ‖AᵀX + XA − XBR⁻¹BᵀX + Q‖_F / max(‖X‖_F, ‖Q‖_F, 1e-300).
    pub residual: f64,
    /// The doubling steps taken.
    pub iterations: usize,
}

fn check(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(), EstimateError> {
    let n = a.nrows();
    let p = b.ncols();
    let dims = [
        ("a", a.shape(), (n, n)),
        ("b", b.shape(), (n, p)),
        ("q", q.shape(), (n, n)),
        ("r", r.shape(), (p, p)),
    ];
    for (name, got, want) in dims {
        if got != want {
            return Err(EstimateError::Shape {
                what: name,
                expected: want,
                got,
            });
        }
    }
    for (name, m) in [("a", a), ("b", b), ("q", q), ("r", r)] {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(EstimateError::NonFinite { what: name });
        }
    }
    for (name, m) in [("q", q), ("r", r)] {
        let asym = (m - m.transpose()).norm();
        if asym > 1e-12 * m.norm().max(1e-300) {
            return Err(EstimateError::NotSymmetric { what: name });
        }
    }
    if r.clone().cholesky().is_none() {
        return Err(EstimateError::NotPositiveDefinite { what: "r" });
    }
    Ok(())
}

fn symmetric(m: DMatrix<f64>) -> DMatrix<f64> {
    (&m + m.transpose()) * 0.5
}

/// The stabilizing solution X of the discrete algebraic Riccati equation
///
/// X = AᵀXA − AᵀXB (R + BᵀXB)⁻¹ BᵀXA + Q,
///
/// with A n × n, B n × p, Q = Qᵀ ⪰ 0 (n × n) and R = Rᵀ ≻ 0 (p × p), by the structured doubling
/// algorithm: A₀ = A, G₀ = BR⁻¹Bᵀ, H₀ = Q and, with W_k = I + G_kH_k,
/// A_{k+1} = A_k W_k⁻¹ A_k, G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ, H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹ A_k;
/// H_k → X quadratically when (A, B) is stabilizable and (A, Q^½) detectable (with no
/// eigenvalue of the symplectic pencil on the unit circle).
///
/// The Kalman filter's a-priori covariance is the dual: P = Φ P Φᵀ − Φ P Cᵀ (C P Cᵀ + R)⁻¹ C P Φᵀ
/// + Q is `solve_dare(Φᵀ, Cᵀ, Q, R)` ([`crate::Kalman`]).
///
/// # Errors
/// [`EstimateError::Shape`], [`EstimateError::NonFinite`], [`EstimateError::NotSymmetric`] or
/// [`EstimateError::NotPositiveDefinite`] for inputs that do not make an equation;
/// [`EstimateError::NoStabilizingSolution`] when the doubling does not converge (an
/// unstabilizable or undetectable mode, or one on the unit circle) or its result does not
/// satisfy the equation to 1e-9 relative; [`EstimateError::Eigen`] when the closed loop's
/// eigenvalues cannot be computed in f64.
///
/// ```
/// use flexarm_estimate::solve_dare;
/// use nalgebra::dmatrix;
/// // A double integrator sampled at 0.1 s, regulated with Q = I, R = 1.
/// let a = dmatrix![1.0, 0.1; 0.0, 1.0];
/// let b = dmatrix![0.005; 0.1];
/// let s = solve_dare(&a, &b, &nalgebra::DMatrix::identity(2, 2), &dmatrix![1.0])?;
/// assert!(s.residual < 1e-12);
/// let closed = &a - &b * &s.k;
/// assert!(closed.complex_eigenvalues().iter().all(|l| l.norm() < 1.0));
/// # Ok::<(), flexarm_estimate::EstimateError>(())
/// ```
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Dare, EstimateError> {
    check(a, b, q, r)?;
    let n = a.nrows();
    let r_inv_bt = r
        .clone()
        .lu()
        .solve(&b.transpose())
        .ok_or(EstimateError::NotPositiveDefinite { what: "r" })?;
    let (mut x, iterations) =
        doubling(a.clone(), symmetric(b * r_inv_bt), symmetric(q.clone()), n)?;
    let (mut k, mut res) = dare_gain_and_residual(a, b, q, r, &x)?;
    let mut residual = res.norm() / x.norm().max(q.norm()).max(1e-300);
    // The doubling's last iterate carries the rounding of its inverses; on models with many
    // modes (a condition number of W_k near 1e8) that leaves residuals of 1e-9 to 1e-8. Up to
    // three Newton steps refine it (Hewer 1971; Lancaster & Rodman, *Algebraic Riccati
    // Equations*, 1995, §16.2): Δ solves the Stein equation Δ − A_cᵀ Δ A_c = Res(X) with
    // A_c = A − BK, by Smith's doubling, and X + Δ is kept while it lowers the residual.
    for _ in 0..3 {
        if residual <= 1e-12 {
            break;
        }
        let a_c = a - b * &k;
        let Some(delta) = stein(&a_c, &res) else {
            break;
        };
        let x_new = symmetric(&x + delta);
        let Ok((k_new, res_new)) = dare_gain_and_residual(a, b, q, r, &x_new) else {
            break;
        };
        let residual_new = res_new.norm() / x_new.norm().max(q.norm()).max(1e-300);
        if residual_new.is_nan() || residual_new >= residual {
            break;
        }
        (x, k, res, residual) = (x_new, k_new, res_new, residual_new);
    }
    if residual.is_nan() || residual > 1e-9 {
        return Err(EstimateError::NoStabilizingSolution {
            reason: format!("the doubling's result leaves a relative residual of {residual:.3e}"),
        });
    }
    // The solution must stabilize: an eigenvalue on the unit circle that the input cannot move
    // (an undetectable integrator, say) can leave a finite fixed point that is not stabilizing.
    let radius = eigenvalues(&(a - b * &k), "the closed loop A − BK")?
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    if radius.is_nan() || radius >= 1.0 - 1e-12 {
        return Err(EstimateError::NoStabilizingSolution {
            reason: format!(
                "the closed loop A − BK keeps an eigenvalue of modulus {radius} (a mode on or outside the unit circle that the input cannot reach or the weights do not see)"
            ),
        });
    }
    Ok(Dare {
        x,
        k,
        residual,
        iterations,
    })
}

/// K = (R + BᵀXB)⁻¹BᵀXA and the residual AᵀXA − X − AᵀXBK + Q of the DARE at X.
fn dare_gain_and_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), EstimateError> {
    let btx = b.transpose() * x;
    let gain_lhs = r + &btx * b;
    let k = gain_lhs
        .lu()
        .solve(&(&btx * a))
        .ok_or(EstimateError::NoStabilizingSolution {
            reason: "R + BᵀXB is singular".into(),
        })?;
    let res = a.transpose() * x * a - x - a.transpose() * x * b * &k + q;
    Ok((k, symmetric(res)))
}

/// The solution Δ = Σₖ (A_cᵀ)ᵏ E A_cᵏ of the Stein equation Δ − A_cᵀ Δ A_c = E for a Schur-stable
/// A_c, by Smith's doubling (S ← S + MᵀSM, M ← M², at most 60 times, until M vanishes); `None`
/// when A_c is not stable enough for it to converge.
fn stein(a_c: &DMatrix<f64>, e: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let mut s = e.clone();
    let mut m = a_c.clone();
    for _ in 0..60 {
        s = &s + m.transpose() * &s * &m;
        m = &m * &m;
        let size = m.norm();
        if !size.is_finite() {
            return None;
        }
        if size < 1e-16 {
            return Some(symmetric(s));
        }
    }
    None
}

/// The doubling iteration of [`solve_dare`] from (A₀, G₀, H₀): returns lim H_k.
fn doubling(
    mut a: DMatrix<f64>,
    mut g: DMatrix<f64>,
    mut h: DMatrix<f64>,
    n: usize,
) -> Result<(DMatrix<f64>, usize), EstimateError> {
    let eye = DMatrix::<f64>::identity(n, n);
    for k in 1..=MAX_DOUBLINGS {
        let w = &eye + &g * &h;
        let lu = w.lu();
        let fail = || EstimateError::NoStabilizingSolution {
            reason: "I + G_k H_k became singular in the doubling".into(),
        };
        // W⁻¹A and W⁻¹G; and Aᵀ H W⁻¹ = (W⁻ᵀ H A)ᵀ = ((I + HG)⁻¹ H A)ᵀ, with H W⁻¹ = (I + HG)⁻¹ H.
        let w_inv_a = lu.solve(&a).ok_or_else(fail)?;
        let w_inv_g = lu.solve(&g).ok_or_else(fail)?;
        let h_next = symmetric(&h + a.transpose() * &h * &w_inv_a);
        let g_next = symmetric(&g + &a * &w_inv_g * a.transpose());
        let a_next = &a * &w_inv_a;
        if h_next.iter().chain(g_next.iter()).any(|v| !v.is_finite()) {
            return Err(EstimateError::NoStabilizingSolution {
                reason: format!("the doubling overflowed at step {k}"),
            });
        }
        let change = (&h_next - &h).norm() / h_next.norm().max(1e-300);
        h = h_next;
        g = g_next;
        a = a_next;
        if change <= 4.0 * f64::EPSILON || a.norm() <= f64::EPSILON * 1e-3 {
            return Ok((h, k));
        }
    }
    Err(EstimateError::NoStabilizingSolution {
        reason: format!(
            "the doubling did not converge in {MAX_DOUBLINGS} steps (a mode that the input cannot stabilize or the weights cannot detect, or one on the unit circle)"
        ),
    })
}

/// The stabilizing solution X of the continuous algebraic Riccati equation
///
/// AᵀX + XA − XBR⁻¹BᵀX + Q = 0,
///
/// by the Cayley transform to a discrete equation solved by doubling (SDA-1 of Chu, Fan & Lin
/// 2005, "A structure-preserving doubling algorithm for continuous-time algebraic Riccati
/// equations"): with A_γ = A − γI, G = BR⁻¹Bᵀ and W_γ = A_γ + G A_γ⁻ᵀ Q (γ > 0 of the order
/// of ‖A‖, so that A_γ and W_γ are well conditioned), A₀ = I + 2γ W_γ⁻¹,
/// G₀ = 2γ A_γ⁻¹ G W_γ⁻ᵀ, H₀ = 2γ W_γ⁻ᵀ Q A_γ⁻¹, then the doubling of [`solve_dare`] (the
/// Cayley map (A_c + γI)(A_c − γI)⁻¹ takes the stable closed loop into the unit disk).
///
/// # Errors
/// As [`solve_dare`].
///
/// ```
/// use flexarm_estimate::solve_care;
/// use nalgebra::dmatrix;
/// // ẍ = u, Q = I, R = 1: X = [√3 1; 1 √3].
/// let s = solve_care(&dmatrix![0.0, 1.0; 0.0, 0.0], &dmatrix![0.0; 1.0],
///                    &nalgebra::DMatrix::identity(2, 2), &dmatrix![1.0])?;
/// assert!((s.x[(0, 0)] - 3f64.sqrt()).abs() < 1e-12 && (s.x[(0, 1)] - 1.0).abs() < 1e-12);
/// # Ok::<(), flexarm_estimate::EstimateError>(())
/// ```
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Care, EstimateError> {
    check(a, b, q, r)?;
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let r_inv_bt = r
        .clone()
        .lu()
        .solve(&b.transpose())
        .ok_or(EstimateError::NotPositiveDefinite { what: "r" })?;
    let g = symmetric(b * &r_inv_bt);
    let q = symmetric(q.clone());
    // γ of the order of ‖A‖ (and of ‖G‖‖Q‖ for the Riccati term) keeps both inverses tame.
    // Above ‖A‖_F (a bound on every eigenvalue of A) A − γI is regular.
    let gamma = 1.5 * a.norm().max((g.norm() * q.norm()).sqrt()).max(1e-3);
    let singular = |what: &str| EstimateError::NoStabilizingSolution {
        reason: format!("{what} is singular in the Cayley transform"),
    };
    let a_g = a - &eye * gamma;
    let a_g_inv = a_g
        .clone()
        .lu()
        .try_inverse()
        .ok_or_else(|| singular("A − γI"))?;
    let w = &a_g + &g * a_g_inv.transpose() * &q;
    let w_inv = w.lu().try_inverse().ok_or_else(|| singular("W_γ"))?;
    let a0 = &eye + &w_inv * (2.0 * gamma);
    let g0 = symmetric(&a_g_inv * &g * w_inv.transpose() * (2.0 * gamma));
    let h0 = symmetric(w_inv.transpose() * &q * &a_g_inv * (2.0 * gamma));
    let (x, iterations) = doubling(a0, g0, h0, n)?;
    let k = r_inv_bt * &x;
    let res = a.transpose() * &x + &x * a - &x * &g * &x + &q;
    let residual = res.norm() / x.norm().max(q.norm()).max(1e-300);
    if residual.is_nan() || residual > 1e-9 {
        return Err(EstimateError::NoStabilizingSolution {
            reason: format!("the doubling's result leaves a relative residual of {residual:.3e}"),
        });
    }
    let rightmost = eigenvalues(&(a - &g * &x), "the closed loop A − GX")?
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if rightmost.is_nan() || rightmost >= 0.0 {
        return Err(EstimateError::NoStabilizingSolution {
            reason: format!(
                "the closed loop A − GX keeps an eigenvalue with real part {rightmost}"
            ),
        });
    }
    Ok(Care {
        x,
        k,
        residual,
        iterations,
    })
}

/// The eigenvalues of `m` ([`flexarm_dynamics::linalg::complex_eigenvalues`]: bounded work),
/// or [`EstimateError::Eigen`] naming `what`.
pub(crate) fn eigenvalues(
    m: &DMatrix<f64>,
    what: &'static str,
) -> Result<Vec<nalgebra::Complex<f64>>, EstimateError> {
    flexarm_dynamics::linalg::complex_eigenvalues(m).ok_or(EstimateError::Eigen { what })
}
