//! Zero dynamics (paper §3.2, §4), linearization about rest and transmission zeros (f64).

use crate::{DynamicsError, FlexibleArm, Scalar, cast, to_f64};
use nalgebra::{Complex, DMatrix, DVector, RowDVector};

/// Stability verdict for a set of eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stability {
    /// Every eigenvalue in the open left half-plane.
    AsymptoticallyStable,
    /// None in the right half-plane, some on the imaginary axis (to round-off) — the undamped
    /// (F = 0) arm's critically stable zero dynamics.
    MarginallyStable,
    /// At least one eigenvalue in the open right half-plane.
    Unstable,
}

impl Stability {
    /// The verdict for `eigenvalues`: real parts within 1e-9·max(1, max|λ|) of zero count as
    /// on the imaginary axis.
    pub fn of(eigenvalues: &[Complex<f64>]) -> Self {
        let scale = eigenvalues.iter().map(|l| l.norm()).fold(1.0, f64::max);
        let tol = 1e-9 * scale;
        if eigenvalues.iter().any(|l| l.re > tol) {
            Stability::Unstable
        } else if eigenvalues.iter().all(|l| l.re < -tol) {
            Stability::AsymptoticallyStable
        } else {
            Stability::MarginallyStable
        }
    }
    /// True unless [`Stability::Unstable`].
    pub fn is_stable(&self) -> bool {
        *self != Stability::Unstable
    }
    /// `"asymptotically stable"`, `"marginally stable"` or `"unstable"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Stability::AsymptoticallyStable => "asymptotically stable",
            Stability::MarginallyStable => "marginally stable",
            Stability::Unstable => "unstable",
        }
    }
}

/// The local zero dynamics of output y(η): (I − B₂₂⁻¹B₁₂Φᵀ/η) δ̈ = −B₂₂⁻¹(Kδ + Fδ̇)
/// (paper §4; docs/ARCHITECTURE.md, §Conventions): δ̈ = −M(η)⁻¹(Kδ + Fδ̇), M(η) = B₂₂ − B₁₂Φᵀ/η.
#[derive(Debug, Clone, PartialEq)]
pub struct ZeroDynamics {
    /// η (length).
    pub eta: f64,
    /// Γ(η) = det(I − B₂₂⁻¹B₁₂Φᵀ/η).
    pub gamma: f64,
    /// The 2m eigenvalues of [0 I; −M⁻¹K −M⁻¹F].
    pub eigenvalues: Vec<Complex<f64>>,
    /// Verdict on them.
    pub stability: Stability,
}

/// The linearization of the model about rest (x = 0, u = 0) with output y(η):
/// ẋ = A x + B u, y = C x, x = (θ, δ, θ̇, δ̇),
/// A = [0 I; −B(0)⁻¹K̄ −B(0)⁻¹F̄], B = [0; B(0)⁻¹e₁], C = [1 Φᵀ(η/L)/η 0 0],
/// K̄ = diag(0, K), F̄ = diag(0, F) (n₁, n₂ are quadratic and vanish to first order).
///
/// In the model's scalar type (f64 by default): the linearization of a dual model built by
/// [`FlexibleArm::from_parameters`] carries ∂A/∂p, ∂B/∂p and ∂C/∂p.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel<T = f64> {
    /// A (2m+2 square).
    pub a: DMatrix<T>,
    /// B (2m+2).
    pub b: DVector<T>,
    /// C (row of 2m+2).
    pub c: RowDVector<T>,
}

