//! The figures of merit of a run (§5 of the paper): one definition of each, used by
//! `summary.json`, `sweep.csv`, `flexarm sensitivity`, `flexarm compare` and `flexarm paper`.

use crate::record::Record;
use flexarm_dynamics::{Scalar, cast, to_f64};
use serde::Serialize;

/// Samples at most this far (s) past the end T of the reference count as "during" it: the
/// sample at t = T belongs to the move, not to what is left after it.
const END_TOLERANCE: f64 = 1e-12;

/// The figures of merit of a run, each a maximum over the recorded samples (every sample unless
/// `record_every` > 1; for a run that ended early, over its partial record). With T the end of
/// the reference ([`crate::Simulation::trajectory_end`]), "during" means t ≤ T and "after"
/// t > T (a sample within 10⁻¹² s of T is during). θ_d is the joint reference, y(η) the recorded
/// output and y_d its reference, x_tip = L cos θ − w(L) sin θ the end point's x (for an arm) and
/// L cos θ_d its reference (see `docs/ARCHITECTURE.md`, "Conventions").
///
/// `V` is the type of each value: the scalar (f64 by default, [`Metrics::of`]) or a [`Peak`],
/// the value with the time of the sample that attains it ([`Metrics::peaks`]). Serialized (with
/// serde) under the field names, as in `summary.json`; a metric without samples is `null`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Metrics<V = f64> {
    /// max |θ − θ_d| (deg) over the run.
    pub max_joint_error_deg: V,
    /// max |y − y_d| (deg) over the run.
    pub max_output_error_deg: V,
    /// max |x_tip − L cos θ_d| (length) over the run; `None` for a plant that is not an arm.
    pub max_tip_x_error: Option<V>,
    /// max |x_tip − L cos θ_d| (length) during the move, t ≤ T.
    pub max_tip_x_error_during: Option<V>,
    /// max |θ − θ_d| (deg) after the move, t > T; `None` without samples after it.
    pub max_joint_error_after_deg: Option<V>,
    /// max |y − y_d| (deg) after the move.
    pub max_output_error_after_deg: Option<V>,
    /// max |x_tip − L cos θ_d| (length) after the move: the residual vibration of the tip
    /// position, joint error included (the paper's figures show this error).
    pub max_tip_x_error_after: Option<V>,
    /// max |w(L)| (length) after the move: the elastic part of the residual vibration alone.
    pub max_tip_deflection_after: Option<V>,
    /// max |u| of the commanded torque over the run.
    pub max_abs_torque: V,
}

/// A maximum over samples: its value and the time of the (first) sample that attains it.
///
/// The maximum is differentiable where its maximiser is unique (almost every run): in dual
/// numbers `value` carries the derivative of that sample's |e|.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak<T> {
    /// The maximum, max |e_k|.
    pub value: T,
    /// t_k of the maximising sample (s).
    pub time: f64,
}

/// max |e_k| over the samples k that `keep` selects, with the first maximiser; NaN samples are
/// passed over unless every kept sample is NaN (as `f64::max` does).
fn peak<T: Scalar>(
    t: &[f64],
    e: impl Iterator<Item = T>,
    keep: impl Fn(f64) -> bool,
) -> Option<Peak<T>> {
    let mut best: Option<(T, f64, f64)> = None;
    for (e, &tk) in e.zip(t) {
        if !keep(tk) {
            continue;
        }
        let a = to_f64(e).abs();
        if best.is_none_or(|(_, b, _)| a > b || b.is_nan()) {
            best = Some((e, a, tk));
        }
    }
    best.map(|(e, _, time)| Peak {
        value: if to_f64(e) < 0.0 { -e } else { e },
        time,
    })
}

/// max |a_k − b_k| (b = 0 if None) over the samples whose time `keep` selects.
pub(crate) fn max_abs_diff(
    t: &[f64],
    a: &[f64],
    b: Option<&[f64]>,
    keep: impl Fn(f64) -> bool,
) -> Option<f64> {
    let e = a
        .iter()
        .enumerate()
        .map(|(k, x)| x - b.map_or(0.0, |b| b[k]));
    peak(t, e, keep).map(|p| p.value)
}

