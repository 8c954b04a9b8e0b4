//! The sampled loop along a trajectory: at rest against the sampled loop of the analytic
//! linearization, along the paper's η = 0.9 ft run against the growth of the distance of two
//! simulated runs of the nonlinear plant a small perturbation apart.

use flexarm_analysis::SampledLoop;
use flexarm_analysis::along::AlongTrajectory;
use flexarm_control::{Cycloidal, Gains, InversionOptions, PointInversion, Reference, Trajectory};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::{Settings, Simulation, Solver};

type R = Result<(), Box<dyn std::error::Error>>;

/// The reference at rest.
struct Rest;

impl Trajectory<f64> for Rest {
    fn sample(&self, _t: f64) -> Reference<f64> {
        Reference {
            y: 0.0,
            y_dot: 0.0,
            y_ddot: 0.0,
        }
    }
}

fn law(arm: &FlexibleArm<f64>) -> Result<PointInversion<f64>, Box<dyn std::error::Error>> {
    Ok(PointInversion::new(
        arm,
        0.9,
        Gains::de_luca_siciliano_1989(),
        InversionOptions {
            allow_unstable: true,
            ..InversionOptions::default()
        },
    )?)
}

#[test]
fn at_rest_the_frozen_loop_is_the_sampled_loop() -> R {
    let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?;
    let ts = 1e-3;
    let mut l = law(&arm)?;
    let sampled = SampledLoop::new(&arm, &mut l, ts)?;
    let samples: Vec<(f64, Vec<f64>)> = (0..50).map(|k| (k as f64 * ts, vec![0.0; 6])).collect();
    let mut l = law(&arm)?;
    let along = AlongTrajectory::new(&arm, &mut l, &Rest).compute(&samples)?;
    // Finite-difference Jacobians of the plant against its analytic linearization.
    let sigma = sampled.growth_rate();
    let w = sampled.dominant_frequency();
    for k in 0..samples.len() {
        assert!(
            (along.growth_rates[k] - sigma).abs() < 1e-5 * sigma,
            "{k}: {} vs {sigma}",
            along.growth_rates[k]
        );
        assert!((along.spectral_radii[k] - sampled.spectral_radius()).abs() < 1e-12);
        assert!((along.dominant_frequencies[k] - w).abs() < 1e-6 * w);
    }
    Ok(())
}

/// The state vector (θ, δ, θ̇, δ̇) of sample k of an arm record.
fn state(sim: &Simulation, k: usize) -> Vec<f64> {
    let r = &sim.record;
    let mut x = vec![r.theta[k]];
    x.extend_from_slice(r.delta_at(k).unwrap());
    x.push(r.theta_dot[k]);
    x.extend_from_slice(r.delta_dot_at(k).unwrap());
    x
}

fn run(
    arm: &FlexibleArm<f64>,
    x0: &[f64],
    duration: f64,
) -> Result<Simulation, Box<dyn std::error::Error>> {
    let mut l = law(arm)?;
    Ok(
        Simulation::builder(arm, &mut l, &Cycloidal::de_luca_siciliano_1989())
            .initial_state(x0)
            .output_eta(0.9)
            .settings(Settings {
                duration,
                solver: Solver::Dop853 {
                    rtol: 1e-12,
                    atol: 1e-14,
                },
                ..Settings::default()
            })
            .run()?,
    )
}

#[test]
fn along_the_paper_run_the_frozen_growth_rate_matches_two_simulated_runs() -> R {
    let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?;
    // The run itself diverges at 10.36 s (REPORT.md): stop before.
    let duration = 8.0;
    let nominal = run(&arm, &[0.0; 6], duration)?;
    let samples: Vec<(f64, Vec<f64>)> = (0..nominal.record.len() - 1)
        .map(|k| (nominal.record.t[k], state(&nominal, k)))
        .collect();
    let mut l = law(&arm)?;
    let along = AlongTrajectory::new(&arm, &mut l, &Cycloidal::de_luca_siciliano_1989())
        .compute(&samples)?;
    eprintln!(
        "max frozen-time growth rate (sigma, t) {:?}",
        along.max_growth_rate()
    );
    // A second run from a perturbed state: the distance grows like e^{λ₁ t} once the
    // perturbation has aligned with the fastest-growing direction (measured from 3 s on).
    let eps = 1e-9;
    let perturbed = run(&arm, &[0.0, eps, 0.0, 0.0, eps, 0.0], duration)?;
    let gap = |k: usize| {
        state(&nominal, k)
            .iter()
            .zip(state(&perturbed, k))
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let (k4, k12) = (3000, nominal.record.len() - 1);
    // Peak gaps over one period of the 19.5 Hz dominant mode at both ends, against beating.
    let peak = |k: usize| (k - 60..k).map(gap).fold(0.0, f64::max);
    let measured = (peak(k12) / peak(k4)).ln() / (nominal.record.t[k12] - nominal.record.t[k4]);
    let predicted = along.mean_growth_rate(nominal.record.t[k4], nominal.record.t[k12]);
    let during = along.mean_growth_rate(0.0, 2.0);
    eprintln!(
        "frozen-time mean sigma {predicted} over 3..8 s ({during} during the motion); two runs {measured}"
    );
    // Measured: 1.09160 (frozen) against 1.09122 1/s (two runs); during the 2 s motion 1.09166.
    assert!(
        (predicted - measured).abs() < 0.005 * measured,
        "{predicted} vs {measured}"
    );
    Ok(())
}
