//! `flexarm compare`: every law on the paper's move, side by side, for payload scales 0.7, 1.0
//! and 1.3 of the nominal (the controller always on the nominal model), written as
//! `compare.md`, `compare.csv` and `compare.svg`.
//!
//! Each row is one run of a scenario built from TOML text (`[plant] payload_scale`,
//! `[trajectory] shaper`, `[controller] kind`), 2 s longer than its reference (shaping
//! included), so every number is produced by the run, none typed in.

use flexarm::dynamics::Arm;
use flexarm::sim::{Metrics, Scenario, Simulation, Termination};
use flexarm_plot::figures::{Figure, Series};
use std::fmt::Write as _;

/// One law of the table: its name, the `[controller]` table and the shaper.
struct Law {
    name: &'static str,
    controller: &'static str,
    shaper: Option<&'static str>,
}

/// The readings of the two estimated laws (`scenarios/joint_inversion_estimated.toml`): a
/// hub encoder and a strain gauge 0.1 ft from the hub, through a steady-state Kalman filter.
macro_rules! readings {
    ($counts:literal) => {
        concat!(
            "\n[[measurement]]\nkind = \"encoder\"\ncounts_per_rev = ",
            $counts,
            "\n[[measurement]]\nkind = \"strain\"\nposition = 0.1\nnoise_std = 1e-4\n",
            "[estimator]\nkind = \"kalman\"\nprocess_noise = 0.1"
        )
    };
}

const LAWS: [Law; 10] = [
    Law {
        name: "PD",
        controller: "kind = \"pd\"",
        shaper: None,
    },
    Law {
        name: "PD + feedforward",
        controller: "kind = \"pd-feedforward\"",
        shaper: None,
    },
    Law {
        name: "joint inversion (closed loop)",
        controller: "kind = \"joint-inversion\"",
        shaper: None,
    },
    Law {
        name: "joint inversion (open loop)",
        controller: "kind = \"joint-inversion-open-loop\"",
        shaper: None,
    },
    Law {
        name: "point inversion, eta = 0.9 ft",
        controller: "kind = \"point-inversion\"\neta = 0.9",
        shaper: None,
    },
    Law {
        name: "stable inversion, tip",
        controller: "kind = \"stable-inversion\"\neta = TIP",
        shaper: None,
    },
    Law {
        name: "PD + feedforward, ZVD-shaped",
        controller: "kind = \"pd-feedforward\"",
        shaper: Some("zvd"),
    },
    Law {
        name: "joint inversion, ZVD-shaped",
        controller: "kind = \"joint-inversion\"",
        shaper: Some("zvd"),
    },
    Law {
        name: "joint inversion from a Kalman filter (encoder 4096, gauge)",
        controller: concat!("kind = \"joint-inversion\"", readings!(4096)),
        shaper: None,
    },
    Law {
        name: "LQG (Kalman, encoder 16384, gauge)",
        controller: concat!("kind = \"lqr\"", readings!(16384)),
        shaper: None,
    },
];

/// The payload scales of the table.
pub const PAYLOAD_SCALES: [f64; 3] = [0.7, 1.0, 1.3];

/// How long each run goes on after its reference ends (s): the residual-vibration window.
pub const AFTER: f64 = 2.0;

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The law.
    pub law: String,
    /// The plant's payload scale (the controller keeps the nominal payload).
    pub payload_scale: f64,
    /// max |tip-x error| while the reference moves, t ≤ T (ft):
    /// [`Metrics::max_tip_x_error_during`].
    pub max_tip_error: f64,
    /// Residual tip vibration: max |tip-x error| over the 2 s after the reference ends (ft):
    /// [`Metrics::max_tip_x_error_after`].
    pub residual_tip_vibration: f64,
    /// max |y(L) − y_d| over the run, y(L) = θ + w(L)/L (deg).
    pub max_tip_angle_error_deg: f64,
    /// Peak |u| (ft·lb): [`Metrics::max_abs_torque`].
    pub peak_torque: f64,
    /// The move: from the first sample (−t_pre for stable inversion) to the end of the shaped
    /// reference, plus the post-actuation of stable inversion (as long as its pre-actuation) (s).
    pub move_duration: f64,
    /// Whether the run diverged (then its numbers are of the partial run).
    pub diverged: bool,
}

/// The `[arm]` table of `arm` (for a user's `--arm FILE`), keys as in the README.
fn arm_table(arm: &Arm) -> String {
    let b = arm.beam();
    format!(
        "[arm]\nlength = {:?}\nmass_per_length = {:?}\nflexural_rigidity = {:?}\npayload_mass = {:?}\npayload_inertia = {:?}\nhub_inertia = {:?}\nmodes = {}\nmode_basis = \"{}\"\nmodal_damping = {:?}\n",
        b.length(),
        b.mass_per_length(),
        b.flexural_rigidity(),
        b.payload_mass(),
        b.payload_inertia(),
        arm.hub_inertia(),
        arm.modes(),
        arm.basis(),
        arm.modal_damping()
    )
}

/// Runs every law at every payload scale on `arm` (None: the benchmark arm), in parallel.
///
/// ```no_run
/// let rows = flexarm_cli::compare::compare(None).map_err(|e| e.to_string())?;
/// let stable = rows.iter().find(|r| r.law == "stable inversion, tip" && r.payload_scale == 1.0);
/// assert!(stable.is_some_and(|r| r.max_tip_error < 1.5e-3));
/// print!("{}", flexarm_cli::compare::markdown(&rows, "benchmark arm"));
/// # Ok::<(), String>(())
/// ```
pub fn compare(arm: Option<&Arm>) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let head = arm.map(arm_table).unwrap_or_default();
    let tip = arm.map_or(4.0, |a| a.beam().length());
    let mut jobs = Vec::new();
    for law in &LAWS {
        for &scale in &PAYLOAD_SCALES {
            jobs.push((law, scale));
        }
    }
    use rayon::prelude::*;
    jobs.par_iter()
        .map(|(law, scale)| run_one(&head, tip, law, *scale).map_err(|e| e.to_string()))
        .collect::<Result<Vec<Row>, String>>()
        .map_err(Into::into)
}

