//! The [`Estimator`] trait and the linear estimators on a [`SampledModel`]: the steady-state
//! Kalman filter ([`Kalman`]) and a fixed-gain Luenberger observer ([`Luenberger`]).

use crate::{EstimateError, SampledModel, solve_dare};
use nalgebra::{Complex, DMatrix, DVector};

/// A state estimator run once per sample: from the measurements y_k (taken at t_k) and the
/// torque u_{k−1} held over the sample before (0 at k = 0), the estimate x̂_k of
/// (θ, δ, θ̇, δ̇) that a law of `flexarm-control` then reads instead of the state.
///
/// A measurement not read at this sample (a multi-rate sensor between its readings) is NaN in
/// `y`.
pub trait Estimator {
    /// The estimate x̂_k after reading `y` (p entries) with u_{k−1} = `u_prev`.
    ///
    /// # Panics
    /// Implementations may panic if `y` does not have their p entries.
    fn update(&mut self, y: &[f64], u_prev: f64) -> &[f64];

    /// Starts over from the initial estimate x̂⁻₀ = `x0` (the a-priori estimate of the first
    /// sample). Default: nothing (an estimator without memory).
    fn reset(&mut self, x0: &[f64]) {
        let _ = x0;
    }
}

/// Forwards to the boxed estimator (a scenario's, chosen at run time).
impl<E: Estimator + ?Sized> Estimator for Box<E> {
    fn update(&mut self, y: &[f64], u_prev: f64) -> &[f64] {
        (**self).update(y, u_prev)
    }
    fn reset(&mut self, x0: &[f64]) {
        (**self).reset(x0);
    }
}

/// The linear estimator x̂⁻_k = Φ x̂_{k−1} + Γ u_{k−1},
/// x̂_k = x̂⁻_k + L (y_k − C x̂⁻_k − D u_{k−1}) with a fixed gain L (n × p); a NaN reading
/// contributes no innovation. At k = 0, x̂⁻₀ is the initial estimate.
#[derive(Debug, Clone, PartialEq)]
struct Filter {
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
    c: DMatrix<f64>,
    d: DVector<f64>,
    gain: DMatrix<f64>,
    estimate: DVector<f64>,
    prior: DVector<f64>,
    innovation: DVector<f64>,
    started: bool,
}

impl Filter {
    fn new(model: &SampledModel, gain: DMatrix<f64>) -> Self {
        let n = model.state_dim();
        let p = model.c.nrows();
        Self {
            phi: model.phi.clone(),
            gamma: model.gamma.clone(),
            c: model.c.clone(),
            d: model.d.clone(),
            gain,
            estimate: DVector::zeros(n),
            prior: DVector::zeros(n),
            innovation: DVector::zeros(p),
            started: false,
        }
    }

    #[track_caller]
    fn update(&mut self, y: &[f64], u_prev: f64) -> &[f64] {
        self.update_with(y, u_prev, None)
    }

    /// The update with `gain` instead of the filter's own (a time-varying Kalman gain).
    #[track_caller]
    fn update_with(&mut self, y: &[f64], u_prev: f64, gain: Option<&DMatrix<f64>>) -> &[f64] {
        assert_eq!(
            y.len(),
            self.c.nrows(),
            "Estimator::update: {} measurements given, the model has {}",
            y.len(),
            self.c.nrows()
        );
        if self.started {
            self.prior.gemv(1.0, &self.phi, &self.estimate, 0.0);
            self.prior.axpy(u_prev, &self.gamma, 1.0);
        }
        self.started = true;
        for (i, &yi) in y.iter().enumerate() {
            self.innovation[i] = if yi.is_nan() {
                0.0
            } else {
                yi - self.c.row(i).dot(&self.prior.transpose()) - self.d[i] * u_prev
            };
        }
        self.estimate.copy_from(&self.prior);
        self.estimate
            .gemv(1.0, gain.unwrap_or(&self.gain), &self.innovation, 1.0);
        self.estimate.as_slice()
    }

    fn reset(&mut self, x0: &[f64]) {
        self.prior.copy_from_slice(x0);
        self.estimate.copy_from_slice(x0);
        self.started = false;
    }

    /// The eigenvalues of the estimation error's dynamics, (I − L C) Φ.
    fn error_eigenvalues(&self) -> Result<Vec<Complex<f64>>, EstimateError> {
        let n = self.phi.nrows();
        let m = (DMatrix::identity(n, n) - &self.gain * &self.c) * &self.phi;
        crate::riccati::eigenvalues(&m, "the estimation error's dynamics (I − K C) Φ")
    }
}

