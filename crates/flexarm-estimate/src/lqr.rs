//! The discrete linear-quadratic regulator on a [`SampledModel`], and the tracking law built on
//! it ([`LqrLaw`]).

use crate::{EstimateError, SampledModel, solve_dare};
use flexarm_control::{Controller, Reference};
use flexarm_dynamics::FlexibleArm;
use nalgebra::{Complex, DMatrix, DVector, RowDVector};

/// The discrete LQR gain K_lqr minimizing Σ_k (x_kᵀ Q x_k + r u_k²) for x_{k+1} = Φ x_k + Γ u_k:
/// S = ΦᵀSΦ − ΦᵀSΓ (r + ΓᵀSΓ)⁻¹ ΓᵀSΦ + Q (the DARE, [`solve_dare`]), K = (r + ΓᵀSΓ)⁻¹ ΓᵀSΦ,
/// u_k = −K x_k. With Q = diag(`q`) in the state order (θ, δ₁ … δ_m, θ̇, δ̇₁ … δ̇_m).
///
/// ```
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_estimate::{Lqr, Measurement, SampledModel};
/// let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
/// let model = SampledModel::new(&arm, &[Measurement::encoder(None)], 1e-3)?;
/// let lqr = Lqr::new(&model, &[1e4, 1e4, 1e4, 1.0, 1.0, 1.0], 1.0)?;
/// assert!(lqr.closed_loop_eigenvalues()?.iter().all(|l| l.norm() < 1.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    q: DMatrix<f64>,
    r: f64,
    s: DMatrix<f64>,
    k: RowDVector<f64>,
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
}

impl Lqr {
    /// The regulator of `model` with state weights `q` (2m + 2 entries, ≥ 0) and input weight
    /// `r` (> 0).
    ///
    /// # Errors
    /// [`EstimateError::Shape`] for `q` of the wrong length; [`EstimateError::InvalidParameter`]
    /// for a weight not finite, a negative `q` or `r` ≤ 0; those of [`solve_dare`] (a mode the
    /// weights do not see and the torque cannot stabilize).
    pub fn new(model: &SampledModel, q: &[f64], r: f64) -> Result<Self, EstimateError> {
        let n = model.state_dim();
        if q.len() != n {
            return Err(EstimateError::Shape {
                what: "q",
                expected: (n, 1),
                got: (q.len(), 1),
            });
        }
        if let Some(&bad) = q.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(EstimateError::InvalidParameter {
                name: "q",
                value: bad,
                reason: "every weight must be finite and >= 0",
            });
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(EstimateError::InvalidParameter {
                name: "r",
                value: r,
                reason: "must be finite and > 0",
            });
        }
        let qm = DMatrix::from_diagonal(&DVector::from_column_slice(q));
        let b = DMatrix::from_column_slice(n, 1, model.gamma.as_slice());
        let dare = solve_dare(&model.phi, &b, &qm, &DMatrix::from_element(1, 1, r))?;
        Ok(Self {
            q: qm,
            r,
            k: dare.k.row(0).into_owned(),
            s: dare.x,
            phi: model.phi.clone(),
            gamma: model.gamma.clone(),
        })
    }

    /// Q = diag(q).
    pub fn q(&self) -> &DMatrix<f64> {
        &self.q
    }
    /// r.
    pub fn r(&self) -> f64 {
        self.r
    }
    /// S, the DARE's solution.
    pub fn s(&self) -> &DMatrix<f64> {
        &self.s
    }
    /// K_lqr (a row of 2m + 2).
    pub fn gain(&self) -> &RowDVector<f64> {
        &self.k
    }
    /// The eigenvalues of Φ − Γ K_lqr.
    ///
    /// # Errors
    /// [`EstimateError::Eigen`] if they cannot be computed in f64 (not seen for a gain that
    /// [`Lqr::new`] accepted).
    pub fn closed_loop_eigenvalues(&self) -> Result<Vec<Complex<f64>>, EstimateError> {
        crate::riccati::eigenvalues(
            &(&self.phi - &self.gamma * &self.k),
            "the LQR closed loop Φ − Γ K",
        )
    }
}

