//! # flexarm-estimate
//!
//! Output feedback for the one-link flexible arm of De Luca & Siciliano (1989): the laws of
//! `flexarm-control` read the state (θ, δ, θ̇, δ̇), which no laboratory measures. This crate
//! holds what turns the sensors a rig has into that state, and the designs that go with them:
//!
//! - [`Measurement`]: the encoder (quantized), tachometer, strain gauge (curvature),
//!   tip accelerometer (with its torque feedthrough) and tip-angle sensor, read from the state
//!   of an arm model of any number of modes, and linearized at rest;
//! - [`SampledModel`]: the controller's m-mode model linearized at rest and sampled with the
//!   zero-order hold, x_{k+1} = Φ x_k + Γ u_k, y_k = C x_k + D u_{k−1};
//! - [`solve_dare`] and [`solve_care`]: the discrete and continuous algebraic Riccati
//!   equations, by the structured doubling algorithm (module [`riccati`]);
//! - the [`Estimator`] trait (one update per sample from y_k and u_{k−1}) with the
//!   steady-state [`Kalman`] filter, the extended Kalman filter [`Ekf`] on the non-linear
//!   model and a pole-placing [`Luenberger`] observer;
//! - [`Lqr`]: the discrete linear-quadratic regulator.
//!
//! Conventions (see `docs/ARCHITECTURE.md`, "Conventions"): the state is
//! (θ, δ₁ … δ_m, θ̇, δ̇₁ … δ̇_m), units those of the arm (the paper's ft, slug, s), matrices
//! nalgebra's `DMatrix<f64>`.
//!
//! ```
//! use flexarm_dynamics::{Arm, FlexibleArm};
//! use flexarm_estimate::{Estimator, Kalman, Measurement, SampledModel};
//! // The paper's arm, a 4096-count encoder and a strain gauge 0.1 ft from the hub, 1 kHz.
//! let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
//! let sensors = [Measurement::encoder(Some(4096)), Measurement::strain(0.1).noise_std(1e-4)];
//! let mut kf = Kalman::new(SampledModel::new(&arm, &sensors, 1e-3)?, 0.1)?;
//! kf.reset(&[0.0; 6]);
//! let x_hat = kf.update(&[0.0, 0.0], 0.0); // y_0 and u_{-1} = 0
//! assert_eq!(x_hat.len(), 6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

mod ekf;
mod error;
mod kalman;
mod lqr;
mod measurement;
pub mod riccati;
mod sampled;

pub use ekf::Ekf;
pub use error::EstimateError;
pub use kalman::{Estimator, Kalman, Luenberger, normalized_autocorrelation};
pub use lqr::{Lqr, LqrLaw};
pub use measurement::{Measurement, MeasurementKind};
pub use riccati::{Care, Dare, solve_care, solve_dare};
pub use sampled::SampledModel;
