//! The report's section "What the paper's analysis misses" (issue 13, item 6): η* as a function
//! of the number of modes, the exact beam's answer on minimum phase, the growth rates of the
//! sampled (1 ms zero-order hold) loops, and the paper's η = 0.9 ft run extended beyond its 4 s
//! horizon. Every number is computed by this run.

use crate::analysis::{ExactArm, Output, SampledLoop};
use crate::control::{Controller, Gains, InversionOptions, JointInversion, Pd, PointInversion};
use crate::dynamics::{Arm, FlexibleArm};
use crate::sim::{Scenario, SimError};
use std::fmt::Write as _;

/// A law of the sampled-data table.
type Law = Box<dyn Controller<f64>>;

/// Inversion options that allow point inversion at any η (the sampled-data analysis looks at
/// η = 0.9 ft whatever η* of the model is).
fn beyond_eta_star() -> InversionOptions {
    InversionOptions {
        allow_unstable: true,
        ..InversionOptions::default()
    }
}

/// The numbers of modes of the η* table.
const MODES: [usize; 7] = [2, 4, 8, 16, 32, 64, 200];

/// How long the extended η = 0.9 ft run may go (s).
const EXTENDED_HORIZON: f64 = 300.0;

/// The section's markdown, from the benchmark arm and the text of the paper's η = 0.9 ft
/// scenario. A quantity that cannot be computed is reported as such, not hidden.
pub fn section(arm: &Arm, point_inversion_0p9: &str) -> String {
    // The paper's two-mode model, which every law below is designed on.
    let nominal = FlexibleArm::<f64>::new(arm).map_err(|e| e.to_string());
    let mut s = String::new();
    let _ = writeln!(s, "\n## What the paper's analysis misses\n");
    let _ = writeln!(
        s,
        "η* — the first zero of Γ(η), below which point inversion has stable zero dynamics — is a property of the truncation, not of the arm. The m-mode model of the same benchmark arm (clamped-mass modes, the first two those of the runs above):\n"
    );
    let _ = writeln!(s, "| modes m | η* [ft] | m·η* [ft] |");
    let _ = writeln!(s, "| --- | --- | --- |");
    for m in MODES {
        let cell = FlexibleArm::<f64>::new(&arm.with_modes(m))
            .map_err(|e| e.to_string())
            .and_then(|model| model.eta_star().map_err(|e| e.to_string()));
        match cell {
            Ok(Some(e)) => {
                let _ = writeln!(s, "| {m} | {e:.4} | {:.3} |", m as f64 * e);
            }
            Ok(None) => {
                let _ = writeln!(s, "| {m} | none | — |");
            }
            Err(e) => {
                let _ = writeln!(s, "| {m} | not computed: {e} | — |");
            }
        }
    }
    let _ = writeln!(
        s,
        "\nThe first zero shrinks roughly like 1/m; the paper's 0.934 ft is close to the four-mode value. The exact (infinite-dimensional) transfer function from the hub torque to y(η) (`flexarm zeros --exact`, crate `flexarm-analysis`) says why: for every η > 0 it has a zero pair ±σ(η) on the real axis, so no link point but the hub is minimum phase; σ η² tends to 2π²√(EI/ρA) as η → 0. A truncated model shows that zero only once its highest mode reaches σ, and looks minimum phase below:\n"
    );
    match ExactArm::new(*arm.beam(), arm.hub_inertia()) {
        Ok(exact) => {
            let _ = writeln!(s, "| η [ft] | smallest real zero σ of the exact y(η) [1/s] | highest mode of the 2-mode model [rad/s] | real zero of the 2-mode model [1/s] |");
            let _ = writeln!(s, "| --- | --- | --- | --- |");
            let two = nominal.as_ref().ok();
            let top = two.map(FlexibleArm::fastest_mode_frequency);
            for eta in [0.5, 0.9, 1.887, 3.0, arm.beam().length()] {
                let sigma = exact
                    .zeros(Output::Point(eta), 1e5)
                    .ok()
                    .and_then(|z| z.real_axis.first().copied());
                let truncated = two.and_then(|m| m.zero_dynamics(eta).ok()).map(|z| {
                    z.eigenvalues
                        .iter()
                        .filter(|l| l.re > 0.0 && l.im.abs() <= 1e-9 * l.re)
                        .map(|l| l.re)
                        .fold(f64::INFINITY, f64::min)
                });
                let _ = writeln!(
                    s,
                    "| {eta} | {} | {} | {} |",
                    sigma.map_or("not found".into(), |v| format!("{v:.2}")),
                    top.map_or("—".into(), |v| format!("{v:.1}")),
                    match truncated {
                        Some(v) if v.is_finite() => format!("{v:.2}"),
                        Some(_) => "none (looks minimum phase)".into(),
                        None => "— (singular zero dynamics)".into(),
                    }
                );
            }
        }
        Err(e) => {
            let _ = writeln!(s, "(exact model not computed: {e})");
        }
    }
    let _ = writeln!(
        s,
        "\nSo \"point inversion is stable for η < η*\" holds for the two-mode model the controller is designed on, not for the arm: the closed loop is stable in the runs above because the plant is that same two-mode model.\n"
    );
    // The sampled loops at the paper's 1 ms, linearized at rest.
    let _ = writeln!(
        s,
        "That stability statement is also a continuous-time one. Linearized at rest and discretized exactly with the 1 ms zero-order hold (`flexarm stability --sample-time 0.001`, `flexarm_analysis::SampledLoop`), the paper's loops give:\n"
    );
    let _ = writeln!(s, "| law | spectral radius of the sampled loop | growth rate σ [1/s] | dominant mode [Hz] | max Re of the continuous loop [1/s] |");
    let _ = writeln!(s, "| --- | --- | --- | --- | --- |");
    match &nominal {
        Ok(model) => {
            let gains = Gains::de_luca_siciliano_1989();
            let laws: Vec<(&str, Result<Law, String>)> = vec![
                ("PD", Ok(Box::new(Pd::new(model, gains)))),
                (
                    "closed-loop joint inversion",
                    JointInversion::closed_loop(model, gains, InversionOptions::default())
                        .map(|l| Box::new(l) as Law)
                        .map_err(|e| e.to_string()),
                ),
                (
                    "point inversion, η = 0.9 ft",
                    PointInversion::new(model, 0.9, gains, beyond_eta_star())
                        .map(|l| Box::new(l) as Law)
                        .map_err(|e| e.to_string()),
                ),
            ];
            for (name, law) in laws {
                let row = law.and_then(|mut l| {
                    SampledLoop::new(model, &mut *l, 1e-3).map_err(|e| e.to_string())
                });
                let _ = match row {
                    Ok(sl) => writeln!(
                        s,
                        "| {name} | {:.9} | {:+.4e} | {:.3} | {} |",
                        sl.spectral_radius(),
                        sl.growth_rate(),
                        sl.dominant_frequency() / std::f64::consts::TAU,
                        real_part_text(sl.continuous_max_real_part())
                    ),
                    Err(e) => writeln!(s, "| {name} | not computed: {e} | | | |"),
                };
            }
        }
        Err(e) => {
            let _ = writeln!(s, "| (model not built: {e}) | | | | |");
        }
    }
    let _ = writeln!(
        s,
        "\nWhat restores stability of the sampled point-inversion loop at η = 0.9 ft (the law designed on the undamped two-mode model; `crates/flexarm-analysis/tests/restore.rs`): a ten times faster rate does not (σ falls roughly with T_s but stays positive), passive damping in the plant does:\n"
    );
    let _ = writeln!(s, "| plant modal damping c | sample time | σ [1/s] |");
    let _ = writeln!(s, "| --- | --- | --- |");
    for (c, ts) in [(0.0, 1e-3), (0.0, 1e-4), (0.02, 1e-3), (0.2, 1e-3)] {
        let sigma = arm
            .with_modal_damping(c)
            .map_err(|e| e.to_string())
            .and_then(|damped| FlexibleArm::<f64>::new(&damped).map_err(|e| e.to_string()))
            .and_then(|plant| {
                let nominal = nominal.as_ref().map_err(Clone::clone)?;
                let mut law = PointInversion::new(
                    nominal,
                    0.9,
                    Gains::de_luca_siciliano_1989(),
                    beyond_eta_star(),
                )
                .map_err(|e| e.to_string())?;
                SampledLoop::new(&plant, &mut law, ts)
                    .map(|l| l.growth_rate())
                    .map_err(|e| e.to_string())
            });
        let _ = writeln!(
            s,
            "| {c} | {} ms | {} |",
            ts * 1e3,
            sigma.map_or_else(|e| format!("not computed: {e}"), |v| format!("{v:+.4e}"))
        );
    }
    let _ = writeln!(
        s,
        "\nThe continuous-time loops of both inversions are marginally stable (undamped zero dynamics); sampled, point inversion grows at every η tested in (0, η*) (0.05 to 1.8 ft, `crates/flexarm-analysis/tests/sampled.rs`) and joint inversion very slowly (σ roughly proportional to T_s). PD, designed on the rigid arm, is damped.\n"
    );
    // The paper's η = 0.9 ft run beyond its 4 s horizon.
    let extended = Scenario::from_toml(point_inversion_0p9, "scenarios/point_inversion_0p9.toml")
        .map_err(|e| e.to_string())
        .and_then(|mut sc| {
            sc.settings.duration = EXTENDED_HORIZON;
            sc.settings.record_every = 1000;
            match sc.run() {
                Ok(_) => Ok(None),
                Err(SimError::Diverged { t, reason, .. }) => Ok(Some((t, reason))),
                Err(e) => Err(e.to_string()),
            }
        });
    let _ = match extended {
        Ok(Some((t, reason))) => writeln!(
            s,
            "The paper's η = 0.9 ft run, extended beyond its 4 s horizon (same scenario, 1 ms zero-order hold), diverges at t = {t:.3} s ({reason}): the sampled loop of point inversion is unstable although the continuous-time design is stable below η*."
        ),
        Ok(None) => writeln!(
            s,
            "The paper's η = 0.9 ft run, extended to {EXTENDED_HORIZON} s, does not diverge."
        ),
        Err(e) => writeln!(s, "The extended η = 0.9 ft run could not be made: {e}"),
    };
    s
}

/// A largest real part of the continuous loop for the report: the undamped inversion loops have
/// poles exactly on the imaginary axis (their zero dynamics), which the eigensolver returns with
/// a real part of round-off size and either sign; those print as 0 rather than as noise that
/// changes sign with the last bit of the model.
fn real_part_text(x: f64) -> String {
    if x.abs() < 1e-9 {
        "0 (to round-off)".to_string()
    } else {
        format!("{x:+.1e}")
    }
}
