//! Sensors: what the controller is given in place of the plant's state. The simulator calls a
//! [`Sensor`] at every sample instant; the built-in ones compose with [`SensorChain`].
//!
//! ```
//! use flexarm_sim::sensor::{Delay, EncoderQuantization, GaussianNoise, Sensor, SensorChain};
//! let mut sensor = SensorChain::new()
//!     .then(EncoderQuantization::new(4096)?)          // θ in steps of 2π/4096
//!     .then(GaussianNoise::new(vec![1e-4], 7)?)        // 1e-4 on every channel, seed 7
//!     .then(Delay::new(2));                            // two samples late
//! let mut y = Vec::new();
//! sensor.measure(0.0, &[0.1, 0.0, 0.0, 0.0], &mut y);
//! assert_eq!(y.len(), 4);
//! # Ok::<(), flexarm_sim::SimError>(())
//! ```

use crate::SimError;
use flexarm_dynamics::{Scalar, cast};
use std::collections::VecDeque;

/// A measurement map from the plant state x(t_k) to what the controller sees. One required
/// method.
///
/// A sensor given to [`crate::SimulationBuilder::sensor`] receives the plant's **whole**
/// state: for an arm plant with more modes than the controller's model, (θ, δ₁ … δ_M, θ̇,
/// δ̇₁ … δ̇_M, further states such as an actuator's) with the plant's M modes, not the
/// controller's m. Reducing it to what the controller expects is then the sensor's job (chain
/// a [`ModalTruncation`], as scenario files do). Without a sensor the simulator inserts that
/// truncation itself when the controller declares a smaller state
/// ([`flexarm_control::Controller::state_dim`]); [`Sensor::output_dim`] must equal the
/// controller's state size when it declares one, which the builder checks before the run.
/// `measure` is called once per sample instant t_k, right before the controller's `torque`
/// at t_k, and once more when a run that stops records its last state (as the controller's
/// `torque` is, see [`flexarm_control::Controller`]).
pub trait Sensor<T: Scalar> {
    /// Writes the measurement of state `x` at time `t` (s) into `y` (cleared first).
    fn measure(&mut self, t: f64, x: &[T], y: &mut Vec<T>);

    /// As [`Sensor::measure`], for a sensor whose reading depends on the torque acting on the
    /// plant just before t_k (a tip accelerometer): `u_prev` is that torque,
    /// [`flexarm_dynamics::Plant::applied_torque`] at (t_k, x(t_k)) of the command u_{k−1} held
    /// over the sample before (0 at k = 0). The simulator calls this one; the default ignores
    /// `u_prev` and calls [`Sensor::measure`].
    fn measure_with_torque(&mut self, t: f64, x: &[T], u_prev: T, y: &mut Vec<T>) {
        let _ = u_prev;
        self.measure(t, x, y);
    }

    /// Entries of the measurement for a plant with `state_dim` states (default: the same).
    fn output_dim(&self, state_dim: usize) -> usize {
        state_dim
    }

    /// Clears internal state (delay lines, noise streams) before a new run. Default: nothing.
    fn reset(&mut self) {}
}

/// The identity: the controller sees the whole state.
impl<T: Scalar> Sensor<T> for () {
    fn measure(&mut self, _t: f64, x: &[T], y: &mut Vec<T>) {
        y.clear();
        y.extend_from_slice(x);
    }
}

/// The controller's view of a plant with more modes (spillover studies): from the plant's
/// (θ, δ₁ … δ_M, θ̇, δ̇₁ … δ̇_M, …) it passes (θ, δ₁ … δ_m, θ̇, δ̇₁ … δ̇_m), the first m modal
/// coordinates in the shared mode basis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModalTruncation {
    plant_modes: usize,
    modes: usize,
}

impl ModalTruncation {
    /// m = `modes` ≤ M = `plant_modes`.
    ///
    /// # Errors
    ///
    /// [`SimError::DimensionMismatch`] (with the state sizes 2m + 2 and 2M + 2) when `modes` >
    /// `plant_modes`.
    pub fn new(plant_modes: usize, modes: usize) -> Result<Self, SimError> {
        if modes > plant_modes {
            return Err(SimError::DimensionMismatch {
                controller: 2 * modes + 2,
                plant: 2 * plant_modes + 2,
            });
        }
        Ok(Self { plant_modes, modes })
    }
}