fn faer_mat(a: &DMatrix<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

fn eigenvalues(a: &DMatrix<f64>, what: &'static str) -> Result<Vec<Complex<f64>>, DynamicsError> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let ev = faer_mat(a)
        .eigenvalues()
        .map_err(|_| DynamicsError::Eigen { what })?;
    let mut out: Vec<Complex<f64>> = ev.iter().map(|z| Complex::new(z.re, z.im)).collect();
    sort_eigenvalues(&mut out);
    Ok(out)
}

/// Sorts by imaginary part, then real part (a stable, comparable order).
fn sort_eigenvalues(v: &mut [Complex<f64>]) {
    v.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
}

impl LinearModel<f64> {
    /// Eigenvalues of A.
    ///
    /// # Errors
    /// [`DynamicsError::Eigen`] if the eigenvalue computation does not converge.
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, DynamicsError> {
        eigenvalues(&self.a, "poles")
    }

    /// Transmission zeros of (A, B, C): the finite generalized eigenvalues s of the Rosenbrock
    /// pencil [A B; C 0] − s[I 0; 0 0] (faer's QZ). Eigenvalues with |s| beyond 10⁸(1 + ‖A‖)
    /// are the pencil's infinite ones (three here: relative degree two plus the border) and are
    /// dropped.
    ///
    /// # Errors
    /// [`DynamicsError::Eigen`] if the generalized eigenvalue computation does not converge.
    pub fn transmission_zeros(&self) -> Result<Vec<Complex<f64>>, DynamicsError> {
        let n = self.a.nrows();
        let p = DMatrix::from_fn(n + 1, n + 1, |i, j| match (i < n, j < n) {
            (true, true) => self.a[(i, j)],
            (true, false) => self.b[i],
            (false, true) => self.c[j],
            (false, false) => 0.0,
        });
        let e = DMatrix::from_fn(n + 1, n + 1, |i, j| if i == j && i < n { 1.0 } else { 0.0 });
        let gev =
            faer_mat(&p)
                .generalized_eigen(faer_mat(&e))
                .map_err(|_| DynamicsError::Eigen {
                    what: "transmission zeros",
                })?;
        let (sa, sb) = (gev.S_a(), gev.S_b());
        let limit = 1e8 * (1.0 + self.a.norm());
        let mut zeros = Vec::new();
        for k in 0..n + 1 {
            let (a, b) = (sa[k], sb[k]);
            let (a, b) = (Complex::new(a.re, a.im), Complex::new(b.re, b.im));
            if b.norm() > 0.0 {
                let s = a / b;
                if s.norm() < limit && s.re.is_finite() && s.im.is_finite() {
                    zeros.push(s);
                }
            }
        }
        sort_eigenvalues(&mut zeros);
        Ok(zeros)
    }
}

impl FlexibleArm<f64> {
    /// M(η) = B₂₂ − B₁₂Φᵀ(η/L)/η, the inertia of the zero dynamics for output y(η).
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] for η outside [0, L].
    pub fn zero_dynamics_inertia(&self, eta: f64) -> Result<DMatrix<f64>, DynamicsError> {
        let p = self.link_point(eta)?;
        Ok(self.b22() - self.b12() * p.phi_over_eta().transpose())
    }

    /// Eigenvalues and stability of the zero dynamics for output y(η), η ∈ [0, L]
    /// (η = 0 is the joint output of §3.2). Errors where Γ(η) vanishes (singular M(η)).
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] for η outside [0, L],
    /// [`DynamicsError::SingularZeroDynamics`] where Γ(η) vanishes, [`DynamicsError::Eigen`] if the
    /// eigenvalues do not converge.
    pub fn zero_dynamics(&self, eta: f64) -> Result<ZeroDynamics, DynamicsError> {
        let gamma = self.gamma(eta)?;
        if self.m == 0 {
            return Ok(ZeroDynamics {
                eta,
                gamma,
                eigenvalues: Vec::new(),
                stability: Stability::AsymptoticallyStable,
            });
        }
        let row = self.link_point(eta)?.phi_over_eta().clone();
        let a = self.zero_dynamics_matrix(&row, eta, gamma)?;
        let eigenvalues = eigenvalues(&a, "zero dynamics")?;
        let stability = Stability::of(&eigenvalues);
        Ok(ZeroDynamics {
            eta,
            gamma,
            eigenvalues,
            stability,
        })
    }
}

