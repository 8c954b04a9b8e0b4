//! The report's section "Two links": the planar two-link benchmark chain of
//! `scenarios/two_link.toml` (after De Luca & Siciliano 1991): its frequencies and how they move
//! with the elbow angle, what its elbow motor acts on, the joint laws on the two-joint move, and
//! the zero dynamics of joint inversion. Every number is computed here.

use flexarm::chain::{Chain, FlexibleChain, joint_zero_dynamics, natural_frequencies};
use flexarm::control::{Gains, JointCycloidal};
use flexarm::sim::chain::ChainMetrics;
use flexarm::sim::scenario::{ChainControllerKind, ChainMotion, ChainScenario};
use flexarm::sim::{Settings, Termination};
use flexarm_plot::figures::{Figure, Series};
use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;

/// Elbow angles (deg) of the frequency figure.
const ELBOW_STEP_DEG: f64 = 5.0;

/// One run of the section's table.
#[derive(Debug, Clone)]
pub struct ChainRun {
    /// The law.
    pub law: &'static str,
    /// T (s) of the move.
    pub duration: f64,
    /// T_s (s).
    pub sample_time: f64,
    /// How it ended.
    pub termination: Termination,
    /// Its metrics.
    pub metrics: ChainMetrics,
    /// max over the links of |w_i(l_i)| / l_i over the run ([`ChainMetrics`]): how far the
    /// model is from small deflections.
    pub deflection_ratio: f64,
    /// Plant evaluations.
    pub rhs_evaluations: u64,
}

/// Everything the section reports.
#[derive(Debug, Clone)]
pub struct TwoLink {
    /// The benchmark chain.
    pub chain: Chain,
    /// Per link: β and the frequencies (Hz) of its clamped-mass problem, and its tip load.
    pub links: Vec<(Vec<f64>, Vec<f64>, f64, f64)>,
    /// (elbow angle deg, locked Hz, free Hz) with two modes per link.
    pub sweep: Vec<(f64, Vec<f64>, Vec<f64>)>,
    /// Locked and free frequencies at the straight configuration with 2, 4 and 8 modes.
    pub convergence: Vec<(usize, Vec<f64>, Vec<f64>)>,
    /// The joints' instantaneous inertias 1/(B⁻¹)_ii at rest with 2, 4 and 8 modes, and the
    /// rigid chain's B_ii.
    pub joint_inertias: Vec<(usize, Vec<f64>)>,
    /// The rigid chain's diagonal B_r,ii(0).
    pub rigid_inertias: Vec<f64>,
    /// max Re of the zero dynamics of joint inversion over the elbow sweep (1/s).
    pub zero_dynamics_max_re: f64,
    /// The runs.
    pub runs: Vec<ChainRun>,
}

/// The move of both joints 0 → 90° in `duration` under `law`, at rest at the start, run as a
/// chain scenario for `duration` + 2 s.
fn run(
    chain: &Chain,
    law: ChainControllerKind,
    duration: f64,
    sample_time: f64,
) -> Result<ChainRun, String> {
    let scenario = ChainScenario {
        chain: chain.clone(),
        initial_theta: vec![0.0; 2],
        initial_theta_dot: vec![0.0; 2],
        motion: ChainMotion::Joints(
            JointCycloidal::new(&[0.0, 0.0], &[FRAC_PI_2; 2], duration)
                .map_err(|e| e.to_string())?,
        ),
        controller: law,
        gains: Gains::de_luca_siciliano_1989(),
        settings: Settings {
            duration: duration + 2.0,
            sample_time,
            ..Settings::default()
        },
    };
    let sim = scenario.run().map_err(|e| e.to_string())?;
    let metrics = sim.metrics();
    Ok(ChainRun {
        law: law.as_str(),
        duration,
        sample_time,
        termination: sim.termination.clone(),
        deflection_ratio: metrics.max_deflection_ratio.unwrap_or(f64::NAN),
        metrics,
        rhs_evaluations: sim.stats.rhs_evaluations,
    })
}

