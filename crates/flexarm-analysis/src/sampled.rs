//! Sampled-data stability of the linearized closed loops (controller every T_s, torque held by a
//! zero-order hold).
//!
//! ## Equations
//!
//! The m-mode model linearized at rest (x = (θ, δ, θ̇, δ̇) = 0, u = 0) is ẋ = A x + B u
//! ([`flexarm_dynamics::LinearModel`], from `FlexibleArm::linearize`; its output row C is not
//! used here). With the torque u_k held on [t_k, t_k + T_s) the state at the sample instants
//! obeys exactly
//!
//! x_{k+1} = Φ x_k + Γ u_k,  Φ = e^{A T_s},  Γ = ∫₀^{T_s} e^{As} ds B,
//!
//! and both come from one matrix exponential (nalgebra's Padé + scaling and squaring):
//!
//! exp([A B; 0 0] T_s) = [Φ Γ; 0 1].
//!
//! A law u = κ(t, x, r) with the reference at rest (y_d = ẏ_d = ÿ_d = 0) is linearized by
//! central differences, K_j = (κ(x + h e_j) − κ(x − h e_j))/(2h) at x = 0 (the laws are smooth;
//! the error is O(h²) plus round-off O(ε/h)). The sampled closed loop is
//!
//! x_{k+1} = (Φ + Γ K) x_k,
//!
//! with spectral radius ρ = max |λ(Φ + ΓK)|, growth rate σ = ln ρ / T_s (1/s; > 0: unstable,
//! the dominant mode grows like e^{σt}) and dominant frequency |arg λ_dom| / T_s (rad/s; at
//! most π/T_s). The continuous-time loop ẋ = (A + BK) x is its T_s → 0 limit: λ(Φ + ΓK) ≈
//! e^{λ(A+BK) T_s}.
//!
//! ## Findings on the benchmark arm (paper gains k_p = 2500, k_v = 100; tests/analysis/sampled.rs)
//!
//! * Point inversion, 0 < η < η*: the continuous loop is marginal (the undamped zero dynamics),
//!   the sampled one grows — at 1 ms σ = 0.017 1/s (η = 0.05 ft) … 40 1/s (η = 1.8 ft); at
//!   η = 0.9 ft σ = 1.0915 1/s at ω = 122.44 rad/s (19.49 Hz), confirmed by a 20 s simulation of
//!   the nonlinear plant (1.0923 1/s). σ grows with T_s (0.104 1/s at 0.1 ms, 6.5 1/s at 5 ms).
//! * Joint inversion (η = 0) is *not* marginal when sampled: ρ − 1 = 3.8·10⁻⁷ at 1 ms, a slow
//!   growth σ ≈ 0.38·T_s 1/s² of the 13.457 rad/s zero-dynamics mode.
//! * PD and PD + feedforward (identical at rest): stable, σ = −0.028 1/s at 13.41 rad/s.
//!
//! ```
//! use flexarm_analysis::SampledLoop;
//! use flexarm_control::{Gains, InversionOptions, JointInversion};
//! use flexarm_dynamics::{Arm, FlexibleArm};
//! let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?;
//! let mut law = JointInversion::closed_loop(&arm, Gains::de_luca_siciliano_1989(), InversionOptions::default())?;
//! let sampled = SampledLoop::new(&arm, &mut law, 1e-3)?;
//! // Joint inversion sampled at 1 ms: ρ − 1 ≈ 3.8e-7, a growth of 3.8e-4 1/s.
//! let growth = sampled.growth_rate();
//! assert!(growth > 0.0 && growth < 1e-3);
//! assert!((sampled.dominant_frequency() - 13.457).abs() < 1e-2); // rad/s
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::AnalysisError;
use flexarm_control::{Controller, Reference};
use flexarm_dynamics::FlexibleArm;
use nalgebra::{Complex, DMatrix, DVector, RowDVector};

/// The largest 1-norm of [A B; 0 0]·T_s that [`zero_order_hold`] exponentiates (see there).
const MAX_EXPONENT_NORM: f64 = 1e30;

/// The default central-difference step of [`SampledLoop::new`] (absolute, in the state's units).
pub const GAIN_STEP: f64 = 1e-6;

