//! `flexarm identify` (arm parameters from a recorded response) and `flexarm record` (a
//! record, optionally noisy, from a run's trajectory.csv).

use super::{AnyResult, arm_label, in_file, load_arm};
use flexarm::dynamics::Parameter;
use flexarm::identify::{
    ArmResiduals, LevenbergMarquardt, NotIdentifiable, Record, Summary, UncertaintyOptions,
};
use flexarm_cli::outdir::{OutputDir, Policy};
use flexarm_plot::figures::{Figure, Series};
use std::path::{Path, PathBuf};

/// Options of `flexarm identify`.
#[derive(clap::Args)]
pub(crate) struct IdentifyArgs {
    /// The record (CSV): columns `t` (uniform, s), `torque` (ft·lb, held over each interval),
    /// `theta` (rad) and optionally `tip_deflection` (w(L), ft); other columns are ignored, so
    /// a `flexarm run` trajectory.csv is a record. The arm starts at rest at the first row.
    record: PathBuf,
    /// The guess: an arm file with an `[arm]` table (its `modes` and `basis` are the model's);
    /// without it, the paper's benchmark arm.
    #[arg(long)]
    arm: Option<PathBuf>,
    /// The parameters to fit, comma-separated, among flexural_rigidity, mass_per_length,
    /// payload_mass, payload_inertia, hub_inertia, modal_damping (and length); the others stay
    /// at the guess.
    #[arg(long, value_delimiter = ',', required = true)]
    fit: Vec<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write DIR/identify.json and DIR/fit.svg (measured against fitted θ and w(L)).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace DIR if it is not empty.
    #[arg(long)]
    force: bool,
    /// Noise standard deviation of θ (rad); estimated from the record when omitted.
    #[arg(long, allow_hyphen_values = true)]
    noise_theta: Option<f64>,
    /// Noise standard deviation of w(L) (ft); estimated from the record when omitted.
    #[arg(long, allow_hyphen_values = true)]
    noise_tip: Option<f64>,
    /// RK4 steps per sample of the replayed record.
    #[arg(long, default_value_t = 4, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(1..=1000))]
    substeps: u64,
    /// Starts of the least-squares fit: the guess, then the fitted parameters scaled by
    /// 0.7 and 1.4 (a parameter whose guess is 0, e.g. the damping, starts at 0.02 and 0.1
    /// instead), up to this many; the best fit is reported, with how many starts agreed on it.
    #[arg(long, default_value_t = 3, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(1..=3))]
    starts: u64,
}

/// The `[arm]` parameters named in a comma-separated `flag` (`--fit`, `--wrt`); an unknown
/// name is an error naming the flag and the accepted keys.
pub(crate) fn parse_parameters(flag: &str, keys: &[String]) -> AnyResult<Vec<Parameter>> {
    keys.iter()
        .map(|k| {
            k.trim()
                .parse::<Parameter>()
                .map_err(|e| format!("invalid value for `{flag}`: {e}").into())
        })
        .collect()
}

fn positive_or_none(flag: &str, v: Option<f64>) -> AnyResult<Option<f64>> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => {
            Err(format!("invalid value for `{flag}` = {x}: must be finite and > 0").into())
        }
        _ => Ok(v),
    }
}

/// The start points: the guess, then scaled copies (see `--starts`).
fn starts(guess: &[f64], n: usize) -> Vec<Vec<f64>> {
    let scaled = |factor: f64, zero: f64| -> Vec<f64> {
        guess
            .iter()
            .map(|&g| if g == 0.0 { zero } else { g * factor })
            .collect()
    };
    [guess.to_vec(), scaled(0.7, 0.02), scaled(1.4, 0.1)]
        .into_iter()
        .take(n)
        .collect()
}

fn reason(r: &NotIdentifiable) -> String {
    match r {
        NotIdentifiable::NoEffect => "the record does not depend on it".into(),
        NotIdentifiable::NullSpace => {
            "it is confounded with the other fitted parameters (null space of the Jacobian)".into()
        }
        NotIdentifiable::NonFiniteStd => "its standard deviation is not finite".into(),
        NotIdentifiable::LargeRelativeStd { relative_std } => {
            format!("its relative standard deviation is {relative_std:.3}")
        }
        other => format!("{other:?}"),
    }
}