/// Joseph's form of the a-posteriori covariance, (I − K C) P (I − K C)ᵀ + K R Kᵀ: symmetric
/// and positive for any gain K.
pub(crate) fn joseph(
    p: &DMatrix<f64>,
    k: &DMatrix<f64>,
    c: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> DMatrix<f64> {
    let n = p.nrows();
    let i_kc = DMatrix::identity(n, n) - k * c;
    &i_kc * p * i_kc.transpose() + k * r * k.transpose()
}

/// The filter gain K = P Cᵀ (C P Cᵀ + R)⁻¹, as (S⁻¹ C P)ᵀ (S = C P Cᵀ + R and P symmetric).
pub(crate) fn filter_gain(
    c: &DMatrix<f64>,
    p: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, EstimateError> {
    let s = c * p * c.transpose() + r;
    Ok(s.lu()
        .solve(&(c * p))
        .ok_or(EstimateError::NotPositiveDefinite {
            what: "C P Cᵀ + R"
        })?
        .transpose())
}

/// The steady-state discrete Kalman filter (Anderson & Moore, *Optimal Filtering*, 1979,
/// ch. 4) on the sampled model x_{k+1} = Φ x_k + Γ (u_k + w_k), y_k = C x_k + D u_{k−1} + v_k,
/// w_k ~ N(0, σ_w²) a torque disturbance held over the sample (σ_w = `process_noise`),
/// v_k ~ N(0, R), R = diag(σᵢ² + qᵢ²/12):
///
/// P = Φ P Φᵀ − Φ P Cᵀ (C P Cᵀ + R)⁻¹ C P Φᵀ + σ_w² Γ Γᵀ (the a-priori covariance, the
/// stabilizing solution, [`solve_dare`] on (Φᵀ, Cᵀ)), K = P Cᵀ (C P Cᵀ + R)⁻¹,
/// prior x̂⁻_k = Φ x̂_{k−1} + Γ u_{k−1}, posterior x̂_k = x̂⁻_k + K (y_k − C x̂⁻_k − D u_{k−1}).
/// The a-posteriori covariance is (I − K C) P. A sample with readings missing (NaN: a
/// multi-rate sensor between its readings) switches to the exact time-varying filter on the
/// rows read (P⁻ = Φ P⁺ Φᵀ + Q, K = P⁻ C_sᵀ (C_s P⁻ C_sᵀ + R_s)⁻¹, Joseph's form for P⁺),
/// which returns to the steady gain once every reading arrives and P⁻ is back at P.
///
/// ```
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_estimate::{Estimator, Kalman, Measurement, SampledModel};
/// let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
/// let sensors = [Measurement::encoder(Some(4096)), Measurement::strain(0.1).noise_std(1e-4)];
/// let mut kf = Kalman::new(SampledModel::new(&arm, &sensors, 1e-3)?, 0.1)?;
/// assert!(kf.estimator_eigenvalues()?.iter().all(|l| l.norm() < 1.0));
/// kf.reset(&[0.0; 6]);
/// let x_hat = kf.update(&[0.001, 0.0], 0.0);
/// assert!(x_hat[0] > 0.0 && x_hat[0] < 0.001);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    model: SampledModel,
    process_noise: f64,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    p: DMatrix<f64>,
    filter: Filter,
    /// The a-posteriori covariance of the last update.
    p_post: DMatrix<f64>,
    /// The steady a-posteriori covariance (I − K C) P.
    p_post_steady: DMatrix<f64>,
    /// Whether the filter is at its steady state (every reading arrived since it last was).
    steady: bool,
}

impl Kalman {
    /// The steady-state filter of `model` with torque disturbance σ_w = `process_noise`.
    ///
    /// # Errors
    /// [`EstimateError::InvalidParameter`] for σ_w not finite and > 0;
    /// [`EstimateError::NotPositiveDefinite`] when R is singular (a measurement without noise
    /// and without quantization: give it a `noise_std`); those of [`solve_dare`] when the
    /// model is not detectable from the measurements (e.g. a strain gauge alone does not see θ).
    pub fn new(model: SampledModel, process_noise: f64) -> Result<Self, EstimateError> {
        if !(process_noise.is_finite() && process_noise > 0.0) {
            return Err(EstimateError::InvalidParameter {
                name: "process_noise",
                value: process_noise,
                reason: "must be finite and > 0",
            });
        }
        let q = model.process_covariance(process_noise);
        let r = model.measurement_covariance();
        let dare = solve_dare(&model.phi.transpose(), &model.c.transpose(), &q, &r)?;
        let p = dare.x;
        let gain = filter_gain(&model.c, &p, &r)?;
        let n = p.nrows();
        let p_post = (DMatrix::identity(n, n) - &gain * &model.c) * &p;
        let filter = Filter::new(&model, gain);
        Ok(Self {
            model,
            process_noise,
            q,
            r,
            p,
            filter,
            p_post: p_post.clone(),
            p_post_steady: p_post,
            steady: true,
        })
    }

    /// The sampled model.
    pub fn model(&self) -> &SampledModel {
        &self.model
    }
    /// σ_w.
    pub fn process_noise(&self) -> f64 {
        self.process_noise
    }
    /// Q = σ_w² Γ Γᵀ.
    pub fn process_covariance(&self) -> &DMatrix<f64> {
        &self.q
    }
    /// R.
    pub fn measurement_covariance(&self) -> &DMatrix<f64> {
        &self.r
    }
    /// The a-priori covariance P (the DARE's solution).
    pub fn prior_covariance(&self) -> &DMatrix<f64> {
        &self.p
    }
    /// The a-posteriori covariance of the last update: the steady (I − K C) P while every
    /// reading arrives at every sample; after a sample with readings missing, that of the
    /// time-varying filter (see [`Kalman`]).
    pub fn posterior_covariance(&self) -> DMatrix<f64> {
        self.p_post.clone()
    }

    /// The update of the time-varying filter, for a sample with readings missing or while the
    /// covariance has not returned to its steady value: P⁻ = Φ P⁺ Φᵀ + Q (the steady P at the
    /// first sample), K = P⁻ C_sᵀ (C_s P⁻ C_sᵀ + R_s)⁻¹ on the rows s read at this sample, and
    /// P⁺ = (I − K C_s) P⁻ (I − K C_s)ᵀ + K R_s Kᵀ.
    fn time_varying_update(&mut self, y: &[f64], u_prev: f64) -> &[f64] {
        let n = self.p.nrows();
        let prior = if self.filter.started {
            &self.model.phi * &self.p_post * self.model.phi.transpose() + &self.q
        } else {
            self.p.clone()
        };
        let present: Vec<usize> = (0..y.len()).filter(|&i| !y[i].is_nan()).collect();
        let mut gain = DMatrix::zeros(n, y.len());
        if !present.is_empty() {
            let cs = self.model.c.select_rows(&present);
            let rs = self.r.select_rows(&present).select_columns(&present);
            // S ⪰ R_s ≻ 0: the solve succeeds (R was checked positive definite).
            let ks = filter_gain(&cs, &prior, &rs).expect("C P Cᵀ + R is positive definite");
            for (c, &i) in present.iter().enumerate() {
                gain.set_column(i, &ks.column(c));
            }
        }
        self.p_post = joseph(&prior, &gain, &self.model.c, &self.r);
        // Back at the steady state when every reading came and P⁻ is the steady P again.
        self.steady =
            present.len() == y.len() && (&prior - &self.p).norm() <= 1e-12 * self.p.norm();
        self.filter.update_with(y, u_prev, Some(&gain))
    }
    /// The gain K (n × p).
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.filter.gain
    }
    /// The eigenvalues of (I − K C) Φ, which the estimation error obeys.
    ///
    /// # Errors
    /// [`EstimateError::Eigen`] if they cannot be computed in f64 (not seen for a gain that
    /// [`Kalman::new`] accepted).
    pub fn estimator_eigenvalues(&self) -> Result<Vec<Complex<f64>>, EstimateError> {
        self.filter.error_eigenvalues()
    }
    /// The innovation y_k − C x̂⁻_k − D u_{k−1} of the last update (0 for a NaN reading).
    pub fn innovation(&self) -> &[f64] {
        self.filter.innovation.as_slice()
    }
}

