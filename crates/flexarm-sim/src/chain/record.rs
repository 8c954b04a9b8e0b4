//! The record of a chain run, its metrics, `trajectory.csv` and `summary.json`.

use super::ChainSimulation;
use crate::Termination;
use crate::decimal::push_shortest;
use flexarm_dynamics::Scalar;
use serde::Serialize;
use std::path::Path;

/// Samples at most this far (s) past the end T of the reference count as "during" it (as for
/// one link, `Metrics`).
const END_TOLERANCE: f64 = 1e-12;

/// Everything a chain run records at its sample instants, row-major per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainRecord<T = f64> {
    /// Number of states.
    pub state_dim: usize,
    /// Number of joints (inputs) n.
    pub joints: usize,
    /// The link lengths (empty for a plant without [`flexarm_dynamics::ChainKinematics`]).
    pub lengths: Vec<f64>,
    /// Sample instants t_k (s).
    pub t: Vec<f64>,
    /// States, `state_dim` per sample.
    pub states: Vec<T>,
    /// Commanded torques u_k, n per sample (held over [t_k, t_{k+1})).
    pub torques: Vec<T>,
    /// Joint references θ_d(t_k), n per sample.
    pub theta_ref: Vec<T>,
    /// The tip r_{n+1}(t_k) (length), with kinematics.
    pub tip: Vec<[T; 2]>,
    /// The rigid chain's tip at the reference angles, Σ_i l_i (cos, sin)(θ_d,1 + … + θ_d,i).
    pub tip_ref: Vec<[T; 2]>,
    /// max_i |w_i(l_i)| / l_i, the largest link-tip deflection relative to its link, with
    /// kinematics: how far the state is from the small deflections the model rests on.
    pub deflection_ratio: Vec<T>,
}

impl<T: Scalar> ChainRecord<T> {
    pub(crate) fn new(state_dim: usize, joints: usize, lengths: Vec<f64>, capacity: usize) -> Self {
        // The kinematic columns exist only for plants with kinematics (lengths given).
        let kinematic = if lengths.is_empty() { 0 } else { capacity };
        Self {
            state_dim,
            joints,
            lengths,
            t: Vec::with_capacity(capacity),
            states: Vec::with_capacity(capacity * state_dim),
            torques: Vec::with_capacity(capacity * joints),
            theta_ref: Vec::with_capacity(capacity * joints),
            tip: Vec::with_capacity(kinematic),
            tip_ref: Vec::with_capacity(kinematic),
            deflection_ratio: Vec::with_capacity(kinematic),
        }
    }

