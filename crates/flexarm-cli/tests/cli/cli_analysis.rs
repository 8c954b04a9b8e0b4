//! `flexarm bode` and `flexarm zeros`: the CSV and JSON contracts, agreement of the models
//! where they must agree, and errors naming the flag.

use crate::common::flexarm;

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("flexarm-bode-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn bode_writes_the_documented_columns() {
    let dir = temp_dir("ok");
    let d = dir.to_str().unwrap();
    let (code, _, err) = flexarm(&[
        "bode", "--eta", "0.9", "--modes", "2,16", "--exact", "--points", "200", "--out", d,
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("bode.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "omega,m2_magnitude_db,m2_phase_deg,m16_magnitude_db,m16_phase_deg,exact_magnitude_db,exact_phase_deg"
        )
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 200);
    assert_eq!((rows[0][0], rows[199][0]), (1.0, 1e4));
    // At 1 rad/s (below the first pole, 14.4 rad/s) all three agree: the rigid body dominates.
    for c in [3, 5] {
        assert!((rows[0][c] - rows[0][1]).abs() < 0.01, "{:?}", rows[0]);
    }
    // The 16-mode model and the exact one agree to 1e-3 dB below 200 rad/s away from the
    // resonances and antiresonances (|G| not near 0 or ∞).
    for r in rows.iter().filter(|r| r[0] < 200.0 && r[5].abs() < 60.0) {
        assert!(
            (r[3] - r[5]).abs() < 1e-3 || (r[3] - r[5]).abs() < 1e-6 * r[5].abs(),
            "{r:?}"
        );
    }
    // The phase is unwrapped: neighbouring values differ by less than 180°.
    for w in rows.windows(2) {
        for c in [2, 4, 6] {
            assert!(
                (w[1][c] - w[0][c]).abs() <= 180.0 + 1e-9,
                "{:?} -> {:?}",
                w[0],
                w[1]
            );
        }
    }
    let svg = std::fs::read_to_string(dir.join("bode.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("exact") && svg.contains("m16"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bode_errors_name_the_flag_and_value() {
    let dir = temp_dir("bad");
    let d = dir.to_str().unwrap();
    for (args, needle) in [
        (vec!["--eta", "-1"], "--eta -1"),
        (vec!["--eta", "4.5"], "--eta 4.5"),
        (vec!["--eta", "NaN"], "--eta NaN"),
        (vec!["--eta", "1", "--modes", "0"], "--modes 0"),
        (vec!["--eta", "1", "--modes", "201"], "--modes 201"),
        (
            vec!["--eta", "1", "--min-frequency", "0"],
            "--min-frequency 0",
        ),
        (
            vec![
                "--eta",
                "1",
                "--min-frequency",
                "10",
                "--max-frequency",
                "5",
            ],
            "--min-frequency 10",
        ),
    ] {
        let mut all = vec!["bode"];
        all.extend(args.iter().copied());
        all.extend(["--out", d]);
        let (code, _, err) = flexarm(&all);
        assert_eq!(code, 1, "{all:?}: {err}");
        assert!(err.contains(needle), "{all:?}: {err}");
        assert!(!dir.exists(), "{all:?} left {d}");
    }
}

fn zeros_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["zeros", "--json"];
    all.extend(args);
    let (code, out, err) = flexarm(&all);
    assert_eq!(code, 0, "{all:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

fn pairs(v: &serde_json::Value) -> Vec<(f64, f64)> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

#[test]
fn zeros_json_contract_and_convergence() {
    let exact = zeros_json(&["--eta", "0.9", "--exact", "--max-frequency", "3000"]);
    assert_eq!(exact["model"], "exact");
    assert!(exact["modes"].is_null());
    assert_eq!(exact["eta"], 0.9);
    let m16 = zeros_json(&["--eta", "0.9", "--modes", "16"]);
    assert_eq!(
        (m16["model"].as_str(), m16["modes"].as_u64()),
        (Some("modes"), Some(16))
    );
    for v in [&exact, &m16] {
        for key in ["poles", "zeros"] {
            let p = pairs(&v[key]);
            assert!(!p.is_empty(), "{key}");
            // Sorted by modulus.
            for w in p.windows(2) {
                assert!(
                    w[0].0.hypot(w[0].1) <= w[1].0.hypot(w[1].1) + 1e-9,
                    "{key}: {w:?}"
                );
            }
        }
    }
    // The lowest zero pair ±16.9479i and the first pole pair ±14.4003i agree between the
    // 16-mode and the exact model; the exact model has the real pair ±1819.67 (non-minimum
    // phase), found by the 16-mode model at 1808.37.
    let lowest = |v: &serde_json::Value, key: &str| {
        pairs(&v[key])
            .into_iter()
            .filter(|p| p.1 > 1.0)
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min)
    };
    assert!((lowest(&exact, "zeros") - 16.947854).abs() < 1e-5);
    assert!((lowest(&m16, "zeros") - 16.947854).abs() < 1e-5);
    assert!((lowest(&exact, "poles") - 14.400334).abs() < 1e-5);
    assert!((lowest(&m16, "poles") - 14.400334).abs() < 1e-3);
    let real = |v: &serde_json::Value| {
        pairs(&v["zeros"])
            .into_iter()
            .filter(|p| p.0 > 1.0 && p.1.abs() < 1e-6 * p.0)
            .map(|p| p.0)
            .fold(f64::INFINITY, f64::min)
    };
    assert!((real(&exact) - 1819.668352).abs() < 1e-3);
    assert!((real(&m16) - 1808.37).abs() < 0.01);
    // Bad values exit 1 naming the flag.
    for (args, needle) in [
        (vec!["--eta", "-0.5"], "--eta -0.5"),
        (
            vec!["--eta", "1", "--max-frequency", "-3"],
            "--max-frequency -3",
        ),
        (vec!["--eta", "1", "--exact", "--modes", "4"], "--modes"),
    ] {
        let mut all = vec!["zeros"];
        all.extend(args.iter().copied());
        let (code, _, err) = flexarm(&all);
        assert_eq!(code, 1, "{all:?}: {err}");
        assert!(err.contains(needle), "{all:?}: {err}");
    }
}

/// `--kelvin-voigt`: the damped exact beam's poles leave the imaginary axis with
/// Re s = −cω²/2 and |s| = ω (proportional damping), the tip's real zero pair ±52.2 1/s
/// becomes two unequal real zeros; bad values and combinations exit 1 naming the flag; the
/// damped Bode plot of the 16-mode model with F = cK follows the damped exact one.
#[test]
fn kelvin_voigt_damping_of_the_exact_beam() {
    let c = 1e-3;
    let v = zeros_json(&[
        "--eta",
        "4",
        "--exact",
        "--kelvin-voigt",
        "1e-3",
        "--max-frequency",
        "400",
    ]);
    assert_eq!(v["model"], "exact");
    assert_eq!(v["kelvin_voigt"], c);
    let poles = pairs(&v["poles"]);
    assert_eq!(poles.len(), 2 + 6, "{poles:?}");
    for &(re, im) in &poles[2..] {
        let w = re.hypot(im);
        assert!((re + c * w * w / 2.0).abs() < 1e-9 * w, "{re} {im}");
    }
    let zeros = pairs(&v["zeros"]);
    assert!(zeros.iter().all(|z| z.1 == 0.0), "{zeros:?}");
    assert!(
        (zeros[0].0 + 50.862).abs() < 1e-3 && (zeros[1].0 - 53.588).abs() < 1e-3,
        "{zeros:?}"
    );

    for (args, flag) in [
        (
            vec!["zeros", "--eta", "4", "--kelvin-voigt", "1e-3"],
            "--kelvin-voigt",
        ),
        (
            vec!["zeros", "--eta", "4", "--exact", "--kelvin-voigt", "-1"],
            "--kelvin-voigt -1",
        ),
        (
            vec![
                "zeros",
                "--eta",
                "4",
                "--exact",
                "--kelvin-voigt",
                "1e-3",
                "--max-frequency",
                "2000",
            ],
            "1/c",
        ),
    ] {
        let (code, out, err) = flexarm(&args);
        assert_eq!(code, 1, "{args:?}: {out}");
        assert!(err.contains(flag), "{args:?}: {err}");
    }

    let dir = temp_dir("kv");
    let d = dir.to_str().unwrap();
    let (code, _, err) = flexarm(&[
        "bode",
        "--eta",
        "2",
        "--modes",
        "16",
        "--exact",
        "--kelvin-voigt",
        "1e-3",
        "--points",
        "100",
        "--max-frequency",
        "300",
        "--out",
        d,
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("bode.csv")).unwrap();
    for line in csv.lines().skip(1) {
        let r: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert!((r[1] - r[3]).abs() < 2e-3, "{line}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A response f64 cannot compute is refused, not written as NaN in every row with exit 0
/// (a Kelvin–Voigt coefficient of 1e300).
#[test]
fn bode_refuses_a_response_that_is_nan() {
    let root = crate::common::scratch("bode-nan");
    let out = root.join("b");
    let (code, _, err) = crate::common::flexarm(&[
        "bode",
        "--eta",
        "1",
        "--exact",
        "--kelvin-voigt",
        "1e300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("the `exact` response cannot be computed in f64"),
        "{err}"
    );
    assert!(!out.exists());
}
