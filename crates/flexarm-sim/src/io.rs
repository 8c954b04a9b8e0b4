//! Writing a run to disk: `trajectory.csv` and `summary.json`.
//!
//! [`write_run`] replaces each file atomically (written to a temporary file in the same
//! directory, then renamed), so a reader of a live directory never sees half a file;
//! [`write_run_fresh`] writes them directly, for a fresh directory that nothing reads until it is
//! complete and published whole by a rename (what `flexarm run` does).
//!
//! Nothing here calls `fsync`. The guarantee is about what a reader can see (never half a file,
//! and with a directory published by rename never a directory mixing two runs), not about what
//! survives a power loss or a kernel crash: that would need an `fsync` of every file and of the
//! directories, which costs 1–2 ms for a 1 MB file on some file systems and which comparable
//! tools (`numpy.save`, MATLAB's `save`, cargo) do not do by default either.

pub use crate::decimal::push_shortest;
use crate::{Metrics, Record, Simulation, Termination};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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
    for i in 1..=r.layout.measurement_dim {
        let _ = write!(out, ",y_{i}");
    }
    let e = r.layout.estimate_dim;
    if e > 0 && e % 2 == 0 {
        for name in estimate_names(e / 2 - 1) {
            let _ = write!(out, ",{name}");
        }
    } else {
        for i in 1..=e {
            let _ = write!(out, ",x_{i}_hat");
        }
    }
    out
}

/// The CSV names of the estimate of an m-mode arm's state: `theta_hat`, `delta_hat_1` …,
/// `theta_dot_hat`, `delta_dot_hat_1` … (the state's name with `_hat` before its index).
pub fn estimate_names(m: usize) -> Vec<String> {
    arm_state_names(m, "_hat")
}

/// The names of the states (θ, δ₁ … δ_m, θ̇, δ̇₁ … δ̇_m) of an m-mode arm as in the CSV:
/// `theta`, `delta_1` …, `theta_dot`, `delta_dot_1` ….
pub fn state_names(m: usize) -> Vec<String> {
    arm_state_names(m, "")
}

/// `theta{mark}`, `delta{mark}_1` …, `theta_dot{mark}`, `delta_dot{mark}_1` ….
fn arm_state_names(m: usize, mark: &str) -> Vec<String> {
    let mut v = vec![format!("theta{mark}")];
    v.extend((1..=m).map(|i| format!("delta{mark}_{i}")));
    v.push(format!("theta_dot{mark}"));
    v.extend((1..=m).map(|i| format!("delta_dot{mark}_{i}")));
    v
}