/// The exact zero-order-hold discretization (Φ, Γ) of ẋ = A x + B u over one period
/// `sample_time`, from the single exponential exp([A B; 0 0] T_s) = [Φ Γ; 0 1]. Errors on a
/// sample time that is not finite and > 0, and when the exponential overflows.
///
/// # Errors
/// [`AnalysisError::SampleTime`] for a sample time that is not finite and > 0,
/// [`AnalysisError::NonFiniteDiscretization`] when A T_s or B T_s has an entry that is not
/// finite or a 1-norm beyond 1e30, or the exponential overflows.
pub fn zero_order_hold(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    sample_time: f64,
) -> Result<(DMatrix<f64>, DVector<f64>), AnalysisError> {
    check_sample_time(sample_time)?;
    let n = a.nrows();
    let mut aug = DMatrix::zeros(n + 1, n + 1);
    aug.view_mut((0, 0), (n, n)).copy_from(a);
    aug.view_mut((0, n), (n, 1)).copy_from(b);
    let scaled = aug * sample_time;
    // nalgebra's exponential picks its squarings from ‖A^8‖^(1/8): with an entry that is not
    // finite, or a 1-norm beyond about 1e38 (where A^8 overflows), it asks for u64::MAX of
    // them and does not return. 1e30 keeps a margin; an arm that fast times T_s (frequencies
    // of 1e30 rad/s at 1 ms) has no discretization worth computing in f64 anyway.
    let norm1 = (0..n + 1)
        .map(|j| scaled.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(
            0.0,
            |a: f64, b| if b.is_nan() { f64::NAN } else { a.max(b) },
        );
    if norm1.is_nan() || norm1 > MAX_EXPONENT_NORM {
        return Err(AnalysisError::NonFiniteDiscretization { sample_time });
    }
    let e = scaled.exp();
    let phi = e.view((0, 0), (n, n)).into_owned();
    let gamma = e.column(n).rows(0, n).into_owned();
    if phi.iter().chain(gamma.iter()).any(|v| !v.is_finite()) {
        return Err(AnalysisError::NonFiniteDiscretization { sample_time });
    }
    Ok((phi, gamma))
}

fn check_sample_time(sample_time: f64) -> Result<(), AnalysisError> {
    if sample_time.is_finite() && sample_time > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::SampleTime { value: sample_time })
    }
}

/// The reference at rest: y_d = ẏ_d = ÿ_d = 0.
pub fn rest_reference() -> Reference<f64> {
    Reference {
        y: 0.0,
        y_dot: 0.0,
        y_ddot: 0.0,
    }
}

/// K = ∂u/∂x of `controller.torque(0, x, rest)` at x = 0 (a state of `n` entries) by central
/// differences with step `step`: K_j = (u(h e_j) − u(−h e_j))/(2h). The controller is reset
/// first.
///
/// # Errors
/// [`AnalysisError::Step`] for a step that is not finite and > 0, [`AnalysisError::StateSize`] for
/// a law that wants another state size, [`AnalysisError::NonFiniteGain`] for a gain that is not
/// finite.
pub fn feedback_gain(
    controller: &mut dyn Controller<f64>,
    n: usize,
    step: f64,
) -> Result<RowDVector<f64>, AnalysisError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(AnalysisError::Step { value: step });
    }
    if let Some(dim) = controller.state_dim() {
        if dim != n {
            return Err(AnalysisError::StateSize {
                controller: dim,
                plant: n,
            });
        }
    }
    controller.reset();
    gain_at(controller, 0.0, &vec![0.0; n], &rest_reference(), step)
}

/// ∂u/∂x of `controller.torque(t, x, r)` at `x` by central differences of step `step`
/// (the loop of [`feedback_gain`], at any state and time). Errors with
/// [`AnalysisError::NonFiniteGain`] naming the first entry that is not finite.
pub(crate) fn gain_at(
    controller: &mut dyn Controller<f64>,
    t: f64,
    x: &[f64],
    r: &Reference<f64>,
    step: f64,
) -> Result<RowDVector<f64>, AnalysisError> {
    let n = x.len();
    let mut xs = x.to_vec();
    let mut k = RowDVector::zeros(n);
    for j in 0..n {
        xs[j] = x[j] + step;
        let up = controller.torque(t, &xs, r);
        xs[j] = x[j] - step;
        let down = controller.torque(t, &xs, r);
        xs[j] = x[j];
        let g = (up - down) / (2.0 * step);
        if !g.is_finite() {
            return Err(AnalysisError::NonFiniteGain { index: j, value: g });
        }
        k[j] = g;
    }
    Ok(k)
}

/// The dominant eigenvalue of a discrete loop: the largest |λ|, of a conjugate pair the one
/// with arg λ ≥ 0 (None for none).
pub(crate) fn dominant(eigenvalues: &[Complex<f64>]) -> Option<Complex<f64>> {
    eigenvalues
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)))
}

pub(crate) fn eigenvalues(
    a: &DMatrix<f64>,
    what: &'static str,
) -> Result<Vec<Complex<f64>>, AnalysisError> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let m = faer::Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    let ev = m.eigenvalues().map_err(|_| AnalysisError::Eigen { what })?;
    let mut out: Vec<Complex<f64>> = ev.iter().map(|z| Complex::new(z.re, z.im)).collect();
    out.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
    Ok(out)
}

/// The linearized sampled-data closed loop x_{k+1} = (Φ + ΓK) x_k of an m-mode arm under a law
/// (see the [module docs](self) for the equations), with the continuous-time loop A + BK for
/// comparison. The controller measures the plant's state, so both have the same m.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLoop {
    sample_time: f64,
    a: DMatrix<f64>,
    b: DVector<f64>,
    k: RowDVector<f64>,
    rest_torque: f64,
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
    discrete: Vec<Complex<f64>>,
    continuous: Vec<Complex<f64>>,
}

