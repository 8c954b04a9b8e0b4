//! The `flexarm` command: analyses of one-link flexible arms (De Luca & Siciliano 1989).

use clap::{Parser, Subcommand};
use flexarm::dynamics::{Arm, DynamicsError};
use flexarm::modes::{Identification, ModalQuantities};
use flexarm::sim::io::write_run_fresh;
use flexarm::sim::scenario::read_arm;
use flexarm::sim::{Scenario, Termination};
use flexarm_cli::exit;
use flexarm_cli::outdir::{OutputDir, Policy};
use std::cell::RefCell;
use std::fmt::Display;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The largest `--modes` accepted (the same bound as the `modes` key of an `[arm]` table).
const MAX_MODES: u64 = 100_000;
/// The largest `--threads` accepted.
const MAX_THREADS: u64 = 1024;
/// Set in the environment, makes `flexarm run` panic once its output directory is prepared:
/// the tests use it to check the panic hook (exit code 70, temporary output removed).
const PANIC_FOR_TESTS: &str = "FLEXARM_PANIC_FOR_TESTS";

thread_local! {
    /// Everything the command prints on stdout, written in one go at exit (so that a closed
    /// pipe, e.g. `| head`, ends the output quietly instead of panicking).
    static OUT: RefCell<String> = const { RefCell::new(String::new()) };
}

macro_rules! say {
    ($($t:tt)*) => {
        crate::OUT.with(|o| {
            use std::fmt::Write as _;
            let _ = writeln!(o.borrow_mut(), $($t)*);
        })
    };
}

mod analysis_cli;
mod chain_cli;
mod design_cli;
mod identify_cli;
mod sensitivity_cli;
mod sweep_cli;

fn flush_stdout() {
    let text = OUT.with(|o| std::mem::take(&mut *o.borrow_mut()));
    let mut stdout = std::io::stdout().lock();
    // A reader that went away (broken pipe) is not an error of ours.
    let _ = stdout
        .write_all(text.as_bytes())
        .and_then(|_| stdout.flush());
}

