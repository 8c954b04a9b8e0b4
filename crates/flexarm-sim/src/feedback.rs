//! Output feedback in the loop: a sensor that reads a rig's measurements from the plant's
//! state ([`MeasurementSensor`]) and a law that runs from an estimator's state
//! ([`Estimated`]).
//!
//! ```
//! use flexarm_control::{Cycloidal, Gains, InversionOptions, JointInversion};
//! use flexarm_dynamics::{Arm, FlexibleArm};
//! use flexarm_estimate::{Kalman, Measurement, SampledModel};
//! use flexarm_sim::feedback::{Estimated, MeasurementSensor};
//! use flexarm_sim::{Settings, Simulation};
//! let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
//! let sensors = [Measurement::encoder(Some(4096)), Measurement::strain(0.1).noise_std(1e-4)];
//! let kalman = Kalman::new(SampledModel::new(&arm, &sensors, 1e-3)?, 0.1)?;
//! let law = JointInversion::closed_loop(&arm, Gains::de_luca_siciliano_1989(), InversionOptions::default())?;
//! let mut controller = Estimated::new(kalman, law, vec![0.0; 6]);
//! let mut sensor = MeasurementSensor::new(&arm, &sensors, 7)?;
//! let sim = Simulation::builder(&arm, &mut controller, &Cycloidal::de_luca_siciliano_1989())
//!     .sensor(&mut sensor)
//!     .settings(Settings { duration: 0.5, ..Settings::default() })
//!     .run()?;
//! assert!(sim.termination.is_completed());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::SimError;
use crate::sensor::{GaussianNoise, Sensor};
use flexarm_control::{Controller, Reference};
use flexarm_dynamics::FlexibleArm;
use flexarm_estimate::{Estimator, Measurement};
use std::collections::VecDeque;

/// The readings of a rig's sensors ([`Measurement`]) taken from the plant's state: y_k, one
/// entry per measurement, each the reading of [`Measurement::read`] on the plant's arm model
/// (its own modes: the sensor sees every mode the plant has) plus white Gaussian noise of its
/// `noise_std` (seeded, one stream per measurement: SplitMix64 uniforms, Box–Muller, so that
/// adding a sensor leaves the others' noise as it was), an encoder's then quantized to its
/// step q = 2π/counts (y = q·round(θ/q)). A measurement read every k-th sample (`every`) is
/// NaN in between; one `delay_samples` late gives at t_k the reading taken at t_{k−d} (the
/// first reading until then). The tip accelerometer reads the torque acting before t_k
/// ([`Sensor::measure_with_torque`]).
#[derive(Debug, Clone)]
pub struct MeasurementSensor {
    arm: FlexibleArm<f64>,
    measurements: Vec<Measurement>,
    /// Unit normal draws (σ = 1), one stream per measurement, scaled by its σ.
    noise: Vec<GaussianNoise>,
    /// The rows of the readings linear in the state (all but the accelerometer's): the reading
    /// is row · x, without evaluating a mode shape per sample.
    rows: Vec<Option<Vec<f64>>>,
    k: usize,
    lines: Vec<VecDeque<f64>>,
}

impl MeasurementSensor {
    /// The sensor of `measurements` on the plant's arm model `arm`, measurement i's noise from
    /// the seed `seed + i` ([`MeasurementSensor::with_seeds`]).
    ///
    /// # Errors
    /// [`SimError::Estimate`] for a measurement that does not fit the arm
    /// ([`Measurement::validate`]).
    pub fn new(
        arm: &FlexibleArm<f64>,
        measurements: &[Measurement],
        seed: u64,
    ) -> Result<Self, SimError> {
        let seeds: Vec<u64> = (0..measurements.len() as u64)
            .map(|i| seed.wrapping_add(i))
            .collect();
        Self::with_seeds(arm, measurements, &seeds)
    }

    /// The sensor of `measurements` on the plant's arm model `arm`, measurement i's noise
    /// drawn from a stream of seed `seeds[i]` (a scenario's `measurement.noise_seed`).
    ///
    /// # Errors
    /// [`SimError::Estimate`] for a measurement that does not fit the arm
    /// ([`Measurement::validate`]); [`SimError::InvalidSetting`] (`noise_seed`, the number of
    /// seeds) unless there is one seed per measurement.
    pub fn with_seeds(
        arm: &FlexibleArm<f64>,
        measurements: &[Measurement],
        seeds: &[u64],
    ) -> Result<Self, SimError> {
        if seeds.len() != measurements.len() {
            return Err(SimError::InvalidSetting {
                name: "noise_seed",
                value: seeds.len() as f64,
                reason: "needs one seed per measurement",
            });
        }
        let linear = arm.linearize(0.0)?;
        let mut rows = Vec::with_capacity(measurements.len());
        for m in measurements {
            m.validate(arm.length())?;
            rows.push(if m.is_linear() {
                Some(m.linear_row(arm, &linear)?.0.iter().copied().collect())
            } else {
                None
            });
        }
        Ok(Self {
            arm: arm.clone(),
            measurements: measurements.to_vec(),
            noise: seeds
                .iter()
                .map(|&s| GaussianNoise::new(vec![1.0], s))
                .collect::<Result<_, _>>()?,
            rows,
            k: 0,
            lines: vec![VecDeque::new(); measurements.len()],
        })
    }
}