impl SampledLoop {
    /// The loop of `plant` under `controller` sampled every `sample_time` (s), with the gain
    /// by central differences of step [`GAIN_STEP`].
    ///
    /// # Errors
    /// As [`SampledLoop::with_step`].
    pub fn new(
        plant: &FlexibleArm<f64>,
        controller: &mut dyn Controller<f64>,
        sample_time: f64,
    ) -> Result<Self, AnalysisError> {
        Self::with_step(plant, controller, sample_time, GAIN_STEP)
    }

    /// As [`SampledLoop::new`] with the finite-difference step `step`.
    ///
    /// # Errors
    /// [`AnalysisError::SampleTime`], [`AnalysisError::Dynamics`] from the linearization, those of
    /// [`feedback_gain`] and of [`SampledLoop::from_matrices`].
    pub fn with_step(
        plant: &FlexibleArm<f64>,
        controller: &mut dyn Controller<f64>,
        sample_time: f64,
        step: f64,
    ) -> Result<Self, AnalysisError> {
        check_sample_time(sample_time)?;
        let lin = plant.linearize(0.0)?;
        let n = lin.a.nrows();
        let k = feedback_gain(controller, n, step)?;
        controller.reset();
        let rest_torque = controller.torque(0.0, &vec![0.0; n], &rest_reference());
        Self::from_matrices(lin.a, lin.b, k, sample_time).map(|mut s| {
            s.rest_torque = rest_torque;
            s
        })
    }

    /// The loop of ẋ = A x + B u, u = K x sampled every `sample_time`.
    ///
    /// # Errors
    /// Those of [`zero_order_hold`], and [`AnalysisError::Eigen`] if an eigenvalue computation does
    /// not converge.
    pub fn from_matrices(
        a: DMatrix<f64>,
        b: DVector<f64>,
        k: RowDVector<f64>,
        sample_time: f64,
    ) -> Result<Self, AnalysisError> {
        let (phi, gamma) = zero_order_hold(&a, &b, sample_time)?;
        let discrete = eigenvalues(&(&phi + &gamma * &k), "Phi + Gamma K")?;
        let continuous = eigenvalues(&(&a + &b * &k), "A + B K")?;
        Ok(Self {
            sample_time,
            a,
            b,
            k,
            rest_torque: 0.0,
            phi,
            gamma,
            discrete,
            continuous,
        })
    }

    /// T_s (s).
    pub fn sample_time(&self) -> f64 {
        self.sample_time
    }
    /// A of the plant at rest.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// B of the plant at rest.
    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }
    /// K = ∂u/∂x at rest (a row of 2m + 2).
    pub fn gain(&self) -> &RowDVector<f64> {
        &self.k
    }
    /// The law's torque at x = 0 with the reference at rest (0 for the built-in laws; the
    /// analysis assumes it vanishes).
    pub fn rest_torque(&self) -> f64 {
        self.rest_torque
    }
    /// Φ = e^{A T_s}.
    pub fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }
    /// Γ = ∫₀^{T_s} e^{As} ds B.
    pub fn gamma(&self) -> &DVector<f64> {
        &self.gamma
    }
    /// Φ + ΓK.
    pub fn closed_loop_matrix(&self) -> DMatrix<f64> {
        &self.phi + &self.gamma * &self.k
    }
    /// The eigenvalues of Φ + ΓK (sorted by imaginary, then real part).
    pub fn discrete_eigenvalues(&self) -> &[Complex<f64>] {
        &self.discrete
    }
    /// The eigenvalues of A + BK (sorted by imaginary, then real part).
    pub fn continuous_eigenvalues(&self) -> &[Complex<f64>] {
        &self.continuous
    }
    /// The dominant eigenvalue λ_dom of Φ + ΓK: the largest |λ| (of a conjugate pair, the
    /// one with arg λ ≥ 0). None for an empty state.
    pub fn dominant_eigenvalue(&self) -> Option<Complex<f64>> {
        dominant(&self.discrete)
    }
    /// ρ = max |λ(Φ + ΓK)| (0 for an empty state). ρ > 1: the sampled loop is unstable.
    pub fn spectral_radius(&self) -> f64 {
        self.dominant_eigenvalue().map_or(0.0, |l| l.norm())
    }
    /// σ = ln ρ / T_s (1/s): the dominant mode grows (σ > 0) or decays like e^{σt}.
    pub fn growth_rate(&self) -> f64 {
        self.spectral_radius().ln() / self.sample_time
    }
    /// |arg λ_dom| / T_s (rad/s), the frequency of the dominant mode (at most π/T_s).
    pub fn dominant_frequency(&self) -> f64 {
        self.dominant_eigenvalue()
            .map_or(0.0, |l| l.im.atan2(l.re).abs() / self.sample_time)
    }
    /// max Re λ(A + BK) (1/s): the continuous-time loop's verdict (−∞ for an empty state).
    pub fn continuous_max_real_part(&self) -> f64 {
        self.continuous
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}
