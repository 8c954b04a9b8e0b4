//! Sampled-data stability along a trajectory: the sampled closed loop linearized about a
//! nominal run, sample by sample.
//!
//! ## Equations
//!
//! At each sample instant t_k of a nominal run with states x_k, reference r_k = y_d(t_k) and
//! torque u_k = κ(t_k, x_k, r_k) held over [t_k, t_k + T_s), a perturbation δx obeys, to first
//! order and with the coefficients frozen over the sample,
//!
//! δx_{k+1} = (Φ_k + Γ_k K_k) δx_k,  Φ_k = e^{A_k T_s},  Γ_k = ∫₀^{T_s} e^{A_k s} ds B_k,
//!
//! A_k = ∂f/∂x and B_k = ∂f/∂u of the plant at (t_k, x_k, u_k), K_k = ∂κ/∂x at (t_k, x_k, r_k),
//! all by central differences. At each sample the frozen-time spectral radius ρ(M_k) of
//! M_k = Φ_k + Γ_k K_k gives the growth rate σ_k = ln ρ(M_k)/T_s and the dominant frequency
//! |arg μ_dom|/T_s; at rest they are those of [`crate::SampledLoop`]. Where the linearization
//! varies slowly against the loop's own time scales, perturbations grow like
//! exp(∫σ dt): tests/analysis/along.rs checks the mean of σ_k against the growth of the distance of two
//! simulated runs of the nonlinear plant along the paper's η = 0.9 ft run.
//!
//! On the benchmark arm (point inversion at η = 0.9 ft, 1 ms): σ_k averages 1.0917 1/s during
//! the 2 s motion and 1.0916 1/s from 3 to 8 s (at rest 1.0915: the motion barely changes the
//! linearization), and rises to 1.168 1/s at 8 s as the growing oscillation approaches a
//! quarter of L; two runs 10⁻⁹ apart separate at 1.0912 1/s over 3 to 8 s.
//!
//! (Finite-time Lyapunov exponents of the product ∏M_k by repeated QR were tried as well: for
//! this loop they converge like ln κ/t, κ the conditioning of its eigenvectors, and the two
//! exponents of the dominant pair were still 1.29 and 0.85 1/s after 20 s at rest, where σ is
//! 1.09; the frozen-time rates are what this module reports.)
//!
//! The law is evaluated as a function of (t, x, r) only: laws with internal state (the
//! open-loop δ generator) are linearized with that state frozen.

use crate::AnalysisError;
use crate::sampled::{dominant, eigenvalues, gain_at, zero_order_hold};
use flexarm_control::{Controller, Trajectory};
use flexarm_dynamics::Plant;
use nalgebra::{DMatrix, DVector};

/// The sampled loop along a nominal run: at each sample the frozen-time spectral radius,
/// growth rate σ_k = ln ρ(M_k)/T_s and dominant frequency |arg μ_dom|/T_s (rad/s) of
/// M_k = Φ_k + Γ_k K_k.
#[derive(Debug, Clone, PartialEq)]
pub struct Along {
    /// t_k (s).
    pub times: Vec<f64>,
    /// σ_k (1/s) of the frozen sampled loop at t_k.
    pub growth_rates: Vec<f64>,
    /// ρ(M_k), the spectral radius of the frozen sampled loop at t_k.
    pub spectral_radii: Vec<f64>,
    /// The dominant frequency (rad/s) of the frozen sampled loop at t_k.
    pub dominant_frequencies: Vec<f64>,
}

impl Along {
    /// The largest frozen-time growth rate and its time (None for an empty run).
    pub fn max_growth_rate(&self) -> Option<(f64, f64)> {
        self.times
            .iter()
            .zip(&self.growth_rates)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(&t, &g)| (g, t))
    }

    /// The mean of σ_k over the samples with t0 ≤ t_k < t1 (NaN if there are none): the growth
    /// rate of perturbations over that window in the frozen-time approximation.
    pub fn mean_growth_rate(&self, t0: f64, t1: f64) -> f64 {
        let (sum, count) = self
            .times
            .iter()
            .zip(&self.growth_rates)
            .filter(|&(&t, _)| t >= t0 && t < t1)
            .fold((0.0, 0usize), |(s, c), (_, &g)| (s + g, c + 1));
        sum / count as f64
    }
}

/// Builder of the sampled loop along a nominal run (see the [module docs](self)).
pub struct AlongTrajectory<'a> {
    plant: &'a dyn Plant<f64>,
    controller: &'a mut dyn Controller<f64>,
    trajectory: &'a dyn Trajectory<f64>,
    sample_time: f64,
    step: f64,
}

