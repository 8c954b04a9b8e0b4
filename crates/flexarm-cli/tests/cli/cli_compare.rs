//! `flexarm compare`: the three files, one row per law and payload scale, and the
//! targets read from the CSV the command writes (stable inversion at the tip, ZVD shaping).

use crate::common::flexarm;

#[test]
fn compare_writes_every_law_and_meets_the_targets() {
    let dir = std::env::temp_dir().join(format!("flexarm-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let (code, out, err) = flexarm(&["compare", "--out", d]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("30 runs"), "{out}");
    let md = std::fs::read_to_string(dir.join("compare.md")).unwrap();
    assert!(md.contains("| stable inversion, tip | 1 |"), "{md}");
    let svg = std::fs::read_to_string(dir.join("compare.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    let csv = std::fs::read_to_string(dir.join("compare.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "law,payload_scale,max_tip_error,residual_tip_vibration,max_tip_angle_error_deg,peak_torque,move_duration,diverged"
        )
    );
    let rows: Vec<(String, Vec<f64>)> = lines
        .map(|l| {
            let (law, rest) = l[1..].split_once("\",").unwrap();
            let v = rest
                .split(',')
                .map(|x| match x {
                    "true" => 1.0,
                    "false" => 0.0,
                    x => x.parse().unwrap(),
                })
                .collect();
            (law.to_string(), v)
        })
        .collect();
    assert_eq!(rows.len(), 30);
    let get = |law: &str, scale: f64| {
        rows.iter()
            .find(|(l, v)| l == law && v[0] == scale)
            .unwrap_or_else(|| panic!("{law} {scale}"))
            .1
            .clone()
    };
    // Stable inversion at the tip on the nominal arm (its targets).
    let s = get("stable inversion, tip", 1.0);
    assert!(s[1] <= 1.5e-3 && s[2] <= 2e-4 && s[3] <= 0.005, "{s:?}");
    assert!(s[6] == 0.0);
    // 50x below closed-loop joint inversion during the move.
    let j = get("joint inversion (closed loop)", 1.0);
    assert!(s[1] * 50.0 <= j[1], "{s:?} vs {j:?}");
    // ZVD-shaped joint inversion: residual <= 5 % of the unshaped at the nominal payload,
    // <= 20 % at 0.7 and 1.3.
    for (scale, bound) in [(0.7, 0.2), (1.0, 0.05), (1.3, 0.2)] {
        let shaped = get("joint inversion, ZVD-shaped", scale);
        let plain = get("joint inversion (closed loop)", scale);
        assert!(
            shaped[2] <= bound * plain[2],
            "x{scale}: {shaped:?} vs {plain:?}"
        );
        // The shaped move is longer by one period of the first clamped-mass mode (0.467 s).
        assert!((shaped[5] - plain[5] - 0.467).abs() < 2e-3, "{shaped:?}");
    }
    // The laws from measurements: the estimated joint inversion's tip error during the move
    // within 10 % of the full-state law's (0.0778 against 0.0773 ft), neither estimated law
    // diverging at any payload.
    let k = get(
        "joint inversion from a Kalman filter (encoder 4096, gauge)",
        1.0,
    );
    assert!((k[1] - j[1]).abs() <= 0.1 * j[1], "{k:?} vs {j:?}");
    for scale in [0.7, 1.0, 1.3] {
        for law in [
            "joint inversion from a Kalman filter (encoder 4096, gauge)",
            "LQG (Kalman, encoder 16384, gauge)",
        ] {
            assert_eq!(get(law, scale)[6], 0.0, "{law} x{scale}");
        }
    }
    // A second run into the same directory needs --force.
    let (code, _, err) = flexarm(&["compare", "--out", d]);
    assert_eq!(code, 1, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_names_a_bad_arm_file() {
    let dir = std::env::temp_dir().join(format!("flexarm-compare-bad-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let arm = dir.join("arm.toml");
    std::fs::write(
        &arm,
        "[arm]\nlength = -1.0\nmass_per_length = 1.0\nflexural_rigidity = 1.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, err) = flexarm(&[
        "compare",
        "--arm",
        arm.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("arm.toml") && err.contains("length"), "{err}");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
