//! `flexarm sensitivity`: the JSON shape, values that agree with `flexarm run`, and refusals.

use crate::common::{flexarm, scratch};

#[test]
fn json_has_every_metric_with_a_derivative_per_parameter() {
    let (code, out, err) = flexarm(&[
        "sensitivity",
        "scenarios/pd_feedforward.toml",
        "--wrt",
        "payload_mass,flexural_rigidity",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let root = scratch("sensitivity");
    let run = root.join("run");
    let (code, _, err) = flexarm(&[
        "run",
        "scenarios/pd_feedforward.toml",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    // The values are those of an RK4 run of the same scenario (the run above uses Dopri5).
    for (metric, key) in [
        ("max_joint_error_deg", "max_joint_error_deg"),
        ("max_tip_x_error", "max_tip_x_error"),
        ("max_tip_deflection_after", "max_tip_deflection_after"),
        ("max_abs_torque", "max_abs_torque"),
    ] {
        let (a, b) = (
            v[metric]["value"].as_f64().unwrap(),
            summary[key].as_f64().unwrap(),
        );
        assert!((a / b - 1.0).abs() < 1e-4, "{metric}: {a} vs {b}");
    }
    for metric in [
        "max_joint_error_deg",
        "max_tip_x_error",
        "max_tip_deflection_after",
        "max_abs_torque",
    ] {
        let m = &v[metric];
        for k in ["value", "d_payload_mass", "d_flexural_rigidity", "at_time"] {
            assert!(
                m[k].as_f64().is_some_and(f64::is_finite),
                "{metric}.{k}: {m}"
            );
        }
    }
}

#[test]
fn unknown_parameters_and_unsupported_laws_are_refused() {
    let (code, _, err) = flexarm(&["sensitivity", "scenarios/pd.toml", "--wrt", "payload"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("payload") && err.contains("payload_mass"),
        "{err}"
    );
    let (code, _, err) = flexarm(&[
        "sensitivity",
        "scenarios/joint_inversion_open_loop.toml",
        "--wrt",
        "payload_mass",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("controller.kind"), "{err}");
}
