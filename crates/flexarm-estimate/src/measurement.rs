//! What a rig measures: the hub encoder, a tachometer, strain gauges, a tip accelerometer and a
//! tip-angle sensor (a camera), as functions of the arm's state and, for the accelerometer, of
//! the torque; their linearization at rest for the Kalman filter.
//!
//! A measurement y_k is taken at t_k from x(t_k), before u_k is applied: a term that depends on
//! the torque (the accelerometer's) reads the torque held over the sample before, u_{k−1}.

use crate::EstimateError;
use flexarm_dynamics::{FlexibleArm, LinearModel, Scalar, cast, to_f64};
use nalgebra::{DVector, RowDVector};

/// The quantity a sensor reads.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum MeasurementKind {
    /// The hub angle θ (rad); quantized to 2π / `counts_per_rev` when given (an encoder of N
    /// lines read in ×4 quadrature has 4N counts per revolution).
    Encoder {
        /// Counts per revolution (None: not quantized).
        counts_per_rev: Option<u64>,
    },
    /// The hub rate θ̇ (rad/s).
    Tachometer,
    /// The link's curvature κ(x) = ∂²w/∂x²(x) = Σᵢ φᵢ''(x/L) δᵢ / L² (1/length) at
    /// `position` x ∈ [0, L); a gauge on a link of thickness h reads the strain (h/2)κ. Mode i
    /// weighs in with φᵢ'', which grows like βᵢ²: the gauge sees the high modes most.
    Strain {
        /// x (length), from the hub.
        position: f64,
    },
    /// The end point's acceleration normal to the undeformed link, in the rotating frame:
    /// a = L θ̈ + ẅ(L) − θ̇² w(L) (length/s²). θ̈ and δ̈ come from the model's forward dynamics
    /// under the torque held over the sample before: a direct feedthrough of u_{k−1}.
    TipAccelerometer,
    /// The angle of the end point seen from the hub, y(L) = θ + w(L)/L (rad): a camera or an
    /// optical sensor.
    TipAngle,
}

/// One sensor: what it reads, its noise and its timing.
///
/// ```
/// use flexarm_estimate::Measurement;
/// let encoder = Measurement::encoder(Some(4096));
/// let gauge = Measurement::strain(0.2).noise_std(1e-4);
/// assert!((encoder.variance() - (std::f64::consts::TAU / 4096.0).powi(2) / 12.0).abs() < 1e-20);
/// assert_eq!(gauge.variance(), 1e-8);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// What it reads.
    pub kind: MeasurementKind,
    /// The standard deviation of its white Gaussian noise (its unit; default 0).
    pub noise_std: f64,
    /// Samples by which the reading is late (default 0).
    pub delay_samples: usize,
    /// Read every k-th sample (default 1: every sample).
    pub every: usize,
}

impl Measurement {
    /// A sensor of `kind`, noiseless, undelayed, read every sample.
    pub fn new(kind: MeasurementKind) -> Self {
        Self {
            kind,
            noise_std: 0.0,
            delay_samples: 0,
            every: 1,
        }
    }
    /// The hub encoder, θ quantized to `counts_per_rev` counts per revolution if given.
    pub fn encoder(counts_per_rev: Option<u64>) -> Self {
        Self::new(MeasurementKind::Encoder { counts_per_rev })
    }
    /// A tachometer, θ̇.
    pub fn tachometer() -> Self {
        Self::new(MeasurementKind::Tachometer)
    }
    /// A strain gauge reading the curvature at `position` (length from the hub).
    pub fn strain(position: f64) -> Self {
        Self::new(MeasurementKind::Strain { position })
    }
    /// A tip accelerometer.
    pub fn tip_accelerometer() -> Self {
        Self::new(MeasurementKind::TipAccelerometer)
    }
    /// A tip-angle sensor, y(L).
    pub fn tip_angle() -> Self {
        Self::new(MeasurementKind::TipAngle)
    }
    /// With noise of standard deviation `std`.
    pub fn noise_std(mut self, std: f64) -> Self {
        self.noise_std = std;
        self
    }

