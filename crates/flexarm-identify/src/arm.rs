//! The arm's residuals for identification: a recorded torque replayed on the m-mode model of a
//! candidate arm, its simulated θ and w(L) against the recorded ones, with the exact Jacobian
//! from dual numbers (one forward-mode pass per fitted parameter).

use crate::{Evaluation, IdentifyError, LeastSquares, Record, estimate_noise_std};
use flexarm_control::{Controller, Reference};
use flexarm_dynamics::modes::ModeBasis;
use flexarm_dynamics::{Arm, ArmParameters, FlexibleArm, Parameter, Scalar, cast};
use flexarm_sim::{Settings, Simulation, Solver};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// Replays a torque sequence: the k-th sample gets `torque[k]` (held over the sample, as the
/// record's convention says), whatever the state.
struct Replay<'a> {
    torque: &'a [f64],
    k: usize,
}

impl<T: Scalar> Controller<T> for Replay<'_> {
    fn torque(&mut self, _t: T, _x: &[T], _reference: &Reference<T>) -> T {
        let u = self.torque.get(self.k).copied().unwrap_or(0.0);
        self.k += 1;
        cast(u)
    }
    fn reset(&mut self) {
        self.k = 0;
    }
}

/// The weighted residuals of a recorded response for the arm parameters being fitted:
///
/// r = [(θ_sim(t_k) − θ_k)/σ_θ; (w_sim(L, t_k) − w_k)/σ_w],
///
/// where the simulated response replays the recorded torque (held over each interval) on the
/// m-mode model of the guess arm with the fitted parameters replaced, from rest, by RK4 with
/// `substeps` steps per sample. The noise levels σ are estimated from each channel
/// ([`estimate_noise_std`]) unless given. The Jacobian is exact: the run is repeated with the
/// model built from dual parameters ([`FlexibleArm::from_parameters`]), one direction per
/// parameter.
///
/// A parameter value that leaves the model's domain, or a run that diverges, is an
/// [`IdentifyError::Evaluation`] (a rejected step for the solver).
///
/// ```
/// use flexarm_dynamics::{Arm, ArmParameters, Parameter};
/// use flexarm_identify::{ArmResiduals, LevenbergMarquardt, Record};
/// let guess = Arm::de_luca_siciliano_1989()?;
/// // A record of a torque pulse on an arm whose payload is 30 % heavier than the guess.
/// let t: Vec<f64> = (0..1501).map(|k| k as f64 * 1e-3).collect();
/// let torque: Vec<f64> = t.iter().map(|&t| if t < 0.3 { 0.5 } else { 0.0 }).collect();
/// let blank = Record { t, torque, theta: vec![0.0; 1501], tip_deflection: Some(vec![0.0; 1501]) };
/// let mut truth = ArmParameters::of(&guess);
/// truth.payload_mass *= 1.3;
/// let replay = ArmResiduals::new(&blank, &guess, &[Parameter::PayloadMass])?.noise(1e-4, Some(1e-5));
/// let (theta, tip) = replay.simulate(&truth)?;
/// let record = Record { theta, tip_deflection: Some(tip), ..blank.clone() }.with_noise(0.01, 3);
/// let mut problem = ArmResiduals::new(&record, &guess, &[Parameter::PayloadMass])?;
/// let start = problem.start();
/// let fit = LevenbergMarquardt::new().lower_bounds(vec![0.0]).minimize(&mut problem, &start)?;
/// assert!((fit.parameters[0] / truth.payload_mass - 1.0).abs() < 0.02);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct ArmResiduals<'a> {
    record: &'a Record,
    guess: ArmParameters<f64>,
    modes: usize,
    basis: ModeBasis,
    keys: Vec<Parameter>,
    substeps: usize,
    noise_theta: f64,
    noise_tip: Option<f64>,
}

impl<'a> ArmResiduals<'a> {
    /// The residuals of `record` for the parameters `keys` of `guess` (the others stay at the
    /// guess). Errors if the record is invalid or `keys` is empty or repeats a key. A channel
    /// whose noise level cannot be estimated (a noise-free or very short record) must get it
    /// from [`ArmResiduals::noise`]; until then evaluating is an error naming the channel.
    ///
    /// # Errors
    /// Those of [`Record::validate`], and [`IdentifyError::InvalidParameter`] for an empty or
    /// repeated key.
    pub fn new(record: &'a Record, guess: &Arm, keys: &[Parameter]) -> Result<Self, IdentifyError> {
        record.validate()?;
        if keys.is_empty() {
            return Err(IdentifyError::InvalidParameter {
                name: "fit",
                value: 0.0,
                reason: "name at least one parameter to fit",
            });
        }
        for (i, k) in keys.iter().enumerate() {
            if keys[..i].contains(k) {
                return Err(IdentifyError::InvalidParameter {
                    name: k.key(),
                    value: f64::NAN,
                    reason: "named twice in the parameters to fit",
                });
            }
        }
        // NaN where a channel's noise cannot be estimated: [`ArmResiduals::noise`] must then
        // give it, and evaluating refuses until it does.
        let noise_theta = estimate_noise_std(&record.theta);
        let noise_tip = record.tip_deflection.as_deref().map(estimate_noise_std);
        Ok(Self {
            record,
            guess: ArmParameters::of(guess),
            modes: guess.modes(),
            basis: guess.basis(),
            keys: keys.to_vec(),
            substeps: 4,
            noise_theta,
            noise_tip,
        })
    }

    /// Sets the noise standard deviations of θ (rad) and w(L) (length) instead of estimating
    /// them.
    pub fn noise(mut self, theta: f64, tip: Option<f64>) -> Self {
        self.noise_theta = theta;
        if self.noise_tip.is_some() {
            self.noise_tip = tip.or(self.noise_tip);
        }
        self
    }

