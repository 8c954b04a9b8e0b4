//! Accuracy of the benchmarked solver settings on the paper's closed-loop run (m = 2, 4 s, 1 ms
//! sampling) against a tight-tolerance Dop853 reference: the figures quoted in BENCHMARKS.md
//! (Dopri5, RK4 and the exponential integrator).
//!
//! Run with `cargo run --release --example solver_accuracy`.

use flexarm::control::{Cycloidal, Gains, InversionOptions, JointInversion};
use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm::sim::{Settings, Simulation, Solver, simulate};

fn run(plant: &FlexibleArm<f64>, solver: Solver) -> Result<Simulation, Box<dyn std::error::Error>> {
    let mut law = JointInversion::closed_loop(
        plant,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )?;
    let settings = Settings {
        solver,
        ..Settings::default()
    };
    let sim = simulate(
        plant,
        &mut law,
        &Cycloidal::de_luca_siciliano_1989(),
        &[0.0; 6],
        0.0,
        &settings,
    )?;
    // The accuracy table compares whole runs: any other ending is an error here.
    if !sim.termination.is_completed() {
        return Err(format!("{solver:?}: {}", sim.termination).into());
    }
    Ok(sim)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    let reference = run(
        &plant,
        Solver::Dop853 {
            rtol: 1e-13,
            atol: 1e-15,
        },
    )?;
    for (name, solver) in [
        (
            "Dopri5 rtol 1e-9",
            Solver::Dopri5 {
                rtol: 1e-9,
                atol: 1e-12,
            },
        ),
        ("RK4, 1 substep", Solver::Rk4 { substeps: 1 }),
        ("RK4, 4 substeps", Solver::Rk4 { substeps: 4 }),
        (
            "exponential, 2 nodes",
            Solver::Exponential {
                nodes: 2,
                substeps: 1,
            },
        ),
        ("exponential, 3 nodes", Solver::DEFAULT_EXPONENTIAL),
    ] {
        let sim = run(&plant, solver)?;
        let r = &reference.record;
        let s = &sim.record;
        let theta = (0..r.len())
            .map(|k| (r.theta[k] - s.theta[k]).abs())
            .fold(0.0, f64::max);
        let tip = (0..r.len())
            .map(|k| (r.tip_x[k] - s.tip_x[k]).abs())
            .fold(0.0, f64::max);
        let u = (0..r.len())
            .map(|k| (r.torque[k] - s.torque[k]).abs())
            .fold(0.0, f64::max);
        println!(
            "{name:>17}: max |theta - ref| {:.2e} deg, max |tip_x - ref| {tip:.2e} ft, max |u - ref| {u:.2e} ft lb, {} RHS evaluations",
            theta.to_degrees(),
            sim.stats.rhs_evaluations
        );
    }
    Ok(())
}
