//! The paper's closed-loop joint inversion run from estimates of what a rig measures (an
//! encoder and a strain gauge) instead of the state.

use flexarm_control::{Controller, Cycloidal, Gains, InversionOptions, JointInversion};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_estimate::{Ekf, Estimator, Kalman, Measurement, SampledModel};
use flexarm_sim::feedback::{Estimated, MeasurementSensor};
use flexarm_sim::{Metrics, Settings, Simulation};

fn arm() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

fn law(arm: &FlexibleArm<f64>) -> JointInversion<f64> {
    JointInversion::closed_loop(
        arm,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap()
}

/// An encoder of 4096 counts per revolution and a strain gauge 0.1 ft from the clamp with
/// noise 1e-4 1/ft (a gauge of ±1 µε on a link 0.02 ft thick reads κ to 1e-4 1/ft).
fn sensors() -> [Measurement; 2] {
    [
        Measurement::encoder(Some(4096)),
        Measurement::strain(0.1).noise_std(1e-4),
    ]
}

const PROCESS_NOISE: f64 = 0.1;

/// The paper's move on `plant` under `law` run from `estimator`, which reads `sensors` off the
/// plant (noise seed 11).
fn from_readings<E: Estimator, C: Controller<f64>>(
    plant: &FlexibleArm<f64>,
    sensors: &[Measurement],
    estimator: E,
    law: C,
    settings: Settings,
) -> Simulation {
    let mut sensor = MeasurementSensor::new(plant, sensors, 11).unwrap();
    let mut c = Estimated::new(estimator, law, vec![0.0; 6]);
    Simulation::builder(plant, &mut c, &Cycloidal::de_luca_siciliano_1989())
        .sensor(&mut sensor)
        .settings(settings)
        .run()
        .unwrap()
}

fn full_state() -> Metrics {
    let arm = arm();
    let mut law = law(&arm);
    let sim = Simulation::builder(&arm, &mut law, &Cycloidal::de_luca_siciliano_1989())
        .run()
        .unwrap();
    assert!(sim.termination.is_completed());
    sim.metrics()
}

#[test]
fn joint_inversion_from_a_kalman_filter_tracks_as_from_the_state() {
    let arm = arm();
    let reference = full_state();
    for name in ["kalman", "ekf"] {
        let model = SampledModel::new(&arm, &sensors(), 1e-3).unwrap();
        let settings = Settings::default();
        let sim = if name == "kalman" {
            let kalman = Kalman::new(model, PROCESS_NOISE).unwrap();
            from_readings(&arm, &sensors(), kalman, law(&arm), settings)
        } else {
            let ekf = Ekf::new(&arm, &sensors(), 1e-3, PROCESS_NOISE).unwrap();
            from_readings(&arm, &sensors(), ekf, law(&arm), settings)
        };
        assert!(
            sim.termination.is_completed(),
            "{name}: {:?}",
            sim.termination
        );
        let m = sim.metrics();
        eprintln!(
            "{name}: joint {} deg (full state {}), tip {} vs {}",
            m.max_joint_error_deg,
            reference.max_joint_error_deg,
            m.max_tip_x_error.unwrap(),
            reference.max_tip_x_error.unwrap()
        );
        assert!(
            m.max_joint_error_deg <= 0.1,
            "{name}: {}",
            m.max_joint_error_deg
        );
        let (tip, tip0) = (
            m.max_tip_x_error.unwrap(),
            reference.max_tip_x_error.unwrap(),
        );
        assert!((tip / tip0 - 1.0).abs() <= 0.1, "{name}: {tip} vs {tip0}");
    }
}

/// max |δ₃| of a six-mode plant's run over [t0, t1) (s).
fn third_mode_peak(sim: &Simulation, t0: f64, t1: f64) -> f64 {
    (0..sim.record.len())
        .filter(|&k| sim.record.t[k] >= t0 && sim.record.t[k] < t1)
        .map(|k| sim.record.delta_at(k).unwrap()[2].abs())
        .fold(0.0, f64::max)
}

#[test]
fn observation_spillover_destabilizes_the_third_mode_unless_the_gauge_moves_or_the_estimator_models_it()
 {
    // A plant of six modes (the controller's two and four more, in the same basis) read by
    // the same sensors: the strain gauge sees the unmodelled modes most (∝ φᵢ''). With the
    // two-mode Kalman filter and the gauge at 0.1 ft the loop is unstable in the third mode:
    // max |δ₃| over [9, 10] s is 2.9e-3 ft against 1.6e-5 ft over [3, 4] s (about ×2.4 a
    // second, σ ≈ 0.87 1/s), though the run stays within 0.05° of joint error for these 10 s
    // (a test of boundedness over 10 s passes it; the same loop from a scenario file diverges
    // at 18.3 s). With the
    // gauge at 1.0 ft the third mode decays (2.2e-6 → 1.1e-6 ft), and it does not grow with
    // the gauge at 0.1 ft when the filter models all six modes and the law reads its first
    // two (3.2e-6 → 2.9e-6 ft).
    let arm = arm();
    let a = Arm::de_luca_siciliano_1989().unwrap();
    let plant = FlexibleArm::new(&a.with_modes(6)).unwrap();
    let settings = flexarm_sim::Settings {
        duration: 10.0,
        ..Default::default()
    };
    let sensors = |gauge: f64| {
        [
            Measurement::encoder(Some(4096)),
            Measurement::strain(gauge).noise_std(1e-4),
        ]
    };
    let growth =
        |sim: &Simulation| third_mode_peak(sim, 9.0, 10.0) / third_mode_peak(sim, 3.0, 4.0);
    let two_mode = |gauge: f64| {
        let s = sensors(gauge);
        let kalman =
            Kalman::new(SampledModel::new(&arm, &s, 1e-3).unwrap(), PROCESS_NOISE).unwrap();
        from_readings(&plant, &s, kalman, law(&arm), settings)
    };
    let near = two_mode(0.1);
    let far = two_mode(1.0);
    // The filter on the plant's six modes; the law gets (θ, δ₁, δ₂, θ̇, δ̇₁, δ̇₂) of its estimate.
    let six = {
        let s = sensors(0.1);
        let kalman =
            Kalman::new(SampledModel::new(&plant, &s, 1e-3).unwrap(), PROCESS_NOISE).unwrap();
        let mut inner = law(&arm);
        let two_of_six = move |t: f64, x: &[f64], r: &flexarm_control::Reference<f64>| {
            let x2 = [x[0], x[1], x[2], x[7], x[8], x[9]];
            inner.torque(t, &x2, r)
        };
        let mut sensor = MeasurementSensor::new(&plant, &s, 11).unwrap();
        let mut c = Estimated::new(kalman, two_of_six, vec![0.0; 14]);
        Simulation::builder(&plant, &mut c, &Cycloidal::de_luca_siciliano_1989())
            .sensor(&mut sensor)
            .settings(settings)
            .run()
            .unwrap()
    };
    for (label, sim) in [
        ("gauge at 0.1 ft", &near),
        ("gauge at 1.0 ft", &far),
        ("six-mode filter", &six),
    ] {
        eprintln!(
            "{label}: max |delta_3| {:.2e} over [3, 4] s, {:.2e} over [9, 10] s; joint {:.4} deg",
            third_mode_peak(sim, 3.0, 4.0),
            third_mode_peak(sim, 9.0, 10.0),
            sim.metrics().max_joint_error_deg
        );
        assert!(
            sim.termination.is_completed(),
            "{label}: {:?}",
            sim.termination
        );
        assert!(sim.metrics().max_joint_error_deg <= 0.1, "{label}");
    }
    assert!(
        growth(&near) > 20.0,
        "gauge at 0.1 ft: growth {}",
        growth(&near)
    );
    assert!(
        growth(&far) < 1.0,
        "gauge at 1.0 ft: growth {}",
        growth(&far)
    );
    assert!(
        growth(&six) < 1.0,
        "six-mode filter: growth {}",
        growth(&six)
    );
}

/// The LQG run of the paper's move: the default LQR weights, a Kalman filter (σ_w = 0.1
/// ft·lb) reading an encoder of `counts` per revolution and the strain gauge at 0.1 ft.
/// Returns max |tip-x error| and max |θ − θ_d| (deg) over [T + 1 s, T + 2 s].
fn lqg(counts: u64, estimated: bool) -> (f64, f64) {
    use flexarm_estimate::{Lqr, LqrLaw};
    let arm = arm();
    let s = [
        Measurement::encoder(Some(counts)),
        Measurement::strain(0.1).noise_std(1e-4),
    ];
    let model = SampledModel::new(&arm, &s, 1e-3).unwrap();
    let lqr = Lqr::new(&model, &LqrLaw::DEFAULT_Q, LqrLaw::DEFAULT_R).unwrap();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let sim = if estimated {
        let kalman = Kalman::new(model, PROCESS_NOISE).unwrap();
        from_readings(
            &arm,
            &s,
            kalman,
            LqrLaw::new(&arm, &lqr),
            Settings::default(),
        )
    } else {
        let mut c = LqrLaw::new(&arm, &lqr);
        Simulation::builder(&arm, &mut c, &reference).run().unwrap()
    };
    assert!(sim.termination.is_completed(), "{:?}", sim.termination);
    (
        sim.record.tip_x_error_in(3.0, 4.0).unwrap(),
        sim.record.joint_error_in(3.0, 4.0).unwrap().to_degrees(),
    )
}

#[test]
fn lqg_damps_the_link_ten_times_below_the_papers_laws() {
    // The paper's laws leave about 0.02 ft of residual tip vibration (the deflection after T
    // of joint inversion is 0.0229 ft above); LQR and LQG leave 6.2e-4 and 1.05e-3 ft.
    let (tip, joint) = lqg(16384, false);
    assert!(tip <= 2e-3 && joint <= 0.01, "LQR: {tip} ft, {joint} deg");
    // A 4096-line encoder read in ×4 quadrature.
    let (tip, joint) = lqg(16384, true);
    assert!(tip <= 2e-3 && joint <= 0.02, "LQG: {tip} ft, {joint} deg");
    // With 4096 counts the joint settles anywhere within half a count, q/2 = 0.044°, which
    // alone moves the tip L q/2 = 3.1e-3 ft: the encoder, not the law, sets the floor.
    let half_count = std::f64::consts::PI / 4096.0;
    let (tip, joint) = lqg(4096, true);
    assert!(
        joint > 0.5 * half_count.to_degrees() && joint < 1.2 * half_count.to_degrees(),
        "{joint} deg"
    );
    assert!(tip > 2e-3 && tip < 4.0 * half_count * 1.3, "{tip} ft");
}

#[test]
fn in_the_loop_the_filter_is_consistent_with_the_disturbance_it_assumes() {
    // The arm held at rest by PD on the Kalman estimate, the plant disturbed by a torque noise
    // of σ_w (Simulation::torque_noise) equal to the filter's process noise, read by an
    // encoder and a strain gauge with the declared noise. The errors of the estimate the
    // controller used over a 20 s run (replayed from the recorded readings and commands) against
    // diag((I − K C) P), and the innovations' whiteness.
    use flexarm_control::Pd;
    use flexarm_estimate::Estimator;
    let arm = arm();
    let sigma_w = 0.5;
    let s = [
        Measurement::encoder(None).noise_std(1e-6),
        Measurement::strain(0.2).noise_std(1e-6),
    ];
    let model = SampledModel::new(&arm, &s, 1e-3).unwrap();
    let kalman = Kalman::new(model, sigma_w).unwrap();
    let mut sensor = MeasurementSensor::new(&arm, &s, 5).unwrap();
    let mut c = Estimated::new(
        kalman.clone(),
        Pd::new(&arm, Gains::de_luca_siciliano_1989()),
        vec![0.0; 6],
    );
    let rest = |_t: f64| flexarm_control::Reference {
        y: 0.0,
        y_dot: 0.0,
        y_ddot: 0.0,
    };
    let mut seen: Vec<(Vec<f64>, Vec<f64>, f64)> = Vec::new();
    let mut watch = |s: &flexarm_sim::Sample<'_, f64>| {
        seen.push((s.state.to_vec(), s.measurement.to_vec(), s.torque));
        flexarm_sim::Flow::Continue
    };
    let duration = 20.0;
    let sim = Simulation::builder(&arm, &mut c, &rest)
        .sensor(&mut sensor)
        .torque_noise(sigma_w, 9)
        .observer(&mut watch)
        .settings(flexarm_sim::Settings {
            duration,
            ..Default::default()
        })
        .run()
        .unwrap();
    assert!(sim.termination.is_completed());
    // The plant received the command plus the disturbance, whose spread is σ_w.
    let w: Vec<f64> = sim
        .record
        .torque_applied
        .iter()
        .zip(&sim.record.torque)
        .map(|(a, u)| a - u)
        .collect();
    let sd = (w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64).sqrt();
    assert!((sd / sigma_w - 1.0).abs() < 0.02, "{sd}");
    // Replay.
    let mut kf = kalman;
    kf.reset(&[0.0; 6]);
    let mut u_prev = 0.0;
    let burn = 5_000;
    let mut sq = [0.0; 6];
    let mut innovations = vec![Vec::new(); 2];
    let mut last_hat = Vec::new();
    for (k, (x, y, u)) in seen.iter().enumerate() {
        let x_hat = kf.update(y, u_prev).to_vec();
        last_hat.clone_from(&x_hat);
        if k >= burn {
            for i in 0..6 {
                sq[i] += (x_hat[i] - x[i]).powi(2);
            }
            for (i, v) in kf.innovation().iter().enumerate() {
                innovations[i].push(*v);
            }
        }
        u_prev = *u;
    }
    // The replay is the filter the controller ran: its last estimate is the controller's.
    assert_eq!(last_hat, c.estimate());
    let count = (seen.len() - burn) as f64;
    let predicted = kf.posterior_covariance();
    for i in 0..6 {
        let ratio = sq[i] / count / predicted[(i, i)];
        assert!((ratio - 1.0).abs() < 0.15, "state {i}: ratio {ratio}");
    }
    crate::common::assert_white(&innovations, seen.len() - burn);
}

