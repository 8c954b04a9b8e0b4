//! What restores the stability of the sampled point-inversion loop: the
//! growth rate σ of the 1 ms loop at η = 0.9 ft against plant damping and the sample rate.

use flexarm_analysis::SampledLoop;
use flexarm_control::{Gains, InversionOptions, PointInversion};
use flexarm_dynamics::{Arm, FlexibleArm};

/// σ (1/s) of point inversion at η designed on the undamped benchmark model (optionally
/// compensating the plant's damping, designed then on the damped model), with a plant of
/// modal damping c, sampled every `ts`.
fn sigma(eta: f64, c: f64, ts: f64, compensate: bool) -> f64 {
    let base = Arm::de_luca_siciliano_1989().unwrap();
    let plant = FlexibleArm::<f64>::new(&base.with_modal_damping(c).unwrap()).unwrap();
    let nominal = if compensate {
        plant.clone()
    } else {
        FlexibleArm::<f64>::new(&base).unwrap()
    };
    let options = InversionOptions {
        compensate_damping: compensate,
        allow_unstable: true,
    };
    let mut law =
        PointInversion::new(&nominal, eta, Gains::de_luca_siciliano_1989(), options).unwrap();
    SampledLoop::new(&plant, &mut law, ts)
        .unwrap()
        .growth_rate()
}

#[test]
fn damping_restores_stability_a_faster_rate_does_not() {
    // Measured: σ = 1.0915 (1 ms), 0.10444 (0.1 ms), −11.997 (plant c = 0.2), −1.2464
    // (c = 0.02), −12.240 (c = 0.2, compensated in the law).
    let undamped = sigma(0.9, 0.0, 1e-3, false);
    let fast = sigma(0.9, 0.0, 1e-4, false);
    let damped = sigma(0.9, 0.2, 1e-3, false);
    let light = sigma(0.9, 0.02, 1e-3, false);
    let compensated = sigma(0.9, 0.2, 1e-3, true);
    eprintln!(
        "sigma (1/s) at eta = 0.9 ft: undamped 1 ms {undamped:.4e}, 0.1 ms {fast:.4e}, plant c = 0.2 {damped:.4e}, c = 0.02 {light:.4e}, c = 0.2 compensated {compensated:.4e}"
    );
    // A faster rate only slows the growth (σ ∝ T_s roughly): still unstable.
    assert!(fast > 0.0 && fast < 0.2 * undamped, "{fast} vs {undamped}");
    // The paper's passive damping c = 0.2 in the plant makes the sampled loop decay.
    assert!(damped < 0.0, "{damped}");
    // So does a tenth of it.
    assert!(light < 0.0, "{light}");
    // Compensating it in the law (designed on the damped model) keeps the loop stable: the
    // damping is in the plant's zero dynamics either way.
    assert!(compensated < 0.0, "{compensated}");
}