pub(crate) fn run_identify(a: &IdentifyArgs) -> AnyResult<()> {
    let shown = a.record.display().to_string();
    let record = Record::read_csv(&a.record)?;
    let label = arm_label(&a.arm);
    let (guess, _) = load_arm(&a.arm)?;
    let keys = parse_parameters("--fit", &a.fit)?;
    let noise_theta = positive_or_none("--noise-theta", a.noise_theta)?;
    let noise_tip = positive_or_none("--noise-tip", a.noise_tip)?;
    if noise_tip.is_some() && record.tip_deflection.is_none() {
        return Err(format!(
            "invalid value for `--noise-tip`: {shown} has no `tip_deflection` column"
        )
        .into());
    }
    let mut problem = ArmResiduals::new(&record, &guess, &keys)
        .map_err(|e| in_file(&shown, e))?
        .substeps(a.substeps as usize);
    let (est_theta, est_tip) = problem.noise_levels();
    problem = problem.noise(noise_theta.unwrap_or(est_theta), noise_tip.or(est_tip));
    if let Err(e) = problem.check_noise() {
        let flag = if e.to_string().contains("`theta`") {
            "--noise-theta"
        } else {
            "--noise-tip"
        };
        return Err(format!("{shown}: {e} with {flag}").into());
    }
    let start = problem.start();
    let lower: Vec<f64> = keys
        .iter()
        .zip(&start)
        .map(|(k, &g)| if k.must_be_positive() { 1e-6 * g } else { 0.0 })
        .collect();
    let lm = LevenbergMarquardt::new()
        .lower_bounds(lower)
        .max_iterations(100);
    let multi = lm
        .minimize_multistart(&mut problem, &starts(&start, a.starts as usize))
        .map_err(|e| in_file(&label, format!("identification from {shown}: {e}")))?;
    let fit = &multi.best;
    let in_record = |e: flexarm::identify::IdentifyError| {
        in_file(&label, format!("identification from {shown}: {e}"))
    };
    let uncertainty = UncertaintyOptions::new().analyze(fit).map_err(in_record)?;
    let names: Vec<&str> = keys.iter().map(|k| k.key()).collect();
    let mut summary = Summary::new(&names, fit, &uncertainty).map_err(in_record)?;
    for (channel, r) in problem.residual_rms(&fit.parameters).map_err(in_record)? {
        summary.residual_rms.insert(channel.into(), r);
    }
    let mut json = serde_json::to_value(&summary)?;
    json["parameter_order"] = serde_json::json!(names);
    // A parameter the record cannot identify gets no value and no std, but the reason. One
    // that stopped at its bound is flagged; if its std also exceeds the scale of its value and
    // of the guess, the record does not pin it inside the admissible range.
    let mut identifiable = uncertainty.identifiable.clone();
    let mut reasons: Vec<Option<String>> = uncertainty
        .reasons
        .iter()
        .map(|r| r.as_ref().map(reason))
        .collect();
    for (i, k) in names.iter().enumerate() {
        if fit.at_bound[i] {
            json["parameters"][*k]["at_bound"] = serde_json::Value::Bool(true);
            let scale = fit.parameters[i].abs().max(start[i].abs());
            if identifiable[i] && uncertainty.std[i].is_none_or(|s| s > scale) {
                identifiable[i] = false;
                reasons[i] = Some(format!(
                    "the fit stopped at its bound ({}) with a standard deviation larger than the guess",
                    fit.parameters[i]
                ));
            }
        }
        json["parameters"][*k]["identifiable"] = serde_json::Value::Bool(identifiable[i]);
        if !identifiable[i] {
            let entry = &mut json["parameters"][*k];
            entry["value"] = serde_json::Value::Null;
            entry["std"] = serde_json::Value::Null;
            if let Some(r) = &reasons[i] {
                entry["reason"] = serde_json::Value::String(r.clone());
            }
        }
    }
    let (nt, nw) = problem.noise_levels();
    json["noise_std"] = serde_json::json!({ "theta": nt, "tip_deflection": nw });
    json["starts"] = serde_json::json!({
        "tried": multi.fits.len(),
        "converged": multi.converged,
        "agreeing": multi.agreeing,
    });
    json["termination"] = serde_json::Value::String(format!("{:?}", fit.termination));
    json["model"] = serde_json::json!({
        "modes": guess.modes(),
        "basis": guess.basis().as_str(),
        "solver": format!("rk4, {} substeps per sample", a.substeps),
    });
    let text = serde_json::to_string_pretty(&json)? + "\n";
    if a.json {
        say!("{}", text.trim_end());
    } else {
        say!("{shown}: {} samples, guess {label}", record.len());
        for (i, k) in names.iter().enumerate() {
            match (identifiable[i], uncertainty.std[i]) {
                (true, Some(s)) => say!(
                    "  {k:<18} {:>14.6e} ± {:.3e}  (guess {:.6e})",
                    fit.parameters[i],
                    s,
                    start[i]
                ),
                _ => say!(
                    "  {k:<18} not identifiable from this record: {}",
                    reasons[i].clone().unwrap_or_default()
                ),
            }
        }
        for (c, r) in &summary.residual_rms {
            say!("  residual rms of {c}: {r:.3e}");
        }
        say!(
            "  {} iterations, {} ({} of {} starts agree)",
            fit.iterations,
            if fit.converged {
                "converged"
            } else {
                "NOT converged"
            },
            multi.agreeing,
            multi.fits.len()
        );
    }
    if let Some(out) = &a.out {
        write_outputs(
            (out, &inputs(a)),
            Policy::from_force(a.force),
            &text,
            &problem,
            fit,
            &record,
        )?;
    }
    Ok(())
}