    /// The name of the kind as in a scenario's `measurement.kind`.
    pub fn name(&self) -> &'static str {
        match self.kind {
            MeasurementKind::Encoder { .. } => "encoder",
            MeasurementKind::Tachometer => "tachometer",
            MeasurementKind::Strain { .. } => "strain",
            MeasurementKind::TipAccelerometer => "tip-accelerometer",
            MeasurementKind::TipAngle => "tip-angle",
        }
    }

    /// The quantization step q (2π / counts for a quantized encoder, else 0).
    pub fn quantization_step(&self) -> f64 {
        match self.kind {
            MeasurementKind::Encoder {
                counts_per_rev: Some(c),
            } => std::f64::consts::TAU / c as f64,
            _ => 0.0,
        }
    }

    /// Whether the reading is linear in the state: all but the tip accelerometer's (which goes
    /// through the forward dynamics). A linear reading is exactly its
    /// [`Measurement::linear_row`] times the state, for any state.
    pub fn is_linear(&self) -> bool {
        !matches!(self.kind, MeasurementKind::TipAccelerometer)
    }

    /// `reading` as the sensor reports it: an encoder with counts rounds it to the nearest
    /// multiple of its step q (q·round(θ/q)); the other readings are unchanged.
    pub fn quantize(&self, reading: f64) -> f64 {
        match self.quantization_step() {
            q if q > 0.0 => (reading / q).round() * q,
            _ => reading,
        }
    }

    /// The variance the Kalman filter assigns to the reading: σ² + q²/12 (the quantization
    /// error, uniform over one step, as white noise).
    pub fn variance(&self) -> f64 {
        self.noise_std * self.noise_std + self.quantization_step().powi(2) / 12.0
    }

    /// Checks the parameters against an arm of length `length`.
    ///
    /// # Errors
    /// [`EstimateError::InvalidParameter`] for a noise σ negative or not finite, `every` 0,
    /// counts per revolution 0 or a strain position outside [0, L).
    pub fn validate(&self, length: f64) -> Result<(), EstimateError> {
        if !(self.noise_std.is_finite() && self.noise_std >= 0.0) {
            return Err(EstimateError::InvalidParameter {
                name: "noise_std",
                value: self.noise_std,
                reason: "must be finite and >= 0",
            });
        }
        if self.every == 0 {
            return Err(EstimateError::InvalidParameter {
                name: "every",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        match self.kind {
            MeasurementKind::Encoder {
                counts_per_rev: Some(0),
            } => Err(EstimateError::InvalidParameter {
                name: "counts_per_rev",
                value: 0.0,
                reason: "must be at least 1",
            }),
            MeasurementKind::Strain { position } if !(0.0..length).contains(&position) => {
                Err(EstimateError::InvalidParameter {
                    name: "position",
                    value: position,
                    reason: "must lie in [0, L) (a strain gauge on the link)",
                })
            }
            _ => Ok(()),
        }
    }

    /// The curvature row: κ(x) = row · δ, rowᵢ = φᵢ''(x/L)/L².
    fn curvature_row<T: Scalar>(
        model: &FlexibleArm<T>,
        position: f64,
    ) -> Result<DVector<T>, EstimateError> {
        let l = to_f64(model.length());
        let xi = position / l;
        let mut row = DVector::zeros(model.modes());
        for (r, shape) in row.iter_mut().zip(model.shapes().shapes()) {
            *r = cast(shape.eval(xi)?.curvature / (l * l));
        }
        Ok(row)
    }

    /// The noiseless, unquantized reading of the arm `model` in state `x` = (θ, δ, θ̇, δ̇)
    /// under the torque `u_prev` held over the sample before (used by the accelerometer
    /// alone), in any scalar type (dual numbers give its derivatives, as the extended Kalman
    /// filter needs). The model may have more modes than an estimator's: a plant's reading.
    ///
    /// # Errors
    /// [`EstimateError::Modes`] when a mode shape cannot be evaluated at a strain gauge's
    /// position (outside [0, L]).
    ///
    /// # Panics
    /// If `x` does not have the model's 2m + 2 entries.
    #[track_caller]
    pub fn read<T: Scalar>(
        &self,
        model: &FlexibleArm<T>,
        x: &[T],
        u_prev: T,
    ) -> Result<T, EstimateError> {
        let m = model.modes();
        assert_eq!(
            x.len(),
            2 * m + 2,
            "Measurement::read: the state has {} entries, the model 2m + 2 = {}",
            x.len(),
            2 * m + 2
        );
        let delta = &x[1..m + 1];
        let l = model.length();
        let dot = |a: &[T], b: &[T]| a.iter().zip(b).fold(T::zero(), |s, (p, d)| s + *p * *d);
        let w = |d: &[T]| dot(model.tip_values().as_slice(), d);
        Ok(match self.kind {
            MeasurementKind::Encoder { .. } => x[0],
            MeasurementKind::Tachometer => x[m + 1],
            MeasurementKind::Strain { position } => {
                dot(Self::curvature_row(model, position)?.as_slice(), delta)
            }
            MeasurementKind::TipAngle => x[0] + w(delta) / l,
            MeasurementKind::TipAccelerometer => {
                let acc = model.forward_dynamics(x, u_prev);
                l * acc.theta_ddot + w(acc.delta_ddot.as_slice()) - x[m + 1] * x[m + 1] * w(delta)
            }
        })
    }

    /// The linearization at rest of [`Measurement::read`]: y ≈ c x + d u_prev, from the model
    /// and its linearization `linear` at rest ([`FlexibleArm::linearize`]): for the
    /// accelerometer, c = [L Φ_eᵀ] A_q̈ and d = [L Φ_eᵀ] B_q̈, with A_q̈, B_q̈ the acceleration
    /// rows of ẋ = A x + B u (the θ̇² w(L) term is of second order at rest).
    ///
    /// # Errors
    /// As [`Measurement::read`].
    pub fn linear_row(
        &self,
        model: &FlexibleArm<f64>,
        linear: &LinearModel<f64>,
    ) -> Result<(RowDVector<f64>, f64), EstimateError> {
        let m = model.modes();
        let n = 2 * m + 2;
        let l = model.length();
        let phi_e = model.tip_values();
        let mut c = RowDVector::zeros(n);
        let mut d = 0.0;
        match self.kind {
            MeasurementKind::Encoder { .. } => c[0] = 1.0,
            MeasurementKind::Tachometer => c[m + 1] = 1.0,
            MeasurementKind::Strain { position } => {
                let row = Self::curvature_row(model, position)?;
                for i in 0..m {
                    c[1 + i] = row[i];
                }
            }
            MeasurementKind::TipAngle => {
                c[0] = 1.0;
                for i in 0..m {
                    c[1 + i] = phi_e[i] / l;
                }
            }
            MeasurementKind::TipAccelerometer => {
                // [L Φ_eᵀ] applied to the rows m + 1 … 2m + 1 of A and B.
                let weights: Vec<f64> = std::iter::once(l).chain(phi_e.iter().copied()).collect();
                for (i, wgt) in weights.iter().enumerate() {
                    c += linear.a.row(m + 1 + i) * *wgt;
                    d += linear.b[m + 1 + i] * wgt;
                }
            }
        }
        Ok((c, d))
    }
}
