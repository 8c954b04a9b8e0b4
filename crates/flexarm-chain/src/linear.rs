//! The chain linearized about a state: state-space matrices and natural frequencies.

use crate::{Chain, ChainError, FlexibleChain};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// ẋ ≈ A (x − x₀) + B_u (τ − τ₀) + f(x₀, τ₀): the Jacobians of [`FlexibleChain::rhs`] at
/// (x₀, τ₀), exact (forward-mode dual numbers through the whole right-hand side, gravity and
/// velocity terms included).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// ∂f/∂x, 2N × 2N.
    pub a: DMatrix<f64>,
    /// ∂f/∂τ, 2N × n.
    pub b: DMatrix<f64>,
}

/// The Jacobians of the chain's right-hand side at the state `x0` (2N entries) and joint
/// torques `tau0` (n entries).
///
/// # Errors
/// [`ChainError::DimensionMismatch`] for wrong lengths, [`ChainError::NotPositiveDefinite`] if
/// B(q₀) is not positive definite, and those of [`FlexibleChain::new`].
///
/// ```
/// use flexarm_chain::{Chain, linearize};
/// let chain = Chain::two_link_benchmark()?;
/// let lin = linearize(&chain, &[0.0; 12], &[0.0; 2])?;
/// // Joint 1's torque accelerates joint 1 at rest: ∂θ̈₁/∂τ₁ > 0.
/// assert!(lin.b[(6, 0)] > 0.0);
/// # Ok::<(), flexarm_chain::ChainError>(())
/// ```
pub fn linearize(chain: &Chain, x0: &[f64], tau0: &[f64]) -> Result<Linearization, ChainError> {
    let model = FlexibleChain::<Dual64>::new(chain)?;
    let (ns, nu) = (model.state_dim(), model.links());
    for (what, v, len) in [("x", x0, ns), ("tau", tau0, nu)] {
        if v.len() != len {
            return Err(ChainError::DimensionMismatch {
                what,
                expected: len,
                got: v.len(),
            });
        }
    }
    let mut a = DMatrix::zeros(ns, ns);
    let mut b = DMatrix::zeros(ns, nu);
    let mut dx = vec![Dual64::from(0.0); ns];
    for col in 0..ns + nu {
        let x: Vec<Dual64> = x0
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, f64::from(u8::from(i == col))))
            .collect();
        let tau: Vec<Dual64> = tau0
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, f64::from(u8::from(ns + i == col))))
            .collect();
        let (q, qd) = x.split_at(model.dof());
        let qdd = model.accelerations(q, qd, &tau)?;
        dx[..model.dof()].copy_from_slice(qd);
        dx[model.dof()..].copy_from_slice(qdd.as_slice());
        for (row, d) in dx.iter().enumerate() {
            if col < ns {
                a[(row, col)] = d.eps;
            } else {
                b[(row, col - ns)] = d.eps;
            }
        }
    }
    Ok(Linearization { a, b })
}

/// Natural frequencies (Hz) of the chain at rest in the configuration with joint angles θ and
/// no deflection, without gravity: the undamped elastic chain's own vibration. Those of the
/// chain's m_i assumed modes per link (Rayleigh–Ritz): upper bounds on the beams' that
/// converge from above as the modes grow, the lowest fastest and the highest one or two of
/// each list the least (on the two-link benchmark at two modes per link the highest free one is
/// 29.3 Hz against 22.1 Hz converged).
#[derive(Debug, Clone, PartialEq)]
pub struct Frequencies {
    /// Joints locked (θ fixed): the roots of det(K − ω² B_δδ(q₀)) = 0, Σm_i of them,
    /// increasing.
    pub locked_hz: Vec<f64>,
    /// Joints torque-free: det(diag(0, K) − ω² B(q₀)) = 0 without its n rigid-body zeros,
    /// Σm_i of them, increasing.
    pub free_hz: Vec<f64>,
}