#[derive(Parser)]
#[command(
    name = "flexarm",
    version,
    about = "One-link flexible arms after De Luca & Siciliano (1989), and planar chains of flexible links after De Luca & Siciliano (1991)",
    after_help = "Exit codes: 0 success; 1 invalid input or I/O error; 2 usage error; 3 the simulation diverged or the solver failed (outputs still written); 4 `paper`: a run ended unexpectedly; 70 internal error; 130 interrupted."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Eigenfrequencies, stiffnesses and modal integrals of the arm's assumed modes; for a chain
    /// file, each link's mode problem and the chain's locked and torque-free frequencies.
    Modes {
        /// Arm file with an `[arm]` table, or a chain file with `[[link]]` tables; without it,
        /// the paper's benchmark arm.
        #[arg(long)]
        arm: Option<PathBuf>,
        /// Number of modes, 0 to 100000 (default: the arm's `modes` key; 2 for the benchmark
        /// arm).
        #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(0..=MAX_MODES))]
        modes: Option<u64>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Reproduces §5 of the paper: the nine runs, figures 3-19 (SVG) and REPORT.md (exit code
    /// 4 if a run ended unexpectedly).
    Paper {
        /// Output directory, owned by this command: replaced whole (atomically) on every run.
        #[arg(long, default_value = "paper-output")]
        out: PathBuf,
    },
    /// Every law (PD, PD + feedforward, joint inversion closed and open loop, point inversion at
    /// 0.9 ft, stable inversion at the tip, ZVD-shaped PD + feedforward and joint inversion) on
    /// the paper's move for payload scales 0.7, 1.0, 1.3: writes DIR/compare.md, compare.csv and
    /// compare.svg.
    Compare {
        /// Arm file with an `[arm]` table; without it, the paper's benchmark arm.
        #[arg(long)]
        arm: Option<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Replace a non-empty output directory.
        #[arg(long)]
        force: bool,
    },
    /// SVG figures of a run (joint and output error, tip x-error, torque, deflections; for a
    /// chain, every joint's and link's) from RUN_DIR/trajectory.csv, written into RUN_DIR.
    Plot {
        /// A directory written by `flexarm run`.
        run_dir: PathBuf,
    },
    /// Runs a scenario file; writes DIR/trajectory.csv, DIR/summary.json and DIR/scenario.toml
    /// (the scenario as run), with --animate also DIR/animation.html (exit code 3 if the run
    /// diverged or the solver failed).
    Run {
        /// The scenario (TOML): one link (`[arm]`) or a chain (`[[link]]` tables).
        scenario: PathBuf,
        /// Output directory: created if missing; must be empty unless --force.
        #[arg(long)]
        out: PathBuf,
        /// Replace DIR if it is not empty (atomically: DIR never holds files of two runs).
        #[arg(long)]
        force: bool,
        /// Also write DIR/animation.html (see `flexarm animate`).
        #[arg(long)]
        animate: bool,
    },
    /// A self-contained HTML page animating the flexible link (or chain) of a run (RUN_DIR from
    /// `flexarm run`) against the rigid reference: play, pause, scrub, speed, magnification.
    Animate {
        /// A directory written by `flexarm run` (with its scenario.toml).
        run_dir: PathBuf,
        /// The page to write (default RUN_DIR/animation.html).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Runs a parameter sweep (a scenario plus a [sweep] table) in parallel; writes
    /// DIR/sweep.csv (one row per run) and DIR/sweep.svg (the chosen metric against the
    /// parameter). Exit code 1 if every run was refused, 3 if no run completed.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Sweep {
        /// `merge DIR... --out DIR`: join the shards of a sharded sweep.
        #[command(subcommand)]
        action: Option<SweepAction>,
        /// The sweep file (TOML).
        #[arg(required = true)]
        sweep: Option<PathBuf>,
        /// Output directory: created if missing; must be empty unless --force.
        #[arg(long, required = true)]
        out: Option<PathBuf>,
        /// Replace DIR if it is not empty (atomically: DIR never holds files of two runs).
        #[arg(long)]
        force: bool,
        /// Worker threads, 1 to 1024 (default: one per core).
        #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(1..=MAX_THREADS))]
        threads: Option<u64>,
        /// Run only shard I of N (1 <= I <= N): the rows whose index is I - 1 modulo N, the same
        /// on every machine; DIR gets their sweep.csv and a shard.json for `sweep merge`.
        #[arg(long, value_name = "I/N", allow_hyphen_values = true, value_parser = sweep_cli::shard_arg)]
        shard: Option<(usize, usize)>,
    },
    /// Zeros of Gamma(eta), eta*, and the zero dynamics of the link-point output y(eta).
    Stability {
        /// Arm file with an `[arm]` table; without it, the paper's benchmark arm.
        #[arg(long)]
        arm: Option<PathBuf>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Output point η (length units, 0 <= η <= L; repeatable): the zero dynamics are
        /// reported at these points instead of at η = 0, L/8, ..., L, and the sampled-data
        /// loops (with --sample-time) use them (0: joint inversion; > 0: point inversion).
        /// Default for the sampled-data loops: the paper's 0 and 0.9 (those <= L).
        #[arg(long = "eta", allow_hyphen_values = true)]
        eta: Vec<f64>,
        /// Sample time T_s (s, > 0): also report the spectral radius, growth rate and
        /// dominant frequency of the linearized sampled-data closed loop at each η.
        #[arg(long = "sample-time", allow_hyphen_values = true)]
        sample_time: Option<f64>,
    },
    /// Poles and zeros (rad/s, as [re, im], sorted by modulus) of the transfer function from the
    /// hub torque to y(eta) (theta at eta = 0): of the m-mode linearization at rest, or with
    /// --exact of the exact Euler-Bernoulli beam.
    Zeros(analysis_cli::ZerosArgs),
    /// Identifies arm parameters from a recorded response (torque, hub angle, optionally the
    /// tip deflection): weighted least squares on the replayed record with the exact
    /// dual-number Jacobian; values, standard deviations, correlations, and which parameters
    /// the record cannot identify.
    Identify(identify_cli::IdentifyArgs),
    /// Writes a record for `flexarm identify` from a run's trajectory.csv (columns t, torque,
    /// theta, tip_deflection), optionally with Gaussian noise or without the tip channel.
    Record(identify_cli::RecordArgs),
    /// Derivatives of a scenario's metrics (max joint error, max tip x-error, residual
    /// vibration, peak torque) with respect to the plant's physical parameters, by dual numbers
    /// through the whole run (the controller fixed at the nominal arm).
    Sensitivity(sensitivity_cli::SensitivityArgs),
    /// The steady-state Kalman filter (`kalman`: of the scenario's [[measurement]] entries and
    /// estimator.process_noise) or the LQR gain (`lqr`: of its [controller] q and r) on the
    /// controller's model sampled with the zero-order hold, with the matrices they come from.
    Design(design_cli::DesignArgs),
    /// Frequency response of y(eta) (theta at eta = 0) to the hub torque for m-mode models and
    /// the exact beam: writes DIR/bode.csv (omega in rad/s, then <model>_magnitude_db and
    /// <model>_phase_deg per model, the phase unwrapped) and DIR/bode.svg.
    Bode {
        /// Arm file with an `[arm]` table; without it, the paper's benchmark arm.
        #[arg(long)]
        arm: Option<PathBuf>,
        /// The link point eta (length units, 0 to L; 0 is the joint angle).
        #[arg(long, allow_hyphen_values = true)]
        eta: f64,
        /// Numbers of modes of the m-mode models, comma-separated, each 1 to 200.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "2,4,8",
            allow_hyphen_values = true
        )]
        modes: Vec<u64>,
        /// Add the exact (infinite-dimensional) Euler-Bernoulli model.
        #[arg(long)]
        exact: bool,
        /// Kelvin-Voigt structural damping (s, >= 0): of the exact beam, and added to each
        /// m-mode model as its equivalent F = cK.
        #[arg(long = "kelvin-voigt", allow_hyphen_values = true)]
        kelvin_voigt: Option<f64>,
        /// Lowest frequency (rad/s).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        min_frequency: f64,
        /// Highest frequency (rad/s).
        #[arg(long, default_value_t = 1e4, allow_hyphen_values = true)]
        max_frequency: f64,
        /// Number of frequencies, log-spaced, 2 to 100000.
        #[arg(long, default_value_t = 400, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(2..=100_000))]
        points: u64,
        /// Output directory: created if missing; must be empty unless --force.
        #[arg(long)]
        out: PathBuf,
        /// Replace DIR if it is not empty.
        #[arg(long)]
        force: bool,
    },
}