impl<T: Scalar> FlexibleArm<T> {
    /// The zero-dynamics matrix for output y(η), balanced: with M(η) = B₂₂ − B₁₂Φᵀ(η/L)/η and
    /// the state scaled as (δ, δ̇/s), s = √max_i |(M⁻¹K)_ii| (about the fastest zero-dynamics
    /// frequency), [0 sI; −M⁻¹K/s −M⁻¹F] — similar to [0 I; −M⁻¹K −M⁻¹F], so the eigenvalues
    /// are the same, but its entries are O(s) instead of O(s²): the eigenvalue solver's error
    /// ε‖A‖κ then falls from about 10⁻⁹ to 10⁻¹³ relative at the fastest modes (which a
    /// finite-difference test of the eigenvalue derivatives needs). Errors where Γ(η)
    /// (`gamma`, its real part) vanishes.
    fn zero_dynamics_matrix(
        &self,
        row: &DVector<T>,
        eta: f64,
        gamma: f64,
    ) -> Result<DMatrix<T>, DynamicsError> {
        let m = self.m;
        let inertia = self.b22() - self.b12() * row.transpose();
        let minv = inertia
            .try_inverse()
            .filter(|_| gamma.abs() > 1e-12)
            .ok_or(DynamicsError::SingularZeroDynamics { eta, gamma })?;
        let stiff = (0..m)
            .map(|i| (to_f64(minv[(i, i)]) * to_f64(self.k[i])).abs())
            .fold(0.0, f64::max);
        let s = if stiff.is_finite() && stiff > 0.0 {
            stiff.sqrt()
        } else {
            1.0
        };
        let st: T = cast(s);
        let mut a = DMatrix::<T>::zeros(2 * m, 2 * m);
        for i in 0..m {
            a[(i, m + i)] = st;
            for j in 0..m {
                a[(m + i, j)] = -minv[(i, j)] * self.k[j] / st;
                a[(m + i, m + j)] = -minv[(i, j)] * self.f[j];
            }
        }
        Ok(a)
    }

    /// The linearization about rest with output y(η) (see [`LinearModel`]).
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] for η outside [0, L],
    /// [`DynamicsError::NotPositiveDefinite`] if B(0) cannot be inverted.
    pub fn linearize(&self, eta: f64) -> Result<LinearModel<T>, DynamicsError> {
        let p = self.link_point(eta)?;
        let m = self.m;
        let n = m + 1;
        let d = self
            .inertia(&vec![T::zero(); m])
            .try_inverse()
            .ok_or(DynamicsError::NotPositiveDefinite)?;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = T::one();
            for j in 1..n {
                a[(n + i, j)] = -d[(i, j)] * self.k[j - 1];
                a[(n + i, n + j)] = -d[(i, j)] * self.f[j - 1];
            }
        }
        let b = DVector::from_fn(2 * n, |i, _| if i >= n { d[(i - n, 0)] } else { T::zero() });
        let c = RowDVector::from_fn(2 * n, |_, j| match j {
            0 => T::one(),
            j if j < n => p.phi_over_eta()[j - 1],
            _ => T::zero(),
        });
        Ok(LinearModel { a, b, c })
    }

    /// The eigenvalues of the zero dynamics for output y(η) in the model's scalar type: those
    /// of the real parts ([`FlexibleArm::zero_dynamics`], same order), each lifted by first-order
    /// perturbation of a simple eigenvalue, λ_T = λ + wᵀ(A_T − A)v / (wᵀv), with v and w the
    /// right and left eigenvectors of the real zero-dynamics matrix A (faer) and A_T the matrix
    /// in `T`, whose real parts are A: for a dual model the dual parts are dλ = wᵀ dA v/(wᵀv).
    /// A repeated eigenvalue (|λ_i − λ_j| < 1e-9 |λ_i|) has no derivative and is refused with
    /// [`DynamicsError::Eigen`].
    ///
    /// # Errors
    /// As [`FlexibleArm::zero_dynamics`], and [`DynamicsError::Eigen`] for a repeated eigenvalue.
    pub fn zero_dynamics_eigenvalues(&self, eta: f64) -> Result<Vec<Complex<T>>, DynamicsError> {
        let row = self.link_point(eta)?.phi_over_eta().clone();
        let gamma = to_f64(self.gamma(eta)?);
        self.lifted_zero_dynamics(&row, eta, gamma)
    }

    /// [`FlexibleArm::zero_dynamics_eigenvalues`] at a position η in the scalar type, so that
    /// a dual η carries dλ/dη (the zero dynamics of y(η) as the output point moves; they grow
    /// without bound as η approaches η*, where Γ vanishes).
    ///
    /// # Errors
    /// As [`FlexibleArm::zero_dynamics_eigenvalues`] (η by its real part).
    pub fn zero_dynamics_eigenvalues_at(&self, eta: T) -> Result<Vec<Complex<T>>, DynamicsError> {
        let row = self.row_at(eta)?;
        let gamma = to_f64(self.gamma_at(eta)?);
        self.lifted_zero_dynamics(&row, to_f64(eta), gamma)
    }

    fn lifted_zero_dynamics(
        &self,
        row: &DVector<T>,
        eta: f64,
        gamma: f64,
    ) -> Result<Vec<Complex<T>>, DynamicsError> {
        if self.m == 0 {
            return Ok(Vec::new());
        }
        let real = self.real_parts();
        let a = self.zero_dynamics_matrix(row, eta, gamma)?;
        let a_re = a.map(to_f64);
        let lift = lift_eigenvalues(&a, &a_re)?;
        // Same order as the f64 zero dynamics of the real parts.
        let reference = real.zero_dynamics(eta)?.eigenvalues;
        let mut out = Vec::with_capacity(reference.len());
        for z in reference {
            let (_, lam) = lift
                .iter()
                .map(|(l, lt)| ((l - z).norm(), lt))
                .min_by(|x, y| x.0.total_cmp(&y.0))
                .ok_or(DynamicsError::Eigen {
                    what: "zero dynamics",
                })?;
            out.push(*lam);
        }
        Ok(out)
    }
}

