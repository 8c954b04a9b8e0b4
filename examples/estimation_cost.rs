//! What output feedback costs a run: the paper's 4 s move under closed-loop joint inversion
//! from the state, from the steady-state Kalman filter and from the EKF (a 4096-count encoder
//! and a strain gauge at 0.1 ft), each run 30 times, interleaved, and the fastest of each
//! reported with its ratio to the full-state run (the minimum is what a shared, noisy machine
//! measures best; `cargo bench -p flexarm --bench perf -- paper_run_from_estimates` is the
//! criterion benchmark of the same runs).
//!
//! `cargo run --release --example estimation_cost`

use flexarm::control::{Cycloidal, Gains, InversionOptions, JointInversion};
use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm::estimate::{Ekf, Kalman, Measurement, SampledModel};
use flexarm::sim::Simulation;
use flexarm::sim::feedback::{Estimated, MeasurementSensor};
use std::time::Instant;
fn main() {
    let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let sensors = [
        Measurement::encoder(Some(4096)),
        Measurement::strain(0.1).noise_std(1e-4),
    ];
    let traj = Cycloidal::de_luca_siciliano_1989();
    let law = || {
        JointInversion::closed_loop(
            &arm,
            Gains::de_luca_siciliano_1989(),
            InversionOptions::default(),
        )
        .unwrap()
    };
    let (mut f, mut e, mut k) = (f64::MAX, f64::MAX, f64::MAX);
    for _ in 0..30 {
        let t = Instant::now();
        let mut l = law();
        let s = Simulation::builder(&arm, &mut l, &traj).run().unwrap();
        f = f.min(t.elapsed().as_secs_f64());
        std::hint::black_box(s);
        let t = Instant::now();
        let mut sensor = MeasurementSensor::new(&arm, &sensors, 11).unwrap();
        let ekf = Ekf::new(&arm, &sensors, 1e-3, 0.1).unwrap();
        let mut c = Estimated::new(ekf, law(), vec![0.0; 6]);
        let s = Simulation::builder(&arm, &mut c, &traj)
            .sensor(&mut sensor)
            .run()
            .unwrap();
        e = e.min(t.elapsed().as_secs_f64());
        std::hint::black_box(s);
        let t = Instant::now();
        let mut sensor = MeasurementSensor::new(&arm, &sensors, 11).unwrap();
        let kf = Kalman::new(SampledModel::new(&arm, &sensors, 1e-3).unwrap(), 0.1).unwrap();
        let mut c = Estimated::new(kf, law(), vec![0.0; 6]);
        let s = Simulation::builder(&arm, &mut c, &traj)
            .sensor(&mut sensor)
            .run()
            .unwrap();
        k = k.min(t.elapsed().as_secs_f64());
        std::hint::black_box(s);
    }
    println!(
        "fastest of 30: full state {:.3} ms, Kalman {:.3} ms ({:.2}x), EKF {:.3} ms ({:.2}x)",
        f * 1e3,
        k * 1e3,
        k / f,
        e * 1e3,
        e / f
    );
}