#[derive(Subcommand, Debug)]
enum SweepAction {
    /// Joins the shard directories of one sweep (written with --shard I/N) into DIR/sweep.csv
    /// and DIR/sweep.svg, identical to those of the unsharded sweep.
    Merge {
        /// The shard directories, in any order.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Replace DIR if it is not empty.
        #[arg(long)]
        force: bool,
    },
}

fn main() -> ExitCode {
    install_panic_hook();
    if let Err(e) = flexarm_cli::outdir::install_signal_handler() {
        eprintln!(
            "flexarm: warning: cannot install the signal handler ({e}); an interrupt may leave temporary output behind"
        );
    }
    // Usage errors exit with clap's code 2 here.
    let cli = Cli::parse();
    let result = run(cli);
    flush_stdout();
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(exit::INVALID_INPUT)
        }
    }
}

/// A panic is a bug: instead of the default report, one line naming it, the temporary output
/// removed, and exit code 70.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        let at = info
            .location()
            .map(|l| format!(" (at {}:{})", l.file(), l.line()))
            .unwrap_or_default();
        flexarm_cli::outdir::remove_all_in_progress(false);
        eprintln!("flexarm: internal error: {message}{at} (please report)");
        std::process::exit(exit::INTERNAL.into());
    }));
}

type AnyResult<T> = Result<T, Box<dyn std::error::Error>>;

