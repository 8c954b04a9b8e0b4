//! What a simulation records, and the metrics of §5 of the paper.

/// Per-sample record of a run, column by column (one entry per sample instant t_k = k·T_s).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    /// Number of modes m (δ and δ̇ hold m entries per sample).
    pub modes: usize,
    /// t_k (s).
    pub t: Vec<f64>,
    /// θ (rad).
    pub theta: Vec<f64>,
    /// θ_d = y_d (rad): the reference of the controlled output.
    pub theta_ref: Vec<f64>,
    /// The controlled output y(η) (θ for joint laws) (rad).
    pub output: Vec<f64>,
    /// y_d (rad).
    pub output_ref: Vec<f64>,
    /// x-component of the end point, L cos θ − w(L) sin θ (length).
    pub tip_x: Vec<f64>,
    /// Its reference L cos θ_d (length).
    pub tip_x_ref: Vec<f64>,
    /// The torque u_k held over [t_k, t_{k+1}).
    pub torque: Vec<f64>,
    /// δ, m entries per sample, sample-major.
    pub delta: Vec<f64>,
    /// δ̇, m entries per sample, sample-major.
    pub delta_dot: Vec<f64>,
    /// θ̇ (rad/s).
    pub theta_dot: Vec<f64>,
}

impl Record {
    /// An empty record for `modes` modes with room for `samples` samples (so that recording
    /// does not allocate during a run).
    pub fn with_capacity(modes: usize, samples: usize) -> Self {
        let v = || Vec::with_capacity(samples);
        Self {
            modes,
            t: v(),
            theta: v(),
            theta_ref: v(),
            output: v(),
            output_ref: v(),
            tip_x: v(),
            tip_x_ref: v(),
            torque: v(),
            delta: Vec::with_capacity(samples * modes),
            delta_dot: Vec::with_capacity(samples * modes),
            theta_dot: v(),
        }
    }
    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True if nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// δ at sample k.
    pub fn delta_at(&self, k: usize) -> &[f64] {
        &self.delta[k * self.modes..(k + 1) * self.modes]
    }
    /// δ̇ at sample k.
    pub fn delta_dot_at(&self, k: usize) -> &[f64] {
        &self.delta_dot[k * self.modes..(k + 1) * self.modes]
    }
    pub(crate) fn push(&mut self, row: Row<'_>) {
        self.t.push(row.t);
        self.theta.push(row.x[0]);
        self.theta_ref.push(row.y_ref);
        self.output.push(row.y);
        self.output_ref.push(row.y_ref);
        self.tip_x.push(row.tip_x);
        self.tip_x_ref.push(row.tip_x_ref);
        self.torque.push(row.u);
        let m = self.modes;
        self.delta.extend_from_slice(&row.x[1..m + 1]);
        self.delta_dot.extend_from_slice(&row.x[m + 2..]);
        self.theta_dot.push(row.x[m + 1]);
    }
    /// max |θ − θ_d| (rad) over samples with t0 ≤ t ≤ t1 (None if there are none).
    pub fn joint_error_in(&self, t0: f64, t1: f64) -> Option<f64> {
        self.window_max(&self.theta, &self.theta_ref, t0, t1)
    }
    /// max |y − y_d| (rad) over samples with t0 ≤ t ≤ t1.
    pub fn output_error_in(&self, t0: f64, t1: f64) -> Option<f64> {
        self.window_max(&self.output, &self.output_ref, t0, t1)
    }
    /// max |x_tip − L cos θ_d| (length) over samples with t0 ≤ t ≤ t1.
    pub fn tip_x_error_in(&self, t0: f64, t1: f64) -> Option<f64> {
        self.window_max(&self.tip_x, &self.tip_x_ref, t0, t1)
    }
    /// max |u| over samples with t0 ≤ t ≤ t1.
    pub fn torque_in(&self, t0: f64, t1: f64) -> Option<f64> {
        let zero = vec![0.0; self.torque.len()];
        self.window_max(&self.torque, &zero, t0, t1)
    }
    fn window_max(&self, a: &[f64], b: &[f64], t0: f64, t1: f64) -> Option<f64> {
        max_abs_diff(a, b, |k| self.t[k] >= t0 && self.t[k] <= t1)
    }
    /// The recorded state (θ, δ, θ̇, δ̇) at sample k.
    pub fn state_at(&self, k: usize) -> Vec<f64> {
        let mut x = vec![self.theta[k]];
        x.extend_from_slice(self.delta_at(k));
        x.push(self.theta_dot[k]);
        x.extend_from_slice(self.delta_dot_at(k));
        x
    }
}

pub(crate) struct Row<'a> {
    pub t: f64,
    pub x: &'a [f64],
    pub y: f64,
    pub y_ref: f64,
    pub tip_x: f64,
    pub tip_x_ref: f64,
    pub u: f64,
}

/// The figures of merit of §5: maximum errors over the run and after the trajectory ends
/// (residual vibration), and the maximum torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// max |θ − θ_d| (deg).
    pub max_joint_error_deg: f64,
    /// max |y − y_d| (deg).
    pub max_output_error_deg: f64,
    /// max |x_tip − L cos θ_d| (length).
    pub max_tip_x_error: f64,
    /// max |θ − θ_d| for t > T (deg); None without samples after the trajectory.
    pub max_joint_error_after_deg: Option<f64>,
    /// max |y − y_d| for t > T (deg).
    pub max_output_error_after_deg: Option<f64>,
    /// max |x_tip − L cos θ_d| for t > T (length).
    pub max_tip_x_error_after: Option<f64>,
    /// max |u|.
    pub max_abs_torque: f64,
}

fn max_abs_diff(a: &[f64], b: &[f64], keep: impl Fn(usize) -> bool) -> Option<f64> {
    a.iter()
        .zip(b)
        .enumerate()
        .filter(|(k, _)| keep(*k))
        .map(|(_, (x, y))| (x - y).abs())
        .fold(None, |m, v| Some(m.map_or(v, |m: f64| m.max(v))))
}

impl Metrics {
    /// The metrics of `record` for a trajectory ending at `trajectory_end` (s).
    pub fn of(record: &Record, trajectory_end: Option<f64>) -> Self {
        let all = |_: usize| true;
        let end = trajectory_end.unwrap_or(f64::INFINITY);
        let after = |k: usize| record.t[k] > end + 1e-12;
        Self {
            max_joint_error_deg: max_abs_diff(&record.theta, &record.theta_ref, all)
                .unwrap_or(0.0)
                .to_degrees(),
            max_output_error_deg: max_abs_diff(&record.output, &record.output_ref, all)
                .unwrap_or(0.0)
                .to_degrees(),
            max_tip_x_error: max_abs_diff(&record.tip_x, &record.tip_x_ref, all).unwrap_or(0.0),
            max_joint_error_after_deg: max_abs_diff(&record.theta, &record.theta_ref, after)
                .map(f64::to_degrees),
            max_output_error_after_deg: max_abs_diff(&record.output, &record.output_ref, after)
                .map(f64::to_degrees),
            max_tip_x_error_after: max_abs_diff(&record.tip_x, &record.tip_x_ref, after),
            max_abs_torque: record.torque.iter().fold(0.0, |m, u| m.max(u.abs())),
        }
    }
}
