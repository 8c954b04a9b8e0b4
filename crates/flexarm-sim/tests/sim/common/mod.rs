//! Shared by the simulator's test files: the paper's closed loop on the benchmark arm.

use flexarm_control::{Cycloidal, Gains, InversionOptions, JointInversion};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::{Settings, Simulation, Solver};

/// The benchmark arm of §5 (two clamped-mass modes, I₀ = 1).
pub fn benchmark() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

/// The paper's closed-loop joint inversion on the benchmark arm, cycloidal 0 → 90° in 2 s,
/// from rest, for `duration` seconds with `solver` (1 ms sampling).
pub fn closed_loop_run(solver: Solver, duration: f64) -> Simulation {
    let plant = benchmark();
    let mut law = JointInversion::closed_loop(
        &plant,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap();
    Simulation::builder(&plant, &mut law, &Cycloidal::de_luca_siciliano_1989())
        .initial_state(&[0.0; 6])
        .output_eta(0.0)
        .settings(Settings {
            duration,
            solver,
            ..Settings::default()
        })
        .run()
        .unwrap()
}

/// Asserts that each innovation sequence is white: its normalized autocorrelation at lags
/// 1 … 10 within ±3/√N, N = `samples`.
#[track_caller]
pub fn assert_white(innovations: &[Vec<f64>], samples: usize) {
    let bound = 3.0 / (samples as f64).sqrt();
    for (i, nu) in innovations.iter().enumerate() {
        for lag in 1..=10 {
            let rho = flexarm_estimate::normalized_autocorrelation(nu, lag);
            assert!(
                rho.abs() < bound,
                "innovation {i}, lag {lag}: {rho} beyond {bound}"
            );
        }
    }
}
