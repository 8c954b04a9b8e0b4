//! Parameter sweeps: many runs of one scenario with one parameter varied, in parallel (rayon),
//! with results in input order whatever the number of threads.
//!
//! A sweep file is a scenario file plus a `[sweep]` table:
//!
//! ```toml
//! [controller]
//! kind = "point-inversion"
//! eta = 0.5
//! allow_unstable = true
//! [sweep]
//! parameter = "eta"       # "eta", "payload_scale", "modal_damping", "kp" or "kv"
//! from = 0.1
//! to = 2.0
//! count = 40
//! draws = "grid"          # or "random" (uniform, seeded)
//! seed = 1                # random draws only
//! metric = "max_tip_x_error"   # plotted against the parameter
//! ```

use crate::scenario::{ControllerKind, Ctx, ScenarioError, ScenarioFile, SweepTable};
use crate::{Metrics, Scenario, SimError, Simulation, Termination};
use flexarm_control::Gains;
use flexarm_control::{Controller, Trajectory};
use flexarm_dynamics::Plant;
use flexarm_dynamics::modes::{Beam, BeamParameters};
use rayon::prelude::*;
use std::path::Path;

/// The swept parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepParameter {
    /// η of a point-inversion controller (length).
    Eta,
    /// Multiplier of the plant's M_L and J_L relative to the nominal arm.
    PayloadScale,
    /// c of the plant's damping f_i = c√k_i.
    ModalDamping,
    /// k_p.
    Kp,
    /// k_v.
    Kv,
}

impl SweepParameter {
    /// The TOML spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            SweepParameter::Eta => "eta",
            SweepParameter::PayloadScale => "payload_scale",
            SweepParameter::ModalDamping => "modal_damping",
            SweepParameter::Kp => "kp",
            SweepParameter::Kv => "kv",
        }
    }
}

/// The most work one sweep may ask for: runs × samples per run × (state size / 6), 2·10⁷ (5000
/// runs of the paper's 4 s move: a few tens of seconds on two cores).
pub const MAX_SWEEP_SAMPLES: f64 = 2e7;

/// Metrics that can be plotted: those of [`Metrics`], named as in `summary.json`.
pub const METRICS: [&str; 9] = Metrics::<f64>::NAMES;

/// The value of metric `name` (one of [`METRICS`]); `None` for another name or a metric
/// without samples.
pub fn metric_value(m: &Metrics, name: &str) -> Option<f64> {
    m.get(name).flatten().copied()
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The base scenario.
    pub base: Scenario,
    /// What is varied.
    pub parameter: SweepParameter,
    /// The parameter values, in run order.
    pub values: Vec<f64>,
    /// The metric to plot.
    pub metric: String,
}

/// The fingerprint of a sweep ([`Sweep::fingerprint`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepFingerprint {
    /// [`fnv1a64`] of the validated base scenario.
    pub scenario: u64,
    /// [`values_fingerprint`] of the parameter values in run order.
    pub values: u64,
}

/// [`fnv1a64`] of the bits of `values` (little-endian, in order): equal for exactly equal
/// values, so a merge can check the rows it joins against the sweep's own values.
pub fn values_fingerprint(values: &[f64]) -> u64 {
    let bytes: Vec<u8> = values
        .iter()
        .flat_map(|v| v.to_bits().to_le_bytes())
        .collect();
    fnv1a64(&bytes)
}

/// The 64-bit FNV-1a hash of `bytes` (Fowler, Noll and Vo; offset basis 0xcbf29ce484222325,
/// prime 0x100000001b3).
///
/// Written here, not taken from a crate, because it is five lines and its output must never
/// change: the standard library's hashers promise no stability across releases. It tells two
/// sweeps apart by accident; it is not a cryptographic digest.
///
/// ```
/// // The published test vectors.
/// assert_eq!(flexarm_sim::sweep::fnv1a64(b""), 0xcbf29ce484222325);
/// assert_eq!(flexarm_sim::sweep::fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
/// assert_eq!(flexarm_sim::sweep::fnv1a64(b"foobar"), 0x85944171f73967e8);
/// ```
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// Position in the sweep.
    pub index: usize,
    /// The parameter value.
    pub value: f64,
    /// Metrics of the (possibly partial) run; None if it could not start.
    pub metrics: Option<Metrics>,
    /// True if the run diverged.
    pub diverged: bool,
    /// Time of divergence or solver failure.
    pub stop_time: Option<f64>,
    /// Why the run could not start or stopped early.
    pub error: Option<String>,
    /// Samples recorded.
    pub samples: usize,
    /// RHS evaluations.
    pub rhs_evaluations: u64,
}

