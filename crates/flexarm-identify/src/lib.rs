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
//!
//! ```
//! use flexarm_identify::{estimate_noise_std, Record};
//! let mut csv = String::from("t,torque,theta\n");
//! for k in 0..2000 {
//!     let t = k as f64 * 1e-3;
//!     csv += &format!("{t},0,{}\n", t.sin());
//! }
//! let noisy = Record::parse_csv(&csv, "sine.csv")?.with_noise(0.01, 1);
//! let rms = flexarm_identify::rms(&Record::parse_csv(&csv, "sine.csv")?.theta);
//! assert!((estimate_noise_std(&noisy.theta) / (0.01 * rms) - 1.0).abs() < 0.1);
//! # Ok::<(), flexarm_identify::IdentifyError>(())
//! ```

mod error;
mod lm;
mod multistart;
mod noise;
mod problem;
mod record;

pub use error::IdentifyError;
pub use lm::{Fit, LevenbergMarquardt, Termination, Tolerances};
pub use multistart::{MultiStart, SAME_COST, SAME_PARAMETER};
pub use noise::{estimate_noise_std, rms};
pub use problem::{Evaluation, FiniteDifferences, LeastSquares};
pub use record::{Record, MIN_ROWS, TIME_UNIFORMITY};