impl Estimator for Kalman {
    /// # Panics
    /// If `y` does not have one entry per measurement.
    #[track_caller]
    fn update(&mut self, y: &[f64], u_prev: f64) -> &[f64] {
        if self.steady && y.iter().all(|v| !v.is_nan()) {
            return self.filter.update(y, u_prev);
        }
        self.time_varying_update(y, u_prev)
    }
    fn reset(&mut self, x0: &[f64]) {
        self.filter.reset(x0);
        self.p_post.copy_from(&self.p_post_steady);
        self.steady = true;
    }
}

/// A fixed-gain (Luenberger) observer in the same predictor–corrector form as [`Kalman`],
/// whose error dynamics (I − L C) Φ have every eigenvalue of modulus at most `radius`: L is
/// the Kalman gain of the model with Φ scaled by 1/`radius` and unit weights
/// (Q = Γ Γᵀ + 10⁻⁶ I, R = I), the "prescribed degree of stability" design of Anderson &
/// Moore, *Optimal Control* (1990), §3.5: the estimator of (Φ/ρ, C) is stable, so the
/// eigenvalues of (I − L C) Φ lie in |λ| < ρ.
///
/// ```
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_estimate::{Luenberger, Measurement, SampledModel};
/// let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
/// let sensors = [Measurement::encoder(None), Measurement::strain(0.1)];
/// let obs = Luenberger::new(&SampledModel::new(&arm, &sensors, 1e-3)?, 0.99)?;
/// assert!(obs.estimator_eigenvalues()?.iter().all(|l| l.norm() < 0.99));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Luenberger {
    filter: Filter,
}

