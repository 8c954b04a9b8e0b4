//! The `Controller` trait and the rigid-model laws PD and PD + feedforward.

use crate::error::check_gain;
use crate::{ControlError, Reference};
use flexarm_dynamics::{FlexibleArm, Scalar};

/// A sampled feedback law: the joint torque u (ft·lb, or the caller's units) from the time,
/// the measured state x = (θ, δ, θ̇, δ̇) and the reference (y_d, ẏ_d, ÿ_d) at that time.
///
/// One required method; any `FnMut(T, &[T], &Reference<T>) -> T` closure is one (as any
/// `Fn(T) -> Reference<T>` is a [`crate::Trajectory`]). Laws that need less than the full
/// state must use less (PD reads only θ and θ̇). A user's own controller:
///
/// ```
/// use flexarm_control::{Controller, Reference};
/// /// Joint PD with a constant gravity-free bias.
/// struct Mine { kp: f64, kv: f64 }
/// impl Controller<f64> for Mine {
///     fn torque(&mut self, _t: f64, x: &[f64], r: &Reference<f64>) -> f64 {
///         let m = x.len() / 2 - 1;
///         self.kp * (r.y - x[0]) + self.kv * (r.y_dot - x[m + 1])
///     }
/// }
/// // The same law as a closure.
/// let mut closure = |_t: f64, x: &[f64], r: &Reference<f64>| {
///     let m = x.len() / 2 - 1;
///     2500.0 * (r.y - x[0]) + 100.0 * (r.y_dot - x[m + 1])
/// };
/// let r = Reference { y: 0.1, y_dot: 0.0, y_ddot: 0.0 };
/// let x = [0.0; 6];
/// assert_eq!(closure.torque(0.0, &x, &r), Mine { kp: 2500.0, kv: 100.0 }.torque(0.0, &x, &r));
/// ```
///
/// # The calls a law receives
/// * Time: `t` is the sample instant t_k = k T_s (s) in the law's scalar `T` (a dual-number
///   run gives it a zero derivative); a [`crate::Trajectory`] is sampled at the same `T`
///   instant, while the simulator's sensors and breakpoints take time in `f64`.
/// * How often: the simulator (`flexarm-sim`) calls [`Controller::reset`] once before a run,
///   then `torque` exactly once per sample instant, in increasing t (k = 0, 1, …, N, the last
///   at the run's end, where the torque is recorded but not applied). When a run ends before
///   its duration because the state diverged (while still finite) or a resource budget ran
///   out, it calls `torque` once more, at the instant the state reached, for the record's last
///   sample (never applied). The finite-difference linearizations of `flexarm-analysis` call
///   it at x ± h e_j (2n calls at one instant) besides x itself: `SampledLoop` after a
///   `reset`, at rest, then once more at rest after another `reset`; `Along` at each nominal
///   sample in turn, without resets. A law with memory is linearized with the memory those
///   calls leave.
/// * What x is: what the sensor gives. Without a sensor the simulator gives an arm plant's
///   (θ, δ, θ̇, δ̇) in the law's [`Controller::state_dim`] modes (the plant's first modes when
///   it has more; further plant states, e.g. a motor's, are not measured), and a plant that
///   is not an arm its whole state. A user's sensor receives the plant's whole state (all its
///   modes and further states) and must itself reduce it to the law's size (e.g. by chaining
///   the simulator's `ModalTruncation`): the simulator refuses a run whose measurement size
///   differs from a `Some` [`Controller::state_dim`].
pub trait Controller<T: Scalar> {
    /// The torque to hold over the next sample period (see the trait docs for when and how
    /// often it is called).
    fn torque(&mut self, t: T, x: &[T], reference: &Reference<T>) -> T;

    /// Clears internal state before a new run (default: nothing to clear).
    fn reset(&mut self) {}

    /// The measurement size the law was designed for (2m + 2 of its model), if it has one.
    /// Every built-in law with a model returns it, and so should a user's law built on a
    /// [`flexarm_dynamics::FlexibleArm`]: the simulator then gives it the plant's first m modes
    /// (when the plant has more) and refuses a sensor or plant of another size. The default,
    /// `None`, means "any size": the law must then read the state by its length (as
    /// [`flexarm_dynamics::ArmState::new`] does) and no size check is made.
    fn state_dim(&self) -> Option<usize> {
        None
    }

    /// η (length) of the output y(η) = θ + w(η)/η the law controls (paper §4); 0, the
    /// default, is the joint angle θ. The simulator records this output unless told otherwise.
    fn output_eta(&self) -> f64 {
        0.0
    }

    /// The state estimate x̂_k = (θ̂, δ̂, θ̂̇, δ̂̇) the law used at its last call, for a law that
    /// runs from an estimator (output feedback: `flexarm-sim`'s `Estimated`); `None`, the
    /// default, for a law that uses what it is given. The simulator records it beside the state
    /// (the `*_hat` columns of `trajectory.csv`, the estimation errors of `summary.json`). Before
    /// the first call it is the estimator's initial state, of the same length.
    fn estimate(&self) -> Option<&[T]> {
        None
    }
}

/// A closure `|t, x, r| u` is a law with the defaults (no reset, any state size, the joint
/// output).
impl<T: Scalar, F: FnMut(T, &[T], &Reference<T>) -> T> Controller<T> for F {
    fn torque(&mut self, t: T, x: &[T], reference: &Reference<T>) -> T {
        self(t, x, reference)
    }
}

// Two impls for the two boxed trait objects the workspace uses, not one generic
// `impl<C: Controller<T> + ?Sized> for Box<C>`: that would overlap the closure impl above (a
// `Box<F>` of a closure is itself `FnMut`).