impl Sweep {
    /// Reads and validates a sweep file (at most [`crate::scenario::MAX_INPUT_BYTES`]).
    ///
    /// # Errors
    ///
    /// Those of [`crate::scenario::read`] ([`ScenarioError::Io`], [`ScenarioError::NotAFile`],
    /// [`ScenarioError::TooLarge`], and [`ScenarioError::Parse`] for text that is not UTF-8), then
    /// those of [`Sweep::from_toml`].
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let shown = path.display().to_string();
        let text = crate::scenario::read(path)?;
        Self::from_toml(&text, &shown)
    }

    /// Parses and validates sweep text (a scenario plus a `[sweep]` table). Errors name the
    /// `table.key` and the line of the text as written.
    ///
    /// # Errors
    ///
    /// [`ScenarioError::Parse`] as for [`Scenario::from_toml`], including a `[sweep]` table with an
    /// unknown key, without `parameter`, `from`, `to` or `count`, or with a value of the wrong
    /// type; [`ScenarioError::Invalid`] for an invalid base scenario (as [`Scenario::from_toml`])
    /// and, naming the `sweep.*` key, for a missing `[sweep]` table, an unknown `parameter`,
    /// `draws` or `metric`, `parameter = "eta"` without `controller.kind = "point-inversion"`, a
    /// non-finite `from` or `to`, a `count` outside 1..=1000000 or whose work exceeds
    /// [`MAX_SWEEP_SAMPLES`], a `seed` with grid draws or below 0, and a range none of whose ends
    /// (`from`, and `to` when `count` > 1) gives a scenario that can be built.
    pub fn from_toml(text: &str, path: &str) -> Result<Self, ScenarioError> {
        let ctx = Ctx { path };
        ctx.one_link_only(text)?;
        let mut file: ScenarioFile = ctx.parse(text)?;
        let sweep: SweepTable = file.sweep.take().ok_or_else(|| {
            ctx.invalid("sweep", "(missing)", "a sweep file needs a [sweep] table")
        })?;
        let base = Scenario::from_file(file, &ctx)?;
        let parameter = match sweep.parameter.as_str() {
            "eta" => SweepParameter::Eta,
            "payload_scale" => SweepParameter::PayloadScale,
            "modal_damping" => SweepParameter::ModalDamping,
            "kp" => SweepParameter::Kp,
            "kv" => SweepParameter::Kv,
            other => {
                return Err(ctx.invalid(
                    "sweep.parameter",
                    format!("{other:?}"),
                    "expected \"eta\", \"payload_scale\", \"modal_damping\", \"kp\" or \"kv\"",
                ));
            }
        };
        if matches!(parameter, SweepParameter::Kp | SweepParameter::Kv)
            && !base.controller_kind.has_joint_pd()
        {
            return Err(ctx.invalid(
                "sweep.parameter",
                format!("{:?}", parameter.as_str()),
                "needs a law with a joint PD (controller.kind = \"none\" and \"lqr\" have none)",
            ));
        }
        if parameter == SweepParameter::Eta
            && !matches!(base.controller_kind, ControllerKind::PointInversion { .. })
        {
            return Err(ctx.invalid(
                "sweep.parameter",
                "\"eta\"",
                "needs controller.kind = \"point-inversion\"",
            ));
        }
        for (key, v) in [("sweep.from", sweep.from), ("sweep.to", sweep.to)] {
            if !v.is_finite() {
                return Err(ctx.invalid(key, v.to_string(), "must be finite"));
            }
        }
        ctx.int_in("sweep.count", sweep.count, 1..=1_000_000, "1..=1000000")?;
        // The sweep's work: runs × samples × (state size / 6), 6 being the paper's two-mode arm.
        let weight = (base.initial_state.len() as f64 / 6.0).max(1.0);
        let work = sweep.count as f64 * (base.settings.periods() + 1) as f64 * weight;
        if work > MAX_SWEEP_SAMPLES {
            return Err(ctx.invalid(
                "sweep.count",
                sweep.count.to_string(),
                format!(
                    "count x samples per run x (states / 6) = {work:.3e} exceeds the limit of {MAX_SWEEP_SAMPLES:e} for one sweep; use fewer runs or shorter ones, or split the sweep into several files"
                ),
            ));
        }
        let n = sweep.count as usize;
        let (a, b) = (sweep.from, sweep.to);
        let values: Vec<f64> = match sweep.draws.as_deref().unwrap_or("grid") {
            "grid" => {
                if sweep.seed.is_some() {
                    return Err(ctx.invalid(
                        "sweep.seed",
                        sweep.seed.unwrap_or_default().to_string(),
                        "only for draws = \"random\"",
                    ));
                }
                (0..n)
                    .map(|i| {
                        if n == 1 {
                            a
                        } else {
                            // (1 − s)a + s b: exact at both ends, whatever the magnitudes.
                            let s = i as f64 / (n - 1) as f64;
                            (1.0 - s) * a + s * b
                        }
                    })
                    .collect()
            }
            "random" => {
                let seed = sweep.seed.unwrap_or(0);
                if seed < 0 {
                    return Err(ctx.invalid(
                        "sweep.seed",
                        seed.to_string(),
                        "must be an integer >= 0",
                    ));
                }
                let mut state = seed as u64;
                (0..n)
                    .map(|_| a + (b - a) * crate::sensor::uniform(&mut state))
                    .collect()
            }
            other => {
                return Err(ctx.invalid(
                    "sweep.draws",
                    format!("{other:?}"),
                    "expected \"grid\" or \"random\"",
                ));
            }
        };
        let metric = sweep.metric.unwrap_or_else(|| "max_tip_x_error".into());
        if !METRICS.contains(&metric.as_str()) {
            return Err(ctx.invalid(
                "sweep.metric",
                format!("{metric:?}"),
                "not a metric of summary.json",
            ));
        }
        let sweep = Self {
            base,
            parameter,
            values,
            metric,
        };
        // A range whose ends no run can use is an input error (found here, by key), not a sweep
        // of refused rows; with one usable end the other values are rows like any other.
        let check = |v: f64| {
            sweep
                .scenario(v)
                .and_then(|s| s.check_buildable(&ctx, true).map_err(|e| e.to_string()))
        };
        let ends: Vec<(&str, f64)> = if n == 1 {
            vec![("sweep.from", a)]
        } else {
            vec![("sweep.from", a), ("sweep.to", b)]
        };
        let refused: Vec<(&str, f64, String)> = ends
            .iter()
            .filter_map(|&(key, v)| check(v).err().map(|e| (key, v, e)))
            .collect();
        if refused.len() == ends.len() {
            let keys: Vec<&str> = refused.iter().map(|r| r.0).collect();
            let values: Vec<String> = refused.iter().map(|r| r.1.to_string()).collect();
            return Err(ctx.invalid(
                &keys.join(", "),
                values.join(", "),
                format!(
                    "no run of the range can start: {} = {} is not admissible: {}",
                    sweep.parameter.as_str(),
                    refused[0].1,
                    refused[0].2
                ),
            ));
        }
        Ok(sweep)
    }

    /// The scenario of run `index`, or why it is invalid.
    fn scenario(&self, value: f64) -> Result<Scenario, String> {
        let mut s = self.base.clone();
        let nominal = s.nominal.beam().parameters();
        match self.parameter {
            SweepParameter::Eta => {
                s.controller_kind = ControllerKind::PointInversion { eta: value }
            }
            SweepParameter::PayloadScale => {
                let plant = s.plant_arm.beam().parameters();
                let beam = Beam::new(BeamParameters {
                    payload_mass: nominal.payload_mass * value,
                    payload_inertia: nominal.payload_inertia * value,
                    ..plant
                })
                .map_err(|e| e.to_string())?;
                s.plant_arm = s.plant_arm.with_beam(beam);
            }
            SweepParameter::ModalDamping => {
                s.plant_arm = s
                    .plant_arm
                    .with_modal_damping(value)
                    .map_err(|e| e.to_string())?
            }
            SweepParameter::Kp => {
                s.gains = Gains::new(value, s.gains.kv()).map_err(|e| e.to_string())?
            }
            SweepParameter::Kv => {
                s.gains = Gains::new(s.gains.kp(), value).map_err(|e| e.to_string())?
            }
        }
        Ok(s)
    }

    fn run_one(&self, value: f64) -> Result<Simulation, SimError> {
        let scenario = self
            .scenario(value)
            .map_err(|reason| SimError::Refused { reason })?;
        scenario.run()
    }

    /// Runs every value on `threads` threads (None: rayon's default, one per core), calling
    /// `progress` after each run. Rows come back in input order, identical for any thread
    /// count; a run that diverges or is refused is a row, not an aborted sweep.
    ///
    /// # Errors
    ///
    /// [`rayon::ThreadPoolBuildError`] when the pool of worker threads cannot be created (the
    /// operating system refuses a thread). Nothing else: a run that cannot start, diverges or fails
    /// is a row, with [`SweepRow::error`] set.
    pub fn run(
        &self,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<SweepRow>, rayon::ThreadPoolBuildError> {
        run_parallel(&self.values, threads, progress, |v| self.run_one(v))
    }

    /// The row indices of shard `shard` of `of` (0 ≤ shard < of): those ≡ shard modulo `of`,
    /// a deterministic 1/`of` of the sweep whatever the machine.
    pub fn shard_indices(&self, shard: usize, of: usize) -> Vec<usize> {
        (0..self.values.len())
            .filter(|i| of > 0 && i % of == shard)
            .collect()
    }

    /// What tells this sweep apart from another: a hash of the validated base scenario (every
    /// key with its default filled in, the file's name left out) and one of the parameter
    /// values in run order. Two files that differ only in layout, comments or defaults written
    /// out have the same fingerprint; any difference in what is run changes it.
    ///
    /// `flexarm sweep --shard` writes it into each shard, and `sweep merge` refuses shards
    /// whose fingerprints differ. The hashes are [`fnv1a64`], stable across platforms and
    /// builds of the same program version (the base is hashed through its `Debug` form, which
    /// a new version of the program may change: shards carry the version too).
    ///
    /// ```
    /// use flexarm_sim::Sweep;
    /// let a = Sweep::from_toml("[controller]\nkind = \"pd\"\n[sweep]\nparameter = \"kp\"\nfrom = 100\nto = 2500\ncount = 3\n", "a.toml")?;
    /// let b = Sweep::from_toml("[sweep]\nparameter = \"kp\"\nfrom = 100\nto = 2500\ncount = 3\n[controller]\nkind = \"pd\"  # same\n", "b.toml")?;
    /// let c = Sweep::from_toml("[controller]\nkind = \"pd\"\n[sweep]\nparameter = \"kp\"\nfrom = 100\nto = 2000\ncount = 3\n", "c.toml")?;
    /// assert_eq!(a.fingerprint(), b.fingerprint());
    /// assert_eq!(a.fingerprint().scenario, c.fingerprint().scenario);
    /// assert_ne!(a.fingerprint().values, c.fingerprint().values);
    /// # Ok::<(), flexarm_sim::ScenarioError>(())
    /// ```
    pub fn fingerprint(&self) -> SweepFingerprint {
        let mut base = self.base.clone();
        base.path = String::new();
        SweepFingerprint {
            scenario: fnv1a64(format!("{base:?}").as_bytes()),
            values: values_fingerprint(&self.values),
        }
    }

    /// [`Sweep::run`] for the rows of shard `shard` of `of` only ([`Sweep::shard_indices`]);
    /// each row keeps its index in the whole sweep, so the shards' rows together are exactly
    /// the rows of [`Sweep::run`].
    ///
    /// # Errors
    ///
    /// As [`Sweep::run`]: only [`rayon::ThreadPoolBuildError`] when the worker threads cannot be
    /// created.
    pub fn run_shard(
        &self,
        shard: usize,
        of: usize,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<SweepRow>, rayon::ThreadPoolBuildError> {
        let indices = self.shard_indices(shard, of);
        let values: Vec<f64> = indices.iter().map(|&i| self.values[i]).collect();
        let mut rows = run_parallel(&values, threads, progress, |v| self.run_one(v))?;
        for (row, &i) in rows.iter_mut().zip(&indices) {
            row.index = i;
        }
        Ok(rows)
    }
}

impl SweepRow {
    /// The row of run `index` with parameter `value` from its result: metrics of the (possibly
    /// partial) run, or the reason it could not start.
    pub fn from_result(index: usize, value: f64, result: Result<Simulation, SimError>) -> Self {
        let mut row = SweepRow {
            index,
            value,
            metrics: None,
            diverged: false,
            stop_time: None,
            error: None,
            samples: 0,
            rhs_evaluations: 0,
        };
        let sim = match result {
            Ok(sim) => sim,
            Err(e) => {
                row.error = Some(e.to_string());
                return row;
            }
        };
        row.metrics = Some(sim.metrics());
        row.samples = sim.stats.samples;
        row.rhs_evaluations = sim.stats.rhs_evaluations;
        if let Some(reason) = sim.termination.reason() {
            row.diverged = matches!(sim.termination, Termination::Diverged { .. });
            row.stop_time = sim.termination.time();
            row.error = Some(if row.diverged {
                reason
            } else {
                format!("solver failed: {reason}")
            });
        }
        row
    }
}

/// Runs `run(value)` for every value on `threads` threads (None: one per core) and returns the
/// rows in input order, identical for any thread count; `progress` is called after each run.
/// The primitive under [`Sweep::run`] and [`CustomSweep::run`].
///
/// # Errors
///
/// [`rayon::ThreadPoolBuildError`] when the pool of worker threads cannot be created; an error of
/// `run` is a row ([`SweepRow::from_result`]), not an error of the sweep.
pub fn run_parallel<F>(
    values: &[f64],
    threads: Option<usize>,
    progress: &(dyn Fn() + Sync),
    run: F,
) -> Result<Vec<SweepRow>, rayon::ThreadPoolBuildError>
where
    F: Fn(f64) -> Result<Simulation, SimError> + Sync,
{
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n.max(1));
    }
    let pool = builder.build()?;
    Ok(pool.install(|| {
        values
            .par_iter()
            .enumerate()
            .map(|(i, &v)| {
                let row = SweepRow::from_result(i, v, run(v));
                progress();
                row
            })
            .collect()
    }))
}