/// The LQR tracking law u_k = u_ff,k − K_lqr (x_k − x_d,k) with the desired state
/// x_d = (θ_d, 0, θ̇_d, 0) (the link undeformed) and the rigid-model feedforward
/// u_ff = J ÿ_d, J = b₁₁(0) = I₀ + ρAL³/3 + M_L L² + J_L the arm's inertia about the hub; K_lqr
/// from [`Lqr`]. Run it from an estimate with `flexarm_sim::feedback::Estimated` (LQG).
///
/// ```
/// use flexarm_control::{Controller, Reference};
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_estimate::{Lqr, LqrLaw, Measurement, SampledModel};
/// let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
/// let model = SampledModel::new(&arm, &[Measurement::encoder(None)], 1e-3)?;
/// let mut law = LqrLaw::new(&arm, &Lqr::new(&model, &LqrLaw::DEFAULT_Q, LqrLaw::DEFAULT_R)?);
/// let at_rest = Reference { y: 0.0, y_dot: 0.0, y_ddot: 0.0 };
/// assert_eq!(law.torque(0.0, &[0.0; 6], &at_rest), 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LqrLaw {
    k: Vec<f64>,
    inertia: f64,
    modes: usize,
}

impl LqrLaw {
    /// The default state weights for the paper's two-mode arm, in the state order
    /// (θ, δ₁, δ₂, θ̇, δ̇₁, δ̇₂) (Bryson's rule: 1/x_max² with θ to 1 mrad, δ to 1 mm-scale
    /// 0.003 ft, rates to 10 mrad/s and 0.03 ft/s).
    pub const DEFAULT_Q: [f64; 6] = [1e6, 1.1e5, 1.1e5, 1e4, 1.1e3, 1.1e3];
    /// The default input weight (1/u_max², u_max = 3 ft·lb, the paper's peak torque).
    pub const DEFAULT_R: f64 = 1.0 / 9.0;

    /// The default state weights for an arm of `modes` modes: those of
    /// [`LqrLaw::DEFAULT_Q`] by kind of state (1e6 on θ, 1.1e5 on each δᵢ, 1e4 on θ̇, 1.1e3 on
    /// each δ̇ᵢ), in the state order; for two modes exactly [`LqrLaw::DEFAULT_Q`].
    ///
    /// ```
    /// use flexarm_estimate::LqrLaw;
    /// assert_eq!(LqrLaw::default_q(2), LqrLaw::DEFAULT_Q.to_vec());
    /// assert_eq!(LqrLaw::default_q(1), vec![1e6, 1.1e5, 1e4, 1.1e3]);
    /// ```
    pub fn default_q(modes: usize) -> Vec<f64> {
        let [theta, delta, _, theta_dot, delta_dot, _] = Self::DEFAULT_Q;
        let mut q = vec![theta];
        q.extend(std::iter::repeat_n(delta, modes));
        q.push(theta_dot);
        q.extend(std::iter::repeat_n(delta_dot, modes));
        q
    }

    /// The law on `arm` (for J) with the gain of `lqr`.
    ///
    /// # Panics
    /// If the gain does not have the arm's 2m + 2 entries.
    #[track_caller]
    pub fn new(arm: &FlexibleArm<f64>, lqr: &Lqr) -> Self {
        let n = arm.state_dim();
        assert_eq!(
            lqr.gain().len(),
            n,
            "LqrLaw::new: a gain of {} entries for an arm of {n} states",
            lqr.gain().len()
        );
        Self {
            k: lqr.gain().iter().copied().collect(),
            inertia: arm.b11(&vec![0.0; arm.modes()]),
            modes: arm.modes(),
        }
    }

    /// K_lqr.
    pub fn gain(&self) -> &[f64] {
        &self.k
    }
}

impl Controller<f64> for LqrLaw {
    /// # Panics
    /// If `x` does not have 2m + 2 entries.
    #[track_caller]
    fn torque(&mut self, _t: f64, x: &[f64], r: &Reference<f64>) -> f64 {
        let m = self.modes;
        assert_eq!(
            x.len(),
            2 * m + 2,
            "LqrLaw::torque: a state of {} entries, expected {}",
            x.len(),
            2 * m + 2
        );
        let mut u = self.inertia * r.y_ddot;
        for (j, (&kj, &xj)) in self.k.iter().zip(x).enumerate() {
            let desired = if j == 0 {
                r.y
            } else if j == m + 1 {
                r.y_dot
            } else {
                0.0
            };
            u -= kj * (xj - desired);
        }
        u
    }
    fn state_dim(&self) -> Option<usize> {
        Some(2 * self.modes + 2)
    }
}
