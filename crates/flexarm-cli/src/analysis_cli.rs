//! The analysis commands of `flexarm`: `stability`, `zeros` and `bode` (moved out of main.rs,
//! which keeps the argument parsing and the simulation commands).

use super::{AnyResult, MAX_ANALYSIS_MODES, arm_keys, arm_label, describe, in_file, load_arm};
use flexarm::dynamics::{Arm, DynamicsError, FlexibleArm};
use flexarm_cli::outdir::{OutputDir, Policy};
use flexarm_plot::bode;
use std::fmt::Display;
use std::path::{Path, PathBuf};

/// The paper's output points for the sampled-data loops when no `--eta` is given (ft).
const PAPER_ETAS: [f64; 2] = [0.0, 0.9];

/// Minimum phase: no zero-dynamics eigenvalue with Re λ > 1e-9·max|λ| (the undamped arm's
/// eigenvalues on the imaginary axis count as minimum phase).
fn minimum_phase(ev: &[flexarm::dynamics::nalgebra::Complex<f64>]) -> bool {
    let tol = 1e-9 * ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
    ev.iter().all(|z| z.re <= tol)
}

pub(crate) fn run_stability(
    path: Option<PathBuf>,
    json: bool,
    eta_flags: &[f64],
    sample_time: Option<f64>,
) -> AnyResult<()> {
    let label = arm_label(&path);
    let (arm, id) = load_arm(&path)?;
    if arm.modes() > MAX_ANALYSIS_MODES {
        return Err(in_file(
            &label,
            format!(
                "invalid value for `arm.modes` = {}: the stability analysis (dense eigenproblems of size 2m) takes at most {MAX_ANALYSIS_MODES} modes",
                arm.modes()
            ),
        ));
    }
    let l = arm.beam().length();
    for &eta in eta_flags {
        check_link_point(eta, &arm, &label)?;
    }
    if let Some(t) = sample_time {
        if !(t.is_finite() && t > 0.0) {
            return Err(format!(
                "invalid value for `--sample-time` = {t}: must be finite and > 0 (s)"
            )
            .into());
        }
    }
    let model = FlexibleArm::<f64>::new(&arm)
        .map_err(|e| flexarm::sim::scenario::arm_model_error(&label, e))?;
    // Analysis errors of a valid model still name the arm's keys and values.
    let keys = arm_keys(&arm);
    let zeros = model
        .gamma_zeros()
        .map_err(|e| in_file(&label, format!("{e} ({keys})")))?;
    let eta_star = zeros.first().copied();
    let etas: Vec<f64> = if eta_flags.is_empty() {
        (0..=8).map(|k| l * k as f64 / 8.0).collect()
    } else {
        eta_flags.to_vec()
    };
    let mut rows = Vec::new();
    for &eta in &etas {
        let gamma = model
            .gamma(eta)
            .map_err(|e| in_file(&label, format!("{e} ({keys})")))?;
        match model.zero_dynamics(eta) {
            Ok(zd) => {
                let mp = Some(minimum_phase(&zd.eigenvalues));
                rows.push((eta, gamma, zd.stability.as_str(), zd.eigenvalues, mp))
            }
            Err(DynamicsError::SingularZeroDynamics { .. }) => {
                rows.push((eta, gamma, "undefined (Gamma = 0)", vec![], None))
            }
            Err(e) => return Err(in_file(&label, format!("η = {eta}: {e} ({keys})"))),
        }
    }
    let sampled_etas: Vec<f64> = if eta_flags.is_empty() {
        PAPER_ETAS.iter().copied().filter(|&e| e <= l).collect()
    } else {
        eta_flags.to_vec()
    };
    let mut sampled = Vec::new();
    if let Some(ts) = sample_time {
        use flexarm::control::{Gains, InversionOptions, JointInversion, PointInversion};
        let gains = Gains::de_luca_siciliano_1989();
        for &eta in &sampled_etas {
            let context = |e: &dyn Display| {
                in_file(
                    &label,
                    format!("--eta {eta}, --sample-time {ts}: {e} ({keys})"),
                )
            };
            let (law, result) = if eta == 0.0 {
                let mut law =
                    JointInversion::closed_loop(&model, gains, InversionOptions::default())
                        .map_err(|e| context(&e))?;
                (
                    "joint inversion",
                    flexarm::analysis::SampledLoop::new(&model, &mut law, ts),
                )
            } else {
                let options = InversionOptions {
                    allow_unstable: true,
                    ..InversionOptions::default()
                };
                let mut law =
                    PointInversion::new(&model, eta, gains, options).map_err(|e| context(&e))?;
                (
                    "point inversion",
                    flexarm::analysis::SampledLoop::new(&model, &mut law, ts),
                )
            };
            let sl = result.map_err(|e| context(&e))?;
            sampled.push((eta, law, sl));
        }
    }
    if json {
        let zd: Vec<serde_json::Value> = rows
            .iter()
            .map(|(eta, gamma, verdict, ev, mp)| {
                serde_json::json!({
                    "eta": eta,
                    "gamma": gamma,
                    "stability": verdict,
                    "minimum_phase": mp,
                    "eigenvalues": ev.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
                })
            })
            .collect();
        let mut value = serde_json::json!({
            "length": l,
            "modes": arm.modes(),
            "basis": arm.basis().as_str(),
            "gamma_zeros": zeros,
            "eta_star": eta_star,
            "zero_dynamics": zd,
        });
        if let Some(ts) = sample_time {
            let sd: Vec<serde_json::Value> = sampled
                .iter()
                .map(|(eta, law, s)| {
                    serde_json::json!({
                        "eta": eta,
                        "law": law,
                        "sample_time": ts,
                        "spectral_radius": s.spectral_radius(),
                        "growth_rate": s.growth_rate(),
                        "dominant_frequency": s.dominant_frequency(),
                        "continuous_max_real_part": s.continuous_max_real_part(),
                    })
                })
                .collect();
            value["sampled_data"] = serde_json::Value::Array(sd);
        }
        let text = serde_json::to_string_pretty(&value)?;
        say!("{text}");
        return Ok(());
    }
    describe(&arm, &id, &path);
    say!("{} basis, {} modes", arm.basis(), arm.modes());
    let shown: Vec<String> = zeros.iter().map(|z| format!("{z:.6}")).collect();
    say!("zeros of Gamma(eta) on (0, L]: [{}]", shown.join(", "));
    match eta_star {
        Some(e) => {
            say!("eta* = {e:.6} (inversion for y(eta) has stable zero dynamics for eta < eta*)")
        }
        None => say!("eta* = none (Gamma has no zero on the link)"),
    }
    say!(
        "{:>10} {:>12}  {:<24} {:<9} eigenvalues of the zero dynamics",
        "eta",
        "Gamma",
        "verdict",
        "min-phase"
    );
    for (eta, gamma, verdict, ev, mp) in rows {
        let ev: Vec<String> = ev
            .iter()
            .map(|z| {
                // A real part that rounds to zero prints as 0.0000, whatever its sign (the
                // undamped arm's zero dynamics are on the axis to round-off).
                let re = if z.re.abs() < 5e-5 { 0.0 } else { z.re };
                format!("{re:.4}{:+.4}i", z.im)
            })
            .collect();
        let mp = match mp {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        say!(
            "{eta:>10.4} {gamma:>12.6}  {verdict:<24} {mp:<9} {}",
            ev.join(" ")
        );
    }
    for (eta, law, s) in sampled {
        say!(
            "sampled-data loop, eta = {eta} ({law}), T_s = {} s: spectral radius {:.12}, growth rate {:+.6e} 1/s, dominant frequency {:.4} rad/s ({:.4} Hz), continuous max Re {:+.3e} 1/s",
            s.sample_time(),
            s.spectral_radius(),
            s.growth_rate(),
            s.dominant_frequency(),
            s.dominant_frequency() / (2.0 * std::f64::consts::PI),
            s.continuous_max_real_part()
        );
    }
    Ok(())
}

/// The options of `flexarm bode`.
pub(crate) struct BodeArgs {
    pub(crate) arm: Option<PathBuf>,
    pub(crate) eta: f64,
    pub(crate) modes: Vec<u64>,
    pub(crate) exact: bool,
    pub(crate) kelvin_voigt: Option<f64>,
    /// (min, max, points) of the log-spaced frequency grid.
    pub(crate) range: (f64, f64, usize),
}

/// `flexarm bode`: DIR/bode.csv and DIR/bode.svg, written atomically.
pub(crate) fn run_bode(args: &BodeArgs, out: &Path, policy: Policy) -> AnyResult<()> {
    let (arm, _) = load_arm(&args.arm)?;
    let label = arm_label(&args.arm);
    check_link_point(args.eta, &arm, &label)?;
    if let Some(m) = args.modes.iter().find(|&&m| !(1..=200).contains(&m)) {
        return Err(format!("--modes {m}: each number of modes must lie in 1..=200").into());
    }
    let (lo, hi, points) = args.range;
    let grid = flexarm::analysis::response::log_grid(lo, hi, points).map_err(|e| {
        format!("--min-frequency {lo} / --max-frequency {hi}: need 0 < min < max, finite ({e})")
    })?;
    let modes: Vec<usize> = args.modes.iter().map(|&m| m as usize).collect();
    if modes.is_empty() && !args.exact {
        return Err("nothing to plot: give --modes or --exact".into());
    }
    let kv = check_kelvin_voigt(args.kelvin_voigt)?;
    let models = bode::bode(&arm, args.eta, &modes, args.exact, kv, &grid)
        .map_err(|e| in_file(&label, e))?;
    // ±∞ dB is a point on a zero or an undamped pole; NaN, or no finite point at all, is a
    // response f64 could not compute (EI or --kelvin-voigt of 1e300 gave NaN in every row).
    for m in &models {
        let bad = m
            .points
            .iter()
            .find(|p| p.magnitude_db.is_nan() || p.phase_deg.is_nan());
        let finite = m.points.iter().any(|p| p.magnitude_db.is_finite());
        if bad.is_some() || !finite {
            let at = bad.map_or(String::new(), |p| {
                format!(
                    " (NaN at omega = {} rad/s)",
                    flexarm::dynamics::modes::shown(p.omega)
                )
            });
            return Err(format!(
                "{label}: the `{}` response cannot be computed in f64{at}: the arm's parameters or --kelvin-voigt are too extreme",
                m.name
            )
            .into());
        }
    }
    let title = format!("y(eta) / torque, eta = {} ({label})", args.eta);
    let svg = bode::bode_svg(&models, &title)?;
    let inputs: Vec<&Path> = args.arm.iter().map(PathBuf::as_path).collect();
    let dir = OutputDir::prepare_keeping(out, policy, &inputs)?;
    let write = |name: &str, text: &str| {
        dir.write(name, text)
            .map_err(|e| format!("cannot write into `{}`: {e}", out.display()))
    };
    write("bode.csv", &bode::bode_csv(&models))?;
    write("bode.svg", &svg)?;
    dir.publish()?;
    say!(
        "{}: {} frequencies from {lo} to {hi} rad/s, models {}",
        out.display(),
        grid.len(),
        models
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// The options of `flexarm zeros`.
#[derive(clap::Args, Debug)]
pub(crate) struct ZerosArgs {
    /// Arm file with an `[arm]` table; without it, the paper's benchmark arm.
    #[arg(long)]
    arm: Option<PathBuf>,
    /// The link point eta (length units, 0 to L; 0 is the joint angle).
    #[arg(long, allow_hyphen_values = true)]
    eta: f64,
    /// Number of modes of the m-mode model, 1 to 200 (default: the arm's).
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(1..=200))]
    modes: Option<u64>,
    /// The exact (infinite-dimensional) model instead of the m-mode one.
    #[arg(long)]
    exact: bool,
    /// Only poles and zeros with modulus up to this (rad/s; default 1e4 for --exact, or
    /// just below 1/c with --kelvin-voigt; all for the m-mode model).
    #[arg(long, allow_hyphen_values = true)]
    max_frequency: Option<f64>,
    /// Kelvin-Voigt structural damping of the exact beam (s, >= 0; only with --exact): the
    /// poles and zeros leave the axes.
    #[arg(long = "kelvin-voigt", allow_hyphen_values = true)]
    kelvin_voigt: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// A `--kelvin-voigt C` value: finite and ≥ 0.
fn check_kelvin_voigt(c: Option<f64>) -> AnyResult<f64> {
    match c {
        None => Ok(0.0),
        Some(c) if c.is_finite() && c >= 0.0 => Ok(c),
        Some(c) => {
            Err(format!("invalid value --kelvin-voigt {c}: must be finite and >= 0 (s)").into())
        }
    }
}

/// `flexarm zeros`: the poles and zeros of y(η)/τ, m-mode or exact, sorted by modulus.
pub(crate) fn run_zeros(args: &ZerosArgs) -> AnyResult<()> {
    use flexarm::analysis::{ExactArm, Output};
    let ZerosArgs {
        ref arm,
        eta,
        modes,
        exact,
        max_frequency,
        kelvin_voigt,
        json,
    } = *args;
    let path = arm;
    let (arm, _) = load_arm(path)?;
    let label = arm_label(path);
    check_link_point(eta, &arm, &label)?;
    if let Some(w) = max_frequency {
        if !(w.is_finite() && w > 0.0) {
            return Err(format!("--max-frequency {w}: must be finite and > 0").into());
        }
    }
    let kv = check_kelvin_voigt(kelvin_voigt)?;
    if kelvin_voigt.is_some() && !exact {
        return Err("--kelvin-voigt: only with --exact (the m-mode zeros are of the undamped zero dynamics)".into());
    }
    if exact && modes.is_some() {
        return Err("--modes: not with --exact (the exact model has no truncation)".into());
    }
    type Pairs = Vec<[f64; 2]>;
    let by_modulus = |mut v: Pairs| {
        v.sort_by(|a, b| {
            (a[0].hypot(a[1]))
                .total_cmp(&b[0].hypot(b[1]))
                .then(a[1].total_cmp(&b[1]))
        });
        v
    };
    let (model_name, m, poles, zeros): (&str, Option<usize>, Pairs, Pairs) = if exact {
        let e = ExactArm::new(*arm.beam(), arm.hub_inertia())
            .and_then(|e| e.with_kelvin_voigt(kv))
            .map_err(|e| in_file(&label, e))?;
        let output = Output::link_point(eta);
        // The rigid body's double pole at 0, then the free-hub modes.
        let mut poles = vec![[0.0, 0.0], [0.0, 0.0]];
        let mut zeros = Vec::new();
        if kv > 0.0 {
            // The roots of a Kelvin–Voigt link accumulate at −1/c: stay below it.
            let w = max_frequency.unwrap_or((0.999 / kv).min(1e4));
            let pairs = |v: Vec<flexarm::dynamics::nalgebra::Complex<f64>>| {
                v.into_iter().map(|z| [z.re, z.im]).collect::<Pairs>()
            };
            poles.extend(pairs(e.damped_poles(w).map_err(|e| in_file(&label, e))?));
            zeros = pairs(e.damped_zeros(output, w).map_err(|e| in_file(&label, e))?);
        } else {
            let w = max_frequency.unwrap_or(1e4);
            for p in e.poles(w).map_err(|e| in_file(&label, e))? {
                poles.extend([[0.0, p], [0.0, -p]]);
            }
            let z = e.zeros(output, w).map_err(|e| in_file(&label, e))?;
            for &w in &z.imaginary_axis {
                zeros.extend([[0.0, w], [0.0, -w]]);
            }
            for &s in &z.real_axis {
                zeros.extend([[s, 0.0], [-s, 0.0]]);
            }
        }
        ("exact", None, poles, zeros)
    } else {
        let m = modes.map_or(arm.modes(), |m| m as usize);
        let model = FlexibleArm::<f64>::new(&arm.with_modes(m)).map_err(|e| in_file(&label, e))?;
        let lin = model.linearize(eta).map_err(|e| in_file(&label, e))?;
        let keep = |z: &flexarm::dynamics::nalgebra::Complex<f64>| {
            max_frequency.is_none_or(|w| z.norm() <= w)
        };
        let poles = lin
            .poles()
            .map_err(|e| in_file(&label, e))?
            .iter()
            .filter(|z| keep(z))
            .map(|z| [z.re, z.im])
            .collect();
        // The zeros from the reduced zero-dynamics eigenproblem (robust for many modes).
        let zd = model
            .zero_dynamics(eta)
            .map_err(|e| in_file(&label, format!("--eta {eta}: {e}")))?;
        let zeros = zd
            .eigenvalues
            .iter()
            .filter(|z| keep(z))
            .map(|z| [z.re, z.im])
            .collect();
        ("modes", Some(m), poles, zeros)
    };
    let (poles, zeros) = (by_modulus(poles), by_modulus(zeros));
    if json {
        let value = serde_json::json!({
            "eta": eta,
            "model": model_name,
            "modes": m,
            "kelvin_voigt": kv,
            "poles": poles,
            "zeros": zeros,
        });
        let text = serde_json::to_string_pretty(&value)?;
        say!("{text}");
        return Ok(());
    }
    let fmt = |v: &Pairs| {
        v.iter()
            .map(|[re, im]| format!("{re:.6}{im:+.6}i"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match m {
        Some(m) => say!("y(eta = {eta}) / torque, {m}-mode model ({label})"),
        None if kv > 0.0 => {
            say!("y(eta = {eta}) / torque, exact model, Kelvin-Voigt damping c = {kv} s ({label})")
        }
        None => say!("y(eta = {eta}) / torque, exact model ({label})"),
    }
    say!("poles (rad/s): {}", fmt(&poles));
    say!("zeros (rad/s): {}", fmt(&zeros));
    Ok(())
}

/// A `--eta E` link point of `arm` (named `label` in messages): finite and in [0, L].
fn check_link_point(eta: f64, arm: &Arm, label: &str) -> AnyResult<()> {
    let l = arm.beam().length();
    if eta.is_finite() && (0.0..=l).contains(&eta) {
        Ok(())
    } else {
        Err(
            format!("invalid value --eta {eta}: must be finite and in [0, L = {l}] ({label})")
                .into(),
        )
    }
}
