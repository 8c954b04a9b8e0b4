//! The report's section "What the paper's analysis misses": η* as a function
//! of the number of modes, the exact beam's answer on minimum phase, the growth rates of the
//! sampled (1 ms zero-order hold) loops, and the paper's η = 0.9 ft run extended beyond its 4 s
//! horizon. Every number is computed by this run.

use flexarm::analysis::{ExactArm, Output, SampledLoop, StabilityMap, sampled_zeros};
use flexarm::control::{Controller, Gains, InversionOptions, JointInversion, Pd, PointInversion};
use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm::sim::{Scenario, Termination};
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

/// The modal damping of the plant of the second stability map (a tenth of the paper's F).
pub const MAP_DAMPING: f64 = 0.02;

/// The two stability maps of the report (default grid of [`StabilityMap::builder`]: η = 0 …
/// 2.5 ft, T_s = 0.1 … 10 ms), both for the laws designed on the undamped two-mode `model`:
/// on that model itself, and on a plant with modal damping [`MAP_DAMPING`].
pub fn stability_maps(model: &FlexibleArm<f64>) -> Result<(StabilityMap, StabilityMap), String> {
    let undamped = StabilityMap::builder(model)
        .compute()
        .map_err(|e| e.to_string())?;
    let plant = model
        .arm()
        .with_modal_damping(MAP_DAMPING)
        .map_err(|e| e.to_string())
        .and_then(|a| FlexibleArm::<f64>::new(&a).map_err(|e| e.to_string()))?;
    let damped = StabilityMap::builder(model)
        .plant(&plant)
        .compute()
        .map_err(|e| e.to_string())?;
    Ok((undamped, damped))
}