    /// Appends the sample at t: state, torques, reference and, with kinematics, the tip, the
    /// rigid reference tip and the largest relative link-tip deflection (`deflections`, n
    /// entries, is the caller's buffer for the link-tip deflections).
    pub(crate) fn push(
        &mut self,
        t: f64,
        x: &[T],
        u: &[T],
        theta_ref: &[T],
        kin: Option<&dyn flexarm_dynamics::ChainKinematics<T>>,
        deflections: &mut [T],
    ) {
        self.t.push(t);
        self.states.extend_from_slice(x);
        self.torques.extend_from_slice(u);
        self.theta_ref.extend_from_slice(theta_ref);
        if let Some(k) = kin {
            self.tip.push(k.tip_position(x));
            let (mut a, mut r) = (T::zero(), [T::zero(); 2]);
            for (th, &l) in theta_ref.iter().zip(&self.lengths) {
                a += *th;
                let l: T = flexarm_dynamics::cast(l);
                r = [r[0] + l * a.cos(), r[1] + l * a.sin()];
            }
            self.tip_ref.push(r);
            k.tip_deflections_into(x, deflections);
            let ratio = deflections
                .iter()
                .zip(&self.lengths)
                .map(|(w, &l)| w.abs() / flexarm_dynamics::cast::<T>(l))
                .fold(T::zero(), |a, b| if b > a { b } else { a });
            self.deflection_ratio.push(ratio);
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// The state of sample k.
    ///
    /// # Panics
    /// If `k` is not below [`ChainRecord::len`].
    #[track_caller]
    pub fn state(&self, k: usize) -> &[T] {
        &self.states[k * self.state_dim..(k + 1) * self.state_dim]
    }
    /// The torques of sample k.
    ///
    /// # Panics
    /// If `k` is not below [`ChainRecord::len`].
    #[track_caller]
    pub fn torque(&self, k: usize) -> &[T] {
        &self.torques[k * self.joints..(k + 1) * self.joints]
    }
    /// The joint references of sample k.
    ///
    /// # Panics
    /// If `k` is not below [`ChainRecord::len`].
    #[track_caller]
    pub fn reference(&self, k: usize) -> &[T] {
        &self.theta_ref[k * self.joints..(k + 1) * self.joints]
    }
}

/// The figures of merit of a chain run, each a maximum over the recorded samples; "during" is
/// t ≤ T and "after" t > T (T the end of the reference; within 1e-12 s of T is during), as for
/// one link. The tip error is the Euclidean distance |r_tip − r_tip,d| between the tip and the
/// rigid chain's tip at the reference angles (length); the joint errors are |θ_i − θ_d,i|.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ChainMetrics {
    /// max over joints and samples of |θ_i − θ_d,i| (deg).
    pub max_joint_error_deg: f64,
    /// Per joint, max |θ_i − θ_d,i| (deg).
    pub joint_error_deg: Vec<f64>,
    /// max over joints of |θ_i − θ_d,i| after the move (deg); `None` without samples after T.
    pub max_joint_error_after_deg: Option<f64>,
    /// max |r_tip − r_tip,d| during the move (length); `None` without kinematics.
    pub max_tip_error_during: Option<f64>,
    /// max |r_tip − r_tip,d| after the move (length): the residual vibration at the tip.
    pub max_tip_error_after: Option<f64>,
    /// max over joints of |u_i| (torque).
    pub max_abs_torque: f64,
    /// Per joint, max |u_i|.
    pub abs_torque: Vec<f64>,
    /// max over samples and links of |w_i(l_i)| / l_i; `None` without kinematics. The model
    /// rests on small deflections: well above 0.1 its numbers are the model's, not an arm's.
    pub max_deflection_ratio: Option<f64>,
}

fn max(acc: f64, v: f64) -> f64 {
    if v.is_nan() { acc } else { acc.max(v) }
}

impl ChainMetrics {
    /// The metrics of `record` for a reference ending at `end` (s; `None`: never, everything is
    /// during).
    pub fn of(record: &ChainRecord<f64>, end: Option<f64>) -> Self {
        let n = record.joints;
        let after = |k: usize| end.is_some_and(|e| record.t[k] > e + END_TOLERANCE);
        let mut joint = vec![0.0f64; n];
        let mut torque = vec![0.0f64; n];
        let mut joint_after: Option<f64> = None;
        let (mut tip_during, mut tip_after): (Option<f64>, Option<f64>) = (None, None);
        for k in 0..record.len() {
            let (x, u, r) = (record.state(k), record.torque(k), record.reference(k));
            for i in 0..n {
                let e = (x[i] - r[i]).abs().to_degrees();
                joint[i] = max(joint[i], e);
                torque[i] = max(torque[i], u[i].abs());
                if after(k) {
                    joint_after = Some(max(joint_after.unwrap_or(0.0), e));
                }
            }
            if let (Some(p), Some(q)) = (record.tip.get(k), record.tip_ref.get(k)) {
                let e = (p[0] - q[0]).hypot(p[1] - q[1]);
                let slot = if after(k) {
                    &mut tip_after
                } else {
                    &mut tip_during
                };
                *slot = Some(max(slot.unwrap_or(0.0), e));
            }
        }
        Self {
            max_joint_error_deg: joint.iter().copied().fold(0.0, max),
            joint_error_deg: joint,
            max_joint_error_after_deg: joint_after,
            max_tip_error_during: tip_during,
            max_tip_error_after: tip_after,
            max_abs_torque: torque.iter().copied().fold(0.0, max),
            abs_torque: torque,
            max_deflection_ratio: (!record.deflection_ratio.is_empty())
                .then(|| record.deflection_ratio.iter().copied().fold(0.0, max)),
        }
    }
}

/// The names of a chain state's columns for links of `modes` modes: `theta_i`,
/// `delta_i_j`, `theta_dot_i`, `delta_dot_i_j` (1-based), in the state's order.
pub fn chain_state_names(modes: &[usize]) -> Vec<String> {
    let n = modes.len();
    let mut names: Vec<String> = (1..=n).map(|i| format!("theta_{i}")).collect();
    for (i, &m) in modes.iter().enumerate() {
        names.extend((1..=m).map(|j| format!("delta_{}_{j}", i + 1)));
    }
    names.extend((1..=n).map(|i| format!("theta_dot_{i}")));
    for (i, &m) in modes.iter().enumerate() {
        names.extend((1..=m).map(|j| format!("delta_dot_{}_{j}", i + 1)));
    }
    names
}

/// The CSV text of a chain run: `t`, the state (names of [`chain_state_names`] for `modes`
/// per link, or `x_1 … x_N` when `modes` does not fit the state), `theta_ref_i`, with
/// kinematics `tip_x, tip_y, tip_x_ref, tip_y_ref`, and `torque_i`; numbers in shortest
/// round-trip form.
pub fn chain_csv(record: &ChainRecord<f64>, modes: &[usize]) -> String {
    let n = record.joints;
    let names = if modes.len() == n && 2 * (n + modes.iter().sum::<usize>()) == record.state_dim {
        chain_state_names(modes)
    } else {
        (1..=record.state_dim).map(|i| format!("x_{i}")).collect()
    };
    let mut header = vec!["t".to_string()];
    header.extend(names);
    header.extend((1..=n).map(|i| format!("theta_ref_{i}")));
    let tips = !record.tip.is_empty();
    if tips {
        header.extend(["tip_x", "tip_y", "tip_x_ref", "tip_y_ref"].map(String::from));
    }
    header.extend((1..=n).map(|i| format!("torque_{i}")));
    let mut out = header.join(",");
    out.push('\n');
    for k in 0..record.len() {
        let mut first = true;
        let mut col = |out: &mut String, v: f64| {
            if !first {
                out.push(',');
            }
            first = false;
            push_shortest(out, v);
        };
        col(&mut out, record.t[k]);
        for &v in record.state(k).iter().chain(record.reference(k)) {
            col(&mut out, v);
        }
        if tips {
            let (p, q) = (record.tip[k], record.tip_ref[k]);
            for v in [p[0], p[1], q[0], q[1]] {
                col(&mut out, v);
            }
        }
        for &v in record.torque(k) {
            col(&mut out, v);
        }
        out.push('\n');
    }
    out
}

/// The summary object of a chain run: its [`ChainMetrics`] under their field names (non-finite
/// ones `null`), the work counters and how it ended (`diverged`, `divergence_time`,
/// `solver_failed`, `stop_reason`, as for one link).
pub fn chain_summary_json(sim: &ChainSimulation<f64>) -> serde_json::Value {
    let m = sim.metrics();
    let t = &sim.termination;
    let diverged = matches!(t, Termination::Diverged { .. });
    let mut v = serde_json::to_value(&m).unwrap_or_default();
    // serde_json writes a non-finite f64 as null already.
    if let Some(o) = v.as_object_mut() {
        o.insert("joints".into(), serde_json::json!(sim.record.joints));
        o.insert("diverged".into(), serde_json::json!(diverged));
        o.insert(
            "divergence_time".into(),
            if diverged {
                serde_json::json!(t.time())
            } else {
                serde_json::Value::Null
            },
        );
        o.insert(
            "solver_failed".into(),
            serde_json::json!(t.is_failure() && !diverged),
        );
        o.insert("stop_reason".into(), serde_json::json!(t.reason()));
        o.insert("samples".into(), serde_json::json!(sim.stats.samples));
        o.insert(
            "rhs_evaluations".into(),
            serde_json::json!(sim.stats.rhs_evaluations),
        );
        o.insert(
            "solver_steps".into(),
            serde_json::json!(sim.stats.solver_steps),
        );
        o.insert(
            "solver".into(),
            serde_json::json!(sim.solver.map_or("custom", |s| s.name())),
        );
        o.insert(
            "recorded_samples".into(),
            serde_json::json!(sim.record.len()),
        );
    }
    v
}

/// Writes `DIR/trajectory.csv` ([`chain_csv`]) and `DIR/summary.json`
/// ([`chain_summary_json`]) of a chain run into a fresh directory (created).
///
/// # Errors
/// The [`std::io::Error`] of creating `dir` or writing either file.
pub fn write_chain_run(
    dir: &Path,
    sim: &ChainSimulation<f64>,
    modes: &[usize],
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut summary =
        serde_json::to_string_pretty(&chain_summary_json(sim)).map_err(std::io::Error::other)?;
    summary.push('\n');
    std::fs::write(dir.join("summary.json"), summary)?;
    std::fs::write(dir.join("trajectory.csv"), chain_csv(&sim.record, modes))
}