impl Luenberger {
    /// The observer of `model` with error eigenvalues inside the circle of `radius`.
    ///
    /// # Errors
    /// [`EstimateError::InvalidParameter`] for a radius outside (0, 1]; those of
    /// [`solve_dare`] when the model is not detectable from the measurements.
    pub fn new(model: &SampledModel, radius: f64) -> Result<Self, EstimateError> {
        if !(radius > 0.0 && radius <= 1.0) {
            return Err(EstimateError::InvalidParameter {
                name: "radius",
                value: radius,
                reason: "must lie in (0, 1]",
            });
        }
        let n = model.state_dim();
        let p = model.c.nrows();
        let phi = &model.phi / radius;
        let q = &model.gamma * model.gamma.transpose() + DMatrix::identity(n, n) * 1e-6;
        let r = DMatrix::identity(p, p);
        let dare = solve_dare(&phi.transpose(), &model.c.transpose(), &q, &r)?;
        let gain = filter_gain(&model.c, &dare.x, &r)?;
        Ok(Self {
            filter: Filter::new(model, gain),
        })
    }
    /// The gain L (n × p).
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.filter.gain
    }
    /// The eigenvalues of (I − L C) Φ.
    ///
    /// # Errors
    /// [`EstimateError::Eigen`] if they cannot be computed in f64.
    pub fn estimator_eigenvalues(&self) -> Result<Vec<Complex<f64>>, EstimateError> {
        self.filter.error_eigenvalues()
    }
}

impl Estimator for Luenberger {
    /// # Panics
    /// If `y` does not have one entry per measurement.
    #[track_caller]
    fn update(&mut self, y: &[f64], u_prev: f64) -> &[f64] {
        self.filter.update(y, u_prev)
    }
    fn reset(&mut self, x0: &[f64]) {
        self.filter.reset(x0);
    }
}

/// The normalized autocorrelation of a sequence e at `lag`, r(ℓ) = Σ_k e_k e_{k+ℓ} / Σ_k e_k²:
/// the whiteness test of a filter's innovations (Mehra, "On the identification of variances
/// and adaptive Kalman filtering", IEEE TAC 1970): for an optimal filter the innovations are
/// white, and over N samples r(ℓ) for ℓ ≥ 1 lies within ±1.96/√N with 95 % probability.
/// 0 for a sequence of zeros or a lag at or beyond its length.
///
/// ```
/// use flexarm_estimate::normalized_autocorrelation;
/// let alternating: Vec<f64> = (0..1000).map(|k| if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
/// assert!((normalized_autocorrelation(&alternating, 1) + 0.999).abs() < 1e-12);
/// assert!((normalized_autocorrelation(&alternating, 2) - 0.998).abs() < 1e-12);
/// ```
pub fn normalized_autocorrelation(e: &[f64], lag: usize) -> f64 {
    let energy: f64 = e.iter().map(|v| v * v).sum();
    if energy == 0.0 || lag >= e.len() {
        return 0.0;
    }
    e.iter().zip(&e[lag..]).map(|(a, b)| a * b).sum::<f64>() / energy
}
