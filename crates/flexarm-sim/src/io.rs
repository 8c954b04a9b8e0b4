//! Writing a run to disk: `trajectory.csv` and `summary.json`, each atomically (written to a
//! temporary file in the same directory, then renamed), so an error never leaves half a file.

use crate::Simulation;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// How a run ended, for the summary.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Ran to the end.
    Completed,
    /// Stopped as diverged at `t` (s).
    Diverged {
        /// Time of divergence.
        t: f64,
        /// Why.
        reason: String,
    },
    /// The solver failed at `t` (s).
    SolverFailed {
        /// Time of failure.
        t: f64,
        /// The solver's message.
        reason: String,
    },
}

impl Outcome {
    /// Splits a run's result into what was recorded and how it ended: a diverged or failed run
    /// keeps its partial record; other errors (bad set-up) stay errors.
    pub fn split(
        result: Result<Simulation, crate::SimError>,
    ) -> Result<(Simulation, Outcome), crate::SimError> {
        match result {
            Ok(sim) => Ok((sim, Outcome::Completed)),
            Err(crate::SimError::Diverged { t, reason, partial }) => {
                Ok((*partial, Outcome::Diverged { t, reason }))
            }
            Err(crate::SimError::SolverFailed { t, reason, partial }) => {
                Ok((*partial, Outcome::SolverFailed { t, reason }))
            }
            Err(e) => Err(e),
        }
    }
}

/// The CSV text of a run: a header row, then one row per sample with columns
/// `t,theta,theta_ref,output,output_ref,tip_x,tip_x_ref,torque,delta_1..delta_m,delta_dot_1..delta_dot_m`
/// (angles in rad; numbers in Rust's shortest round-trip form).
pub fn trajectory_csv(sim: &Simulation) -> String {
    let r = &sim.record;
    let m = r.modes;
    let mut out = String::from("t,theta,theta_ref,output,output_ref,tip_x,tip_x_ref,torque");
    for i in 1..=m {
        let _ = write!(out, ",delta_{i}");
    }
    for i in 1..=m {
        let _ = write!(out, ",delta_dot_{i}");
    }
    out.push('\n');
    for k in 0..r.len() {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{}",
            r.t[k],
            r.theta[k],
            r.theta_ref[k],
            r.output[k],
            r.output_ref[k],
            r.tip_x[k],
            r.tip_x_ref[k],
            r.torque[k]
        );
        for v in r.delta_at(k).iter().chain(r.delta_dot_at(k)) {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    out
}

fn json_number(x: Option<f64>) -> serde_json::Value {
    match x {
        Some(v) if v.is_finite() => serde_json::json!(v),
        _ => serde_json::Value::Null,
    }
}

/// The summary object of a run (the keys of `summary.json`).
pub fn summary_json(sim: &Simulation, outcome: &Outcome) -> serde_json::Value {
    let m = sim.metrics();
    let (diverged, time, reason) = match outcome {
        Outcome::Completed => (false, None, None),
        Outcome::Diverged { t, reason } => (true, Some(*t), Some(reason.clone())),
        Outcome::SolverFailed { t, reason } => (false, Some(*t), Some(reason.clone())),
    };
    serde_json::json!({
        "max_joint_error_deg": json_number(Some(m.max_joint_error_deg)),
        "max_output_error_deg": json_number(Some(m.max_output_error_deg)),
        "max_tip_x_error": json_number(Some(m.max_tip_x_error)),
        "max_joint_error_after_deg": json_number(m.max_joint_error_after_deg),
        "max_output_error_after_deg": json_number(m.max_output_error_after_deg),
        "max_tip_x_error_after": json_number(m.max_tip_x_error_after),
        "max_abs_torque": json_number(Some(m.max_abs_torque)),
        "diverged": diverged,
        "divergence_time": if diverged { json_number(time) } else { serde_json::Value::Null },
        "solver_failed": matches!(outcome, Outcome::SolverFailed { .. }),
        "stop_reason": reason,
        "samples": sim.stats.samples,
        "rhs_evaluations": sim.stats.rhs_evaluations,
        "solver_steps": sim.stats.solver_steps,
        "output_eta": sim.output_eta,
    })
}

/// Writes `contents` to `path` atomically: a temporary sibling file, flushed and synced, then
/// renamed over `path`.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp: PathBuf = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `DIR/trajectory.csv` and `DIR/summary.json` for a run (creating DIR).
pub fn write_run(dir: &Path, sim: &Simulation, outcome: &Outcome) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    write_atomic(&dir.join("trajectory.csv"), trajectory_csv(sim).as_bytes())?;
    let summary =
        serde_json::to_string_pretty(&summary_json(sim, outcome)).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), (summary + "\n").as_bytes())
}
