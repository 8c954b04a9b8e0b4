//! `flexarm record` and `flexarm identify`: the README's worked example end to end (with
//! its targets), a record of θ alone, and bad input.

use crate::common::{flexarm, scratch};
use std::path::Path;

const TRUE_ARM: &str = "examples/identify/true_arm_pd_feedforward.toml";
const GUESS: &str = "examples/identify/guess_arm.toml";

/// The true values of examples/identify/true_arm_pd_feedforward.toml.
const TRUE_EI: f64 = 31.627585;
const TRUE_ML: f64 = 3.976448e-3;
const TRUE_C: f64 = 0.05;

fn run_true_arm(root: &Path) -> String {
    let run = root.join("run");
    let (code, _, err) = flexarm(&["run", TRUE_ARM, "--out", run.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    run.join("trajectory.csv").display().to_string()
}

fn record(root: &Path, trajectory: &str, extra: &[&str], name: &str) -> String {
    let out = root.join(name).display().to_string();
    let mut args = vec![
        "record", trajectory, "--noise", "0.01", "--seed", "1", "--out", &out,
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = flexarm(&args);
    assert_eq!(code, 0, "{err}");
    out
}

fn identify(record: &str, fit: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["identify", record, "--arm", GUESS, "--fit", fit, "--json"];
    args.extend_from_slice(extra);
    let (code, out, err) = flexarm(&args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).expect("identify --json prints JSON")
}

#[test]
fn recovers_ei_payload_and_damping_from_a_noisy_record() {
    let root = scratch("identify");
    let trajectory = run_true_arm(&root);
    let rec = record(&root, &trajectory, &[], "record.csv");
    let out = root.join("fit");
    let v = identify(
        &rec,
        "flexural_rigidity,payload_mass,modal_damping",
        &["--out", out.to_str().unwrap()],
    );
    assert_eq!(v["converged"], true, "{v}");
    for (key, truth, limit) in [
        ("flexural_rigidity", TRUE_EI, 0.01),
        ("payload_mass", TRUE_ML, 0.03),
        ("modal_damping", TRUE_C, 0.10),
    ] {
        let p = &v["parameters"][key];
        let (value, std) = (p["value"].as_f64().unwrap(), p["std"].as_f64().unwrap());
        assert!(
            (value / truth - 1.0).abs() < limit,
            "{key} = {value}, true {truth}"
        );
        assert!(
            (value - truth).abs() <= 2.0 * std,
            "{key} = {value} ± {std} does not cover {truth}"
        );
        assert_eq!(p["identifiable"], true);
    }
    // The residuals are at the noise level: the fitted model explains the record.
    for channel in ["theta", "tip_deflection"] {
        let (r, n) = (
            v["residual_rms"][channel].as_f64().unwrap(),
            v["noise_std"][channel].as_f64().unwrap(),
        );
        assert!((r / n - 1.0).abs() < 0.1, "{channel}: rms {r} vs noise {n}");
    }
    let order: Vec<&str> = v["parameter_order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(
        order,
        ["flexural_rigidity", "payload_mass", "modal_damping"]
    );
    let c = &v["correlation"];
    assert_eq!(c[0][0], 1.0);
    assert_eq!(c[0][1], c[1][0]);
    for f in ["identify.json", "fit_theta.svg", "fit_tip_deflection.svg"] {
        assert!(out.join(f).is_file(), "{f} written");
    }
}

/// θ alone (1 % noise on θ, no tip channel): the payload still sets the rigid inertia and is
/// found, but the flexible parameters barely show in the hub angle, and the error bars say so.
#[test]
fn a_record_of_theta_alone_identifies_what_theta_can() {
    let root = scratch("identify-theta");
    let trajectory = run_true_arm(&root);
    let rec = record(&root, &trajectory, &["--theta-only"], "theta.csv");
    let v = identify(&rec, "flexural_rigidity,payload_mass,modal_damping", &[]);
    let get = |k: &str, f: &str| v["parameters"][k][f].as_f64();
    let ml = get("payload_mass", "value").unwrap();
    assert!((ml / TRUE_ML - 1.0).abs() < 0.03, "payload_mass = {ml}");
    for (key, truth, min_relative_std) in [
        ("flexural_rigidity", TRUE_EI, 0.1),
        ("modal_damping", TRUE_C, 0.5),
    ] {
        let p = &v["parameters"][key];
        match (get(key, "value"), get(key, "std")) {
            (Some(value), Some(std)) => {
                assert_eq!(p["identifiable"], true);
                assert!(std / value.abs() > min_relative_std, "{key}: {p}");
                assert!((value - truth).abs() <= 2.0 * std, "{key}: {p} vs {truth}");
            }
            _ => {
                assert_eq!(p["identifiable"], false, "{key}: {p}");
                assert!(p["reason"].is_string(), "{key}: {p}");
            }
        }
    }
    assert!(v["residual_rms"]["tip_deflection"].is_null());
}

#[test]
fn bad_records_and_keys_are_refused_with_the_file_line_and_column() {
    let root = scratch("identify-bad");
    let bad = root.join("bad.csv");
    std::fs::write(&bad, "t,torque,theta\n0,0,0\n0.001,0,zero\n0.002,0,0\n").unwrap();
    let (code, _, err) = flexarm(&["identify", bad.to_str().unwrap(), "--fit", "payload_mass"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("bad.csv") && err.contains("line 3") && err.contains("theta"),
        "{err}"
    );
    std::fs::write(&bad, "t,torque\n0,0\n0.001,0\n0.002,0\n").unwrap();
    let (code, _, err) = flexarm(&["identify", bad.to_str().unwrap(), "--fit", "payload_mass"]);
    assert_eq!(code, 1);
    assert!(err.contains("theta"), "{err}");
    std::fs::write(&bad, "t,torque,theta\n0,0,0\n0.001,0,0\n0.003,0,0\n").unwrap();
    let (code, _, err) = flexarm(&["identify", bad.to_str().unwrap(), "--fit", "payload_mass"]);
    assert_eq!(code, 1);
    assert!(err.contains("bad.csv") && err.contains("uniform"), "{err}");
    std::fs::write(&bad, "t,torque,theta\n0,0,0\n0.001,1,0.1\n0.002,0,0.3\n").unwrap();
    let (code, _, err) = flexarm(&["identify", bad.to_str().unwrap(), "--fit", "payload_mas"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("payload_mas") && err.contains("payload_mass"),
        "{err}"
    );
    let (code, _, err) = flexarm(&["identify", "/nonexistent/r.csv", "--fit", "payload_mass"]);
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent/r.csv"), "{err}");
    // Finite readings so large that the sum of squared residuals overflows: named as such,
    // with the file (it was "invalid parameter `cost` = inf", naming neither).
    let rows: String = (0..50)
        .map(|k| {
            format!(
                "{},0,{}\n",
                k as f64 * 1e-3,
                if k == 20 { "1e200" } else { "0" }
            )
        })
        .collect();
    std::fs::write(&bad, format!("t,torque,theta\n{rows}")).unwrap();
    let (code, _, err) = flexarm(&[
        "identify",
        bad.to_str().unwrap(),
        "--fit",
        "payload_mass",
        "--noise-theta",
        "1e-3",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("bad.csv") && err.contains("sum of squared residuals overflows"),
        "{err}"
    );
}

/// `record` refuses to write over its input (a run's trajectory.csv was replaced by a noisy
/// four-column record, exit 0) and refuses a noise whose record is not finite (θ = 1e300 made
/// the channel's RMS overflow: every θ written as -inf).
#[test]
fn record_keeps_its_input_and_writes_only_finite_values() {
    let root = scratch("record-guards");
    let input = root.join("trajectory.csv");
    let rows: String = (0..20)
        .map(|k| format!("{},{},{},{}\n", 0.001 * k as f64, 0.1, 0.01 * k as f64, 0.0))
        .collect();
    std::fs::write(&input, format!("t,torque,theta,tip_deflection\n{rows}")).unwrap();
    let before = std::fs::read(&input).unwrap();
    let i = input.to_str().unwrap();
    let (code, _, err) = flexarm(&["record", i, "--noise", "0.01", "--out", i]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("it is the input record"), "{err}");
    assert_eq!(std::fs::read(&input).unwrap(), before);
    let huge = format!("t,torque,theta,tip_deflection\n{rows}").replacen(
        "0.001,0.1,0.01,0",
        "0.001,0.1,1e300,0",
        1,
    );
    assert!(huge.contains("1e300"));
    std::fs::write(&input, huge).unwrap();
    let out = root.join("noisy.csv");
    let (code, _, err) = flexarm(&[
        "record",
        i,
        "--noise",
        "0.01",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("`--noise` = 0.01: the noisy `theta`") && err.contains("not finite"),
        "{err}"
    );
    assert!(!out.exists());
}