/// An eigenvalue of the real matrix and its lift to the scalar type.
type LiftedEigenvalue<T> = (Complex<f64>, Complex<T>);

/// Eigenvalues λ of `a_re` (the real parts of `a`) paired with their first-order lifts to
/// `T`: λ + wᵀ(a − a_re)v/(wᵀv) (right eigenvector v of `a_re`, left w = right eigenvector of
/// `a_reᵀ` for the same eigenvalue). Refuses repeated eigenvalues.
fn lift_eigenvalues<T: Scalar>(
    a: &DMatrix<T>,
    a_re: &DMatrix<f64>,
) -> Result<Vec<LiftedEigenvalue<T>>, DynamicsError> {
    let what = "zero-dynamics eigenvalue derivatives";
    let n = a_re.nrows();
    let right = faer_mat(a_re)
        .eigen()
        .map_err(|_| DynamicsError::Eigen { what })?;
    let left = faer_mat(&a_re.transpose())
        .eigen()
        .map_err(|_| DynamicsError::Eigen { what })?;
    let cx = |z: faer::c64| Complex::new(z.re, z.im);
    let lr: Vec<Complex<f64>> = (0..n).map(|k| cx(right.S()[k])).collect();
    let ll: Vec<Complex<f64>> = (0..n).map(|k| cx(left.S()[k])).collect();
    let scale = lr.iter().map(|l| l.norm()).fold(1.0, f64::max);
    let mut out = Vec::with_capacity(n);
    for (k, &lam) in lr.iter().enumerate() {
        if lr
            .iter()
            .enumerate()
            .any(|(j, &o)| j != k && (o - lam).norm() < 1e-9 * scale)
        {
            return Err(DynamicsError::Eigen { what });
        }
        let kl = (0..n)
            .min_by(|&i, &j| (ll[i] - lam).norm().total_cmp(&(ll[j] - lam).norm()))
            .ok_or(DynamicsError::Eigen { what })?;
        let v: Vec<Complex<f64>> = (0..n).map(|i| cx(right.U()[(i, k)])).collect();
        let w: Vec<Complex<f64>> = (0..n).map(|i| cx(left.U()[(i, kl)])).collect();
        let q: Complex<f64> = (0..n).map(|i| w[i] * v[i]).sum();
        if q.norm().is_nan() || q.norm() <= 0.0 {
            return Err(DynamicsError::Eigen { what });
        }
        // s = Σ_ij w_i (a − a_re)_ij v_j, in T (the bracket has zero real part).
        let (mut s_re, mut s_im) = (T::zero(), T::zero());
        for i in 0..n {
            for j in 0..n {
                let d = a[(i, j)] - cast::<T>(a_re[(i, j)]);
                let wv = w[i] * v[j];
                s_re += d * cast::<T>(wv.re);
                s_im += d * cast::<T>(wv.im);
            }
        }
        // s / q = s·conj(q)/|q|².
        let q2 = q.norm_sqr();
        let re =
            cast::<T>(lam.re) + (s_re * cast::<T>(q.re) + s_im * cast::<T>(q.im)) / cast::<T>(q2);
        let im =
            cast::<T>(lam.im) + (s_im * cast::<T>(q.re) - s_re * cast::<T>(q.im)) / cast::<T>(q2);
        out.push((lam, Complex::new(re, im)));
    }
    Ok(out)
}
