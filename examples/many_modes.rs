//! Scaling study of the solvers with the number of modes (the "Many modes" table of
//! BENCHMARKS.md): the benchmark arm's plant with m = 2 … 200 clamped-mass modes under the
//! paper's two-mode closed-loop joint inversion (4 s, cycloidal 0 → 90°, 1 ms hold), with each
//! solver: wall time per simulated second (best of `REPEATS`), RHS evaluations, and the max θ
//! and tip-x errors against Dop853 at rtol 1e-12, atol 1e-14; then the cost exponent
//! time ∝ m^p fitted by least squares over m ≥ 8.
//!
//! Run with `cargo run --release --example many_modes [-- M1,M2,...]` (default
//! 2,8,32,64,128,200). The explicit solvers need ω_max T_s / (their stability bound) steps per
//! sample, so m = 200 takes about half a minute per explicit solver.

use flexarm::control::{Cycloidal, Gains, InversionOptions, JointInversion};
use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm::sim::{Settings, Simulation, Solver};
use std::time::Instant;

const REPEATS: usize = 3;
const DURATION: f64 = 4.0;

/// RK4 substeps for stability on the fastest mode: h ω_max ≤ 2.
fn rk4_substeps(plant: &FlexibleArm<f64>) -> usize {
    ((1e-3 * plant.fastest_mode_frequency() / 2.0).ceil() as usize).max(1)
}

/// One run of the m-mode plant under the two-mode law; the wall time excludes building the
/// plant and the law but includes everything the solver prepares (the exponential
/// integrator's modal form).
fn run(
    plant: &FlexibleArm<f64>,
    nominal: &FlexibleArm<f64>,
    solver: Solver,
) -> Result<(Simulation, f64), String> {
    let mut law = JointInversion::closed_loop(
        nominal,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .expect("the paper's law");
    let start = Instant::now();
    let sim = Simulation::builder(plant, &mut law, &Cycloidal::de_luca_siciliano_1989())
        .settings(Settings {
            duration: DURATION,
            solver,
            max_rhs_evaluations: Some(1_000_000_000_000),
            ..Settings::default()
        })
        .run()
        .map_err(|e| format!("{solver:?}: {e}"))?;
    // A run that did not complete (Dop853's stiffness stop, a divergence) is a failure here:
    // the tables compare whole runs.
    if !sim.termination.is_completed() {
        return Err(format!("{solver:?}: {}", sim.termination));
    }
    Ok((sim, start.elapsed().as_secs_f64()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let modes: Vec<usize> = match std::env::args().nth(1) {
        Some(list) => list
            .split(',')
            .map(|s| s.parse())
            .collect::<Result<_, _>>()?,
        None => vec![2, 8, 32, 64, 128, 200],
    };
    let base = Arm::de_luca_siciliano_1989()?;
    let nominal = FlexibleArm::<f64>::new(&base)?;
    let names = [
        "dopri5 1e-9",
        "dop853 1e-9",
        "rk4 (h w <= 2)",
        "exponential (3 nodes)",
    ];
    let mut times: Vec<Vec<(f64, f64)>> = vec![Vec::new(); names.len()];
    println!(
        "| m | solver | time per simulated s | RHS evaluations | max θ error (rad) | max tip-x error (ft) |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for &m in &modes {
        let plant = FlexibleArm::<f64>::new(&base.with_modes(m))?;
        // Dop853 at rtol 1e-12; where ode_solvers' Dop853 stops on its stiffness test (m = 200),
        // our Dopri5 at rtol 1e-12 (without that test's abort: it keeps going).
        let reference = match run(
            &plant,
            &nominal,
            Solver::Dop853 {
                rtol: 1e-12,
                atol: 1e-14,
            },
        ) {
            Ok((sim, _)) => sim,
            Err(e) => {
                println!(
                    "| {m} | reference dop853 1e-12 failed ({e}); dopri5 1e-12 instead | | | | |"
                );
                run(
                    &plant,
                    &nominal,
                    Solver::Dopri5 {
                        rtol: 1e-12,
                        atol: 1e-14,
                    },
                )?
                .0
            }
        };
        let solvers = [
            Solver::Dopri5 {
                rtol: 1e-9,
                atol: 1e-12,
            },
            Solver::Dop853 {
                rtol: 1e-9,
                atol: 1e-12,
            },
            Solver::Rk4 {
                substeps: rk4_substeps(&plant),
            },
            Solver::DEFAULT_EXPONENTIAL,
        ];
        for (k, solver) in solvers.into_iter().enumerate() {
            let mut best = f64::INFINITY;
            let mut last = None;
            // The slow explicit runs at large m once, the others best of REPEATS.
            let repeats = if m >= 64 && k < 3 { 1 } else { REPEATS };
            for _ in 0..repeats {
                match run(&plant, &nominal, solver) {
                    Ok((sim, t)) => {
                        best = best.min(t);
                        last = Some(sim);
                    }
                    Err(e) => {
                        println!("| {m} | {} | failed: {e} | | | |", names[k]);
                        break;
                    }
                }
            }
            let Some(sim) = last else { continue };
            let theta = max_diff(&sim.record.theta, &reference.record.theta);
            let tip = max_diff(&sim.record.tip_x, &reference.record.tip_x);
            times[k].push((m as f64, best / DURATION));
            println!(
                "| {m} | {} | {:.3e} s | {} | {theta:.1e} | {tip:.1e} |",
                names[k],
                best / DURATION,
                sim.stats.rhs_evaluations
            );
        }
    }
    // time ∝ m^p: least squares of ln t on ln m over m ≥ 8.
    for (name, series) in names.iter().zip(&times) {
        let pts: Vec<(f64, f64)> = series
            .iter()
            .filter(|(m, _)| *m >= 8.0)
            .map(|(m, t)| (m.ln(), t.ln()))
            .collect();
        if pts.len() < 2 {
            continue;
        }
        let n = pts.len() as f64;
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        let (mx, my) = (sx / n, sy / n);
        let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
            (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
        });
        println!(
            "{name}: time per simulated second grows like m^{:.2}",
            sxy / sxx
        );
    }
    Ok(())
}