impl<T: Scalar> Metrics<Peak<T>> {
    /// The metrics of `record`, each with the time of its maximising sample, for a reference
    /// ending at `trajectory_end` (s; `None`: every sample is during the move). An empty record
    /// has the always-present metrics 0 at t = 0.
    ///
    /// ```
    /// use flexarm_control::{Cycloidal, Gains, Pd};
    /// use flexarm_dynamics::{Arm, FlexibleArm};
    /// use flexarm_sim::{Metrics, Simulation};
    /// let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    /// let mut pd = Pd::new(&model, Gains::de_luca_siciliano_1989());
    /// let reference = Cycloidal::de_luca_siciliano_1989();
    /// let sim = Simulation::builder(&model, &mut pd, &reference).run()?;
    /// let peaks = Metrics::peaks(&sim.record, sim.trajectory_end);
    /// let tip = peaks.max_tip_x_error.expect("an arm");
    /// assert!(tip.time > 0.0 && tip.time <= 4.0);
    /// assert_eq!(tip.value, sim.metrics().max_tip_x_error.unwrap());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn peaks(record: &Record<T>, trajectory_end: Option<f64>) -> Self {
        let r = record;
        let end = trajectory_end.map_or(f64::INFINITY, |e| e + END_TOLERANCE);
        let all = |_: f64| true;
        let during = |t: f64| t <= end;
        let after = |t: f64| t > end;
        let deg: T = cast(180.0 / std::f64::consts::PI);
        let to_deg = |p: Peak<T>| Peak {
            value: p.value * deg,
            time: p.time,
        };
        let diff = |a: &[T], b: &[T], keep: &dyn Fn(f64) -> bool| {
            peak(&r.t, a.iter().zip(b).map(|(&a, &b)| a - b), keep)
        };
        let zero = Peak {
            value: T::zero(),
            time: 0.0,
        };
        Self {
            max_joint_error_deg: diff(&r.theta, &r.theta_ref, &all).map_or(zero, to_deg),
            max_output_error_deg: diff(&r.output, &r.output_ref, &all).map_or(zero, to_deg),
            max_tip_x_error: diff(&r.tip_x, &r.tip_x_ref, &all),
            max_tip_x_error_during: diff(&r.tip_x, &r.tip_x_ref, &during),
            max_joint_error_after_deg: diff(&r.theta, &r.theta_ref, &after).map(to_deg),
            max_output_error_after_deg: diff(&r.output, &r.output_ref, &after).map(to_deg),
            max_tip_x_error_after: diff(&r.tip_x, &r.tip_x_ref, &after),
            max_tip_deflection_after: peak(&r.t, r.tip_deflection.iter().copied(), after),
            max_abs_torque: peak(&r.t, r.torque.iter().copied(), all).unwrap_or(zero),
        }
    }
}

impl<T: Scalar> Metrics<T> {
    /// The metrics of `record` for a reference ending at `trajectory_end` (s): the values of
    /// [`Metrics::peaks`].
    pub fn of(record: &Record<T>, trajectory_end: Option<f64>) -> Self {
        Metrics::peaks(record, trajectory_end).map(|p| p.value)
    }
}

impl<V> Metrics<V> {
    /// The names of the metrics, as serialized (the keys of `summary.json`).
    pub const NAMES: [&'static str; 9] = [
        "max_joint_error_deg",
        "max_output_error_deg",
        "max_tip_x_error",
        "max_tip_x_error_during",
        "max_joint_error_after_deg",
        "max_output_error_after_deg",
        "max_tip_x_error_after",
        "max_tip_deflection_after",
        "max_abs_torque",
    ];

