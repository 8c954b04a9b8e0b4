//! Writing a run to disk: `trajectory.csv` and `summary.json`, each atomically (written to a
//! temporary file in the same directory, then renamed), so an error never leaves half a file.

pub use crate::decimal::push_shortest;
use crate::{Record, Simulation};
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
            Err(e @ crate::SimError::BudgetExceeded { .. }) => {
                let reason = e.to_string();
                match e {
                    crate::SimError::BudgetExceeded { t, partial, .. } => {
                        Ok((*partial, Outcome::SolverFailed { t, reason }))
                    }
                    other => Err(other),
                }
            }
            Err(e) => Err(e),
        }
    }
}

/// The CSV header of a record's columns (see [`trajectory_csv`]).
pub fn csv_header(r: &Record) -> String {
    let mut out = String::from("t");
    if let Some(m) = r.layout.modes {
        out.push_str(
            ",theta,theta_dot,theta_ref,output,output_ref,tip_x,tip_x_ref,tip_deflection,torque",
        );
        if r.layout.torque_applied {
            out.push_str(",torque_applied");
        }
        for i in 1..=m {
            let _ = write!(out, ",delta_{i}");
        }
        for i in 1..=m {
            let _ = write!(out, ",delta_dot_{i}");
        }
        for i in 1..=r.layout.extra_states() {
            let _ = write!(out, ",extra_{i}");
        }
    } else {
        out.push_str(",output,output_ref,torque");
        if r.layout.torque_applied {
            out.push_str(",torque_applied");
        }
        for i in 1..=r.layout.state_dim {
            let _ = write!(out, ",x_{i}");
        }
    }
    out
}

/// The CSV text of a record: a header row, then one row per sample. For an arm plant the
/// columns are `t,theta,theta_dot,theta_ref,output,output_ref,tip_x,tip_x_ref,tip_deflection,
/// torque[,torque_applied],delta_1..delta_m,delta_dot_1..delta_dot_m[,extra_1..]` (angles in
/// rad, the further states of wrapped plants as `extra_i`); for another plant
/// `t,output,output_ref,torque[,torque_applied],x_1..x_n`. Numbers are in shortest round-trip
/// form ([`push_shortest`]), so the file reproduces the record exactly.
pub fn record_csv(r: &Record) -> String {
    let mut out = csv_header(r);
    out.push('\n');
    let columns = out.matches(',').count() + 1;
    // Long records are formatted in two halves, the second on a scoped thread: the text of
    // the paper's 4001-sample run is about a tenth of the CPU time of a whole `flexarm run`.
    let rows = r.len();
    let split = if rows >= 2048 { rows / 2 } else { rows };
    std::thread::scope(|scope| {
        let second = (split < rows).then(|| {
            scope.spawn(move || {
                let mut text = String::new();
                push_csv_rows(&mut text, r, split..rows, columns);
                text
            })
        });
        push_csv_rows(&mut out, r, 0..split, columns);
        if let Some(second) = second {
            match second.join() {
                Ok(text) => out.push_str(&text),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
    });
    out
}

/// Appends the CSV rows `rows` of a record with `columns` columns (see [`record_csv`]).
fn push_csv_rows(out: &mut String, r: &Record, rows: std::ops::Range<usize>, columns: usize) {
    // At most about 24 bytes a number: one allocation instead of a dozen doublings.
    out.reserve(rows.len() * columns * 24);
    for k in rows {
        push_shortest(out, r.t[k]);
        let mut col = |v: f64| {
            out.push(',');
            push_shortest(out, v);
        };
        if r.layout.modes.is_some() {
            for v in [
                r.theta[k],
                r.theta_dot[k],
                r.theta_ref[k],
                r.output[k],
                r.output_ref[k],
                r.tip_x[k],
                r.tip_x_ref[k],
                r.tip_deflection[k],
                r.torque[k],
            ] {
                col(v);
            }
            if r.layout.torque_applied {
                col(r.torque_applied[k]);
            }
            let d = r.delta_at(k).unwrap_or(&[]);
            let dd = r.delta_dot_at(k).unwrap_or(&[]);
            let e = r.extra_at(k).unwrap_or(&[]);
            for &v in d.iter().chain(dd).chain(e) {
                col(v);
            }
        } else {
            for v in [r.output[k], r.output_ref[k], r.torque[k]] {
                col(v);
            }
            if r.layout.torque_applied {
                col(r.torque_applied[k]);
            }
            for &v in r.state_at(k).unwrap_or(&[]) {
                col(v);
            }
        }
        out.push('\n');
    }
}

/// The CSV text of a run ([`record_csv`] of its record).
pub fn trajectory_csv(sim: &Simulation) -> String {
    record_csv(&sim.record)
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
        "max_tip_x_error": json_number(m.max_tip_x_error),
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
        "solver": sim.solver.name(),
        "output_eta": sim.output_eta,
        "stopped_early": json_number(sim.stopped_early),
        "recorded_samples": sim.record.len(),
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
///
/// Each file is written with [`write_atomic`]; the summary is written on a second thread while
/// the trajectory is, so that the two `fsync`s overlap (on ext4 they then share one journal
/// commit: about 0.4 ms of the whole-process time of `flexarm run`).
pub fn write_run(dir: &Path, sim: &Simulation, outcome: &Outcome) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let summary =
        serde_json::to_string_pretty(&summary_json(sim, outcome)).map_err(std::io::Error::other)?;
    let summary_path = dir.join("summary.json");
    std::thread::scope(|scope| {
        let summary = scope.spawn(|| write_atomic(&summary_path, (summary + "\n").as_bytes()));
        let trajectory = write_atomic(&dir.join("trajectory.csv"), trajectory_csv(sim).as_bytes());
        let summary = summary
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("the summary writer panicked")));
        trajectory.and(summary)
    })
}