/// A number of a run's one-line summary: six decimals, as the summary has always printed
/// them, except beyond 1e9 in magnitude (a run driven far outside any arm's range, e.g. by a
/// huge `gravity`), where fixed notation would print hundreds of digits: there six decimals in
/// scientific notation (`1.234568e9`).
fn summary_number(x: f64) -> String {
    if x.abs() >= 1e9 {
        format!("{x:.6e}")
    } else {
        format!("{x:.6}")
    }
}

/// Whether `a` and `b` name the same existing file or directory (an output that would
/// replace one of a command's inputs).
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(a), Ok(b)) if a == b)
}

/// `label: message`, unless the message already names `label` (most file errors do).
fn in_file(label: &str, e: impl Display) -> Box<dyn std::error::Error> {
    let message = e.to_string();
    if message.contains(label) {
        message.into()
    } else {
        format!("{label}: {message}").into()
    }
}

/// The most modes `flexarm stability` analyses (nine dense 2m × 2m eigenproblems).
const MAX_ANALYSIS_MODES: usize = 200;

/// `arm.length = …, arm.mass_per_length = …, …` of an arm, for analysis errors.
fn arm_keys(arm: &Arm) -> String {
    let p = arm.beam().parameters();
    format!(
        "arm.length = {}, arm.mass_per_length = {}, arm.flexural_rigidity = {}, arm.payload_mass = {}, arm.payload_inertia = {}, arm.hub_inertia = {}, arm.modes = {}",
        p.length,
        p.mass_per_length,
        p.flexural_rigidity,
        p.payload_mass,
        p.payload_inertia,
        arm.hub_inertia(),
        arm.modes()
    )
}

/// How an arm is named in messages: its file, or `benchmark arm`.
fn arm_label(path: &Option<PathBuf>) -> String {
    match path {
        Some(p) => p.display().to_string(),
        None => "benchmark arm".into(),
    }
}