    /// Each metric mapped through `f`.
    pub fn map<W>(self, mut f: impl FnMut(V) -> W) -> Metrics<W> {
        Metrics {
            max_joint_error_deg: f(self.max_joint_error_deg),
            max_output_error_deg: f(self.max_output_error_deg),
            max_tip_x_error: self.max_tip_x_error.map(&mut f),
            max_tip_x_error_during: self.max_tip_x_error_during.map(&mut f),
            max_joint_error_after_deg: self.max_joint_error_after_deg.map(&mut f),
            max_output_error_after_deg: self.max_output_error_after_deg.map(&mut f),
            max_tip_x_error_after: self.max_tip_x_error_after.map(&mut f),
            max_tip_deflection_after: self.max_tip_deflection_after.map(&mut f),
            max_abs_torque: f(self.max_abs_torque),
        }
    }

    /// The metric called `name` (one of [`Metrics::NAMES`]); `None` for another name, and
    /// `Some(None)` for a metric without samples.
    pub fn get(&self, name: &str) -> Option<Option<&V>> {
        Some(match name {
            "max_joint_error_deg" => Some(&self.max_joint_error_deg),
            "max_output_error_deg" => Some(&self.max_output_error_deg),
            "max_tip_x_error" => self.max_tip_x_error.as_ref(),
            "max_tip_x_error_during" => self.max_tip_x_error_during.as_ref(),
            "max_joint_error_after_deg" => self.max_joint_error_after_deg.as_ref(),
            "max_output_error_after_deg" => self.max_output_error_after_deg.as_ref(),
            "max_tip_x_error_after" => self.max_tip_x_error_after.as_ref(),
            "max_tip_deflection_after" => self.max_tip_deflection_after.as_ref(),
            "max_abs_torque" => Some(&self.max_abs_torque),
            _ => return None,
        })
    }
}

/// The errors of a recorded state estimate, state by state: for each entry j of
/// x̂ = (θ̂, δ̂₁ … δ̂_m, θ̂̇, δ̂̇₁ … δ̂̇_m) (the controller's m modes) and the plant's matching
/// state x_j (its first m modes when it has more), e_k = x̂_{k,j} − x_{k,j} over the recorded
/// samples: `rms` = √(Σ e_k² / N) and `max` = max |e_k|. Serialized as `summary.json`'s
/// `estimation_error` object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EstimationErrors {
    /// The state names, `theta`, `delta_1` …, `theta_dot`, `delta_dot_1` … (the CSV's state
    /// columns; the estimate's are `theta_hat`, `delta_hat_1` …).
    pub states: Vec<String>,
    /// The RMS error of each state (rad, length, rad/s, length/s).
    pub rms: Vec<f64>,
    /// The largest absolute error of each state.
    pub max: Vec<f64>,
}

impl EstimationErrors {
    /// The estimation errors of a record with an estimate ([`crate::Layout::estimate_dim`] > 0)
    /// of an arm plant; `None` otherwise, or when the estimate has more modes than the plant.
    pub fn of(r: &Record) -> Option<Self> {
        let e = r.layout.estimate_dim;
        let mm = r.layout.modes?;
        if e < 2 || e % 2 != 0 || e / 2 - 1 > mm {
            return None;
        }
        let m = e / 2 - 1;
        // Where entry j of the estimate is in the plant's state.
        let index = |j: usize| if j <= m { j } else { mm + 1 + (j - m - 1) };
        let states = crate::io::state_names(m);
        let n = r.len();
        let mut rms = vec![0.0; e];
        let mut max = vec![0.0_f64; e];
        for k in 0..n {
            let (Some(x), Some(xh)) = (r.state_at(k), r.estimate_at(k)) else {
                continue;
            };
            for j in 0..e {
                let d = xh[j] - x[index(j)];
                rms[j] += d * d;
                // NaN propagates and stays (a diverged estimate has no finite error; f64::max
                // would drop it at the next finite sample).
                max[j] = if d.is_nan() || max[j].is_nan() {
                    f64::NAN
                } else {
                    max[j].max(d.abs())
                };
            }
        }
        for v in &mut rms {
            *v = (*v / n.max(1) as f64).sqrt();
        }
        Some(Self { states, rms, max })
    }
}
