//! Stability of the sampled inversion loops over the (η, T_s) plane, and the inversion designed
//! on the sampled model.
//!
//! ## The map
//!
//! [`StabilityMap`] evaluates the growth rate σ(η, T_s) = ln ρ(Φ + ΓK_η)/T_s of
//! [`crate::SampledLoop`] on a grid of output points η (η = 0: closed-loop joint inversion, η > 0:
//! point inversion of y(η), both designed on the `nominal` m-mode model with the paper's
//! gains) and sample times T_s, for a `plant` that may differ from the nominal model (for
//! example by its modal damping). The law's gain K_η does not depend on T_s, so it is computed
//! once per η. Beside it, the continuous-time loop's max Re λ(A + BK_η), whose sign change in
//! η is the continuous-time stability boundary (for the undamped two-mode benchmark, η* of
//! the model: the loop is marginal below it and unstable above).
//!
//! ## Inversion on the sampled model
//!
//! [`sampled_zeros`]: an inversion designed on the zero-order-hold model itself,
//! x_{k+1} = Φx_k + Γu_k, y_k = Cx_k, chooses u_k so that the output error obeys
//! e_{k+1} = α e_k exactly at the samples, u_k = (CΓ)⁻¹(y_{d,k+1} − α e_k − CΦx_k) (CΓ ≠ 0:
//! the sampled model has relative degree 1 although the continuous one has 2). Its closed loop
//! is x_{k+1} = PΦx_k + …, P = I − Γ(CΓ)⁻¹C, whose eigenvalues are α and the n − 1
//! transmission zeros of (Φ, Γ, C): the eigenvalues of PΦ restricted to ker C (PΦ maps into
//! ker C since CP = 0). The design is stable exactly when every sampled zero lies inside the
//! unit circle. For a continuous relative degree of 2 the ZOH adds a sampling zero that tends to
//! −1 as T_s → 0 (Åström, Hagander & Sternby, *Zeros of sampled systems*, Automatica 20, 1984),
//! and the undamped zero dynamics' imaginary-axis zeros map close to the unit circle.
//!
//! Findings on the benchmark arm (tests/analysis/map.rs): for the undamped two-mode model every sampled
//! zero of y(0.9 ft) lies on the unit circle to 1e-9 (a lossless plant's sampled numerator is
//! palindromic, so its zeros pair as z, 1/z̄, and its odd degree puts one at exactly −1): the
//! inversion on the sampled model is marginal, never asymptotically stable. With modal damping
//! c = 0.02 the flexible zeros move inside but the sampling zero moves outside (−1.00369 at
//! 1 ms): that design grows at the Nyquist frequency at σ = 3.69 1/s, faster than the
//! continuous design sampled (σ = −1.25 1/s for the same plant). Designing the inversion on
//! the discretized model does not restore stability; damping in the plant under the
//! continuous design does.
//!
//! ```
//! use flexarm_analysis::map::StabilityMap;
//! use flexarm_dynamics::{Arm, FlexibleArm};
//! let model = FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?;
//! let map = StabilityMap::builder(&model)
//!     .etas(vec![0.0, 0.9])
//!     .sample_times(vec![1e-3])
//!     .compute()?;
//! // Point inversion at the paper's η = 0.9 ft grows when sampled at 1 ms (σ ≈ 1.09 1/s).
//! assert!((map.growth_rate(0, 1) - 1.0915).abs() < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::AnalysisError;
use crate::sampled::{GAIN_STEP, dominant, eigenvalues, feedback_gain, zero_order_hold};
use flexarm_control::{Controller, Gains, InversionOptions, JointInversion, PointInversion};
use flexarm_dynamics::FlexibleArm;
use nalgebra::{Complex, DMatrix, DVector, RowDVector};

/// Builder of a [`StabilityMap`] (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct StabilityMapBuilder<'a> {
    nominal: &'a FlexibleArm<f64>,
    plant: Option<&'a FlexibleArm<f64>>,
    gains: Gains,
    etas: Vec<f64>,
    sample_times: Vec<f64>,
}

impl<'a> StabilityMapBuilder<'a> {
    /// The plant the law acts on (default: the nominal model). It must have the nominal
    /// model's number of modes (the law measures its state).
    pub fn plant(mut self, plant: &'a FlexibleArm<f64>) -> Self {
        self.plant = Some(plant);
        self
    }

