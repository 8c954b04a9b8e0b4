//! What a simulation records ([`Record`], one [`Sample`] at a time); its metrics are in
//! [`crate::Metrics`].

use crate::observer::{Flow, Observer};
use crate::sample::Sample;
use flexarm_dynamics::{Scalar, to_f64};

/// How the state of the recorded plant is laid out. Build one with [`Layout::arm`] and set
/// the fields that differ (the struct may gain fields).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct Layout {
    /// The plant's number of states n.
    pub state_dim: usize,
    /// m for an arm plant (its first 2m + 2 states are (θ, δ, θ̇, δ̇)); `None` otherwise.
    pub modes: Option<usize>,
    /// Whether the plant may apply another torque than commanded (then `torque_applied` is
    /// recorded).
    pub torque_applied: bool,
    /// The number p of measured values recorded per sample (the sensor's output y_k, when the
    /// run is asked to record it: [`crate::SimulationBuilder::record_measurements`]); 0: none.
    pub measurement_dim: usize,
    /// The size of the state estimate recorded per sample (2m + 2 of the controller's model,
    /// for a law with an [`flexarm_control::Controller::estimate`]); 0: none.
    pub estimate_dim: usize,
}

impl Layout {
    /// An arm with m modes and no further states.
    pub fn arm(modes: usize) -> Self {
        Self {
            state_dim: 2 * modes + 2,
            modes: Some(modes),
            torque_applied: false,
            measurement_dim: 0,
            estimate_dim: 0,
        }
    }
    /// States beyond the arm's (e.g. an actuator torque).
    pub fn extra_states(&self) -> usize {
        self.state_dim - self.modes.map_or(0, |m| 2 * m + 2)
    }
}

/// Per-sample record of a run, column by column (one entry per recorded sample instant). Every
/// column has one entry per sample except `state` (n entries per sample, sample-major) and the
/// arm columns, which are empty for plants that are not arms.
#[derive(Debug, Clone, PartialEq)]
pub struct Record<T = f64> {
    /// The state layout.
    pub layout: Layout,
    /// t_k (s).
    pub t: Vec<f64>,
    /// The whole state, n entries per sample.
    pub state: Vec<T>,
    /// θ (rad); x₀ for a plant that is not an arm.
    pub theta: Vec<T>,
    /// θ̇ (rad/s) (arm plants).
    pub theta_dot: Vec<T>,
    /// θ_d (rad): the joint reference, y_d itself (for point laws too: see the README).
    pub theta_ref: Vec<T>,
    /// The recorded output y(η) (θ for joint laws) (rad).
    pub output: Vec<T>,
    /// y_d (rad).
    pub output_ref: Vec<T>,
    /// x-component of the end point (length; arm plants).
    pub tip_x: Vec<T>,
    /// Its reference L cos θ_d (length; arm plants).
    pub tip_x_ref: Vec<T>,
    /// w(L) (length; arm plants).
    pub tip_deflection: Vec<T>,
    /// The commanded torque u_k held over [t_k, t_{k+1}).
    pub torque: Vec<T>,
    /// The torque the plant received (when [`Layout::torque_applied`]).
    pub torque_applied: Vec<T>,
    /// The measured values y_k, [`Layout::measurement_dim`] entries per sample (sample-major).
    pub measurement: Vec<T>,
    /// The state estimate x̂_k, [`Layout::estimate_dim`] entries per sample (sample-major).
    pub estimate: Vec<T>,
}

impl<T: Scalar> Record<T> {
    /// An empty record for `layout` with room for `samples` samples.
    pub fn new(layout: Layout, samples: usize) -> Self {
        fn v<U>(samples: usize) -> Vec<U> {
            Vec::with_capacity(samples)
        }
        let arm = |on: bool| v::<T>(if on { samples } else { 0 });
        let is_arm = layout.modes.is_some();
        let v = v::<T>;
        Self {
            layout,
            t: Vec::with_capacity(samples),
            state: Vec::with_capacity(samples.saturating_mul(layout.state_dim)),
            theta: v(samples),
            theta_dot: arm(is_arm),
            theta_ref: v(samples),
            output: v(samples),
            output_ref: v(samples),
            tip_x: arm(is_arm),
            tip_x_ref: arm(is_arm),
            tip_deflection: arm(is_arm),
            torque: v(samples),
            torque_applied: arm(layout.torque_applied),
            measurement: Vec::with_capacity(samples.saturating_mul(layout.measurement_dim)),
            estimate: Vec::with_capacity(samples.saturating_mul(layout.estimate_dim)),
        }
    }

    /// Appends one sample.
    ///
    /// # Panics
    /// If the sample's state does not have [`Layout::state_dim`] entries, an arm record gets
    /// a sample without its [`crate::ArmSample`], or a record of measurements or estimates gets
    /// a sample whose measurement or estimate has another size than its layout's.
    #[track_caller]
    pub fn push(&mut self, s: &Sample<'_, T>) {
        let l = self.layout;
        assert_eq!(
            s.state.len(),
            l.state_dim,
            "sample state has {} entries, the record's layout {}",
            s.state.len(),
            l.state_dim
        );
        self.t.push(s.t);
        self.state.extend_from_slice(s.state);
        self.theta.push(s.state[0]);
        self.theta_ref.push(s.reference.y);
        self.output.push(s.output);
        self.output_ref.push(s.reference.y);
        self.torque.push(s.torque);
        if l.torque_applied {
            self.torque_applied.push(s.torque_applied);
        }
        if let Some(m) = l.modes {
            let a = s
                .arm
                .expect("an arm record needs the sample's arm quantities");
            self.theta_dot.push(s.state[m + 1]);
            self.tip_x.push(a.tip_x);
            self.tip_x_ref.push(a.tip_x_ref);
            self.tip_deflection.push(a.tip_deflection);
        }
        for (what, column, values, size) in [
            (
                "measurement",
                &mut self.measurement,
                s.measurement,
                l.measurement_dim,
            ),
            (
                "estimate",
                &mut self.estimate,
                s.estimate.unwrap_or(&[]),
                l.estimate_dim,
            ),
        ] {
            if size > 0 {
                assert_eq!(
                    values.len(),
                    size,
                    "sample {what} has {} entries, the record's layout {size}",
                    values.len()
                );
                column.extend_from_slice(values);
            }
        }
    }

