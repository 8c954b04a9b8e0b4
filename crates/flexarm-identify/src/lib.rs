//! # flexarm-identify
//!
//! The model-independent part of identifying the parameters of a flexible arm from a recorded
//! response. So far: [`Record`], time, applied torque, joint angle θ and (optionally) tip
//! deflection, read from CSV by column name (a `flexarm run`'s `trajectory.csv` is accepted
//! as it is), with errors that name the file, line and column; [`Record::with_noise`] adds
//! seeded Gaussian measurement noise and [`estimate_noise_std`] estimates the noise level of a
//! signal.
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
mod noise;
mod record;

pub use error::IdentifyError;
pub use noise::{estimate_noise_std, rms};
pub use record::{Record, MIN_ROWS, TIME_UNIFORMITY};