/// A sweep over anything: for each parameter value a closure builds the plant and the
/// controller (a user's own law or plant included), which are simulated on a common reference
/// with common settings, in parallel, rows in input order.
///
/// ```
/// use flexarm_control::{Cycloidal, Gains, Pd};
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_sim::{sweep::CustomSweep, Settings};
/// let arm = Arm::de_luca_siciliano_1989()?;
/// let reference = Cycloidal::de_luca_siciliano_1989();
/// let rows = CustomSweep::new(vec![1000.0, 2500.0], &reference)
///     .settings(Settings { duration: 0.2, ..Settings::default() })
///     .run(|kp| {
///         let model = FlexibleArm::<f64>::new(&arm)?;
///         let law = Pd::new(&model, Gains::new(kp, 100.0)?);
///         Ok((model, law))
///     })?;
/// assert_eq!(rows.len(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct CustomSweep<'a, R> {
    values: Vec<f64>,
    trajectory: &'a R,
    settings: crate::Settings,
    threads: Option<usize>,
    progress: Option<&'a (dyn Fn() + Sync)>,
}

impl<'a, R: Trajectory<f64> + Sync> CustomSweep<'a, R> {
    /// A sweep of `values` on `trajectory` with the default settings.
    pub fn new(values: Vec<f64>, trajectory: &'a R) -> Self {
        Self {
            values,
            trajectory,
            settings: crate::Settings::default(),
            threads: None,
            progress: None,
        }
    }
    /// The settings of every run.
    pub fn settings(mut self, settings: crate::Settings) -> Self {
        self.settings = settings;
        self
    }
    /// Worker threads (default: one per core).
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }
    /// Called after each run.
    pub fn progress(mut self, progress: &'a (dyn Fn() + Sync)) -> Self {
        self.progress = Some(progress);
        self
    }
    /// Builds and runs every value: `build(value)` gives the plant and the controller (an error
    /// makes a refused row).
    ///
    /// # Errors
    ///
    /// [`rayon::ThreadPoolBuildError`] when the pool of worker threads cannot be created; an error
    /// of `build` or of a run's set-up is a refused row ([`SweepRow::error`]), and a run that
    /// diverges is a row with [`SweepRow::diverged`] set.
    pub fn run<P, C, F>(&self, build: F) -> Result<Vec<SweepRow>, rayon::ThreadPoolBuildError>
    where
        P: Plant<f64>,
        C: Controller<f64>,
        F: Fn(f64) -> Result<(P, C), SimError> + Sync,
    {
        let none = || {};
        run_parallel(
            &self.values,
            self.threads,
            self.progress.unwrap_or(&none),
            |v| {
                let (plant, mut controller) = build(v)?;
                Simulation::builder(&plant, &mut controller, self.trajectory)
                    .settings(self.settings)
                    .run()
            },
        )
    }
}

/// The rows as CSV: `index,<parameter>,diverged,stop_time,samples,rhs_evaluations,<metrics…>,error`.
pub fn sweep_csv(parameter: SweepParameter, rows: &[SweepRow]) -> String {
    let mut out = format!(
        "index,{},diverged,stop_time,samples,rhs_evaluations",
        parameter.as_str()
    );
    for m in METRICS {
        out.push(',');
        out.push_str(m);
    }
    out.push_str(",error\n");
    let num = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{}",
            r.index,
            r.value,
            r.diverged,
            num(r.stop_time),
            r.samples,
            r.rhs_evaluations
        ));
        for m in METRICS {
            out.push(',');
            out.push_str(&num(r.metrics.as_ref().and_then(|x| metric_value(x, m))));
        }
        // Quote the message (CSV), doubling inner quotes.
        let e = r.error.as_deref().unwrap_or("").replace('"', "\"\"");
        out.push_str(&format!(",\"{e}\"\n"));
    }
    out
}