/// The files `identify` reads: the record and the arm file, if any.
fn inputs(a: &IdentifyArgs) -> Vec<&Path> {
    std::iter::once(a.record.as_path())
        .chain(a.arm.as_deref())
        .collect()
}

fn write_outputs(
    (out, inputs): (&Path, &[&Path]),
    policy: Policy,
    json: &str,
    problem: &ArmResiduals<'_>,
    fit: &flexarm::identify::Fit,
    record: &Record,
) -> AnyResult<()> {
    let dir = OutputDir::prepare_keeping(out, policy, inputs)?;
    let (theta, tip) = problem.simulate(&problem.parameters_at(&fit.parameters))?;
    let t = &record.t;
    let pts = |v: &[f64], scale: f64| t.iter().zip(v).map(|(&t, &y)| (t, y * scale)).collect();
    let deg = 180.0 / std::f64::consts::PI;
    let mut figures = vec![Figure {
        file: "fit_theta.svg".into(),
        title: "Measured and fitted hub angle".into(),
        x_label: "time [s]".into(),
        y_label: "theta [deg]".into(),
        series: vec![
            Series {
                name: "measured".into(),
                points: pts(&record.theta, deg),
            },
            Series {
                name: "fitted".into(),
                points: pts(&theta, deg),
            },
        ],
        x_range: None,
    }];
    if let Some(w) = &record.tip_deflection {
        figures.push(Figure {
            file: "fit_tip_deflection.svg".into(),
            title: "Measured and fitted tip deflection".into(),
            x_label: "time [s]".into(),
            y_label: "w(L) [ft]".into(),
            series: vec![
                Series {
                    name: "measured".into(),
                    points: pts(w, 1.0),
                },
                Series {
                    name: "fitted".into(),
                    points: pts(&tip, 1.0),
                },
            ],
            x_range: None,
        });
    }
    let io =
        |name: &str, e: std::io::Error| format!("cannot write {}: {e}", out.join(name).display());
    dir.write("identify.json", json)
        .map_err(|e| io("identify.json", e))?;
    for f in figures {
        dir.write(&f.file, f.to_svg()?)
            .map_err(|e| io(&f.file, e))?;
    }
    dir.publish()?;
    Ok(())
}

/// Options of `flexarm record`.
#[derive(clap::Args)]
pub(crate) struct RecordArgs {
    /// A CSV with the record's columns (a `flexarm run` trajectory.csv).
    input: PathBuf,
    /// Gaussian noise added to θ and w(L), as a fraction of each channel's RMS (0.01 = 1 %).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    noise: f64,
    /// Seed of the noise (the same seed gives the same record on every platform).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    seed: u64,
    /// Also drop the `tip_deflection` channel (a record of θ alone).
    #[arg(long)]
    theta_only: bool,
    /// The record to write (columns t, torque, theta[, tip_deflection]).
    #[arg(long)]
    out: PathBuf,
}

pub(crate) fn run_record(a: &RecordArgs) -> AnyResult<()> {
    if !(a.noise.is_finite() && a.noise >= 0.0) {
        return Err(format!(
            "invalid value for `--noise` = {}: must be finite and >= 0",
            flexarm::dynamics::modes::shown(a.noise)
        )
        .into());
    }
    if super::same_file(&a.out, &a.input) {
        return Err(format!(
            "cannot write `{}`: it is the input record (--out names a new file; the input, e.g. a run's trajectory.csv, stays as it is)",
            a.out.display()
        )
        .into());
    }
    let mut record = Record::read_csv(&a.input)?;
    if a.theta_only {
        record.tip_deflection = None;
    }
    if a.noise > 0.0 {
        record = record.with_noise(a.noise, a.seed);
        // The noise is a fraction of each channel's RMS, which overflows for values near
        // f64's limit (θ = 1e300): refused rather than written as inf.
        let channels = [
            ("theta", Some(&record.theta)),
            ("tip_deflection", record.tip_deflection.as_ref()),
        ];
        for (name, values) in channels {
            if let Some(v) = values.and_then(|v| v.iter().find(|x| !x.is_finite())) {
                return Err(format!(
                    "invalid value for `--noise` = {}: the noisy `{name}` of {} is {v} (its RMS times the noise is not finite)",
                    flexarm::dynamics::modes::shown(a.noise),
                    a.input.display()
                )
                .into());
            }
        }
    }
    flexarm::sim::io::write_atomic(&a.out, record.to_csv().as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", a.out.display()))?;
    say!(
        "{}: {} samples{}{}",
        a.out.display(),
        record.len(),
        if record.tip_deflection.is_some() {
            ", theta and tip_deflection"
        } else {
            ", theta only"
        },
        if a.noise > 0.0 {
            format!(
                ", {} % noise (seed {})",
                flexarm::dynamics::modes::shown(100.0 * a.noise),
                a.seed
            )
        } else {
            String::new()
        }
    );
    Ok(())
}
