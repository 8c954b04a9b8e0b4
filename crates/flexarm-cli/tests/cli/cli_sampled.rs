//! `flexarm stability --eta E --sample-time T`: the zero dynamics at the given points, the
//! sampled-data loops, and bad values refused with exit code 1 naming the flag and value.

use crate::common::flexarm;

#[test]
fn sampled_data_json_of_the_benchmark_arm() {
    let (code, out, err) = flexarm(&[
        "stability",
        "--json",
        "--eta",
        "0",
        "--eta",
        "0.9",
        "--eta",
        "3",
        "--sample-time",
        "1e-3",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["gamma_zeros"].as_array().unwrap().len(), 2);
    assert!(v["eta_star"].as_f64().unwrap() > 1.8);
    let zd = v["zero_dynamics"].as_array().unwrap();
    let etas: Vec<f64> = zd.iter().map(|r| r["eta"].as_f64().unwrap()).collect();
    assert_eq!(etas, [0.0, 0.9, 3.0]);
    let mp: Vec<bool> = zd
        .iter()
        .map(|r| r["minimum_phase"].as_bool().unwrap())
        .collect();
    // Undamped arm: on the imaginary axis below η*, a real pair ±122 1/s at η = 3 ft.
    assert_eq!(mp, [true, true, false]);
    assert_eq!(zd[0]["eigenvalues"].as_array().unwrap().len(), 4);
    let sd = v["sampled_data"].as_array().unwrap();
    assert_eq!(sd.len(), 3);
    let get = |i: usize, k: &str| sd[i][k].as_f64().unwrap();
    for i in 0..3 {
        assert_eq!(get(i, "sample_time"), 1e-3);
        let (rho, sigma) = (get(i, "spectral_radius"), get(i, "growth_rate"));
        assert!((sigma - rho.ln() / 1e-3).abs() <= 1e-9 * sigma.abs().max(1.0));
    }
    assert_eq!(sd[0]["law"], "joint inversion");
    assert_eq!(sd[1]["law"], "point inversion");
    // Joint inversion: a very slow growth (3.8e-4 1/s) of the 13.46 rad/s zero-dynamics mode.
    assert!(get(0, "growth_rate") > 0.0 && get(0, "growth_rate") < 1e-3);
    assert!((get(0, "dominant_frequency") - 13.457).abs() < 0.01);
    // Point inversion at 0.9 ft: about 1.09 1/s at 122.4 rad/s (19.5 Hz).
    assert!(
        (get(1, "growth_rate") - 1.0915).abs() < 0.01,
        "{}",
        get(1, "growth_rate")
    );
    assert!((get(1, "dominant_frequency") - 122.44).abs() < 0.1);
    // Beyond η* the continuous loop is unstable too.
    assert!(get(2, "continuous_max_real_part") > 100.0);
}

#[test]
fn defaults_keep_the_grid_and_use_the_paper_points() {
    let (code, out, err) = flexarm(&["stability", "--json", "--sample-time", "0.005"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["zero_dynamics"].as_array().unwrap().len(), 9);
    let sd = v["sampled_data"].as_array().unwrap();
    let etas: Vec<f64> = sd.iter().map(|r| r["eta"].as_f64().unwrap()).collect();
    assert_eq!(etas, [0.0, 0.9]);
    // Without --sample-time there is no sampled_data key.
    let (code, out, _) = flexarm(&["stability", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v.get("sampled_data").is_none());
    // The text output: one line per loop.
    let (code, out, _) = flexarm(&["stability", "--sample-time", "1e-3"]);
    assert_eq!(code, 0);
    assert_eq!(out.matches("sampled-data loop, eta = ").count(), 2, "{out}");
    assert!(out.contains("eta = 0.9 (point inversion)"), "{out}");
}

#[test]
fn bad_values_exit_1_naming_the_flag() {
    for (args, flag, value) in [
        (vec!["--eta", "-1"], "--eta", "-1"),
        (vec!["--eta", "4.5"], "--eta", "4.5"),
        (vec!["--eta", "nan"], "--eta", "NaN"),
        (vec!["--eta", "inf"], "--eta", "inf"),
        (vec!["--sample-time", "-1e-3"], "--sample-time", "-0.001"),
        (vec!["--sample-time", "0"], "--sample-time", "0"),
        (vec!["--sample-time", "inf"], "--sample-time", "inf"),
        (vec!["--sample-time", "NaN"], "--sample-time", "NaN"),
    ] {
        let mut all = vec!["stability", "--json"];
        all.extend(&args);
        let (code, out, err) = flexarm(&all);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(flag) && err.contains(value), "{args:?}: {err}");
        assert!(out.is_empty(), "{out}");
    }
    // Not a number at all: a usage error (clap).
    let (code, _, _) = flexarm(&["stability", "--sample-time", "fast"]);
    assert_eq!(code, 2);
}