impl Sensor<f64> for MeasurementSensor {
    fn measure(&mut self, t: f64, x: &[f64], y: &mut Vec<f64>) {
        self.measure_with_torque(t, x, 0.0, y);
    }

    /// # Panics
    /// If `x` has fewer than the arm's 2m + 2 entries.
    #[track_caller]
    fn measure_with_torque(&mut self, _t: f64, x: &[f64], u_prev: f64, y: &mut Vec<f64>) {
        y.clear();
        let n = self.arm.state_dim();
        for i in 0..self.measurements.len() {
            let m = self.measurements[i];
            let reading = if self.k % m.every == 0 {
                let clean = match &self.rows[i] {
                    Some(row) => row.iter().zip(&x[..n]).map(|(r, v)| r * v).sum(),
                    None => m.read(&self.arm, &x[..n], u_prev).expect(
                        "a reading that is not linear (the accelerometer's) evaluates no mode shape",
                    ),
                };
                m.quantize(clean + m.noise_std * self.noise[i].normal())
            } else {
                f64::NAN
            };
            let line = &mut self.lines[i];
            line.push_back(reading);
            // The reading of d samples ago; before that, the first one.
            y.push(line[0]);
            if line.len() > m.delay_samples {
                line.pop_front();
            }
        }
        self.k += 1;
    }

    fn output_dim(&self, _state_dim: usize) -> usize {
        self.measurements.len()
    }

    fn reset(&mut self) {
        for noise in &mut self.noise {
            Sensor::<f64>::reset(noise);
        }
        self.k = 0;
        for l in &mut self.lines {
            l.clear();
        }
    }
}

/// A law run from an estimate: at each sample the estimator takes the readings y_k and the
/// torque u_{k−1} this controller commanded the sample before ([`Estimator::update`]), and
/// the law computes u_k from x̂_k instead of the state. Composes any [`Estimator`] with any
/// [`Controller<f64>`]; give the simulator a sensor that produces the readings
/// ([`MeasurementSensor`]).
///
/// Called again at the same t (a run's last state recorded twice), it returns the torque of
/// that sample without a second update.
#[derive(Debug, Clone)]
pub struct Estimated<E, C> {
    estimator: E,
    law: C,
    initial: Vec<f64>,
    u_prev: f64,
    last: Option<(f64, f64)>,
    estimate: Vec<f64>,
}

impl<E: Estimator, C: Controller<f64>> Estimated<E, C> {
    /// `law` run from `estimator`, whose estimate starts (before the first reading) at
    /// `initial` (the state the law expects, 2m + 2 entries).
    pub fn new(estimator: E, law: C, initial: Vec<f64>) -> Self {
        Self {
            estimator,
            law,
            estimate: initial.clone(),
            initial,
            u_prev: 0.0,
            last: None,
        }
    }
    /// The estimate x̂_k of the last sample.
    pub fn estimate(&self) -> &[f64] {
        &self.estimate
    }
    /// The estimator.
    pub fn estimator(&self) -> &E {
        &self.estimator
    }
}

impl<E: Estimator, C: Controller<f64>> Controller<f64> for Estimated<E, C> {
    fn torque(&mut self, t: f64, y: &[f64], reference: &Reference<f64>) -> f64 {
        if let Some((tl, ul)) = self.last {
            if tl == t {
                return ul;
            }
        }
        let x_hat = self.estimator.update(y, self.u_prev);
        self.estimate.clear();
        self.estimate.extend_from_slice(x_hat);
        let u = self.law.torque(t, &self.estimate, reference);
        self.u_prev = u;
        self.last = Some((t, u));
        u
    }
    fn reset(&mut self) {
        self.estimator.reset(&self.initial);
        self.law.reset();
        self.estimate.clone_from(&self.initial);
        self.u_prev = 0.0;
        self.last = None;
    }
    fn output_eta(&self) -> f64 {
        self.law.output_eta()
    }
    fn estimate(&self) -> Option<&[f64]> {
        Some(&self.estimate)
    }
}