/// The CSV text of a record: a header row, then one row per sample. For an arm plant the
/// columns are `t,theta,theta_dot,theta_ref,output,output_ref,tip_x,tip_x_ref,tip_deflection,
/// torque[,torque_applied],delta_1..delta_m,delta_dot_1..delta_dot_m[,extra_1..]` (angles in
/// rad, the further states of wrapped plants as `extra_i`); for another plant
/// `t,output,output_ref,torque[,torque_applied],x_1..x_n`. A run that records its
/// measurements ([`crate::SimulationBuilder::record_measurements`]) appends `y_1..y_p` (NaN for
/// a reading not taken at that sample), and one with a state estimate appends
/// `theta_hat,delta_hat_1..delta_hat_m,theta_dot_hat,delta_dot_hat_1..delta_dot_hat_m` (the
/// controller's m). Numbers are in shortest round-trip form ([`push_shortest`]), so the file
/// reproduces the record exactly.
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
        let y = r.measurement_at(k).unwrap_or(&[]);
        let e = r.estimate_at(k).unwrap_or(&[]);
        for &v in y.iter().chain(e) {
            col(v);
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

/// The summary object of a run (the keys of `summary.json`): its [`crate::Metrics`] under
/// their names (`null` for one without samples or not finite), the work counters, and how it
/// ended, from
/// [`Simulation::termination`]: `diverged` and `divergence_time` for a diverged run;
/// `solver_failed` for a failed integrator and for an exhausted budget (then `stop_reason` is the
/// whole message of [`Termination::BudgetExceeded`]); `stop_reason` for those three;
/// `stopped_early` for a run an observer stopped; for a run with a state estimate,
/// `estimation_error` ([`crate::EstimationErrors`]: `states`, `rms`, `max`).
pub fn summary_json(sim: &Simulation) -> serde_json::Value {
    let m = sim.metrics();
    let t = &sim.termination;
    let diverged = matches!(t, Termination::Diverged { .. });
    let solver_failed = t.is_failure() && !diverged;
    let reason = t.reason();
    let stopped_early = match t {
        Termination::StoppedByObserver { time } => Some(*time),
        _ => None,
    };
    let mut v = serde_json::json!({
        "diverged": diverged,
        "divergence_time": if diverged { json_number(sim.termination.time()) } else { serde_json::Value::Null },
        "solver_failed": solver_failed,
        "stop_reason": reason,
        "samples": sim.stats.samples,
        "rhs_evaluations": sim.stats.rhs_evaluations,
        "solver_steps": sim.stats.solver_steps,
        "solver": sim.solver.map_or("custom", |s| s.name()),
        "output_eta": sim.output_eta,
        "stopped_early": json_number(stopped_early),
        "recorded_samples": sim.record.len(),
    });
    // The metrics under their own names; a non-finite one (a diverged run's) is null.
    if let Some(v) = v.as_object_mut() {
        for name in Metrics::<f64>::NAMES {
            v.insert(name.into(), json_number(m.get(name).flatten().copied()));
        }
        if let Some(e) = crate::EstimationErrors::of(&sim.record) {
            let numbers = |x: &[f64]| x.iter().map(|v| json_number(Some(*v))).collect::<Vec<_>>();
            v.insert(
                "estimation_error".into(),
                serde_json::json!({ "states": e.states, "rms": numbers(&e.rms), "max": numbers(&e.max) }),
            );
        }
    }
    v
}

/// Writes `contents` to `path` atomically: a temporary sibling file `.<name>.tmp-<pid>` is
/// written, then renamed over `path`, so that a reader sees either the previous file or the
/// whole new one, never part of it, and an error leaves the previous file as it was (the
/// temporary file is removed).
///
/// The file is not synced (no `fsync`): after a power loss or a kernel crash shortly after the
/// call, `path` may hold the previous contents or, depending on the file system, be empty. Call
/// [`std::fs::File::sync_all`] yourself if you need the file to be durable.
///
/// # Errors
///
/// The [`std::io::Error`] of writing the temporary file (the directory of `path` is missing or not
/// writable, the disk is full, ...) or of renaming it over `path`; the temporary file is then
/// removed and `path` is left as it was. A `path` that exists and is not a regular file is
/// refused before anything is written (`InvalidInput`, naming what it is): a symbolic link
/// (`/dev/stdout`), a directory, a FIFO, a socket or a device such as `/dev/full`, each of
/// which the rename would replace by a regular file.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    if let Ok(m) = std::fs::symlink_metadata(path) {
        if !m.is_file() {
            use std::os::unix::fs::FileTypeExt;
            let t = m.file_type();
            let kind = if t.is_symlink() {
                "a symbolic link"
            } else if t.is_dir() {
                "a directory"
            } else if t.is_fifo() {
                "a FIFO"
            } else if t.is_socket() {
                "a socket"
            } else if t.is_char_device() || t.is_block_device() {
                "a device"
            } else {
                "not a regular file"
            };
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("it exists and is {kind}, not a regular file: not replaced"),
            ));
        }
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp: PathBuf = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = std::fs::write(&tmp, contents).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `DIR/trajectory.csv` and `DIR/summary.json` for a run (creating DIR), each with
/// [`write_atomic`], so a directory that is being read meanwhile never holds half a file.
///
/// # Errors
///
/// The [`std::io::Error`] of creating `dir` or of [`write_atomic`] for either file. `summary.json`
/// is written first, so an error on `trajectory.csv` leaves the new `summary.json` beside the
/// previous `trajectory.csv` (if any).
pub fn write_run(dir: &Path, sim: &Simulation) -> std::io::Result<()> {
    write_run_with(dir, sim, write_atomic)
}

/// Writes `DIR/trajectory.csv` and `DIR/summary.json` for a run (creating DIR) directly, without
/// the temporary file and rename of [`write_run`]: for a fresh directory that nothing reads
/// before it is complete, such as the temporary directory that `flexarm run` publishes whole by
/// renaming it into place (there the per-file rename would add nothing: the directory's rename
/// already makes the run appear at once). After an error the files may be partial; remove the
/// directory.
///
/// # Errors
///
/// The [`std::io::Error`] of creating `dir` or of writing either file; the files written may then
/// be partial.
pub fn write_run_fresh(dir: &Path, sim: &Simulation) -> std::io::Result<()> {
    write_run_with(dir, sim, |path, contents| std::fs::write(path, contents))
}

fn write_run_with(
    dir: &Path,
    sim: &Simulation,
    write: fn(&Path, &[u8]) -> std::io::Result<()>,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut summary =
        serde_json::to_string_pretty(&summary_json(sim)).map_err(std::io::Error::other)?;
    summary.push('\n');
    write(&dir.join("summary.json"), summary.as_bytes())?;
    write(&dir.join("trajectory.csv"), trajectory_csv(sim).as_bytes())
}
