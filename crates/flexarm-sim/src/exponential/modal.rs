//! The linear part of an m-mode arm in complex modal form, for the exponential integrator.
//!
//! The model B(δ) q̈ + n + [0; Kδ + Fδ̇] = [τ; 0] (paper §2) is rewritten exactly as
//!
//! B₀ q̈ + [0; Kδ + Fδ̇] = e₁ a + [0; Φ_e] b,  a = τ − n₁ − μ θ̈,  b = M_L θ̇² w,
//!
//! with B₀ = B(0), μ = M_L w², w = Φ_eᵀδ (b₁₁(δ) = b₁₁(0) + μ, n₂ = −b Φ_e). In the
//! coordinates (ψ, δ) with ψ = θ + B₁₂ᵀδ / b₁₁(0) (the hub angle that carries the whole angular
//! momentum of the linear model) the inertia matrix is block diagonal,
//! diag(b₁₁(0), M_r) with M_r = B₂₂ − B₁₂B₁₂ᵀ/b₁₁(0), so
//!
//! b₁₁(0) ψ̈ = a,   M_r δ̈ + F δ̇ + K δ = −B₁₂ a / b₁₁(0) + Φ_e b.
//!
//! The flexible part y = (δ, δ̇) is diagonalized once, y = X z, ż = Λ z + β s₁ + ε s₂ with
//! s₁ = −a/b₁₁(0), s₂ = b, β = X⁻¹[0; M_r⁻¹B₁₂], ε = X⁻¹[0; M_r⁻¹Φ_e]; the non-linear terms
//! need only five linear functionals of y (B₁₂ᵀδ, B₁₂ᵀδ̇, w, ẇ and M_r⁻¹B₁₂ᵀ(Kδ + Fδ̇)), each
//! an O(m) product with z. The eigenproblem is solved on the energy-scaled matrix
//! S A S⁻¹ (δ scaled by √k_i, δ̇ by √(M_r)_ii), whose entries are O(ω) instead of O(ω²).

use flexarm_dynamics::{FlexibleArm, Scalar, to_f64};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// The largest condition number of the modal matrix X (scaled) that is accepted: beyond it
/// the linear part is too close to defective (critically damped modes) for a modal solution.
const MAX_CONDITION: f64 = 1e10;

/// The linear part of an arm model in complex modal form (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct ModalForm {
    /// Number of modes m.
    pub(crate) m: usize,
    /// b₁₁(0).
    pub(crate) b: f64,
    /// M_L.
    pub(crate) payload_mass: f64,
    /// d₁₁(0) = [B₀⁻¹]₁₁ = 1/b + κ/b², κ = B₁₂ᵀM_r⁻¹B₁₂.
    pub(crate) d11: f64,
    /// κ_e = B₁₂ᵀM_r⁻¹Φ_e.
    pub(crate) kappa_e: f64,
    /// B₁₂.
    pub(crate) b12: Vec<f64>,
    /// One eigenvalue of each conjugate pair (Im > 0) and every real one.
    pub(crate) lambda: Vec<C64>,
    /// Rows of X⁻¹ of those eigenvalues (n_r × 2m, row-major), in the original coordinates.
    pub(crate) xinv: Vec<C64>,
    /// β and ε of those eigenvalues.
    pub(crate) beta: Vec<C64>,
    pub(crate) eps: Vec<C64>,
    /// The functionals q(y) = Re Σ_k γ^q_k z_k, q = B₁₂ᵀδ, B₁₂ᵀδ̇, w, ẇ, B₁₂ᵀM_r⁻¹(Kδ + Fδ̇)
    /// (γ includes the factor 2 of a conjugate pair).
    pub(crate) gamma: [Vec<C64>; 5],
    /// δ = V r₀ and δ̇ = V r₁ with r₀ = (Re z₀, Im z₀, Re z₁, …) and r₁ the same of λ∘z
    /// (the eigenvectors of the first-order system are [v_k; λ_k v_k]): m × 2n_r, columns
    /// (w Re v_k, −w Im v_k), w = 2 for a pair and 1 for a real eigenvalue.
    pub(crate) output: faer::Mat<f64>,
}

