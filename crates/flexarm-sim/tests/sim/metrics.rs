//! The metrics' definitions on hand-built records whose maxima are known, and their names.

use flexarm_sim::{Layout, Metrics, Record};

/// A one-mode arm record of four samples at t = 0, 1, 2 (= T), 3 with the given columns
/// (theta_ref, output_ref, tip_x_ref zero).
fn record(theta: [f64; 4], tip_x: [f64; 4], w: [f64; 4], u: [f64; 4]) -> Record {
    let mut r = Record::new(Layout::arm(1), 4);
    r.t = vec![0.0, 1.0, 2.0, 3.0];
    r.theta = theta.to_vec();
    r.theta_ref = vec![0.0; 4];
    r.output = theta.to_vec();
    r.output_ref = vec![0.0; 4];
    r.tip_x = tip_x.to_vec();
    r.tip_x_ref = vec![0.0; 4];
    r.tip_deflection = w.to_vec();
    r.torque = u.to_vec();
    r
}

#[test]
fn during_ends_with_the_sample_at_t_and_after_starts_past_it() {
    let r = record(
        [0.0, -0.01, 0.02, 0.005],
        [0.3, -0.5, 0.4, -0.2],
        [0.0, 0.1, -0.7, 0.06],
        [1.0, -3.0, 2.0, 0.5],
    );
    let m = Metrics::of(&r, Some(2.0));
    assert_eq!(m.max_joint_error_deg, 0.02_f64.to_degrees());
    assert_eq!(m.max_output_error_deg, 0.02_f64.to_degrees());
    assert_eq!(m.max_tip_x_error, Some(0.5));
    assert_eq!(m.max_tip_x_error_during, Some(0.5));
    // Only t = 3 is after T = 2: the sample at T belongs to the move.
    assert_eq!(m.max_tip_x_error_after, Some(0.2));
    assert_eq!(m.max_tip_deflection_after, Some(0.06));
    assert_eq!(m.max_joint_error_after_deg, Some(0.005_f64.to_degrees()));
    assert_eq!(m.max_abs_torque, 3.0);
    // With the peaks: the times of the maximising samples, the signs dropped.
    let p = Metrics::peaks(&r, Some(2.0));
    assert_eq!(
        p.max_tip_x_error.map(|p| (p.value, p.time)),
        Some((0.5, 1.0))
    );
    assert_eq!(p.max_tip_deflection_after.map(|p| p.time), Some(3.0));
    assert_eq!((p.max_abs_torque.value, p.max_abs_torque.time), (3.0, 1.0));
    // A run that ends with the reference has no "after" metrics; no end: all is during.
    let m = Metrics::of(&r, Some(3.0));
    assert_eq!(m.max_tip_x_error_after, None);
    assert_eq!(m.max_tip_deflection_after, None);
    let m = Metrics::of(&r, None);
    assert_eq!(
        (m.max_tip_x_error_during, m.max_tip_x_error_after),
        (Some(0.5), None)
    );
}

#[test]
fn a_nan_sample_is_passed_over_as_f64_max_does() {
    let r = record(
        [f64::NAN, 0.01, 0.0, 0.0],
        [f64::NAN, 0.1, 0.0, 0.0],
        [0.0; 4],
        [f64::NAN, 2.0, 0.0, 0.0],
    );
    let m = Metrics::of(&r, Some(2.0));
    assert_eq!(m.max_joint_error_deg, 0.01_f64.to_degrees());
    assert_eq!(m.max_tip_x_error, Some(0.1));
    assert_eq!(m.max_abs_torque, 2.0);
}

#[test]
fn names_are_the_serialized_keys_and_get_reads_each() {
    let r = record(
        [0.1, 0.2, 0.3, 0.4],
        [1.0, 2.0, 3.0, 4.0],
        [5.0, 6.0, 7.0, 8.0],
        [9.0; 4],
    );
    let m = Metrics::of(&r, Some(1.0));
    let v = serde_json::to_value(m).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    let mut names = Metrics::<f64>::NAMES.to_vec();
    names.sort_unstable();
    assert_eq!(keys, names);
    for name in Metrics::<f64>::NAMES {
        assert_eq!(v[name].as_f64(), m.get(name).flatten().copied(), "{name}");
    }
    assert_eq!(m.get("residual_vibration"), None);
}

#[test]
fn estimation_errors_are_rms_and_max_per_state_and_keep_a_nan() {
    // A one-mode arm under a one-mode estimate: four samples of (θ, δ, θ̇, δ̇) and their
    // estimates, errors chosen by hand (θ: 1, −1, 1, −1 → RMS 1, max 1; δ: 0, 0, 0, 2 → RMS 1,
    // max 2; θ̇: 3 at one sample → RMS 1.5; δ̇: NaN at the second sample, then finite: NaN).
    let mut layout = Layout::arm(1);
    layout.estimate_dim = 4;
    let mut r = record([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
    r.layout = layout;
    r.state = vec![0.0; 16];
    r.estimate = vec![
        1.0,
        0.0,
        3.0,
        0.0, //
        -1.0,
        0.0,
        0.0,
        f64::NAN, //
        1.0,
        0.0,
        0.0,
        0.5, //
        -1.0,
        2.0,
        0.0,
        0.5,
    ];
    let e = flexarm_sim::EstimationErrors::of(&r).unwrap();
    assert_eq!(e.states, ["theta", "delta_1", "theta_dot", "delta_dot_1"]);
    assert_eq!(&e.rms[..3], &[1.0, 1.0, 1.5]);
    assert_eq!(&e.max[..3], &[1.0, 2.0, 3.0]);
    assert!(e.rms[3].is_nan() && e.max[3].is_nan(), "{e:?}");
    // Without an estimate there are none.
    assert!(
        flexarm_sim::EstimationErrors::of(&record([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]))
            .is_none()
    );
}