#[test]
fn a_torque_noise_that_is_not_a_standard_deviation_is_refused() {
    let arm = arm();
    for std in [-0.1, f64::NAN, f64::INFINITY] {
        let mut law = law(&arm);
        let e = Simulation::builder(&arm, &mut law, &Cycloidal::de_luca_siciliano_1989())
            .torque_noise(std, 1)
            .run()
            .unwrap_err();
        assert!(
            matches!(
                e,
                flexarm_sim::SimError::InvalidSetting {
                    name: "torque_noise_std",
                    ..
                }
            ),
            "{std}: {e}"
        );
    }
    // Zero is no disturbance: the run is the undisturbed one.
    let mut a = law(&arm);
    let mut b = law(&arm);
    let settings = flexarm_sim::Settings {
        duration: 0.3,
        ..Default::default()
    };
    let x = Simulation::builder(&arm, &mut a, &Cycloidal::de_luca_siciliano_1989())
        .settings(settings)
        .run()
        .unwrap();
    let y = Simulation::builder(&arm, &mut b, &Cycloidal::de_luca_siciliano_1989())
        .settings(settings)
        .torque_noise(0.0, 1)
        .run()
        .unwrap();
    assert_eq!(x.record.state, y.record.state);
    assert_eq!(y.record.torque_applied, y.record.torque);
}