/// The section's markdown, from the benchmark arm and the text of the paper's η = 0.9 ft
/// scenario. A quantity that cannot be computed is reported as such, not hidden.
///
/// `maps` are the two maps of [`stability_maps`] (or why they could not be computed).
pub fn section(
    arm: &Arm,
    point_inversion_0p9: &str,
    maps: Result<(&StabilityMap, &StabilityMap), &str>,
) -> String {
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
            let _ = writeln!(
                s,
                "| η [ft] | smallest real zero σ of the exact y(η) [1/s] | highest mode of the 2-mode model [rad/s] | real zero of the 2-mode model [1/s] |"
            );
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
    damped_zero_table(&mut s, arm);
    let _ = writeln!(
        s,
        "\nSo \"point inversion is stable for η < η*\" holds for the two-mode model the controller is designed on, not for the arm: the closed loop is stable in the runs above because the plant is that same two-mode model.\n"
    );
    // The sampled loops at the paper's 1 ms, linearized at rest.
    let _ = writeln!(
        s,
        "That stability statement is also a continuous-time one. Linearized at rest and discretized exactly with the 1 ms zero-order hold (`flexarm stability --sample-time 0.001`, `flexarm_analysis::SampledLoop`), the paper's loops give:\n"
    );
    let _ = writeln!(
        s,
        "| law | spectral radius of the sampled loop | growth rate σ [1/s] | dominant mode [Hz] | max Re of the continuous loop [1/s] |"
    );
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
        "\nWhat restores stability of the sampled point-inversion loop at η = 0.9 ft (the law designed on the undamped two-mode model; `crates/flexarm-analysis/tests/analysis/restore.rs`): a ten times faster rate does not (σ falls roughly with T_s but stays positive), passive damping in the plant does:\n"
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
        "\nThe continuous-time loops of both inversions are marginally stable (undamped zero dynamics); sampled, point inversion grows at every η tested in (0, η*) (0.05 to 1.8 ft, `crates/flexarm-analysis/tests/analysis/sampled.rs`) and joint inversion very slowly (σ roughly proportional to T_s). PD, designed on the rigid arm, is damped.\n"
    );
    map_paragraphs(&mut s, arm, maps);
    // The paper's η = 0.9 ft run beyond its 4 s horizon.
    let extended = Scenario::from_toml(point_inversion_0p9, "scenarios/point_inversion_0p9.toml")
        .map_err(|e| e.to_string())
        .and_then(|mut sc| {
            sc.settings.duration = EXTENDED_HORIZON;
            sc.settings.record_every = 1000;
            match sc.run().map(|sim| sim.termination) {
                Ok(Termination::Diverged { time, reason }) => Ok(Some((time, reason))),
                // A solver failure or an exhausted budget says nothing about divergence.
                Ok(t @ (Termination::SolverFailed { .. } | Termination::BudgetExceeded { .. })) => {
                    Err(t.to_string())
                }
                Ok(_) => Ok(None),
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

/// Index of the grid value nearest to `v`.
fn nearest(grid: &[f64], v: f64) -> Option<usize> {
    (0..grid.len()).min_by(|&a, &b| (grid[a] - v).abs().total_cmp(&(grid[b] - v).abs()))
}

/// The paragraphs on the stability maps and on the inversion designed on the sampled model.
fn map_paragraphs(s: &mut String, arm: &Arm, maps: Result<(&StabilityMap, &StabilityMap), &str>) {
    let (undamped, damped) = match maps {
        Ok(m) => m,
        Err(e) => {
            let _ = writeln!(s, "The stability maps could not be computed: {e}\n");
            return;
        }
    };
    let (etas, times) = (undamped.etas(), undamped.sample_times());
    let (lo, hi) = (0..times.len())
        .flat_map(|t| (1..etas.len()).map(move |e| (t, e)))
        .map(|(t, e)| undamped.growth_rate(t, e))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let _ = writeln!(
        s,
        "Over the whole (η, T_s) plane (`stability_map.svg`, `stability_map_damped.svg` beside this report; `flexarm_analysis::StabilityMap`, η = {} … {} ft, T_s = {} … {} ms, laws designed on the undamped two-mode model): on that model itself every η > 0 grows at every sample time (σ from {lo:.2e} to {hi:.2e} 1/s), and the continuous-time boundary is the first grid η past η* = {} ft. With modal damping c = {MAP_DAMPING} in the plant, part of the plane is stable:\n",
        etas[0],
        etas[etas.len() - 1],
        times[0] * 1e3,
        times[times.len() - 1] * 1e3,
        undamped
            .eta_star()
            .map_or("none".into(), |e| format!("{e:.3}")),
    );
    let _ = writeln!(
        s,
        "| sample time [ms] | plant c = {MAP_DAMPING}: stable for η up to [ft] | σ at η = 0.9 ft, c = {MAP_DAMPING} [1/s] | σ at η = 0.9 ft, undamped [1/s] |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- |");
    let e09 = nearest(etas, 0.9);
    for ts in [1e-4, 1e-3, 1e-2] {
        if let (Some(t), Some(e)) = (nearest(times, ts), e09) {
            let _ = writeln!(
                s,
                "| {:.3} | {} | {:+.4e} | {:+.4e} |",
                times[t] * 1e3,
                damped
                    .stable_up_to(t)
                    .map_or("not stable at η = 0".into(), |v| format!("{v:.1}")),
                damped.growth_rate(t, e),
                undamped.growth_rate(t, e),
            );
        }
    }
    let _ = writeln!(
        s,
        "\nDesigning the inversion on the sampled model instead (tracking y(η) exactly at the samples, u_k = (CΓ)⁻¹(y_d,k+1 − CΦx_k)) makes the zeros of the sampled model closed-loop poles (`flexarm_analysis::sampled_zeros`):\n"
    );
    let _ = writeln!(
        s,
        "| plant at η = 0.9 ft, T_s = 1 ms | largest modulus ρ of the sampled zeros | the zero nearest −1 | growth rate ln ρ / T_s [1/s] |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- |");
    for (name, c) in [("undamped", 0.0), ("modal damping c = 0.02", MAP_DAMPING)] {
        let row = arm
            .with_modal_damping(c)
            .map_err(|e| e.to_string())
            .and_then(|a| FlexibleArm::<f64>::new(&a).map_err(|e| e.to_string()))
            .and_then(|p| p.linearize(0.9).map_err(|e| e.to_string()))
            .and_then(|lin| sampled_zeros(&lin.a, &lin.b, &lin.c, 1e-3).map_err(|e| e.to_string()));
        let _ = match row {
            Ok(z) => {
                let rho = z.iter().map(|v| v.norm()).fold(0.0, f64::max);
                let near = z
                    .iter()
                    .copied()
                    .min_by(|a, b| (a + 1.0).norm().total_cmp(&(b + 1.0).norm()));
                let on_circle = (rho - 1.0).abs() < 1e-9;
                writeln!(
                    s,
                    "| {name} | {} | {} | {} |",
                    if on_circle {
                        "1 (to round-off)".to_string()
                    } else {
                        format!("1 {:+.3e}", rho - 1.0)
                    },
                    near.map_or("—".into(), |v| if v.im == 0.0 {
                        format!("{:.6} (real)", v.re)
                    } else {
                        format!("{:.6} {:+.1e} i", v.re, v.im)
                    }),
                    if on_circle {
                        "0 (to round-off)".to_string()
                    } else {
                        format!("{:+.4e}", rho.ln() / 1e-3)
                    }
                )
            }
            Err(e) => writeln!(s, "| {name} | not computed: {e} | | |"),
        };
    }
    let _ = writeln!(
        s,
        "\nUndamped, every sampled zero lies on the unit circle (the sampled numerator of a lossless plant is palindromic, so its zeros pair as z, 1/z̄, and its odd degree puts one at exactly −1): that design is marginal at best. With damping the sampling zero near −1 (Åström, Hagander & Sternby 1984) moves outside the circle, and the design oscillates at the Nyquist frequency with a growing amplitude. Designing on the discretized model does not restore stability; passive damping under the continuous design does.\n"
    );
}

/// Kelvin–Voigt coefficient (s) of the report's damped-zero table.
const KELVIN_VOIGT: f64 = 1e-4;

/// The real zeros of the exact y(η) with Kelvin–Voigt damping: damping does not make a link
/// point minimum phase.
fn damped_zero_table(s: &mut String, arm: &Arm) {
    let exact = ExactArm::new(*arm.beam(), arm.hub_inertia())
        .and_then(|e| e.with_kelvin_voigt(KELVIN_VOIGT));
    let exact = match exact {
        Ok(e) => e,
        Err(e) => {
            let _ = writeln!(s, "\n(damped exact model not computed: {e})");
            return;
        }
    };
    let _ = writeln!(
        s,
        "\nStructural damping does not change this. With Kelvin–Voigt damping c = {KELVIN_VOIGT} s in the exact beam (`flexarm zeros --exact --kelvin-voigt`; proportional to the stiffness, so each undamped zero pair ±σ becomes the roots of s² − cσ²s − σ² = 0), the real pair splits but keeps a zero in the right half plane:\n"
    );
    let _ = writeln!(
        s,
        "| η [ft] | right-half-plane zero [1/s] | left-half-plane zero [1/s] | undamped pair ±σ [1/s] |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- |");
    let undamped = exact.with_kelvin_voigt(0.0);
    for eta in [0.5, 0.9, arm.beam().length()] {
        let output = Output::Point(eta);
        let row = exact.damped_zeros(output, 9000.0).and_then(|z| {
            let sigma = undamped
                .as_ref()
                .map_err(Clone::clone)?
                .zeros(output, 9000.0)?;
            Ok((z, sigma.real_axis.first().copied()))
        });
        let _ = match row {
            Ok((z, sigma)) => {
                let real: Vec<f64> = z.iter().filter(|v| v.im == 0.0).map(|v| v.re).collect();
                let rhp = real
                    .iter()
                    .copied()
                    .filter(|&v| v > 0.0)
                    .fold(f64::INFINITY, f64::min);
                let lhp = real
                    .iter()
                    .copied()
                    .filter(|&v| v < 0.0)
                    .fold(f64::NEG_INFINITY, f64::max);
                let cell = |v: f64| {
                    if v.is_finite() {
                        format!("{v:+.2}")
                    } else {
                        "none below 9000".into()
                    }
                };
                writeln!(
                    s,
                    "| {eta} | {} | {} | {} |",
                    cell(rhp),
                    cell(lhp),
                    sigma.map_or("none".into(), |v| format!("±{v:.2}"))
                )
            }
            Err(e) => writeln!(s, "| {eta} | not computed: {e} | | |"),
        };
    }
}