    /// The law's gains (default: the paper's k_p = 2500, k_v = 100).
    pub fn gains(mut self, gains: Gains) -> Self {
        self.gains = gains;
        self
    }

    /// The output points η (ft; 0 for joint inversion). Default: 0, 0.1, …, 2.5 ft.
    pub fn etas(mut self, etas: Vec<f64>) -> Self {
        self.etas = etas;
        self
    }

    /// The sample times T_s (s). Default: 21 log-spaced values from 0.1 ms to 10 ms.
    pub fn sample_times(mut self, sample_times: Vec<f64>) -> Self {
        self.sample_times = sample_times;
        self
    }

    /// Evaluates the map. Errors name the first η or T_s that fails (an η outside [0, L], a
    /// sample time that is not finite and > 0, a plant of another size).
    ///
    /// # Errors
    /// [`AnalysisError::Dynamics`] for an η outside [0, L] (or at a zero of Γ for the point
    /// inversion), [`AnalysisError::SampleTime`], [`AnalysisError::StateSize`] and the other errors
    /// of [`crate::SampledLoop::new`].
    pub fn compute(self) -> Result<StabilityMap, AnalysisError> {
        let plant = self.plant.unwrap_or(self.nominal);
        let lin = plant.linearize(0.0)?;
        let n = lin.a.nrows();
        let options = InversionOptions {
            allow_unstable: true,
            ..InversionOptions::default()
        };
        let mut growth = vec![0.0; self.etas.len() * self.sample_times.len()];
        let mut continuous = Vec::with_capacity(self.etas.len());
        for (e, &eta) in self.etas.iter().enumerate() {
            let mut law: Box<dyn Controller<f64>> = if eta == 0.0 {
                Box::new(JointInversion::closed_loop(
                    self.nominal,
                    self.gains,
                    options,
                )?)
            } else {
                Box::new(PointInversion::new(self.nominal, eta, self.gains, options)?)
            };
            let k = feedback_gain(&mut *law, n, GAIN_STEP)?;
            let a_cl = &lin.a + &lin.b * &k;
            let max_re = eigenvalues(&a_cl, "A + B K")?
                .iter()
                .map(|l| l.re)
                .fold(f64::NEG_INFINITY, f64::max);
            continuous.push(max_re);
            for (t, &ts) in self.sample_times.iter().enumerate() {
                // σ of SampledLoop::from_matrices without its continuous-time eigenproblem,
                // which does not depend on T_s (computed once above).
                let (phi, gamma) = zero_order_hold(&lin.a, &lin.b, ts)?;
                let rho = dominant(&eigenvalues(&(phi + gamma * &k), "Phi + Gamma K")?)
                    .map_or(0.0, |l| l.norm());
                growth[t * self.etas.len() + e] = rho.ln() / ts;
            }
        }
        Ok(StabilityMap {
            etas: self.etas,
            sample_times: self.sample_times,
            growth,
            continuous,
            eta_star: self.nominal.eta_star()?,
        })
    }
}

/// Growth rates σ(η, T_s) of the sampled inversion loops on a grid (see the
/// [module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityMap {
    etas: Vec<f64>,
    sample_times: Vec<f64>,
    /// σ, row-major by sample time.
    growth: Vec<f64>,
    continuous: Vec<f64>,
    eta_star: Option<f64>,
}