/// Whether the run completed, max |y(η) − y_d| (deg) and max |tip-x error| over [T + 1 s,
/// T + 2 s] of a law for output point `eta` on the paper's arm and move, from the state or
/// from the Kalman filter of `sensors()`, its clock starting at `start` (s; < 0 for the
/// non-causal stable inversion) and the run lasting until 4 s.
fn from_estimates<C: flexarm_control::Controller<f64>>(
    law: C,
    eta: f64,
    start: f64,
    estimated: bool,
) -> (bool, f64, f64) {
    use flexarm_control::{Reference, Trajectory};
    let arm = arm();
    let traj = Cycloidal::de_luca_siciliano_1989();
    let shifted = move |t: f64| -> Reference<f64> { traj.sample(t + start) };
    let mut law = law;
    let mut clock = move |t: f64, x: &[f64], r: &Reference<f64>| law.torque(t + start, x, r);
    let settings = flexarm_sim::Settings {
        duration: 4.0 - start,
        ..Default::default()
    };
    let sim = if estimated {
        let model = SampledModel::new(&arm, &sensors(), 1e-3).unwrap();
        let mut sensor = MeasurementSensor::new(&arm, &sensors(), 11).unwrap();
        let mut c = Estimated::new(
            Kalman::new(model, PROCESS_NOISE).unwrap(),
            &mut clock,
            vec![0.0; 6],
        );
        Simulation::builder(&arm, &mut c, &shifted)
            .sensor(&mut sensor)
            .settings(settings)
            .output_eta(eta)
            .run()
            .unwrap()
    } else {
        Simulation::builder(&arm, &mut clock, &shifted)
            .settings(settings)
            .output_eta(eta)
            .run()
            .unwrap()
    };
    let m = sim.metrics();
    let after = sim
        .record
        .tip_x_error_in(3.0 - start, 4.0 - start)
        .unwrap_or(f64::NAN);
    (
        sim.termination.is_completed(),
        m.max_output_error_deg,
        after,
    )
}

