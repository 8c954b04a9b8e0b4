//! The inverse inertia D(δ) = B(δ)⁻¹ in the paper's block form, and forward dynamics — each in
//! an O(m) structured form and a dense O(m³) form kept for cross-checking.

use crate::model::c;
use crate::{DynamicsError, FlexibleArm, Scalar};
use nalgebra::{DMatrix, DVector};

/// The blocks of D(δ) = B(δ)⁻¹ = [d₁₁ D₁₂ᵀ; D₁₂ D₂₂] (paper §2):
/// d₁₁ = 1/(b₁₁ − B₁₂ᵀB₂₂⁻¹B₁₂), D₁₂ = −Δ⁻¹B₁₂/b₁₁, D₂₂ = Δ⁻¹, Δ = B₂₂ − B₁₂B₁₂ᵀ/b₁₁.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseInertia<T: Scalar> {
    /// d₁₁(δ).
    pub d11: T,
    /// D₁₂(δ) (m entries).
    pub d12: DVector<T>,
    /// D₂₂(δ) = Δ⁻¹(δ) (m × m).
    pub d22: DMatrix<T>,
    /// Δ(δ) = B₂₂ − B₁₂B₁₂ᵀ/b₁₁(δ) (m × m).
    pub delta_matrix: DMatrix<T>,
}

/// Generalized accelerations (θ̈, δ̈).
#[derive(Debug, Clone, PartialEq)]
pub struct Accelerations<T: Scalar> {
    /// θ̈ (rad/s²).
    pub theta_ddot: T,
    /// δ̈ (m entries).
    pub delta_ddot: DVector<T>,
}

impl<T: Scalar> FlexibleArm<T> {
    /// d₁₁(δ) = 1/(b₁₁(δ) − B₁₂ᵀB₂₂⁻¹B₁₂) (paper §2), O(m). The denominator is at least
    /// b₁₁(0) − B₁₂ᵀB₂₂⁻¹B₁₂, which construction checks to be positive.
    ///
    /// # Panics
    /// If `delta` does not have m entries.
    #[track_caller]
    pub fn d11(&self, delta: &[T]) -> T {
        T::one() / (self.b11(delta) - self.b12_g)
    }

    /// D₁₂(δ) = −d₁₁(δ) B₂₂⁻¹B₁₂ (equal to the paper's −Δ⁻¹B₁₂/b₁₁), O(m).
    ///
    /// # Panics
    /// If `delta` does not have m entries.
    #[track_caller]
    pub fn d12(&self, delta: &[T]) -> DVector<T> {
        let d11 = self.d11(delta);
        self.g.map(|g| -d11 * g)
    }

    /// All blocks of D(δ) by the structured path: D₁₂ = −d₁₁ g and
    /// D₂₂ = B₂₂⁻¹ + d₁₁ g gᵀ with g = B₂₂⁻¹B₁₂ (block inversion via the Schur complement of
    /// B₂₂); B₂₂⁻¹ itself from the Woodbury identity. O(m) per entry, O(m²) to fill D₂₂ and Δ.
    ///
    /// # Panics
    /// If `delta` does not have m entries.
    #[track_caller]
    pub fn inverse_inertia_blocks(&self, delta: &[T]) -> InverseInertia<T> {
        let b11 = self.b11(delta);
        let d11 = T::one() / (b11 - self.b12_g);
        let m = self.m;
        let mut d22 = DMatrix::zeros(m, m);
        let mut col = vec![T::zero(); m];
        for j in 0..m {
            self.b22_solve_with(|i| if i == j { T::one() } else { T::zero() }, &mut col);
            for i in 0..m {
                d22[(i, j)] = col[i] + d11 * self.g[i] * self.g[j];
            }
        }
        let b22 = self.b22();
        let delta_matrix =
            DMatrix::from_fn(m, m, |i, j| b22[(i, j)] - self.b12[i] * self.b12[j] / b11);
        InverseInertia {
            d11,
            d12: self.g.map(|g| -d11 * g),
            d22,
            delta_matrix,
        }
    }

    /// The same blocks by dense inversion of B(δ) (O(m³)), for cross-checking.
    ///
    /// # Errors
    /// [`DynamicsError::NotPositiveDefinite`] if the dense inversion fails (B(δ) numerically
    /// singular).
    ///
    /// # Panics
    /// If `delta` does not have m entries.
    #[track_caller]
    pub fn inverse_inertia_blocks_dense(
        &self,
        delta: &[T],
    ) -> Result<InverseInertia<T>, DynamicsError> {
        let b = self.inertia(delta);
        let b11 = b[(0, 0)];
        let d = b.try_inverse().ok_or(DynamicsError::NotPositiveDefinite)?;
        let m = self.m;
        let b22 = self.b22();
        Ok(InverseInertia {
            d11: d[(0, 0)],
            d12: DVector::from_fn(m, |i, _| d[(i + 1, 0)]),
            d22: DMatrix::from_fn(m, m, |i, j| d[(i + 1, j + 1)]),
            delta_matrix: DMatrix::from_fn(m, m, |i, j| {
                b22[(i, j)] - self.b12[i] * self.b12[j] / b11
            }),
        })
    }