fn run_one(head: &str, tip: f64, law: &Law, scale: f64) -> Result<Row, Box<dyn std::error::Error>> {
    let shaper = law
        .shaper
        .map_or(String::new(), |s| format!("shaper = \"{s}\"\n"));
    let controller = law.controller.replace("TIP", &format!("{tip:?}"));
    let base = format!(
        "{head}[plant]\npayload_scale = {scale:?}\n[trajectory]\n{shaper}[controller]\n{controller}\n"
    );
    let mut scenario = Scenario::from_toml(&base, "compare")?;
    let end = flexarm::control::Trajectory::duration(&scenario.trajectory).unwrap_or(2.0);
    scenario.settings.duration = end + AFTER;
    let sim = scenario.run()?;
    Ok(row(law.name, scale, &sim, end, tip))
}

fn row(name: &str, scale: f64, sim: &Simulation, end: f64, tip: f64) -> Row {
    let r = &sim.record;
    let m = Metrics::of(r, Some(end));
    let start = r.t.first().copied().unwrap_or(0.0);
    // The tip angle y(L) = θ + w(L)/L against y_d, whichever output the law controls (the
    // record's output is y(η) of the law's own η): the link length is the table's, not the
    // record's, so this column is computed here.
    let angle = (0..r.len())
        .map(|k| {
            (r.theta[k] + r.tip_deflection[k] / tip - r.output_ref[k])
                .abs()
                .to_degrees()
        })
        .fold(0.0, f64::max);
    Row {
        law: name.into(),
        payload_scale: scale,
        max_tip_error: m.max_tip_x_error_during.unwrap_or(0.0),
        residual_tip_vibration: m.max_tip_x_error_after.unwrap_or(0.0),
        max_tip_angle_error_deg: angle,
        peak_torque: m.max_abs_torque,
        move_duration: end - start + if start < 0.0 { -start } else { 0.0 },
        diverged: matches!(sim.termination, Termination::Diverged { .. }),
    }
}

/// `compare.md`: the table with its definitions.
pub fn markdown(rows: &[Row], arm_label: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Every law on the paper's move ({arm_label})\n");
    let _ = writeln!(
        s,
        "The paper's 90° cycloidal move in 2 s, 1 ms zero-order hold, Dopri5; the controller on the nominal model, the plant's payload scaled. Each run goes on {AFTER} s after its reference ends (shaping included). Produced by `flexarm compare`; every number is measured by the run.\n"
    );
    let _ = writeln!(
        s,
        "| law | payload scale | max tip-x error during the move [ft] | residual tip vibration [ft] | max abs(y(L) − y_d) [deg] | peak abs(u) [ft·lb] | move duration [s] | diverged |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.3} | {:.3} | {} |",
            r.law,
            r.payload_scale,
            r.max_tip_error,
            r.residual_tip_vibration,
            r.max_tip_angle_error_deg,
            r.peak_torque,
            r.move_duration,
            if r.diverged { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        s,
        "\nResidual tip vibration: max abs(tip-x error) over the {AFTER} s after the reference ends. y(L) = θ + w(L)/L is the tip angle, y_d the reference. The move duration runs from the first sample (−t_pre for stable inversion, whose pre-actuation starts before the motion) to the end of the shaped reference, plus stable inversion's post-actuation (as long as its pre-actuation). Where each method breaks: stable inversion needs the whole future of y_d (and a pre-actuation window); shapers lengthen the move by one period of each shaped mode; point inversion beyond η* and every sampled inversion of an undamped arm grow slowly (REPORT.md, \"What the paper's analysis misses\"). The last two laws run from a Kalman filter on the nominal model, reading an encoder and a strain gauge (REPORT.md, \"From measurements\"): the filter's model is as wrong as the controller's when the payload changes, and LQG, which trades joint tracking during the move for damping, is still settling during the first of the {AFTER} s counted here (its residual over the second is in the report)."
    );
    s
}

/// `compare.csv`.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "law,payload_scale,max_tip_error,residual_tip_vibration,max_tip_angle_error_deg,peak_torque,move_duration,diverged\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "\"{}\",{},{},{},{},{},{},{}",
            r.law,
            r.payload_scale,
            r.max_tip_error,
            r.residual_tip_vibration,
            r.max_tip_angle_error_deg,
            r.peak_torque,
            r.move_duration,
            r.diverged
        );
    }
    s
}

/// `compare.svg`: log₁₀ of the residual tip vibration against the payload scale, one line per
/// law.
pub fn figure(rows: &[Row]) -> Figure {
    let mut series: Vec<Series> = Vec::new();
    for r in rows {
        let p = (r.payload_scale, r.residual_tip_vibration.max(1e-12).log10());
        match series.iter_mut().find(|s| s.name == r.law) {
            Some(s) => s.points.push(p),
            None => series.push(Series {
                name: r.law.clone(),
                points: vec![p],
            }),
        }
    }
    Figure {
        file: "compare.svg".into(),
        title: "Residual tip vibration of every law (2 s after the move)".into(),
        x_label: "payload scale of the plant".into(),
        y_label: "log10 residual tip vibration [ft]".into(),
        series,
        x_range: Some((0.65, 1.35)),
    }
}
