//! Zero dynamics (paper §3.2, §4), linearization about rest and transmission zeros (f64).

use crate::{DynamicsError, FlexibleArm};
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
/// (paper §4; DESIGN §3), i.e. δ̈ = −M(η)⁻¹(Kδ + Fδ̇) with M(η) = B₂₂ − B₁₂Φᵀ(η/L)/η.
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
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// A (2m+2 square).
    pub a: DMatrix<f64>,
    /// B (2m+2).
    pub b: DVector<f64>,
    /// C (row of 2m+2).
    pub c: RowDVector<f64>,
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

impl LinearModel {
    /// Eigenvalues of A.
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, DynamicsError> {
        eigenvalues(&self.a, "poles")
    }

    /// Transmission zeros of (A, B, C): the finite generalized eigenvalues s of the Rosenbrock
    /// pencil [A B; C 0] − s[I 0; 0 0] (faer's QZ). Eigenvalues with |s| beyond 10⁸(1 + ‖A‖)
    /// are the pencil's infinite ones (three here: relative degree two plus the border) and are
    /// dropped.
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
    pub fn zero_dynamics_inertia(&self, eta: f64) -> Result<DMatrix<f64>, DynamicsError> {
        let p = self.link_point(eta)?;
        Ok(self.b22() - self.b12() * p.phi_over_eta().transpose())
    }

    /// Eigenvalues and stability of the zero dynamics for output y(η), η ∈ [0, L]
    /// (η = 0 is the joint output of §3.2). Errors where Γ(η) vanishes (singular M(η)).
    pub fn zero_dynamics(&self, eta: f64) -> Result<ZeroDynamics, DynamicsError> {
        let gamma = self.gamma(eta)?;
        let m = self.m;
        if m == 0 {
            return Ok(ZeroDynamics {
                eta,
                gamma,
                eigenvalues: Vec::new(),
                stability: Stability::AsymptoticallyStable,
            });
        }
        let minv = self
            .zero_dynamics_inertia(eta)?
            .try_inverse()
            .filter(|_| gamma.abs() > 1e-12)
            .ok_or(DynamicsError::SingularZeroDynamics { eta, gamma })?;
        let mut a = DMatrix::zeros(2 * m, 2 * m);
        for i in 0..m {
            a[(i, m + i)] = 1.0;
            for j in 0..m {
                a[(m + i, j)] = -minv[(i, j)] * self.k[j];
                a[(m + i, m + j)] = -minv[(i, j)] * self.f[j];
            }
        }
        let eigenvalues = eigenvalues(&a, "zero dynamics")?;
        let stability = Stability::of(&eigenvalues);
        Ok(ZeroDynamics {
            eta,
            gamma,
            eigenvalues,
            stability,
        })
    }

    /// The linearization about rest with output y(η) (see [`LinearModel`]).
    pub fn linearize(&self, eta: f64) -> Result<LinearModel, DynamicsError> {
        let p = self.link_point(eta)?;
        let m = self.m;
        let n = m + 1;
        let d = self
            .inertia(&vec![0.0; m])?
            .try_inverse()
            .ok_or(DynamicsError::NotPositiveDefinite)?;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 1..n {
                a[(n + i, j)] = -d[(i, j)] * self.k[j - 1];
                a[(n + i, n + j)] = -d[(i, j)] * self.f[j - 1];
            }
        }
        let b = DVector::from_fn(2 * n, |i, _| if i >= n { d[(i - n, 0)] } else { 0.0 });
        let c = RowDVector::from_fn(2 * n, |_, j| match j {
            0 => 1.0,
            j if j < n => p.phi_over_eta()[j - 1],
            _ => 0.0,
        });
        Ok(LinearModel { a, b, c })
    }
}