/// The eigenvalues λ of K v = λ M v, K = diag(`k`) positive and M symmetric positive
/// definite, increasing, the lowest and the highest to about machine precision relative to
/// themselves.
///
/// Either symmetric reduction alone loses the far end of a wide spectrum: through M's Cholesky
/// factor (C = L⁻¹ K L⁻ᵀ, λ = eig C) the symmetric eigensolver's error is about ε·λ_max in
/// every λ, a relative ε·λ_max/λ_min in the lowest; through K (C = K^(−1/2) M K^(−1/2),
/// μ = 1/λ) it is ε·λ/λ_min, worst in the highest. So both are solved, and each λ (the same
/// index in both increasing lists) is taken from the reduction whose relative error bound is
/// the smaller there, the one through K below √(λ_min λ_max), the one through M above (Golub
/// & Van Loan, *Matrix Computations*, §8.7, on the symmetric-definite problem and its
/// conditioning). A chain of sixteen links or a heavy payload spreads λ over ten decades and
/// more; with the M reduction alone its lowest frequencies were off by up to 1e-5. In the
/// middle of such a spectrum with M far from well conditioned (a payload a million times the
/// links' mass) neither bound is small, and the roots there are as good as M's own rounding
/// allows (in that case up to 5e-10 relative locked and 4e-7 free, measured against 60-digit
/// arithmetic on the same B and K).
fn pencil_eigenvalues(k: &[f64], m: &DMatrix<f64>) -> Result<Vec<f64>, ChainError> {
    let low = k_reduced(k, m)?;
    if low.is_empty() {
        return Ok(low);
    }
    let high = cholesky_reduced(&DMatrix::from_diagonal(&DVector::from_column_slice(k)), m)?;
    Ok(either_end(low, &high))
}

/// The eigenvalues λ of K v = λ M v (K = diag(`k`) positive, M symmetric positive definite)
/// through K: λ = 1/μ, μ the eigenvalues of K^(−1/2) M K^(−1/2) by decreasing μ, so
/// increasing λ. Only the low end is accurate: the smallest μ (the highest λ) carry an error
/// of about ε·μ_max and may come out as noise, even zero or negative, which [`either_end`]
/// does not take.
fn k_reduced(k: &[f64], m: &DMatrix<f64>) -> Result<Vec<f64>, ChainError> {
    let n = k.len();
    // A chain without modes has no flexible problem (nalgebra refuses an empty matrix).
    if n == 0 {
        return Ok(Vec::new());
    }
    // A non-finite entry would keep the symmetric QR iteration from converging; a modal
    // stiffness is positive for every beam basis.
    if m.iter().any(|v| !v.is_finite()) || k.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(ChainError::NotPositiveDefinite);
    }
    let s: Vec<f64> = k.iter().map(|v| 1.0 / v.sqrt()).collect();
    let c = DMatrix::from_fn(n, n, |i, j| s[i] * m[(i, j)] * s[j]);
    let mu = symmetric_eigenvalues(c)?;
    if !(mu[n - 1].is_finite() && mu[n - 1] > 0.0) {
        return Err(ChainError::NotPositiveDefinite);
    }
    Ok(mu.into_iter().rev().map(|mu| 1.0 / mu).collect())
}

/// The eigenvalues of a symmetric matrix (symmetrized against rounding), increasing.
fn symmetric_eigenvalues(c: DMatrix<f64>) -> Result<Vec<f64>, ChainError> {
    let c = (&c + c.transpose()) * 0.5;
    let ev = flexarm_dynamics::linalg::symmetric_eigenvalues(c).ok_or(ChainError::Eigen)?;
    let mut ev: Vec<f64> = ev.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    Ok(ev)
}

