//! What the tolerance buys on the two-link benchmark: the 4 s runs of BENCHMARKS.md (section
//! "Chains": the 2 s two-joint move and the first 4 s of the 8 s move, joint inversion, 1 ms
//! samples) with Dopri5 at several tolerances, each against a tight-tolerance Dop853 reference
//! (rtol 1e-13, atol 1e-15): right-hand-side evaluations and the largest deviations of the tip,
//! the joint angles and the torques over the run.
//!
//! Run with `cargo run --release --example chain_tolerance`.

use flexarm::chain::{Chain, FlexibleChain};
use flexarm::control::{ChainJointInversion, Gains, JointCycloidal};
use flexarm::sim::chain::ChainSimulation;
use flexarm::sim::{Settings, Solver};
use std::f64::consts::FRAC_PI_2;

fn run(
    model: &FlexibleChain<f64>,
    motion: &JointCycloidal,
    solver: Solver,
) -> Result<ChainSimulation<f64>, Box<dyn std::error::Error>> {
    let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
    let settings = Settings {
        solver,
        duration: 4.0,
        ..Settings::default()
    };
    let sim = ChainSimulation::builder(model, &mut law, motion)
        .settings(settings)
        .run()?;
    // The table compares whole runs: any other ending is an error here.
    if !sim.termination.is_completed() {
        return Err(format!("{solver:?}: {}", sim.termination).into());
    }
    Ok(sim)
}

/// The largest |a − b| over the run of `f`'s values at each sample.
fn deviation(
    a: &ChainSimulation<f64>,
    b: &ChainSimulation<f64>,
    f: impl Fn(&ChainSimulation<f64>, usize) -> Vec<f64>,
) -> f64 {
    (0..a.record.len())
        .flat_map(|k| {
            f(a, k)
                .into_iter()
                .zip(f(b, k))
                .map(|(x, y)| (x - y).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = FlexibleChain::<f64>::new(&Chain::two_link_benchmark()?)?;
    for duration in [2.0, 8.0] {
        let motion = JointCycloidal::new(&[0.0; 2], &[FRAC_PI_2; 2], duration)?;
        let reference = run(
            &model,
            &motion,
            Solver::Dop853 {
                rtol: 1e-13,
                atol: 1e-15,
            },
        )?;
        println!(
            "{duration} s move, the first 4 s (reference: {} RHS evaluations)",
            reference.stats.rhs_evaluations
        );
        for (rtol, atol) in [(1e-9, 1e-12), (1e-9, 1e-10), (1e-8, 1e-8), (1e-6, 1e-9)] {
            let sim = run(&model, &motion, Solver::Dopri5 { rtol, atol })?;
            let tip = deviation(&sim, &reference, |s, k| s.record.tip[k].to_vec());
            let joints = model.chain().len();
            let theta = deviation(&sim, &reference, |s, k| {
                s.record.state(k)[..joints].to_vec()
            });
            let torque = deviation(&sim, &reference, |s, k| s.record.torque(k).to_vec());
            println!(
                "  Dopri5 rtol {rtol:e} atol {atol:e}: {:>6} RHS evaluations, max |tip - ref| {tip:.1e} m, \
                 max |theta - ref| {:.1e} deg, max |tau - ref| {torque:.1e} N m",
                sim.stats.rhs_evaluations,
                theta.to_degrees()
            );
        }
    }
    Ok(())
}
