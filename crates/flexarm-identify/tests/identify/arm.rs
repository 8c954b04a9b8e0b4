//! Identification of EI, M_L and the modal damping from a noisy record (its accuracy target),
//! the record made by an independent integrator (Dopri5) on the true arm.

use flexarm_control::{Controller, Reference};
use flexarm_dynamics::{Arm, ArmParameters, FlexibleArm, Parameter};
use flexarm_identify::{ArmResiduals, LevenbergMarquardt, Record, UncertaintyOptions};
use flexarm_sim::{Settings, Simulation, Solver};
use std::time::Instant;

/// The rigid-body feedforward torque of the paper's 90° cycloidal move in 1 s, then rest.
struct Feedforward {
    inertia: f64,
}

impl Controller<f64> for Feedforward {
    fn torque(&mut self, t: f64, _x: &[f64], _r: &Reference<f64>) -> f64 {
        let (q, tf) = (std::f64::consts::FRAC_PI_2, 1.0);
        if t < tf {
            self.inertia * q * 2.0 * std::f64::consts::PI / (tf * tf)
                * (2.0 * std::f64::consts::PI * t / tf).sin()
        } else {
            0.0
        }
    }
}

fn record_of(truth: &Arm) -> Record {
    let model = FlexibleArm::<f64>::new(truth).unwrap();
    let inertia = model.b11(&[0.0, 0.0]);
    let still = |_t: f64| Reference {
        y: 0.0,
        y_dot: 0.0,
        y_ddot: 0.0,
    };
    let sim = Simulation::builder(&model, &mut Feedforward { inertia }, &still)
        .settings(Settings {
            duration: 4.0,
            solver: Solver::Dopri5 {
                rtol: 1e-11,
                atol: 1e-13,
            },
            ..Settings::default()
        })
        .run()
        .unwrap();
    let r = &sim.record;
    Record {
        t: r.t.clone(),
        torque: r.torque.clone(),
        theta: r.theta.clone(),
        tip_deflection: Some(r.tip_deflection.clone()),
    }
}

#[test]
fn recovers_flexural_rigidity_payload_and_damping_from_a_noisy_record() {
    let guess = Arm::de_luca_siciliano_1989().unwrap();
    let mut p = ArmParameters::of(&guess);
    p.flexural_rigidity *= 1.1;
    p.payload_mass *= 1.6;
    p.modal_damping = 0.05;
    let truth = p.arm(2, guess.basis()).unwrap();
    let record = record_of(&truth).with_noise(0.01, 7);
    let keys = [
        Parameter::FlexuralRigidity,
        Parameter::PayloadMass,
        Parameter::ModalDamping,
    ];
    let clock = Instant::now();
    let mut problem = ArmResiduals::new(&record, &guess, &keys).unwrap();
    let start = problem.start();
    let fit = LevenbergMarquardt::new()
        .lower_bounds(vec![1e-6 * start[0], 0.0, 0.0])
        .max_iterations(60)
        .minimize(&mut problem, &start)
        .unwrap();
    let elapsed = clock.elapsed().as_secs_f64();
    let u = UncertaintyOptions::new().analyze(&fit).unwrap();
    let truth_values = [p.flexural_rigidity, p.payload_mass, p.modal_damping];
    let limits = [0.01, 0.03, 0.10];
    for (i, k) in keys.iter().enumerate() {
        let (v, t) = (fit.parameters[i], truth_values[i]);
        let std = u.std[i].expect("identifiable");
        println!(
            "{k}: {v} (true {t}, std {std}, {:.3} %)",
            100.0 * (v / t - 1.0)
        );
        assert!((v / t - 1.0).abs() < limits[i], "{k}: {v} vs {t}");
        assert!(
            (v - t).abs() < 3.0 * std,
            "{k}: {v} ± {std} does not cover {t}"
        );
    }
    assert!(fit.converged, "{:?}", fit.termination);
    println!("{} iterations, {elapsed:.2} s", fit.iterations);
}