    /// Forward dynamics in O(m) without allocation: for the state x = (θ, δ, θ̇, δ̇) and joint
    /// torque u, writes δ̈ into `delta_ddot` and returns θ̈, from
    /// [θ̈; δ̈] = D(δ)([u; 0] − [n₁; n₂] − [0; Kδ + Fδ̇]) (paper §2):
    /// with r₁ = u − n₁ and r₂ = −n₂ − Kδ − Fδ̇,
    /// θ̈ = d₁₁(δ)(r₁ − gᵀr₂) and δ̈ = B₂₂⁻¹r₂ − g θ̈, g = B₂₂⁻¹B₁₂.
    ///
    /// ```
    /// use flexarm_dynamics::{Arm, FlexibleArm};
    /// let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    /// let mut delta_ddot = [0.0; 2];
    /// let theta_ddot = model.forward_dynamics_into(&[0.0; 6], 1.0, &mut delta_ddot);
    /// assert_eq!(theta_ddot, model.d11(&[0.0, 0.0])); // at rest θ̈ = d₁₁(0) u
    /// # Ok::<(), flexarm_dynamics::DynamicsError>(())
    /// ```
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries or `delta_ddot` m.
    #[track_caller]
    pub fn forward_dynamics_into(&self, x: &[T], u: T, delta_ddot: &mut [T]) -> T {
        Self::assert_len("state", x.len(), self.state_dim());
        Self::assert_len("delta_ddot", delta_ddot.len(), self.m);
        self.forward_dynamics_unchecked(x, u, delta_ddot)
    }

    // Parallel arrays walked by index in the hot loop (clearer than a five-way zip).
    #[allow(clippy::needless_range_loop)]
    pub(crate) fn forward_dynamics_unchecked(&self, x: &[T], u: T, out: &mut [T]) -> T {
        let m = self.m;
        let (theta_dot, delta, delta_dot) = (x[m + 1], &x[1..m + 1], &x[m + 2..]);
        let w = self.tip_deflection_unchecked(delta);
        let wd = self.tip_deflection_unchecked(delta_dot);
        let two: T = c(2.0);
        let n1 = two * self.payload_mass * theta_dot * w * wd;
        // −n₂ = M_L θ̇² (Φ_eᵀδ) Φ_e.
        let s = self.payload_mass * theta_dot * theta_dot * w;
        let (phi, k, f, g) = (
            self.phi_e.as_slice(),
            self.k.as_slice(),
            self.f.as_slice(),
            self.g.as_slice(),
        );
        let r2 = |i: usize| s * phi[i] - k[i] * delta[i] - f[i] * delta_dot[i];
        let mut g_r2 = T::zero();
        let out = &mut out[..m];
        for i in 0..m {
            out[i] = r2(i);
            g_r2 += g[i] * out[i];
        }
        let b11 = self.b11_rigid + self.payload_mass * w * w - self.b12_g;
        let theta_ddot = (u - n1 - g_r2) / b11;
        self.b22_parts.solve_in_place(out);
        if self.b22_parts.refines() {
            self.b22_parts.refine_step(&r2, out);
        }
        for (o, g) in out.iter_mut().zip(self.g.iter()) {
            *o -= *g * theta_ddot;
        }
        theta_ddot
    }

    /// Forward dynamics (θ̈, δ̈) by the structured O(m) path; see
    /// [`FlexibleArm::forward_dynamics_into`].
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries.
    #[track_caller]
    pub fn forward_dynamics(&self, x: &[T], u: T) -> Accelerations<T> {
        let mut delta_ddot = DVector::zeros(self.m);
        let theta_ddot = self.forward_dynamics_into(x, u, delta_ddot.as_mut_slice());
        Accelerations {
            theta_ddot,
            delta_ddot,
        }
    }

    /// Forward dynamics by a dense LU solve of B(δ) q̈ = [u − n₁; −n₂ − Kδ − Fδ̇] (O(m³)), for
    /// cross-checking.
    ///
    /// # Errors
    /// [`DynamicsError::NotPositiveDefinite`] if the LU solve fails (B(δ) numerically
    /// singular).
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries.
    #[track_caller]
    pub fn forward_dynamics_dense(&self, x: &[T], u: T) -> Result<Accelerations<T>, DynamicsError> {
        Self::assert_len("state", x.len(), self.state_dim());
        let m = self.m;
        let (theta_dot, delta, delta_dot) = (x[m + 1], &x[1..m + 1], &x[m + 2..]);
        let b = self.inertia(delta);
        let n2 = self.n2(theta_dot, delta);
        let mut rhs = DVector::zeros(m + 1);
        rhs[0] = u - self.n1(theta_dot, delta, delta_dot);
        for i in 0..m {
            rhs[i + 1] = -n2[i] - self.k[i] * delta[i] - self.f[i] * delta_dot[i];
        }
        let q = b
            .lu()
            .solve(&rhs)
            .ok_or(DynamicsError::NotPositiveDefinite)?;
        Ok(Accelerations {
            theta_ddot: q[0],
            delta_ddot: DVector::from_fn(m, |i, _| q[i + 1]),
        })
    }

    /// Total energy E = ½ q̇ᵀB(δ)q̇ + ½ δᵀKδ of the state x.
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries.
    #[track_caller]
    pub fn energy(&self, x: &[T]) -> T {
        Self::assert_len("state", x.len(), self.state_dim());
        let m = self.m;
        let (delta, qd) = (&x[1..m + 1], &x[m + 1..]);
        let b = self.inertia(delta);
        let qd = DVector::from_column_slice(qd);
        let half: T = c(0.5);
        let v = self
            .k
            .iter()
            .zip(delta)
            .fold(T::zero(), |v, (k, d)| v + *k * *d * *d);
        half * (qd.dot(&(&b * &qd)) + v)
    }

    /// The power balance dE/dt = u θ̇ − δ̇ᵀFδ̇ that the model must satisfy at state x.
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries.
    #[track_caller]
    pub fn power(&self, x: &[T], u: T) -> T {
        Self::assert_len("state", x.len(), self.state_dim());
        let m = self.m;
        let mut p = u * x[m + 1];
        for i in 0..m {
            p -= self.f[i] * x[m + 2 + i] * x[m + 2 + i];
        }
        p
    }
}