#[test]
fn point_and_stable_inversion_from_estimates() {
    // What estimation (a 4096-count encoder, the gauge at 0.1 ft) costs the point laws, over
    // nine noise seeds (0-7 and this test's 11). Point inversion at η = 0.9 ft: max |y − y_d|
    // 4.3e-4° from the state, 0.0116-0.0157° from the filter; the tip-x error over
    // [T + 1, T + 2] 0.0144 ft from the state, 0.0119-0.0189 ft from the filter (the law's
    // own residual dominates). Stable inversion of the tip: 9.8e-5° and 0.023-0.058°; its
    // residual 1.4e-6 ft becomes 1.1e-3-4.0e-3 ft, of the order of the encoder's half count
    // at the tip, L q/2 = 3.1e-3 ft (not a bound: the filter averages counts, and the noise
    // moves it either way).
    use flexarm_control::{PointInversion, StableInversion, StableOptions};
    let arm = arm();
    let g = Gains::de_luca_siciliano_1989();
    let point = |estimated| {
        let law = PointInversion::new(&arm, 0.9, g, InversionOptions::default()).unwrap();
        from_estimates(law, 0.9, 0.0, estimated)
    };
    let stable = |estimated| {
        let traj = Cycloidal::de_luca_siciliano_1989();
        let law = StableInversion::new(&arm, 4.0, &traj, g, StableOptions::default()).unwrap();
        let start = law.start_time();
        from_estimates(law, 4.0, start, estimated)
    };
    let floor = 4.0 * std::f64::consts::PI / 4096.0;
    let (p0, p1) = (point(false), point(true));
    assert!(p0.0 && p1.0);
    assert!(
        p0.1 < 1e-3 && p1.1 > 10.0 * p0.1 && p1.1 < 0.05,
        "{p0:?} {p1:?}"
    );
    assert!((p1.2 - p0.2).abs() < 0.6 * p0.2, "{p0:?} {p1:?}");
    let (s0, s1) = (stable(false), stable(true));
    eprintln!("{p0:?} {p1:?} {s0:?} {s1:?}");
    assert!(s0.0 && s1.0);
    assert!(s0.1 < 1e-3 && s1.1 < 0.1, "{s0:?} {s1:?}");
    assert!(
        s0.2 < 1e-5 && s1.2 > 100.0 * s0.2 && s1.2 < 2.0 * floor,
        "{s0:?} {s1:?}"
    );
}

