//! # flexarm-identify
//!
//! The model-independent part of identifying the parameters of a flexible arm from a recorded
//! response:
//!
//! * [`Record`]: time, applied torque, joint angle θ and (optionally) tip deflection, read
//!   from CSV by column name (a `flexarm run`'s `trajectory.csv` is accepted as it is), with
//!   errors that name the file, line and column; [`Record::with_noise`] adds seeded Gaussian
//!   measurement noise and [`estimate_noise_std`] estimates the noise level of a signal.
//! * [`LeastSquares`]: a problem is one method that returns weighted residuals and, when asked,
//!   their Jacobian; [`FiniteDifferences`] supplies the Jacobian of a plain residual function.
//! * [`LevenbergMarquardt`]: a box-bounded Levenberg–Marquardt solver with Marquardt scaling,
//!   QR-based steps, cost, step and gradient tolerances, and multi-start fits.
//! * [`UncertaintyOptions::analyze`]: covariance s² (JᵀJ)⁻¹, standard deviations, correlations
//!   and identifiability from the SVD of the column-scaled Jacobian; [`Summary`] is its JSON.
//!
//! The arm-specific part — residuals that simulate the arm for candidate parameters — lives
//! with the model and implements [`LeastSquares`].
//!
//! ```
//! use flexarm_identify::{
//!     Evaluation, IdentifyError, LeastSquares, LevenbergMarquardt, Record, Summary,
//!     UncertaintyOptions, Variance,
//! };
//! use nalgebra::{DMatrix, DVector};
//!
//! // A recorded free decay θ(t) = a e^(−b t) with a = 0.5 rad, b = 2 /s, plus noise.
//! let mut csv = String::from("t,torque,theta\n");
//! for k in 0..200 {
//!     let t = k as f64 * 0.01;
//!     csv += &format!("{t},0,{}\n", 0.5 * (-2.0 * t).exp());
//! }
//! let record = Record::parse_csv(&csv, "decay.csv")?.with_noise(0.01, 1);
//!
//! // The residuals (model − measurement) / σ and their Jacobian.
//! struct Decay { t: Vec<f64>, theta: Vec<f64>, sigma: f64 }
//! impl LeastSquares for Decay {
//!     fn parameters(&self) -> usize { 2 }
//!     fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
//!         let n = self.t.len();
//!         let e: Vec<f64> = self.t.iter().map(|t| (-p[1] * t).exp()).collect();
//!         let r = DVector::from_fn(n, |k, _| (p[0] * e[k] - self.theta[k]) / self.sigma);
//!         let j = jacobian.then(|| DMatrix::from_fn(n, 2, |k, i| {
//!             if i == 0 { e[k] / self.sigma } else { -p[0] * self.t[k] * e[k] / self.sigma }
//!         }));
//!         Ok(Evaluation::new(r, j))
//!     }
//! }
//! let sigma = flexarm_identify::estimate_noise_std(&record.theta);
//! let mut problem = Decay { t: record.t.clone(), theta: record.theta.clone(), sigma };
//! let fit = LevenbergMarquardt::new()
//!     .lower_bounds(vec![0.0, 0.0])
//!     .minimize(&mut problem, &[1.0, 1.0])?;
//! assert!(fit.converged);
//! let u = UncertaintyOptions::new().variance(Variance::ReducedChiSquare).analyze(&fit)?;
//! let (b, std_b) = (fit.parameters[1], u.std[1].unwrap());
//! assert!((b - 2.0).abs() < 4.0 * std_b);
//! let summary = Summary::new(&["a", "b"], &fit, &u)?;
//! assert!(summary.parameters.iter().all(|(_, p)| p.identifiable));
//! # Ok::<(), IdentifyError>(())
//! ```

#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

mod arm;
mod error;
mod lm;
mod multistart;
mod noise;
mod problem;
mod record;
mod stats;
mod summary;

pub use arm::ArmResiduals;
pub use error::IdentifyError;
pub use lm::{Fit, LevenbergMarquardt, Termination, Tolerances};
pub use multistart::{MultiStart, SAME_COST, SAME_PARAMETER};
pub use noise::{estimate_noise_std, rms};
pub use problem::{Evaluation, FiniteDifferences, LeastSquares};
pub use record::{MIN_ROWS, Record, TIME_UNIFORMITY};
pub use stats::{
    DEFAULT_MAX_RELATIVE_STD, DEFAULT_RANK_TOLERANCE, LOADING_TOLERANCE, NotIdentifiable,
    Uncertainty, UncertaintyOptions, Variance,
};
pub use summary::{ParameterSummary, Summary};