/// Computes the section's numbers (the runs in parallel).
///
/// # Errors
/// A chain or run that cannot be built (a bug: the chain is fixed).
pub fn measure() -> Result<TwoLink, String> {
    let chain = Chain::two_link_benchmark().map_err(|e| e.to_string())?;
    let mut links = Vec::new();
    for i in 0..chain.len() {
        let q = chain.link_modes(i).map_err(|e| e.to_string())?;
        let (m, j) = chain.tip_load(i);
        links.push((q.beta, q.frequency_hz, m, j));
    }
    let mut sweep = Vec::new();
    let mut zero_max = f64::NEG_INFINITY;
    let steps = (180.0 / ELBOW_STEP_DEG) as usize;
    for k in 0..=steps {
        let deg = k as f64 * ELBOW_STEP_DEG;
        let theta = [0.0, deg.to_radians()];
        let f = natural_frequencies(&chain, &theta).map_err(|e| e.to_string())?;
        let z = joint_zero_dynamics(&chain, &theta).map_err(|e| e.to_string())?;
        zero_max = z.iter().map(|(re, _)| *re).fold(zero_max, f64::max);
        sweep.push((deg, f.locked_hz, f.free_hz));
    }
    let mut convergence = Vec::new();
    let mut joint_inertias = Vec::new();
    for m in [2, 4, 8] {
        let c = chain.with_modes(m).map_err(|e| e.to_string())?;
        let f = natural_frequencies(&c, &[0.0, 0.0]).map_err(|e| e.to_string())?;
        convergence.push((m, f.locked_hz, f.free_hz));
        let model = FlexibleChain::<f64>::new(&c).map_err(|e| e.to_string())?;
        let b = model
            .inertia(&vec![0.0; c.dof()])
            .map_err(|e| e.to_string())?;
        let inv = b.try_inverse().ok_or("B(0) is singular")?;
        joint_inertias.push((m, (0..c.len()).map(|i| 1.0 / inv[(i, i)]).collect()));
    }
    let rigid = FlexibleChain::<f64>::new(&chain.rigid()).map_err(|e| e.to_string())?;
    let br = rigid.inertia(&[0.0, 0.0]).map_err(|e| e.to_string())?;
    use ChainControllerKind::{JointInversion, Pd, PdFeedforward};
    let cases: [(ChainControllerKind, f64, f64); 6] = [
        (Pd, 2.0, 1e-3),
        (PdFeedforward, 2.0, 1e-3),
        (JointInversion, 2.0, 1e-3),
        (Pd, 2.0, 2e-5),
        (PdFeedforward, 2.0, 2e-5),
        (JointInversion, 8.0, 1e-3),
    ];
    let runs = std::thread::scope(|scope| {
        let handles: Vec<_> = cases
            .iter()
            .map(|&(law, t, ts)| {
                let chain = &chain;
                scope.spawn(move || run(chain, law, t, ts))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a run's thread panicked".into()))
            })
            .collect::<Result<Vec<_>, _>>()
    })?;
    Ok(TwoLink {
        links,
        sweep,
        convergence,
        joint_inertias,
        rigid_inertias: vec![br[(0, 0)], br[(1, 1)]],
        zero_dynamics_max_re: zero_max,
        runs,
        chain,
    })
}

/// The figure of the locked and free frequencies against the elbow angle.
pub fn figure(t: &TwoLink) -> Figure {
    let mut series = Vec::new();
    for (which, pick) in [("locked", 1usize), ("free", 2)] {
        let count = t.sweep.first().map_or(0, |s| s.1.len());
        for k in 0..count {
            series.push(Series {
                name: format!("{which} {}", k + 1),
                points: t
                    .sweep
                    .iter()
                    .map(|(deg, locked, free)| (*deg, if pick == 1 { locked[k] } else { free[k] }))
                    .collect(),
            });
        }
    }
    Figure {
        file: "two_link_frequencies.svg".into(),
        title:
            "Two-link benchmark: natural frequencies against the elbow angle (two modes per link)"
                .into(),
        x_label: "elbow angle theta_2 [deg]".into(),
        y_label: "frequency [Hz]".into(),
        series,
        x_range: Some((0.0, 180.0)),
    }
}