#[test]
fn the_measurement_sensor_quantizes_reads_every_kth_sample_and_delays() {
    use flexarm_sim::Sensor;
    // An encoder of 4 counts per revolution (q = π/2), read every second sample, one sample
    // late: at k = 0 … 3 the hub angles 0.1, 0.9, 1.7, 2.5 rad read 0, –, π/2, – (– = not
    // read), and the sensor hands on the reading of the sample before, the first until then.
    let arm = arm();
    let encoder = Measurement {
        every: 2,
        delay_samples: 1,
        ..Measurement::encoder(Some(4))
    };
    let mut sensor = MeasurementSensor::new(&arm, &[encoder], 3).unwrap();
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut y = Vec::new();
    let mut out = Vec::new();
    for theta in [0.1, 0.9, 1.7, 2.5] {
        sensor.measure(0.0, &[theta, 0.0, 0.0, 0.0, 0.0, 0.0], &mut y);
        out.push(y[0]);
    }
    assert_eq!((out[0], out[1]), (0.0, 0.0));
    assert!(out[2].is_nan());
    assert_eq!(out[3], half_pi);
    // After a reset the same stream again; noise σ = 0 adds nothing.
    sensor.reset();
    sensor.measure(0.0, &[1.7, 0.0, 0.0, 0.0, 0.0, 0.0], &mut y);
    assert_eq!(y, vec![half_pi]);
}
