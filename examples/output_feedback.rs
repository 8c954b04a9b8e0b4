//! The paper's laws run from what a rig measures: a 4096-count hub encoder and a strain gauge
//! 0.1 ft from the clamp, read at 1 kHz, through a steady-state Kalman filter, the extended
//! Kalman filter, and an LQG design (LQR on the Kalman estimate), on the paper's move.
//!
//! Run with `cargo run --release --example output_feedback`.

use flexarm::control::{Cycloidal, Gains, InversionOptions, JointInversion};
use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm::estimate::{Ekf, Kalman, Lqr, LqrLaw, Measurement, SampledModel};
use flexarm::sim::Simulation;
use flexarm::sim::feedback::{Estimated, MeasurementSensor};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    let move_ = Cycloidal::de_luca_siciliano_1989();
    let sensors = [
        Measurement::encoder(Some(4096)),
        Measurement::strain(0.1).noise_std(1e-4),
    ];
    let law = || {
        JointInversion::closed_loop(
            &arm,
            Gains::de_luca_siciliano_1989(),
            InversionOptions::default(),
        )
    };
    // The filter's model: the 2-mode arm linearized at rest, zero-order hold at 1 ms.
    let model = SampledModel::new(&arm, &sensors, 1e-3)?;
    let report = |name: &str, sim: &Simulation| {
        let m = sim.metrics();
        let residual = sim.record.tip_x_error_in(3.0, 4.0).unwrap_or(f64::NAN);
        println!(
            "{name:<36} max |θ − θ_d| {:.4} deg   max tip-x error {:.4} ft   tip-x error over [T+1, T+2] {:.2e} ft",
            m.max_joint_error_deg,
            m.max_tip_x_error.unwrap_or(f64::NAN),
            residual
        );
    };

    let mut full = law()?;
    report(
        "joint inversion, full state",
        &Simulation::builder(&arm, &mut full, &move_).run()?,
    );

    let mut sensor = MeasurementSensor::new(&arm, &sensors, 1)?;
    let mut kf = Estimated::new(Kalman::new(model.clone(), 0.1)?, law()?, vec![0.0; 6]);
    let sim = Simulation::builder(&arm, &mut kf, &move_)
        .sensor(&mut sensor)
        .run()?;
    report("joint inversion, Kalman filter", &sim);

    let mut sensor = MeasurementSensor::new(&arm, &sensors, 1)?;
    let mut ekf = Estimated::new(Ekf::new(&arm, &sensors, 1e-3, 0.1)?, law()?, vec![0.0; 6]);
    let sim = Simulation::builder(&arm, &mut ekf, &move_)
        .sensor(&mut sensor)
        .run()?;
    report("joint inversion, extended Kalman", &sim);

    // LQG with a 4096-line encoder read in ×4 quadrature (16384 counts): with 4096 counts the
    // joint settles anywhere within half a count, 3.1e-3 ft at the tip.
    let fine = [
        Measurement::encoder(Some(16384)),
        Measurement::strain(0.1).noise_std(1e-4),
    ];
    let model = SampledModel::new(&arm, &fine, 1e-3)?;
    let lqr = Lqr::new(&model, &LqrLaw::DEFAULT_Q, LqrLaw::DEFAULT_R)?;
    let mut sensor = MeasurementSensor::new(&arm, &fine, 1)?;
    let mut lqg = Estimated::new(
        Kalman::new(model, 0.1)?,
        LqrLaw::new(&arm, &lqr),
        vec![0.0; 6],
    );
    let sim = Simulation::builder(&arm, &mut lqg, &move_)
        .sensor(&mut sensor)
        .run()?;
    report("LQG (16384 counts)", &sim);
    Ok(())
}