impl StabilityMap {
    /// A builder for the laws designed on `nominal`.
    pub fn builder(nominal: &FlexibleArm<f64>) -> StabilityMapBuilder<'_> {
        StabilityMapBuilder {
            nominal,
            plant: None,
            gains: Gains::de_luca_siciliano_1989(),
            etas: (0..=25).map(|i| 0.1 * i as f64).collect(),
            sample_times: (0..=20)
                .map(|i| 1e-4 * 10f64.powf(i as f64 / 10.0))
                .collect(),
        }
    }

    /// The output points η (ft).
    pub fn etas(&self) -> &[f64] {
        &self.etas
    }

    /// The sample times T_s (s).
    pub fn sample_times(&self) -> &[f64] {
        &self.sample_times
    }

    /// σ (1/s) at sample time index `t` and output point index `e`.
    ///
    /// # Panics
    /// If an index is out of range.
    #[track_caller]
    pub fn growth_rate(&self, t: usize, e: usize) -> f64 {
        assert!(t < self.sample_times.len() && e < self.etas.len());
        self.growth[t * self.etas.len() + e]
    }

    /// max Re λ(A + BK) (1/s) of the continuous-time loop at output point index `e`.
    ///
    /// # Panics
    /// If the index is out of range.
    #[track_caller]
    pub fn continuous_max_real_part(&self, e: usize) -> f64 {
        self.continuous[e]
    }

    /// The continuous-time stability boundary: the first grid η whose continuous loop has
    /// max Re λ > `1e-9` 1/s (round-off of the marginal loops excluded), if any.
    pub fn continuous_boundary(&self) -> Option<f64> {
        self.etas
            .iter()
            .zip(&self.continuous)
            .find(|&(_, &re)| re > 1e-9)
            .map(|(&eta, _)| eta)
    }

    /// η* of the nominal model (the first zero of Γ(η)), if it has one in (0, L].
    pub fn eta_star(&self) -> Option<f64> {
        self.eta_star
    }

    /// For sample time index `t`, the largest grid η such that the loop is stable (σ < 0) at
    /// it and at every smaller grid η; None if the first grid point is not stable.
    ///
    /// # Panics
    /// If the index is out of range.
    #[track_caller]
    pub fn stable_up_to(&self, t: usize) -> Option<f64> {
        let row = &self.growth[t * self.etas.len()..(t + 1) * self.etas.len()];
        let stable = row.iter().take_while(|&&s| s < 0.0).count();
        (stable > 0).then(|| self.etas[stable - 1])
    }
}

/// The transmission zeros of the sampled model (Φ, Γ, C) of ẋ = Ax + Bu, y = Cx under a
/// zero-order hold of period `sample_time`: the closed-loop eigenvalues (besides the error
/// pole α) of the inversion designed on that model (see the [module docs](self)).
///
/// Computed as the eigenvalues of Nᵀ(I − Γ(CΓ)⁻¹C)ΦN, N an orthonormal basis of ker C from a
/// Householder reflector (a dozen lines, so no dependency for it). Errors when CΓ vanishes to
/// round-off (no relative degree 1) and as [`zero_order_hold`].
///
/// ```
/// use flexarm_analysis::sampled_zeros;
/// use nalgebra::{DMatrix, DVector, RowDVector};
/// // The double integrator 1/s²: its zero-order-hold model T²(z + 1)/(2(z − 1)²) has its
/// // sampling zero at −1 for every T.
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
/// let b = DVector::from_vec(vec![0.0, 1.0]);
/// let c = RowDVector::from_vec(vec![1.0, 0.0]);
/// let z = sampled_zeros(&a, &b, &c, 1e-3)?;
/// assert!((z[0].re + 1.0).abs() < 1e-12 && z[0].im.abs() < 1e-12);
/// # Ok::<(), flexarm_analysis::AnalysisError>(())
/// ```
///
/// # Errors
/// [`AnalysisError::RelativeDegree`] when CΓ vanishes, and those of [`zero_order_hold`].
pub fn sampled_zeros(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &RowDVector<f64>,
    sample_time: f64,
) -> Result<Vec<Complex<f64>>, AnalysisError> {
    let (phi, gamma) = zero_order_hold(a, b, sample_time)?;
    let n = a.nrows();
    let cg = (c * &gamma)[(0, 0)];
    let scale = c.norm() * gamma.norm();
    if cg.is_nan() || cg.abs() <= 1e-14 * scale {
        return Err(AnalysisError::RelativeDegree {
            sample_time,
            c_gamma: cg,
        });
    }
    // P = I − Γ(CΓ)⁻¹C, then PΦ.
    let p = DMatrix::identity(n, n) - &gamma * c / cg;
    let p_phi = p * phi;
    // Householder H = I − 2vvᵀ/(vᵀv) with H cᵀ = ∓‖c‖e₁: its columns 2..n span ker C.
    let mut v = c.transpose();
    let norm = c.norm();
    v[0] += norm.copysign(v[0]);
    let h = DMatrix::identity(n, n) - &v * v.transpose() * (2.0 / v.norm_squared());
    let basis = h.columns(1, n - 1).into_owned();
    let reduced = basis.transpose() * p_phi * &basis;
    eigenvalues(&reduced, "the sampled zero dynamics")
}