/// The eigenvalues λ of K v = λ M v (M symmetric positive definite) through M's Cholesky
/// factor, L⁻¹ K L⁻ᵀ with M = L Lᵀ, increasing.
fn cholesky_reduced(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<Vec<f64>, ChainError> {
    let l = m
        .clone()
        .cholesky()
        .ok_or(ChainError::NotPositiveDefinite)?
        .l();
    let li_k = l
        .solve_lower_triangular(k)
        .ok_or(ChainError::NotPositiveDefinite)?;
    let c = l
        .solve_lower_triangular(&li_k.transpose())
        .ok_or(ChainError::NotPositiveDefinite)?;
    symmetric_eigenvalues(c)
}

/// The same roots from the reduction through K (`low`, accurate at the low end) and through M
/// (the last `low.len()` of `high`, accurate at the high end): each from the one whose
/// relative error bound, estimated from its own value, is the smaller: ε·μ_max/μ = ε·μ_max·λ
/// through K, ε·λ_max/|λ| through M. Where both are accurate the choice changes at
/// √(λ_min λ_max); where one side's value is rounding noise (of size ε·μ_max in μ, ε·λ_max in
/// λ), its own estimate is 1 or more, so the other side's is taken.
fn either_end(low: Vec<f64>, high: &[f64]) -> Vec<f64> {
    let high = &high[high.len() - low.len()..];
    let (mu_max, lambda_max) = (1.0 / low[0], high[high.len() - 1].abs());
    low.into_iter()
        .zip(high)
        .map(|(lk, &lm)| {
            let through_k = if lk > 0.0 && lk.is_finite() {
                mu_max * lk
            } else {
                f64::INFINITY
            };
            if through_k < lambda_max / lm.abs() {
                lk
            } else {
                lm
            }
        })
        .collect()
}

/// The gravity-free model of `chain` and its B(q₀) at the joint angles `theta` (n entries) with
/// δ = 0.
fn at_rest(chain: &Chain, theta: &[f64]) -> Result<(FlexibleChain<f64>, DMatrix<f64>), ChainError> {
    let model = FlexibleChain::<f64>::new(&chain.with_gravity(0.0)?)?;
    let n = model.links();
    if theta.len() != n {
        return Err(ChainError::DimensionMismatch {
            what: "theta",
            expected: n,
            got: theta.len(),
        });
    }
    let mut q = vec![0.0; model.dof()];
    q[..n].copy_from_slice(theta);
    let b = model.inertia(&q)?;
    Ok((model, b))
}

fn hz(lambda: f64) -> f64 {
    lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}

/// The locked and free natural frequencies at the joint angles `theta` (rad, n entries),
/// δ = 0 ([`Frequencies`]).
///
/// # Errors
/// [`ChainError::DimensionMismatch`] unless `theta` has n entries, those of
/// [`FlexibleChain::new`], [`ChainError::NotPositiveDefinite`] (also for a non-finite B or K),
/// [`ChainError::Eigen`] if the eigenvalues cannot be computed in f64.
/// A chain without modes has no frequencies (empty lists).
///
/// ```
/// use flexarm_chain::{Chain, natural_frequencies};
/// let f = natural_frequencies(&Chain::two_link_benchmark()?, &[0.0, 0.0])?;
/// assert_eq!(f.locked_hz.len(), 4);
/// // Freeing the joints raises every frequency (the joints' constraint is removed).
/// assert!(f.free_hz[0] > f.locked_hz[0]);
/// # Ok::<(), flexarm_chain::ChainError>(())
/// ```
pub fn natural_frequencies(chain: &Chain, theta: &[f64]) -> Result<Frequencies, ChainError> {
    let (model, b) = at_rest(chain, theta)?;
    // A non-finite entry would keep the symmetric QR iteration from converging.
    if b.iter().any(|v| !v.is_finite()) {
        return Err(ChainError::NotPositiveDefinite);
    }
    let (n, dof) = (model.links(), model.dof());
    let flex = dof - n;
    let k: Vec<f64> = (0..n)
        .flat_map(|i| model.stiffness(i).iter().copied())
        .collect();
    let (b_tt, b_dt, b_dd) = (
        b.view((0, 0), (n, n)),
        b.view((n, 0), (flex, n)),
        b.view((n, n), (flex, flex)).into_owned(),
    );
    let locked = pencil_eigenvalues(&k, &b_dd)?;
    // Torque-free joints: det(diag(0, K) − ω² B) = 0 without its n rigid-body zeros. The joint
    // rows carry no stiffness (B_θθ θ̈ + B_θδ δ̈ = 0), so its non-zero roots are exactly those of
    // K − ω² M with the joints condensed out, M = B_δδ − B_δθ B_θθ⁻¹ B_θδ, which the reduction
    // through K solves accurately at the low end; the high end comes from the whole pencil
    // through B's Cholesky factor (the condensation's own rounding, where M is much lighter
    // than B_δδ, would otherwise enter it).
    let free = if flex == 0 {
        Vec::new()
    } else {
        let chol = b_tt
            .into_owned()
            .cholesky()
            .ok_or(ChainError::NotPositiveDefinite)?;
        let reduced = &b_dd - b_dt * chol.solve(&b_dt.transpose());
        let low = k_reduced(&k, &reduced)?;
        let mut k_full = DMatrix::zeros(dof, dof);
        for (i, &kj) in k.iter().enumerate() {
            k_full[(n + i, n + i)] = kj;
        }
        either_end(low, &cholesky_reduced(&k_full, &b)?)
    };
    Ok(Frequencies {
        locked_hz: locked.into_iter().map(hz).collect(),
        free_hz: free.into_iter().map(hz).collect(),
    })
}

/// The zero dynamics of joint inversion at rest in the configuration θ: with the joints held on
/// their reference (θ̈ = 0), the deflections obey B_δδ(q₀) δ̈ + F δ̇ + K δ = 0 linearized at
/// δ = 0 without gravity, the chain's locked-joint vibration with its modal damping. Returns
/// the eigenvalues (re, im) (1/s) of [[0, I], [−B_δδ⁻¹K, −B_δδ⁻¹F]], 2Σm_i of them, by
/// increasing |im|: purely imaginary without damping (marginally stable, as the one-link
/// arm's, paper §3), in the open left half-plane with it.
///
/// # Errors
/// As [`natural_frequencies`] (a chain without modes has no zero dynamics: an empty list).
///
/// ```
/// use flexarm_chain::{Chain, joint_zero_dynamics};
/// let chain = Chain::two_link_benchmark()?;
/// let z = joint_zero_dynamics(&chain, &[0.0, 0.5])?;
/// assert_eq!(z.len(), 8);
/// assert!(z.iter().all(|(re, _)| re.abs() < 1e-9));
/// # Ok::<(), flexarm_chain::ChainError>(())
/// ```
pub fn joint_zero_dynamics(chain: &Chain, theta: &[f64]) -> Result<Vec<(f64, f64)>, ChainError> {
    let (model, b) = at_rest(chain, theta)?;
    let (n, dof) = (model.links(), model.dof());
    let flex = dof - n;
    if flex == 0 {
        return Ok(Vec::new());
    }
    let bdd = b.view((n, n), (flex, flex)).into_owned();
    let mut k = DMatrix::zeros(flex, flex);
    let mut f = DMatrix::zeros(flex, flex);
    for (i, l) in model.links.iter().enumerate() {
        for (j, &kj) in model.stiffness(i).iter().enumerate() {
            let at = l.offset - n + j;
            k[(at, at)] = kj;
            f[(at, at)] = l.damping[j];
        }
    }
    if bdd
        .iter()
        .chain(k.iter())
        .chain(f.iter())
        .any(|v| !v.is_finite())
    {
        return Err(ChainError::NotPositiveDefinite);
    }
    let chol = bdd.cholesky().ok_or(ChainError::NotPositiveDefinite)?;
    let (bk, bf) = (chol.solve(&k), chol.solve(&f));
    if bk.iter().chain(bf.iter()).any(|v| !v.is_finite()) {
        return Err(ChainError::NotPositiveDefinite);
    }
    let mut a = DMatrix::zeros(2 * flex, 2 * flex);
    for i in 0..flex {
        a[(i, flex + i)] = 1.0;
        for j in 0..flex {
            a[(flex + i, j)] = -bk[(i, j)];
            a[(flex + i, flex + j)] = -bf[(i, j)];
        }
    }
    let mut ev: Vec<(f64, f64)> = flexarm_dynamics::linalg::complex_eigenvalues(&a)
        .ok_or(ChainError::Eigen)?
        .iter()
        .map(|c| (c.re, c.im))
        .collect();
    ev.sort_by(|x, y| x.1.abs().total_cmp(&y.1.abs()).then(x.1.total_cmp(&y.1)));
    Ok(ev)
}