/// Forwards every method to the boxed law.
impl<T: Scalar> Controller<T> for Box<dyn Controller<T> + '_> {
    fn torque(&mut self, t: T, x: &[T], reference: &Reference<T>) -> T {
        (**self).torque(t, x, reference)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn state_dim(&self) -> Option<usize> {
        (**self).state_dim()
    }
    fn output_eta(&self) -> f64 {
        (**self).output_eta()
    }
    fn estimate(&self) -> Option<&[T]> {
        (**self).estimate()
    }
}

/// Forwards every method to the boxed law.
impl<T: Scalar> Controller<T> for Box<dyn Controller<T> + Send + '_> {
    fn torque(&mut self, t: T, x: &[T], reference: &Reference<T>) -> T {
        (**self).torque(t, x, reference)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn state_dim(&self) -> Option<usize> {
        (**self).state_dim()
    }
    fn output_eta(&self) -> f64 {
        (**self).output_eta()
    }
    fn estimate(&self) -> Option<&[T]> {
        (**self).estimate()
    }
}

/// The zero controller: u = 0 always (free motion).
impl<T: Scalar> Controller<T> for () {
    fn torque(&mut self, _t: T, _x: &[T], _reference: &Reference<T>) -> T {
        T::zero()
    }
}

/// Validated PD gains (k_p in 1/s², k_v in 1/s; the paper: 2500 and 100, a double pole at −50).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    kp: f64,
    kv: f64,
}

impl Gains {
    /// Both finite and ≥ 0.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a negative or non-finite gain.
    pub fn new(kp: f64, kv: f64) -> Result<Self, ControlError> {
        Ok(Self {
            kp: check_gain("kp", kp)?,
            kv: check_gain("kv", kv)?,
        })
    }
    /// k_p = 2500, k_v = 100 (paper §5).
    pub fn de_luca_siciliano_1989() -> Self {
        Self {
            kp: 2500.0,
            kv: 100.0,
        }
    }
    /// k_p.
    pub fn kp(&self) -> f64 {
        self.kp
    }
    /// k_v.
    pub fn kv(&self) -> f64 {
        self.kv
    }
    /// k_p e + k_v ė in the scalar type.
    pub(crate) fn feedback<T: Scalar>(&self, e: T, e_dot: T) -> T {
        flexarm_dynamics::cast::<T>(self.kp) * e + flexarm_dynamics::cast::<T>(self.kv) * e_dot
    }
}

/// Co-located PD designed on the rigid arm (paper §5; docs/ARCHITECTURE.md, §Conventions):
/// u = b̂ (k_v(θ̇_d − θ̇) + k_p(θ_d − θ)), b̂ = b₁₁(0) of the controller's model.
/// [`PdFeedforward`] adds the acceleration feedforward.
#[derive(Debug, Clone, PartialEq)]
pub struct Pd<T: Scalar> {
    b_hat: T,
    gains: Gains,
}

/// PD plus acceleration feedforward designed on the rigid arm: u = b̂ (θ̈_d + k_v ė + k_p e)
/// (paper §5), b̂ = b₁₁(0).
#[derive(Debug, Clone, PartialEq)]
pub struct PdFeedforward<T: Scalar> {
    pd: Pd<T>,
}

impl<T: Scalar> Pd<T> {
    /// Plain PD on `model` (whose b₁₁(0) is b̂).
    pub fn new(model: &FlexibleArm<T>, gains: Gains) -> Self {
        let b_hat = model.b11(&vec![T::zero(); model.modes()]);
        Self { b_hat, gains }
    }
    /// PD with acceleration feedforward on `model`: the same as [`PdFeedforward::new`].
    pub fn with_feedforward(model: &FlexibleArm<T>, gains: Gains) -> PdFeedforward<T> {
        PdFeedforward::new(model, gains)
    }
    /// b̂ = b₁₁(0).
    pub fn b_hat(&self) -> T {
        self.b_hat
    }
    /// b̂ (a + k_v ė + k_p e) from θ and θ̇ of the state x.
    #[track_caller]
    fn law(&self, x: &[T], r: &Reference<T>, a: T) -> T {
        let n = x.len();
        assert!(
            n >= 2 && n % 2 == 0,
            "Pd::torque: expected a state of 2m + 2 entries (an even number >= 2), got {n}"
        );
        let m = n / 2 - 1;
        self.b_hat * (a + self.gains.feedback(r.y - x[0], r.y_dot - x[m + 1]))
    }
}

impl<T: Scalar> PdFeedforward<T> {
    /// PD + feedforward on `model` (whose b₁₁(0) is b̂).
    pub fn new(model: &FlexibleArm<T>, gains: Gains) -> Self {
        Self {
            pd: Pd::new(model, gains),
        }
    }
    /// b̂ = b₁₁(0).
    pub fn b_hat(&self) -> T {
        self.pd.b_hat
    }
}

impl<T: Scalar> Controller<T> for Pd<T> {
    /// Reads θ = x₀ and θ̇ = x_{m+1} only, so it runs on a plant with any number of modes.
    ///
    /// # Panics
    /// If the state does not have 2m + 2 entries for some m ≥ 0 (an even number, at least 2).
    #[track_caller]
    fn torque(&mut self, _t: T, x: &[T], r: &Reference<T>) -> T {
        self.law(x, r, T::zero())
    }
}

impl<T: Scalar> Controller<T> for PdFeedforward<T> {
    /// Reads θ, θ̇ and ÿ_d only, so it runs on a plant with any number of modes.
    ///
    /// # Panics
    /// If the state does not have 2m + 2 entries for some m ≥ 0 (an even number, at least 2).
    #[track_caller]
    fn torque(&mut self, _t: T, x: &[T], r: &Reference<T>) -> T {
        self.pd.law(x, r, r.y_ddot)
    }
}