fn run(cli: Cli) -> AnyResult<u8> {
    match cli.command {
        Command::Modes { arm, modes, json } => run_modes(arm, modes, json).map(|_| exit::OK),
        Command::Stability {
            arm,
            json,
            eta,
            sample_time,
        } => analysis_cli::run_stability(arm, json, &eta, sample_time).map(|_| exit::OK),
        Command::Zeros(args) => analysis_cli::run_zeros(&args).map(|_| exit::OK),
        Command::Identify(args) => identify_cli::run_identify(&args).map(|_| exit::OK),
        Command::Record(args) => identify_cli::run_record(&args).map(|_| exit::OK),
        Command::Sensitivity(args) => sensitivity_cli::run_sensitivity(&args).map(|_| exit::OK),
        Command::Design(args) => design_cli::run_design(&args).map(|_| exit::OK),
        Command::Bode {
            arm,
            eta,
            modes,
            exact,
            kelvin_voigt,
            min_frequency,
            max_frequency,
            points,
            out,
            force,
        } => analysis_cli::run_bode(
            &analysis_cli::BodeArgs {
                arm,
                eta,
                modes,
                exact,
                kelvin_voigt,
                range: (min_frequency, max_frequency, points as usize),
            },
            &out,
            Policy::from_force(force),
        )
        .map(|_| exit::OK),
        Command::Run {
            scenario,
            out,
            force,
            animate,
        } => run_scenario(&scenario, &out, Policy::from_force(force), animate),
        Command::Animate { run_dir, out } => {
            let html =
                flexarm_plot::animate::animation_html(&run_dir, &run_dir.display().to_string())?;
            let file = out.unwrap_or_else(|| run_dir.join("animation.html"));
            // The page beside the run's files, never over them (the CSV and the scenario it was
            // drawn from would be gone).
            for input in ["trajectory.csv", "scenario.toml", "summary.json"] {
                if same_file(&file, &run_dir.join(input)) {
                    return Err(format!(
                        "cannot write `{}`: it is the run's own {input} (--out names the page to write; the run directory's files stay as they are)",
                        file.display()
                    )
                    .into());
                }
            }
            flexarm::sim::io::write_atomic(&file, html.as_bytes())
                .map_err(|e| format!("cannot write `{}`: {e}", file.display()))?;
            say!("wrote {}", file.display());
            Ok(exit::OK)
        }
        Command::Paper { out } => run_paper(&out),
        Command::Plot { run_dir } => {
            let figures = flexarm_plot::plot::plot(&run_dir)?;
            for (name, svg) in &figures {
                flexarm::sim::io::write_atomic(&run_dir.join(name), svg.as_bytes())
                    .map_err(|e| format!("cannot write into `{}`: {e}", run_dir.display()))?;
            }
            say!(
                "{}: {}",
                run_dir.display(),
                figures
                    .iter()
                    .map(|f| f.0.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(exit::OK)
        }
        Command::Compare { arm, out, force } => {
            run_compare(&arm, &out, Policy::from_force(force)).map(|_| exit::OK)
        }
        Command::Sweep {
            action: Some(SweepAction::Merge { dirs, out, force }),
            ..
        } => sweep_cli::run_merge(&dirs, &out, Policy::from_force(force)),
        Command::Sweep {
            action: None,
            sweep,
            out,
            force,
            threads,
            shard,
        } => {
            // Both are required by clap when there is no subcommand.
            let (Some(sweep), Some(out)) = (sweep, out) else {
                return Err("sweep: give SWEEP.toml and --out DIR".into());
            };
            run_sweep(&sweep, &out, Policy::from_force(force), threads, shard)
        }
    }
}

/// `flexarm sweep`: exit 0 when at least one run completed, 3 when every run that started
/// diverged or failed, 1 when every run was refused (the files are written in all three cases).
fn run_sweep(
    path: &Path,
    out: &Path,
    policy: Policy,
    threads: Option<u64>,
    shard: Option<(usize, usize)>,
) -> AnyResult<u8> {
    use flexarm::sim::sweep::{metric_value, sweep_csv};
    use std::io::IsTerminal;
    let sweep = flexarm::sim::Sweep::read(path)?;
    let dir = OutputDir::prepare_keeping(out, policy, &[path])?;
    // Bounded by the value parser; the conversion cannot fail.
    let threads = threads.map(|n| usize::try_from(n).unwrap_or(1));
    let n = shard.map_or(sweep.values.len(), |(i, n)| {
        sweep.shard_indices(i - 1, n).len()
    }) as u64;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(n)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = std::time::Instant::now();
    let rows = match shard {
        Some((i, n)) => sweep.run_shard(i - 1, n, threads, &|| bar.inc(1)),
        None => sweep.run(threads, &|| bar.inc(1)),
    }
    .map_err(|e| format!("cannot start the sweep's worker threads: {e}"))?;
    bar.finish_and_clear();
    let cannot_write = |e: std::io::Error| format!("cannot write into `{}`: {e}", out.display());
    dir.write("sweep.csv", sweep_csv(sweep.parameter, &rows))
        .map_err(cannot_write)?;
    let figure_rows: Vec<sweep_cli::FigureRow> = rows
        .iter()
        .map(|r| sweep_cli::FigureRow {
            value: r.value,
            metric: r
                .metrics
                .as_ref()
                .and_then(|m| metric_value(m, &sweep.metric)),
            diverged: r.diverged,
            failed: r.error.is_some(),
        })
        .collect();
    let diverged = rows.iter().filter(|r| r.diverged).count();
    let failed = rows
        .iter()
        .filter(|r| !r.diverged && r.error.is_some())
        .count();
    match shard {
        Some((i, n)) => {
            let meta = sweep_cli::ShardMeta::new(&sweep, i, n);
            dir.write("shard.json", meta.to_json())
                .map_err(cannot_write)?;
        }
        None => {
            let svg = sweep_cli::sweep_svg(sweep.parameter.as_str(), &sweep.metric, &figure_rows)
                .map_err(|e| in_file("sweep.svg", e))?;
            dir.write("sweep.svg", svg).map_err(cannot_write)?;
        }
    }
    dir.publish()?;
    say!(
        "{}: {} runs ({diverged} diverged, {failed} refused or failed) in {:.2} s; wrote {} into {}",
        path.display(),
        rows.len(),
        start.elapsed().as_secs_f64(),
        if shard.is_some() {
            "sweep.csv and shard.json"
        } else {
            "sweep.csv and sweep.svg"
        },
        out.display()
    );
    let code = exit::sweep(&rows);
    if code == exit::INVALID_INPUT {
        eprintln!(
            "{}: every run was refused (see the error column of sweep.csv)",
            path.display()
        );
    } else if code == exit::DIVERGED {
        eprintln!(
            "{}: no run completed: every run that started diverged or failed",
            path.display()
        );
    }
    Ok(code)
}

/// `flexarm paper`: exit 0 when every run ended as expected (all complete, η = 2 diverges), 4
/// otherwise. The output directory is replaced whole.
fn run_paper(out: &Path) -> AnyResult<u8> {
    let start = std::time::Instant::now();
    let dir = OutputDir::prepare(out, Policy::Replace)?;
    let rep = flexarm_cli::paper::Reproduction::compute(|r| {
        let m = r.metrics();
        let how = match r.divergence_time() {
            Some(t) => format!("diverged at t = {t:.3} s (expected)"),
            None => "completed".into(),
        };
        eprintln!(
            "{:<36} {how}: max joint error {:.6} deg, max x-error {:.5} ft ({:.0} ms)",
            r.name,
            m.max_joint_error_deg,
            m.max_tip_x_error.unwrap_or(f64::NAN),
            r.elapsed.as_secs_f64() * 1e3
        );
    })?;
    rep.write(dir.path())
        .map_err(|e| format!("cannot write into `{}`: {e}", out.display()))?;
    dir.publish()?;
    let claims = rep.claims();
    let reproduced = claims
        .iter()
        .filter(|c| c.verdict == flexarm_cli::paper::Verdict::Reproduced)
        .count();
    say!(
        "wrote figures 3-19, the two stability maps and REPORT.md into {} ({reproduced} of {} claims reproduced) in {:.2} s",
        out.display(),
        claims.len(),
        start.elapsed().as_secs_f64()
    );
    let unexpected = rep.unexpected();
    for u in &unexpected {
        eprintln!("unexpected: {u}");
    }
    Ok(exit::paper(unexpected.len()))
}

/// `flexarm compare`: DIR/compare.md, compare.csv and compare.svg, written atomically.
fn run_compare(path: &Option<PathBuf>, out: &Path, policy: Policy) -> AnyResult<()> {
    let start = std::time::Instant::now();
    let label = arm_label(path);
    let arm = match path {
        Some(_) => Some(load_arm(path)?.0),
        None => None,
    };
    let inputs: Vec<&Path> = path.iter().map(PathBuf::as_path).collect();
    let dir = OutputDir::prepare_keeping(out, policy, &inputs)?;
    let rows = flexarm_cli::compare::compare(arm.as_ref()).map_err(|e| in_file(&label, e))?;
    let write = |name: &str, text: &str| {
        dir.write(name, text)
            .map_err(|e| format!("cannot write into `{}`: {e}", out.display()))
    };
    write("compare.md", &flexarm_cli::compare::markdown(&rows, &label))?;
    write("compare.csv", &flexarm_cli::compare::csv(&rows))?;
    write(
        "compare.svg",
        &flexarm_cli::compare::figure(&rows).to_svg()?,
    )?;
    dir.publish()?;
    say!(
        "{}: {} runs ({} laws x {} payload scales) in {:.2} s",
        out.display(),
        rows.len(),
        rows.len() / flexarm_cli::compare::PAYLOAD_SCALES.len(),
        flexarm_cli::compare::PAYLOAD_SCALES.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `flexarm run`: exit 0 when the run completes, 3 when it diverged or the solver failed
/// (both files are still written, with the partial trajectory).
fn run_scenario(path: &Path, out: &Path, policy: Policy, animate: bool) -> AnyResult<u8> {
    let text = flexarm::sim::scenario::read(path)?;
    if flexarm::sim::scenario::is_chain_text(&text) {
        return chain_cli::run_chain(path, &text, out, policy, animate);
    }
    let scenario = Scenario::read(path)?;
    // `text`, the scenario as run, is kept beside the CSV (what `flexarm animate` redraws from).
    let dir = OutputDir::prepare_keeping(out, policy, &[path])?;
    if std::env::var_os(PANIC_FOR_TESTS).is_some() {
        panic!("{PANIC_FOR_TESTS} is set");
    }
    let label = path.display().to_string();
    // A progress bar on a terminal for runs of more than about a second of work.
    let samples = scenario.settings.periods() + 1;
    let long = samples as f64 * (scenario.plant_arm.modes() as f64 + 4.0) > 2e5;
    let mut progress = flexarm_cli::progress::ProgressObserver::new(
        samples,
        long && std::io::IsTerminal::is_terminal(&std::io::stderr()),
    );
    let result = match scenario.stable_inversion() {
        Some(law) => {
            let law = law.map_err(|e| in_file(&label, e))?;
            let (iterations, residual) = law.convergence();
            say!(
                "{}: stable inversion: {iterations} Picard iterations (last relative change {residual:.1e}), pre-actuation {} s",
                path.display(),
                -law.start_time()
            );
            scenario.run_stable_inversion(law, &mut [&mut progress])
        }
        None => scenario.run_observed(&mut [&mut progress]),
    };
    progress.finish();
    let sim = result.map_err(|e| in_file(&label, e))?;
    let cannot_write = |e: std::io::Error| format!("cannot write into `{}`: {e}", out.display());
    // Written directly into the fresh temporary directory, without fsync: publishing it by
    // rename is what keeps the output directory from ever mixing two runs (see OutputDir::write).
    write_run_fresh(dir.path(), &sim).map_err(cannot_write)?;
    dir.write("scenario.toml", &text).map_err(cannot_write)?;
    if animate {
        let html = flexarm_plot::animate::animation_html(dir.path(), &out.display().to_string())?;
        dir.write("animation.html", &html).map_err(cannot_write)?;
    }
    dir.publish()?;
    let m = sim.metrics();
    say!(
        "{}: {} samples, max joint error {} deg, max output error {} deg, max tip-x error {}, max |u| {}, solver {}",
        path.display(),
        sim.stats.samples,
        summary_number(m.max_joint_error_deg),
        summary_number(m.max_output_error_deg),
        // A plant that is not an arm has no tip: "none", as `summary.json`'s null.
        m.max_tip_x_error
            .map_or_else(|| "none".to_string(), summary_number),
        summary_number(m.max_abs_torque),
        sim.solver.map_or("custom", |s| s.name())
    );
    // An exhausted budget is reported as a solver failure, with its whole message.
    let (Some(reason), Some(time)) = (sim.termination.reason(), sim.termination.time()) else {
        return Ok(exit::OK);
    };
    let what = if matches!(sim.termination, Termination::Diverged { .. }) {
        "diverged"
    } else {
        "solver failed"
    };
    eprintln!("{}: {what} at t = {time} s: {reason}", path.display());
    Ok(exit::DIVERGED)
}

/// The arm of `--arm FILE`, or the paper's benchmark arm (with its identification).
fn load_arm(path: &Option<PathBuf>) -> AnyResult<(Arm, Option<Identification>)> {
    let label = arm_label(path);
    match path {
        Some(p) => Ok((read_arm(p).map_err(|e| in_file(&label, e))?, None)),
        None => Ok((
            Arm::de_luca_siciliano_1989().map_err(|e| in_file(&label, e))?,
            Some(Identification::de_luca_siciliano_1989().map_err(|e| in_file(&label, e))?),
        )),
    }
}

fn describe(arm: &Arm, id: &Option<Identification>, path: &Option<PathBuf>) {
    let p = arm.beam().parameters();
    match id {
        Some(id) => {
            say!("Benchmark arm of De Luca & Siciliano (1989), §5, identified from L = 4 ft,");
            say!("f = (2.12, 14.3) Hz, k = (5.54, 198.56) lbf/ft (clamped-mass modes, J_L >= 0):");
            say!(
                "  residuals: f {:+.3}% {:+.3}%, k {:+.3}% {:+.3}%; I_0 = 1 slug ft^2 assumed",
                100.0 * id.frequency_residuals[0],
                100.0 * id.frequency_residuals[1],
                100.0 * id.stiffness_residuals[0],
                100.0 * id.stiffness_residuals[1]
            );
        }
        None => say!(
            "Arm from {}",
            path.as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ),
    }
    say!(
        "  L = {}, rhoA = {:.6e}, EI = {:.6e}, M_L = {:.6e}, J_L = {:.6e}, I_0 = {}",
        p.length,
        p.mass_per_length,
        p.flexural_rigidity,
        p.payload_mass,
        p.payload_inertia,
        arm.hub_inertia()
    );
    say!(
        "  M = M_L/(rhoA L) = {:.6}, J = J_L/(rhoA L^3) = {:.6}",
        arm.beam().mass_ratio(),
        arm.beam().inertia_ratio()
    );
}

fn run_modes(path: Option<PathBuf>, modes: Option<u64>, json: bool) -> AnyResult<()> {
    let label = arm_label(&path);
    if let Some(p) = &path {
        let text = flexarm::sim::scenario::read(p).map_err(|e| in_file(&label, e))?;
        if flexarm::sim::scenario::is_chain_text(&text) {
            let arm = flexarm::sim::scenario::parse_chain(&text, &label)?;
            return chain_cli::run_chain_modes(p, arm, modes, json);
        }
    }
    let (arm, id) = load_arm(&path)?;
    // `--modes` is bounded by its value parser, so it fits a usize.
    let n = match modes {
        Some(m) => usize::try_from(m).map_err(|e| format!("--modes {m}: {e}"))?,
        None => arm.modes(),
    };
    let q = ModalQuantities::for_beam(arm.beam(), arm.basis(), n)
        .map_err(|e| flexarm::sim::scenario::arm_model_error(&label, DynamicsError::from(e)))?;
    if json {
        let value = serde_json::json!({
            "basis": arm.basis().as_str(),
            "beta": q.beta,
            "frequency_hz": q.frequency_hz,
            "stiffness": q.stiffness,
            "sigma": q.sigma,
            "tip_value": q.tip_value,
            "tip_slope": q.tip_slope,
        });
        let text = serde_json::to_string_pretty(&value)?;
        say!("{text}");
        return Ok(());
    }
    describe(&arm, &id, &path);
    say!("{} basis, {} modes:", arm.basis(), n);
    say!(
        "{:>4} {:>16} {:>14} {:>16} {:>16} {:>14} {:>14}",
        "i",
        "beta_i",
        "f_i [Hz]",
        "k_i",
        "sigma_i",
        "phi_ie",
        "phi'_ie"
    );
    for i in 0..n {
        say!(
            "{:>4} {:>16.10} {:>14.6} {:>16.8e} {:>16.8e} {:>14.8} {:>14.8}",
            i + 1,
            q.beta[i],
            q.frequency_hz[i],
            q.stiffness[i],
            q.sigma[i],
            q.tip_value[i],
            q.tip_slope[i]
        );
    }
    Ok(())
}