fn list(v: &[f64], digits: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.digits$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn outcome(t: &Termination) -> String {
    match t {
        Termination::Completed => "completed".into(),
        Termination::Diverged { time, .. } => format!("diverged at {time:.3} s"),
        other => format!("stopped at {:.3} s", other.time().unwrap_or(f64::NAN)),
    }
}

/// The section of REPORT.md.
pub fn section(t: &Result<TwoLink, String>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\n## Two links\n");
    let t = match t {
        Ok(t) => t,
        Err(e) => {
            let _ = writeln!(s, "The computations of this section failed: {e}");
            return s;
        }
    };
    let _ = writeln!(
        s,
        "The paper's one-link arm is its \"first step towards general multi-link arms\". `scenarios/two_link.toml` holds the planar two-link benchmark (SI units, after De Luca & Siciliano 1991): l₁ = l₂ = 0.5 m, ρA = 0.2 kg/m, EI = 1 N·m², two clamped-mass modes per link, rotor inertias Jh₁ = Jh₂ = 0.1 kg·m², elbow hub mass 1 kg, payload 0.1 kg and 0.0005 kg·m², horizontal plane, no damping. Each link's modes carry at its tip everything beyond it (`flexarm modes --arm scenarios/two_link.toml`); the model (`flexarm::chain::FlexibleChain`) keeps every body's kinetic energy exactly in the assumed-mode kinematics except each link's own ½α̇²∫ρA w² dx, as the paper's one-link model does, so that a one-link chain is the one-link model (tested to 1e-10 along a trajectory).\n"
    );
    let _ = writeln!(
        s,
        "| link | tip mass [kg] | tip inertia [kg m²] | β | clamped-mass frequencies [Hz] |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- |");
    for (i, (beta, f, m, j)) in t.links.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {m:.4} | {j:.6} | {} | {} |",
            i + 1,
            list(beta, 6),
            list(f, 4)
        );
    }
    let _ = writeln!(
        s,
        "\nNatural frequencies of the chain linearized at rest (joints locked, and torque-free without the two rigid-body zeros), against the number of modes per link at θ₂ = 0; the chain's tests check the eight-mode values against an independent finite-element model of the two inextensible beams (Hermite elements, at four elbow angles) to 2e-8 (locked) and 5e-7 (free):\n"
    );
    let _ = writeln!(s, "| modes per link | locked [Hz] | free [Hz] |");
    let _ = writeln!(s, "| --- | --- | --- |");
    for (m, l, f) in &t.convergence {
        let _ = writeln!(s, "| {m} | {} | {} |", list(l, 4), list(f, 4));
    }
    let two = &t.convergence[0];
    let eight = &t.convergence[2];
    let _ = writeln!(
        s,
        "\nWith the scenario's two modes per link the locked frequencies are within {:.1e} of the converged ones, but the fourth free frequency is {:.0} % high ({:.2} Hz against {:.2} Hz): two clamped-mass modes per link cannot represent the torque-free chain's fourth mode. `two_link_frequencies.svg` (beside this file) shows how the frequencies move with the elbow angle; from θ₂ = 0° to 90° the first locked frequency goes from {:.4} to {:.4} Hz and the first free one from {:.4} to {:.4} Hz.\n",
        two.1
            .iter()
            .zip(&eight.1)
            .map(|(a, b)| a / b - 1.0)
            .fold(0.0, f64::max),
        100.0 * (two.2[3] / eight.2[3] - 1.0),
        two.2[3],
        eight.2[3],
        t.sweep[0].1[0],
        t.sweep[t.sweep.len() / 2].1[0],
        t.sweep[0].2[0],
        t.sweep[t.sweep.len() / 2].2[0],
    );
    let _ = writeln!(
        s,
        "**The elbow motor acts on almost no inertia.** Its torque turns link 2 and reacts on link 1's tip, whose rotation carries no rotary inertia in this model: the elbow hub is a point mass whose stator has no inertia (the benchmark's Jh₂ turns with link 2) and the Euler–Bernoulli link has none. The joint's instantaneous inertia 1/(B⁻¹)₂₂ at rest is {} kg·m² with 2, 4 and 8 modes per link — it vanishes as the model is refined, a consequence of that modelling choice (a stator inertia J_s at the elbow would keep it above about J_s) — against the rigid chain's B_r,22 = {:.4} kg·m² (the shoulder's 1/(B⁻¹)₁₁ tends to Jh₁ = 0.1). A joint PD designed on the rigid chain (gains k_p B̂, k_v B̂, B̂ = diag B_r(0), the paper's design for one link) closes a sampled rate loop on that inertia, stable only for T_s < 2 (1/(B⁻¹)₂₂)/(k_v B̂₂₂) = {:.1} µs with two modes (a test runs it at 0.8 and 1.25 times that: stable, then diverging). At the paper's 1 ms both PD laws diverge within 10 ms; the table also runs them at 20 µs.\n",
        t.joint_inertias
            .iter()
            .map(|(_, v)| format!("{:.3e}", v[1]))
            .collect::<Vec<_>>()
            .join(", "),
        t.rigid_inertias[1],
        2.0 * t.joint_inertias[0].1[1] / (100.0 * t.rigid_inertias[1]) * 1e6,
    );
    let _ = writeln!(
        s,
        "Both joints 0 → 90° on the cycloid in T = 2 s (and 8 s), k_p = 2500, k_v = 100, Dopri5 between samples, T + 2 s runs. Tip error: the distance between the tip and the rigid chain's tip at the reference angles; \"after\" is t > T (the residual vibration); max w/l the largest link-tip deflection relative to its link (summary.json's `max_deflection_ratio`; link 1's in every run here).\n"
    );
    let _ = writeln!(
        s,
        "| law | T [s] | T_s | outcome | joint errors [deg] | tip error during [m] | after [m] | max w/l | max abs u [N m] | RHS evaluations |"
    );
    let _ = writeln!(
        s,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for r in &t.runs {
        let m = &r.metrics;
        let opt = |v: Option<f64>| v.map_or("—".into(), |x| format!("{x:.4}"));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {:.3} | {} | {} |",
            r.law,
            r.duration,
            if r.sample_time >= 1e-3 {
                format!("{} ms", r.sample_time * 1e3)
            } else {
                format!("{} µs", r.sample_time * 1e6)
            },
            outcome(&r.termination),
            if r.termination.is_completed() {
                list(&m.joint_error_deg, 4)
            } else {
                "—".into()
            },
            if r.termination.is_completed() {
                opt(m.max_tip_error_during)
            } else {
                "—".into()
            },
            if r.termination.is_completed() {
                opt(m.max_tip_error_after)
            } else {
                "—".into()
            },
            r.deflection_ratio,
            if r.termination.is_completed() {
                list(&m.abs_torque, 3)
            } else {
                "—".into()
            },
            r.rhs_evaluations
        );
    }
    let fast = t
        .runs
        .iter()
        .find(|r| r.law == "joint-inversion" && r.duration == 2.0);
    let slow = t
        .runs
        .iter()
        .find(|r| r.law == "joint-inversion" && r.duration == 8.0);
    if let (Some(f), Some(w)) = (fast, slow) {
        let _ = writeln!(
            s,
            "\n**The benchmark move is outside the model's range.** The chain's first locked frequency is {:.2} Hz, so the 2 s move lasts less than one period of it: under joint inversion link 1's tip deflects to {:.0} % of its length, far beyond the small deflections (and small tip slopes, which turn link 2's frame) the assumed-mode kinematics rest on. Its tip errors are the model's, not a real arm's. In 8 s the deflection stays at {:.1} % and the residual tip vibration is {:.4} m. Joint inversion tracks both joints to the sample-and-hold error (first order in T_s: halving T_s halves it, a test), and its zero dynamics are the locked chain's vibration: marginally stable without damping at every elbow angle (largest real part {:.1e} 1/s over 0–180°), asymptotically with modal damping.\n",
            t.sweep[0].1[0],
            100.0 * f.deflection_ratio,
            100.0 * w.deflection_ratio,
            w.metrics.max_tip_error_after.unwrap_or(f64::NAN),
            t.zero_dynamics_max_re,
        );
    }
    let _ = writeln!(
        s,
        "Run one yourself with `flexarm run scenarios/two_link.toml --out DIR` (`controller.kind` = `\"pd\"`, `\"pd-feedforward\"`, `\"joint-inversion\"` or `\"none\"`)."
    );
    s
}