    /// RK4 steps per sample of the replay (default 4).
    pub fn substeps(mut self, n: usize) -> Self {
        self.substeps = n.max(1);
        self
    }

    /// Whether every channel has a usable noise level.
    ///
    /// # Errors
    /// [`IdentifyError::InvalidParameter`] naming the channel whose noise level is not a
    /// finite positive number.
    pub fn check_noise(&self) -> Result<(), IdentifyError> {
        for (name, v) in [
            ("theta", Some(self.noise_theta)),
            ("tip_deflection", self.noise_tip),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(IdentifyError::InvalidParameter {
                        name,
                        value: v,
                        reason: "the noise level of this channel cannot be estimated from the \
                                 record (noise-free or too short): give it",
                    });
                }
            }
        }
        Ok(())
    }

    /// The noise levels (σ_θ, σ_w) used as weights.
    pub fn noise_levels(&self) -> (f64, Option<f64>) {
        (self.noise_theta, self.noise_tip)
    }

    /// The fitted parameters' values at the guess (a start point).
    pub fn start(&self) -> Vec<f64> {
        self.keys.iter().map(|&k| self.guess.get(k)).collect()
    }

    /// The guess with the fitted parameters set to `p`.
    pub fn parameters_at(&self, p: &[f64]) -> ArmParameters<f64> {
        let mut q = self.guess;
        for (&k, &v) in self.keys.iter().zip(p) {
            q.set(k, v);
        }
        q
    }

    /// The simulated (θ, w(L)) of the replayed record for parameters `p` in any scalar type.
    ///
    /// # Errors
    /// [`IdentifyError::Evaluation`] when the model cannot be built for `p` or the replay fails
    /// (diverges).
    pub fn simulate<T: Scalar>(
        &self,
        p: &ArmParameters<T>,
    ) -> Result<(Vec<T>, Vec<T>), IdentifyError> {
        let err = |e: &dyn std::fmt::Display| IdentifyError::Evaluation {
            message: e.to_string(),
        };
        let model = FlexibleArm::from_parameters(p, self.modes, self.basis).map_err(|e| err(&e))?;
        let n = self.record.len();
        let dt = self.record.dt();
        let settings = Settings {
            duration: dt * (n - 1) as f64,
            sample_time: dt,
            solver: Solver::Rk4 {
                substeps: self.substeps,
            },
            ..Settings::default()
        };
        let mut replay = Replay {
            torque: &self.record.torque,
            k: 0,
        };
        let still = |_t: T| Reference {
            y: T::zero(),
            y_dot: T::zero(),
            y_ddot: T::zero(),
        };
        let sim = Simulation::builder(&model, &mut replay, &still)
            .settings(settings)
            .run()
            .map_err(|e| err(&e))?;
        if !sim.termination.is_completed() {
            return Err(err(&sim.termination));
        }
        if sim.record.theta.len() < n {
            return Err(IdentifyError::Evaluation {
                message: format!(
                    "the replay stopped after {} of {n} samples (diverged)",
                    sim.record.theta.len()
                ),
            });
        }
        let mut theta = sim.record.theta;
        let mut tip = sim.record.tip_deflection;
        theta.truncate(n);
        tip.truncate(n);
        Ok((theta, tip))
    }

    /// The weighted residuals of a simulated response (θ, w).
    fn weigh<T: Scalar>(
        &self,
        theta: &[T],
        tip: &[T],
        part: impl Fn(T) -> f64,
        offset: bool,
    ) -> Vec<f64> {
        let mut r: Vec<f64> = theta
            .iter()
            .zip(&self.record.theta)
            .map(|(&s, &m)| (part(s) - if offset { m } else { 0.0 }) / self.noise_theta)
            .collect();
        if let (Some(w), Some(sw)) = (&self.record.tip_deflection, self.noise_tip) {
            r.extend(
                tip.iter()
                    .zip(w)
                    .map(|(&s, &m)| (part(s) - if offset { m } else { 0.0 }) / sw),
            );
        }
        r
    }

    /// The RMS of the unweighted residuals per channel (`theta`, `tip_deflection`) at `p`.
    ///
    /// # Errors
    /// As [`ArmResiduals::simulate`].
    pub fn residual_rms(&self, p: &[f64]) -> Result<Vec<(&'static str, f64)>, IdentifyError> {
        let (theta, tip) = self.simulate(&self.parameters_at(p))?;
        let rms = |s: &[f64], m: &[f64]| {
            (s.iter().zip(m).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / m.len() as f64).sqrt()
        };
        let mut out = vec![("theta", rms(&theta, &self.record.theta))];
        if let Some(w) = &self.record.tip_deflection {
            out.push(("tip_deflection", rms(&tip, w)));
        }
        Ok(out)
    }
}

impl LeastSquares for ArmResiduals<'_> {
    fn parameters(&self) -> usize {
        self.keys.len()
    }

    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        self.check_noise()?;
        let q = self.parameters_at(p);
        let (theta, tip) = self.simulate(&q)?;
        let r = self.weigh(&theta, &tip, |x| x, true);
        let jac = if jacobian {
            let mut j = DMatrix::zeros(r.len(), self.keys.len());
            for (c, &k) in self.keys.iter().enumerate() {
                let qd = q.map(Dual64::from).seeded(k);
                let (td, wd) = self.simulate(&qd)?;
                let col = self.weigh(&td, &wd, |x| x.eps, false);
                j.set_column(c, &DVector::from_vec(col));
            }
            Some(j)
        } else {
            None
        };
        Ok(Evaluation {
            residuals: DVector::from_vec(r),
            jacobian: jac,
        })
    }
}