impl ModalForm {
    /// The modal form of `arm` (its values converted to f64). Errors say why the arm has no
    /// usable modal form (a singular inertia, near-defective modes).
    pub(crate) fn new<T: Scalar>(arm: &FlexibleArm<T>) -> Result<Self, String> {
        let m = arm.modes();
        let zeros = vec![T::zero(); m];
        let b = to_f64(arm.b11(&zeros));
        let v = |d: &DVector<T>| d.iter().map(|x| to_f64(*x)).collect::<Vec<f64>>();
        let b12 = v(arm.b12());
        let k = v(arm.stiffness());
        let f = v(arm.damping());
        let phi = v(arm.tip_values());
        let payload_mass = arm.arm().beam().payload_mass();
        let b22 = arm.b22().map(to_f64);
        let mr = DMatrix::from_fn(m, m, |i, j| b22[(i, j)] - b12[i] * b12[j] / b);
        let mr_inv = mr
            .clone()
            .cholesky()
            .ok_or("the reduced inertia B22 - B12 B12^T / b11(0) is not positive definite")?
            .inverse();
        let hv = DVector::from_column_slice(&b12);
        let q_h = &mr_inv * &hv;
        let q_e = &mr_inv * DVector::from_column_slice(&phi);
        let kappa = hv.dot(&q_h);
        let kappa_e = q_h.dot(&DVector::from_column_slice(&phi));
        let d11 = 1.0 / b + kappa / (b * b);
        let n = 2 * m;
        // Energy scaling of (δ, δ̇).
        let s: Vec<f64> = (0..n)
            .map(|i| {
                let v = if i < m { k[i] } else { mr[(i - m, i - m)] };
                if v > 0.0 && v.is_finite() {
                    v.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        // Ã = S A S⁻¹, A = [0 I; −M_r⁻¹K −M_r⁻¹F].
        let scaled = faer::Mat::<f64>::from_fn(n, n, |i, j| {
            let a = match (i < m, j < m) {
                (true, true) => 0.0,
                (true, false) => f64::from(u8::from(i == j - m)),
                (false, true) => -mr_inv[(i - m, j)] * k[j],
                (false, false) => -mr_inv[(i - m, j - m)] * f[j - m],
            };
            s[i] * a / s[j]
        });
        let eig = scaled
            .eigen()
            .map_err(|e| format!("eigendecomposition of the linear arm failed: {e:?}"))?;
        let undamped = f.iter().all(|&x| x == 0.0);
        let (u, ev) = (eig.U(), eig.S().column_vector());
        // Representatives: Im λ > 0 (a pair, the conjugate is implied) or a real λ.
        let mut reps: Vec<(usize, bool)> = Vec::with_capacity(n);
        let mut count = 0;
        for i in 0..n {
            let l = ev[i];
            let tol = 1e-12 * (l.re.abs() + l.im.abs());
            if l.im > tol {
                reps.push((i, true));
                count += 2;
            } else if l.im.abs() <= tol {
                reps.push((i, false));
                count += 1;
            }
        }
        if count != n {
            return Err(format!(
                "the modal matrix is not conjugate-symmetric ({count} of {n} eigenvalues paired)"
            ));
        }
        // The full scaled modal matrix with exact conjugate columns of the exact form
        // [v; λv] (from the eigensolver's δ-part v), then its inverse.
        let mut x_full = faer::Mat::<faer::c64>::zeros(n, n);
        let mut col = 0;
        for &(i, pair) in &reps {
            let l = if pair {
                ev[i]
            } else {
                faer::c64::new(ev[i].re, 0.0)
            };
            for r in 0..m {
                let mut v = u[(r, i)] * (1.0 / s[r]);
                if !pair {
                    v.im = 0.0;
                }
                let e = [v * s[r], v * l * s[m + r]];
                for (row, e) in [r, m + r].into_iter().zip(e) {
                    x_full[(row, col)] = e;
                    if pair {
                        x_full[(row, col + 1)] = faer::c64::new(e.re, -e.im);
                    }
                }
            }
            col += if pair { 2 } else { 1 };
        }
        let inv = faer::linalg::solvers::DenseSolveCore::inverse(&x_full.partial_piv_lu());
        let norm1 = |a: &faer::Mat<faer::c64>| {
            (0..n)
                .map(|j| (0..n).map(|i| a[(i, j)].norm()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let cond = norm1(&x_full) * norm1(&inv);
        if !(cond.is_finite() && cond < MAX_CONDITION) {
            return Err(format!(
                "the linear arm's modes are nearly defective (condition number of the modal matrix {cond:.2e} > {MAX_CONDITION:.0e}; critically damped modes?)"
            ));
        }
        let nr = reps.len();
        let mut lambda = Vec::with_capacity(nr);
        let mut xinv = Vec::with_capacity(nr * n);
        let mut gamma: [Vec<C64>; 5] = std::array::from_fn(|_| Vec::with_capacity(nr));
        let mut output = faer::Mat::<f64>::zeros(m, 2 * nr);
        let (mut beta, mut eps) = (Vec::with_capacity(nr), Vec::with_capacity(nr));
        let functional = |q: usize, r: usize| -> f64 {
            match (q, r < m) {
                (0, true) => b12[r],
                (1, false) => b12[r - m],
                (2, true) => phi[r],
                (3, false) => phi[r - m],
                (4, true) => k[r] * q_h[r],
                (4, false) => f[r - m] * q_h[r - m],
                _ => 0.0,
            }
        };
        let mut col = 0;
        for (j, &(i, pair)) in reps.iter().enumerate() {
            let mut l = C64::new(ev[i].re, if pair { ev[i].im } else { 0.0 });
            if undamped {
                // F = 0: the linear part is conservative and its spectrum is imaginary; the
                // eigensolver's round-off real parts (~1e-16 ‖Ã‖) would add spurious damping.
                l.re = 0.0;
            }
            lambda.push(l);
            let weight = if pair { 2.0 } else { 1.0 };
            // Column of X (original coordinates) and row of X⁻¹.
            let xcol: Vec<C64> = (0..n)
                .map(|r| {
                    let e = x_full[(r, col)];
                    C64::new(e.re, e.im) / s[r]
                })
                .collect();
            let row: Vec<C64> = (0..n)
                .map(|r| {
                    let e = inv[(col, r)];
                    C64::new(e.re, e.im) * s[r]
                })
                .collect();
            beta.push((0..m).map(|r| row[m + r] * q_h[r]).sum());
            eps.push((0..m).map(|r| row[m + r] * q_e[r]).sum());
            for (q, g) in gamma.iter_mut().enumerate() {
                let sum: C64 = (0..n).map(|r| xcol[r] * functional(q, r)).sum();
                g.push(sum * weight);
            }
            for r in 0..m {
                output[(r, 2 * j)] = weight * xcol[r].re;
                output[(r, 2 * j + 1)] = -weight * xcol[r].im;
            }
            xinv.extend_from_slice(&row);
            col += if pair { 2 } else { 1 };
        }
        Ok(Self {
            m,
            b,
            payload_mass,
            d11,
            kappa_e,
            b12,
            lambda,
            xinv,
            beta,
            eps,
            gamma,
            output,
        })
    }

    /// Number of modal coordinates kept (one per conjugate pair or real eigenvalue).
    pub(crate) fn len(&self) -> usize {
        self.lambda.len()
    }

    /// (ψ, ψ̇, z) of the arm state x = (θ, δ, θ̇, δ̇).
    pub(crate) fn project(&self, x: &[f64], z: &mut [C64]) -> (f64, f64) {
        let m = self.m;
        let (delta, delta_dot) = (&x[1..m + 1], &x[m + 2..2 * m + 2]);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let psi = x[0] + dot(&self.b12, delta) / self.b;
        let psi_dot = x[m + 1] + dot(&self.b12, delta_dot) / self.b;
        let n = 2 * m;
        for (k, zk) in z.iter_mut().enumerate() {
            let row = &self.xinv[k * n..(k + 1) * n];
            let mut acc = C64::new(0.0, 0.0);
            for (r, v) in row[..m].iter().zip(delta) {
                acc += *r * *v;
            }
            for (r, v) in row[m..].iter().zip(delta_dot) {
                acc += *r * *v;
            }
            *zk = acc;
        }
        (psi, psi_dot)
    }

    /// The functional q of z (see [`ModalForm::gamma`]).
    pub(crate) fn functional(&self, q: usize, z: &[C64]) -> f64 {
        self.gamma[q]
            .iter()
            .zip(z)
            .map(|(g, v)| g.re * v.re - g.im * v.im)
            .sum()
    }

    /// x = (θ, δ, θ̇, δ̇) of (ψ, ψ̇, z); `r` (2n_r × 2) and `y` (m × 2) are work buffers.
    /// The one O(m·n_r) operation per sample: a matrix product by faer (SIMD kernels; the
    /// matrix stays in cache between samples).
    pub(crate) fn state(
        &self,
        (psi, psi_dot): (f64, f64),
        z: &[C64],
        r: &mut faer::Mat<f64>,
        y: &mut faer::Mat<f64>,
        x: &mut [f64],
    ) {
        let m = self.m;
        for (k, (zk, l)) in z.iter().zip(&self.lambda).enumerate() {
            let dz = *zk * *l;
            r[(2 * k, 0)] = zk.re;
            r[(2 * k + 1, 0)] = zk.im;
            r[(2 * k, 1)] = dz.re;
            r[(2 * k + 1, 1)] = dz.im;
        }
        faer::linalg::matmul::matmul(
            y.as_mut(),
            faer::Accum::Replace,
            self.output.as_ref(),
            r.as_ref(),
            1.0,
            faer::Par::Seq,
        );
        x[0] = psi - self.functional(0, z) / self.b;
        x[m + 1] = psi_dot - self.functional(1, z) / self.b;
        for i in 0..m {
            x[1 + i] = y[(i, 0)];
            x[m + 2 + i] = y[(i, 1)];
        }
    }
}
