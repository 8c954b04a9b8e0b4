//! The error type of `flexarm-analysis`.

use flexarm_control::ControlError;
use flexarm_dynamics::DynamicsError;
use flexarm_modes::ModesError;

/// Everything that can go wrong when building an [`crate::ExactArm`] or asking it for a
/// transfer function, poles or zeros. Every variant names the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// The beam parameters are invalid (see [`flexarm_modes::Beam::new`]).
    #[error(transparent)]
    Beam(#[from] ModesError),
    /// The hub inertia I₀ is negative or non-finite.
    #[error("hub inertia I_0 = {} must be finite and >= 0", flexarm_modes::shown(*value))]
    HubInertia {
        /// The rejected value.
        value: f64,
    },
    /// The hub inertia combines with the beam into a non-finite I₀/(ρAL³).
    #[error("hub inertia ratio I_0 / (rho_A L^3) = {} is not finite", flexarm_modes::shown(*value))]
    HubInertiaRatio {
        /// The non-finite ratio.
        value: f64,
    },
    /// An output point η outside (0, L] or non-finite.
    #[error("output point eta = {eta} is outside (0, L = {length}]")]
    Point {
        /// The rejected point.
        eta: f64,
        /// The link length L.
        length: f64,
    },
    /// A frequency bound that is not finite and > 0.
    #[error("frequency bound {} rad/s must be finite and > 0", flexarm_modes::shown(*value))]
    FrequencyBound {
        /// The rejected bound.
        value: f64,
    },
    /// A frequency bound beyond the range in which an exact scan is computed in f64 (see
    /// [`crate::MAX_SCAN_LAMBDA`] and [`crate::MAX_REAL_AXIS_DECAY`]).
    #[error(
        "frequency bound {} rad/s is beyond the exact model's {what} in f64: at most {} rad/s for this arm{}",
        flexarm_modes::shown(*value),
        flexarm_modes::shown(*limit),
        if *what == "real-axis zero scan" { " and output point (there φ(η/L) ~ e^(−k η/(√2 L)) leaves the normal range of f64)" } else { " (λ = √(ω/Ω₀) at most 4·10⁴: a grid of 1.6·10⁶ points per axis)" }
    )]
    ScanRange {
        /// The rejected bound (rad/s).
        value: f64,
        /// The largest bound the scan accepts for this arm (rad/s).
        limit: f64,
        /// Which scan: `"pole and zero scans"` or `"real-axis zero scan"`.
        what: &'static str,
    },
    /// A Laplace variable with a non-finite part.
    #[error("Laplace variable s = {re} + {im} i is not finite")]
    NonFiniteS {
        /// Real part of s.
        re: f64,
        /// Imaginary part of s.
        im: f64,
    },
    /// A sample time T_s that is not finite and > 0.
    #[error("sample time T_s = {} s must be finite and > 0", flexarm_modes::shown(*value))]
    SampleTime {
        /// The rejected value.
        value: f64,
    },
    /// e^{A T_s} cannot be computed in f64: A T_s not finite or too large (an arm whose
    /// frequencies times T_s pass 1e30), or the exponential overflowed (T_s far beyond the
    /// arm's time scales).
    #[error(
        "the zero-order-hold discretization over T_s = {} s is not finite in f64 (the arm's rates times T_s are too large, or e^(A T_s) overflows)",
        flexarm_modes::shown(*sample_time)
    )]
    NonFiniteDiscretization {
        /// The sample time.
        sample_time: f64,
    },
    /// The m-mode model failed (linearization or eigenproblem of the dynamics crate).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The controller was designed for a state of another size than the plant's 2m + 2.
    #[error("the controller expects a state of {controller} entries, the plant has {plant}")]
    StateSize {
        /// The controller's [`flexarm_control::Controller::state_dim`].
        controller: usize,
        /// The plant's 2m + 2.
        plant: usize,
    },
    /// A finite-difference step that is not finite and > 0.
    #[error("finite-difference step h = {} must be finite and > 0", flexarm_modes::shown(*value))]
    Step {
        /// The rejected value.
        value: f64,
    },
    /// The controller's torque is not finite near rest (entry `index` of the gain).
    #[error("the law's torque is not finite near rest (gain entry {index} = {})", flexarm_modes::shown(*value))]
    NonFiniteGain {
        /// The state entry whose derivative is not finite.
        index: usize,
        /// The non-finite value.
        value: f64,
    },
    /// A law could not be designed (for example an output point outside the link).
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The sampled model has no relative degree 1: CΓ vanishes to round-off, so the inversion
    /// on the sampled model is not defined.
    #[error(
        "C Gamma = {c_gamma} vanishes for T_s = {sample_time} s: the sampled output has no relative degree 1"
    )]
    RelativeDegree {
        /// The sample time.
        sample_time: f64,
        /// CΓ.
        c_gamma: f64,
    },
    /// A Kelvin–Voigt coefficient that is not finite and ≥ 0.
    #[error("Kelvin-Voigt coefficient c = {} s must be finite and >= 0", flexarm_modes::shown(*value))]
    KelvinVoigt {
        /// The rejected value.
        value: f64,
    },
    /// An axis scan (poles or zeros of the conservative link) asked of a damped link.
    #[error(
        "the axis scan for {what} assumes the undamped link (Kelvin-Voigt c = {kelvin_voigt} s); use damped_{what}"
    )]
    Damped {
        /// `poles` or `zeros`.
        what: &'static str,
        /// The link's Kelvin–Voigt coefficient.
        kelvin_voigt: f64,
    },
    /// A bound on |s| at or beyond 1/c, where the roots of a Kelvin–Voigt link accumulate
    /// (infinitely many inside the disk).
    #[error("max frequency {max_frequency} rad/s is not below 1/c = {} rad/s, where the poles and zeros of the Kelvin-Voigt link (c = {kelvin_voigt} s) accumulate", 1.0 / kelvin_voigt)]
    AccumulationPoint {
        /// The requested bound.
        max_frequency: f64,
        /// The link's Kelvin–Voigt coefficient.
        kelvin_voigt: f64,
    },
    /// A dense eigenproblem (faer) did not converge.
    #[error("the eigenvalues of {what} did not converge")]
    Eigen {
        /// Which matrix.
        what: &'static str,
    },
}