    /// Number of modes m (0 for a plant that is not an arm).
    pub fn modes(&self) -> usize {
        self.layout.modes.unwrap_or(0)
    }
    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True if nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// The recorded state at sample k, or `None` if k is out of range.
    pub fn state_at(&self, k: usize) -> Option<&[T]> {
        let n = self.layout.state_dim;
        (k < self.len()).then(|| &self.state[k * n..(k + 1) * n])
    }
    /// δ at sample k (m entries; empty for a plant that is not an arm), or `None` out of range.
    pub fn delta_at(&self, k: usize) -> Option<&[T]> {
        let m = self.modes();
        self.state_at(k)
            .map(|x| if m == 0 { &x[..0] } else { &x[1..m + 1] })
    }
    /// δ̇ at sample k, or `None` out of range.
    pub fn delta_dot_at(&self, k: usize) -> Option<&[T]> {
        let m = self.modes();
        self.state_at(k).map(|x| {
            if m == 0 {
                &x[..0]
            } else {
                &x[m + 2..2 * m + 2]
            }
        })
    }
    /// The measured values y_k at sample k (empty when none are recorded), or `None` out of
    /// range.
    pub fn measurement_at(&self, k: usize) -> Option<&[T]> {
        let p = self.layout.measurement_dim;
        (k < self.len()).then(|| &self.measurement[k * p..(k + 1) * p])
    }
    /// The state estimate x̂_k at sample k (empty when none is recorded), or `None` out of
    /// range.
    pub fn estimate_at(&self, k: usize) -> Option<&[T]> {
        let e = self.layout.estimate_dim;
        (k < self.len()).then(|| &self.estimate[k * e..(k + 1) * e])
    }
    /// The states beyond the arm's at sample k (all states for a non-arm plant).
    pub fn extra_at(&self, k: usize) -> Option<&[T]> {
        let skip = self.layout.modes.map_or(0, |m| 2 * m + 2);
        self.state_at(k).map(|x| &x[skip..])
    }

    /// The record with every value converted to f64 (the real part of dual numbers), for
    /// metrics and files.
    pub fn to_f64(&self) -> Record<f64> {
        let f = |v: &Vec<T>| v.iter().map(|x| to_f64(*x)).collect::<Vec<f64>>();
        Record {
            layout: self.layout,
            t: self.t.clone(),
            state: f(&self.state),
            theta: f(&self.theta),
            theta_dot: f(&self.theta_dot),
            theta_ref: f(&self.theta_ref),
            output: f(&self.output),
            output_ref: f(&self.output_ref),
            tip_x: f(&self.tip_x),
            tip_x_ref: f(&self.tip_x_ref),
            tip_deflection: f(&self.tip_deflection),
            torque: f(&self.torque),
            torque_applied: f(&self.torque_applied),
            measurement: f(&self.measurement),
            estimate: f(&self.estimate),
        }
    }
}

/// A record is the built-in observer: it keeps every sample it sees and never stops the run.
impl<T: Scalar> Observer<T> for Record<T> {
    fn observe(&mut self, sample: &Sample<'_, T>) -> Flow {
        self.push(sample);
        Flow::Continue
    }
}

impl Record<f64> {
    /// max |θ − θ_d| (rad) over samples with t0 ≤ t ≤ t1 (None if there are none).
    pub fn joint_error_in(&self, t0: f64, t1: f64) -> Option<f64> {
        self.window_max(&self.theta, Some(&self.theta_ref), t0, t1)
    }
    /// max |y − y_d| (rad) over samples with t0 ≤ t ≤ t1.
    pub fn output_error_in(&self, t0: f64, t1: f64) -> Option<f64> {
        self.window_max(&self.output, Some(&self.output_ref), t0, t1)
    }
    /// max |x_tip − L cos θ_d| (length) over samples with t0 ≤ t ≤ t1 (None for a non-arm).
    pub fn tip_x_error_in(&self, t0: f64, t1: f64) -> Option<f64> {
        self.window_max(&self.tip_x, Some(&self.tip_x_ref), t0, t1)
    }
    /// max |u| over samples with t0 ≤ t ≤ t1.
    pub fn torque_in(&self, t0: f64, t1: f64) -> Option<f64> {
        self.window_max(&self.torque, None, t0, t1)
    }
    fn window_max(&self, a: &[f64], b: Option<&[f64]>, t0: f64, t1: f64) -> Option<f64> {
        crate::metrics::max_abs_diff(&self.t, a, b, |t| t >= t0 && t <= t1)
    }
}

/// The end-point x reference L cos y_d in the scalar type.
pub(crate) fn tip_x_ref<T: Scalar>(length: T, y_ref: T) -> T {
    length * y_ref.cos()
}