impl<T: Scalar> Sensor<T> for ModalTruncation {
    fn measure(&mut self, _t: f64, x: &[T], y: &mut Vec<T>) {
        let (mm, m) = (self.plant_modes, self.modes);
        y.clear();
        y.extend_from_slice(&x[..m + 1]);
        y.extend_from_slice(&x[mm + 1..mm + 2 + m]);
    }
    fn output_dim(&self, _state_dim: usize) -> usize {
        2 * self.modes + 2
    }
}

/// An incremental encoder on the joint: θ is quantized to q·round(θ/q), q = 2π/counts per
/// revolution; the other channels pass unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderQuantization {
    step: f64,
}

impl EncoderQuantization {
    /// `counts_per_rev` ≥ 1.
    ///
    /// # Errors
    ///
    /// [`SimError::InvalidSetting`] (`encoder_counts_per_rev`) when `counts_per_rev` is 0.
    pub fn new(counts_per_rev: u64) -> Result<Self, SimError> {
        if counts_per_rev == 0 {
            return Err(SimError::InvalidSetting {
                name: "encoder_counts_per_rev",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(Self {
            step: std::f64::consts::TAU / counts_per_rev as f64,
        })
    }
    /// q = 2π/counts (rad).
    pub fn step(&self) -> f64 {
        self.step
    }
}

impl<T: Scalar> Sensor<T> for EncoderQuantization {
    fn measure(&mut self, _t: f64, x: &[T], y: &mut Vec<T>) {
        y.clear();
        y.extend_from_slice(x);
        if let Some(theta) = y.first_mut() {
            let q: T = cast(self.step);
            *theta = (*theta / q).round() * q;
        }
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, well-known generator, so that seeded streams
/// are reproducible from the seed alone on every platform (no `rand` dependency for one
/// uniform stream).
///
/// `flexarm-identify` draws the noise of `flexarm record` from rand's ChaCha8 instead. The two
/// generators stay apart because each fixes the outputs that users keep: a seeded
/// `[sensor] noise_std` run, and a seeded record. Switching either one to the other generator
/// would change those numbers for the same seed.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform draw in [0, 1) from SplitMix64 (53 random bits).
pub(crate) fn uniform(state: &mut u64) -> f64 {
    (splitmix64(state) >> 11) as f64 / (1u64 << 53) as f64
}

/// Additive white Gaussian noise, y_i = x_i + σ_i n_i with n_i ~ N(0, 1) independent per
/// channel and sample, from a seeded stream (SplitMix64 uniforms, Box–Muller transform), so a
/// run is reproducible from its seed. One σ applies to every channel; otherwise σ has one
/// entry per measured channel (0 for a clean channel).
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianNoise {
    std: Vec<f64>,
    seed: u64,
    state: u64,
    spare: Option<f64>,
}

impl GaussianNoise {
    /// σ (finite, ≥ 0; one entry, or one per channel) and the seed.
    ///
    /// # Errors
    ///
    /// [`SimError::InvalidSetting`] (`noise_std`) when `std` is empty or has an entry that is
    /// negative or not finite.
    pub fn new(std: Vec<f64>, seed: u64) -> Result<Self, SimError> {
        if std.is_empty() {
            return Err(SimError::InvalidSetting {
                name: "noise_std",
                value: 0.0,
                reason: "needs at least one standard deviation",
            });
        }
        if let Some(&bad) = std.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
            return Err(SimError::InvalidSetting {
                name: "noise_std",
                value: bad,
                reason: "must be finite and >= 0",
            });
        }
        Ok(Self {
            std,
            seed,
            state: seed,
            spare: None,
        })
    }
    /// One standard normal draw (Box–Muller: two uniforms give two independent normals).
    pub(crate) fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - uniform(&mut self.state); // (0, 1]: ln is finite
        let u2 = uniform(&mut self.state);
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

impl GaussianNoise {
    /// `v` with the noise of `channel` added: v + σ_channel n, one draw n per call (also for a
    /// clean channel, so that the channels' streams do not shift with each other's σ).
    pub(crate) fn disturb<T: Scalar>(&mut self, channel: usize, v: T) -> T {
        let s = if self.std.len() == 1 {
            self.std[0]
        } else {
            self.std.get(channel).copied().unwrap_or(0.0)
        };
        let n = self.normal();
        if s > 0.0 { v + cast::<T>(s * n) } else { v }
    }
}

impl<T: Scalar> Sensor<T> for GaussianNoise {
    fn measure(&mut self, _t: f64, x: &[T], y: &mut Vec<T>) {
        y.clear();
        for (i, &xi) in x.iter().enumerate() {
            let v = self.disturb(i, xi);
            y.push(v);
        }
    }
    fn reset(&mut self) {
        self.state = self.seed;
        self.spare = None;
    }
}

/// A measurement delay of n samples: at t_k the controller sees what the sensor measured at
/// t_{k−n} (the first measurement until n samples exist).
#[derive(Debug, Clone, PartialEq)]
pub struct Delay<T> {
    samples: usize,
    line: VecDeque<Vec<T>>,
}

impl<T> Delay<T> {
    /// A delay of `samples` sample periods (0: none).
    pub fn new(samples: usize) -> Self {
        Self {
            samples,
            line: VecDeque::new(),
        }
    }
}

impl<T: Scalar> Sensor<T> for Delay<T> {
    fn measure(&mut self, _t: f64, x: &[T], y: &mut Vec<T>) {
        // Reuse the oldest buffer once the line is full, so that no allocation happens per
        // sample in steady state.
        let mut slot = if self.line.len() > self.samples {
            self.line.pop_front().unwrap_or_default()
        } else {
            Vec::new()
        };
        slot.clear();
        slot.extend_from_slice(x);
        if self.line.is_empty() {
            // Pad with the first measurement.
            for _ in 0..self.samples {
                self.line.push_back(slot.clone());
            }
        }
        self.line.push_back(slot);
        y.clear();
        y.extend_from_slice(&self.line[0]);
    }
    fn reset(&mut self) {
        self.line.clear();
    }
}

/// Sensors applied in order (each to the previous one's output).
pub struct SensorChain<T> {
    stages: Vec<Box<dyn Sensor<T>>>,
    scratch: Vec<T>,
}

impl<T: Scalar> Default for SensorChain<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Scalar> SensorChain<T> {
    /// The identity chain.
    pub fn new() -> Self {
        Self {
            stages: Vec::new(),
            scratch: Vec::new(),
        }
    }
    /// Appends a stage.
    pub fn then(mut self, sensor: impl Sensor<T> + 'static) -> Self {
        self.stages.push(Box::new(sensor));
        self
    }
    /// Appends a boxed stage.
    pub fn push(&mut self, sensor: Box<dyn Sensor<T>>) {
        self.stages.push(sensor);
    }
    /// Number of stages.
    pub fn len(&self) -> usize {
        self.stages.len()
    }
    /// True for the identity chain.
    pub fn is_empty(&self) -> bool {
        self.stages.is_empty()
    }
}

impl<T: Scalar> Sensor<T> for SensorChain<T> {
    fn measure(&mut self, t: f64, x: &[T], y: &mut Vec<T>) {
        self.measure_with_torque(t, x, T::zero(), y);
    }
    /// Every stage gets `u_prev` with the previous stage's output.
    fn measure_with_torque(&mut self, t: f64, x: &[T], u_prev: T, y: &mut Vec<T>) {
        y.clear();
        y.extend_from_slice(x);
        for s in &mut self.stages {
            std::mem::swap(y, &mut self.scratch);
            s.measure_with_torque(t, &self.scratch, u_prev, y);
        }
    }
    fn output_dim(&self, state_dim: usize) -> usize {
        self.stages.iter().fold(state_dim, |n, s| s.output_dim(n))
    }
    fn reset(&mut self) {
        for s in &mut self.stages {
            s.reset();
        }
    }
}