impl<'a> AlongTrajectory<'a> {
    /// The loop of `plant` under `controller` tracking `trajectory`, sampled every 1 ms
    /// (change with [`AlongTrajectory::sample_time`]).
    ///
    /// ```
    /// use flexarm_analysis::along::AlongTrajectory;
    /// use flexarm_control::{Cycloidal, Gains, InversionOptions, JointInversion};
    /// use flexarm_dynamics::{Arm, FlexibleArm};
    /// let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?;
    /// let mut law = JointInversion::closed_loop(&arm, Gains::de_luca_siciliano_1989(), InversionOptions::default())?;
    /// let move_ = Cycloidal::de_luca_siciliano_1989();
    /// // Three samples at rest before the move: the sampled joint-inversion loop grows slowly.
    /// let samples: Vec<(f64, Vec<f64>)> = (0..3).map(|k| (1e-3 * k as f64, vec![0.0; 6])).collect();
    /// let along = AlongTrajectory::new(&arm, &mut law, &move_).compute(&samples)?;
    /// assert!(along.growth_rates.iter().all(|&g| g > 0.0 && g < 1e-3));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        plant: &'a dyn Plant<f64>,
        controller: &'a mut dyn Controller<f64>,
        trajectory: &'a dyn Trajectory<f64>,
    ) -> Self {
        Self {
            plant,
            controller,
            trajectory,
            sample_time: 1e-3,
            step: 1e-6,
        }
    }

    /// The sample time T_s (s) of the zero-order hold; the nominal states must be given at
    /// these instants.
    pub fn sample_time(mut self, sample_time: f64) -> Self {
        self.sample_time = sample_time;
        self
    }

    /// The central-difference step (absolute, in the state's units; default 1e-6).
    pub fn step(mut self, step: f64) -> Self {
        self.step = step;
        self
    }

    /// The frozen-time sampled loop at each nominal sample `(t_k, x_k)` (see [`Along`]).
    ///
    /// # Errors
    /// [`AnalysisError::SampleTime`], [`AnalysisError::Step`],
    /// [`AnalysisError::StateSize`] for a state of another size than the plant's,
    /// [`AnalysisError::NonFiniteGain`] where the law or the plant is not finite, and
    /// [`AnalysisError::Eigen`].
    pub fn compute(&mut self, samples: &[(f64, Vec<f64>)]) -> Result<Along, AnalysisError> {
        let ts = self.sample_time;
        if !(ts.is_finite() && ts > 0.0) {
            return Err(AnalysisError::SampleTime { value: ts });
        }
        let h = self.step;
        if !(h.is_finite() && h > 0.0) {
            return Err(AnalysisError::Step { value: h });
        }
        let n = self.plant.state_dim();
        let mut spectral_radii = Vec::with_capacity(samples.len());
        let mut growth_rates = Vec::with_capacity(samples.len());
        let mut dominant_frequencies = Vec::with_capacity(samples.len());
        for (t, x) in samples {
            if x.len() != n {
                return Err(AnalysisError::StateSize {
                    controller: x.len(),
                    plant: n,
                });
            }
            let r = self.trajectory.sample(*t);
            let u = self.controller.torque(*t, x, &r);
            let k = gain_at(&mut *self.controller, *t, x, &r, h)?;
            let (a, b) = self.jacobians(*t, x, u, h);
            let (phi, gamma) = zero_order_hold(&a, &b, ts)?;
            let m = phi + gamma * k;
            let (rho, arg) = dominant(&eigenvalues(&m, "Phi_k + Gamma_k K_k")?)
                .map_or((0.0, 0.0), |l| (l.norm(), l.im.atan2(l.re).abs()));
            spectral_radii.push(rho);
            growth_rates.push(rho.ln() / ts);
            dominant_frequencies.push(arg / ts);
        }
        Ok(Along {
            times: samples.iter().map(|(t, _)| *t).collect(),
            growth_rates,
            spectral_radii,
            dominant_frequencies,
        })
    }

    /// A = ∂f/∂x and B = ∂f/∂u at (t, x, u) by central differences of step h.
    fn jacobians(&self, t: f64, x: &[f64], u: f64, h: f64) -> (DMatrix<f64>, DVector<f64>) {
        let n = x.len();
        let f = |x: &[f64], u: f64| {
            let mut dx = vec![0.0; n];
            self.plant.rhs(t, x, u, &mut dx);
            dx
        };
        let mut a = DMatrix::zeros(n, n);
        let mut xs = x.to_vec();
        for j in 0..n {
            xs[j] = x[j] + h;
            let up = f(&xs, u);
            xs[j] = x[j] - h;
            let down = f(&xs, u);
            xs[j] = x[j];
            for i in 0..n {
                a[(i, j)] = (up[i] - down[i]) / (2.0 * h);
            }
        }
        let (up, down) = (f(x, u + h), f(x, u - h));
        let b = DVector::from_fn(n, |i, _| (up[i] - down[i]) / (2.0 * h));
        (a, b)
    }
}
