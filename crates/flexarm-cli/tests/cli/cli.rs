//! `flexarm modes`: output against independent values, and input errors naming the key.

use std::io::Write;

use crate::common::flexarm;

fn arm_file(body: &str) -> tempfile_like::TempFile {
    tempfile_like::TempFile::new(body)
}

/// A tiny self-cleaning temporary file (std only).
mod tempfile_like {
    use std::path::PathBuf;
    pub struct TempFile(pub PathBuf);
    impl TempFile {
        pub fn new(body: &str) -> Self {
            use std::sync::atomic::{AtomicUsize, Ordering};
            static N: AtomicUsize = AtomicUsize::new(0);
            let p = std::env::temp_dir().join(format!(
                "flexarm-cli-{}-{}.toml",
                std::process::id(),
                N.fetch_add(1, Ordering::SeqCst)
            ));
            let mut f = std::fs::File::create(&p).unwrap();
            super::Write::write_all(&mut f, body.as_bytes()).unwrap();
            TempFile(p)
        }
        pub fn path(&self) -> &str {
            self.0.to_str().unwrap()
        }
    }
    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }
}

const CANTILEVER: &str = "[arm]\nlength = 2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\n";

#[test]
fn benchmark_arm_json() {
    let (code, out, err) = flexarm(&["modes", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "beta",
        "frequency_hz",
        "stiffness",
        "sigma",
        "tip_value",
        "tip_slope",
    ] {
        assert_eq!(v[key].as_array().unwrap().len(), 2, "{key}");
    }
    // Within the identification residuals (~1 %) of the paper's figures.
    let f: Vec<f64> = v["frequency_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let k: Vec<f64> = v["stiffness"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (a, b) in f
        .iter()
        .zip([2.12, 14.3])
        .chain(k.iter().zip([5.54, 198.56]))
    {
        assert!((a / b - 1.0).abs() < 0.015, "{a} vs {b}");
    }
}

#[test]
fn cantilever_file_matches_literature() {
    let file = arm_file(CANTILEVER);
    let (code, out, err) = flexarm(&["modes", "--arm", file.path(), "--modes", "4", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let beta: Vec<f64> = v["beta"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (a, b) in beta.iter().zip([1.875104, 4.694091, 7.854757, 10.995541]) {
        assert!((a - b).abs() < 1e-6);
    }
    // f_1 = β₁²√(EI/ρA)/(2πL²), k_1 = EI β₁⁴/L³ for the cantilever.
    let f1 = v["frequency_hz"][0].as_f64().unwrap();
    let want =
        1.875104068711961f64.powi(2) * (50.0f64 / 3.0).sqrt() / (2.0 * std::f64::consts::PI * 4.0);
    assert!((f1 / want - 1.0).abs() < 1e-12, "{f1} vs {want}");
    let k1 = v["stiffness"][0].as_f64().unwrap();
    assert!((k1 / (50.0 * 1.875104068711961f64.powi(4) / 8.0) - 1.0).abs() < 1e-12);
    // Human-readable output works too.
    let (code, out, _) = flexarm(&["modes", "--arm", file.path()]);
    assert_eq!(code, 0);
    assert!(out.contains("clamped-mass basis, 2 modes"), "{out}");
}

#[test]
fn bad_arm_files_name_the_key() {
    let cases: &[(&str, &[&str])] = &[
        (
            "[arm]\nlength = 2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\nlenght = 1.0\n",
            &["lenght"],
        ),
        (
            "[arm]\nlength = 2.0\nflexural_rigidity = 50.0\n",
            &["mass_per_length"],
        ),
        (
            "[arm]\nlength = \"long\"\nmass_per_length = 3.0\nflexural_rigidity = 50.0\n",
            &["length"],
        ),
        (
            "[arm]\nlength = -2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\n",
            &["arm.length", "-2"],
        ),
        (
            "[arm]\nlength = 2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\npayload_mass = -1.0\n",
            &["arm.payload_mass", "-1"],
        ),
        (
            "[arm]\nlength = 2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\nmode_basis = \"free\"\n",
            &["arm.mode_basis", "free"],
        ),
        (
            "[arm]\nlength = 2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\nmodes = -3\n",
            &["arm.modes", "-3"],
        ),
        (
            "[arm]\nlength = 2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\nhub_inertia = nan\n",
            &["arm.hub_inertia"],
        ),
        ("[arms]\nlength = 2.0\n", &["arms"]),
    ];
    for (body, needles) in cases {
        let file = arm_file(body);
        let (code, out, err) = flexarm(&["modes", "--arm", file.path()]);
        assert_ne!(code, 0, "accepted:\n{body}");
        assert!(out.is_empty(), "printed output for a bad file: {out}");
        for n in *needles {
            assert!(
                err.contains(n),
                "error for\n{body}\ndoes not name `{n}`: {err}"
            );
        }
    }
    let (code, _, err) = flexarm(&["modes", "--arm", "/nonexistent/arm.toml"]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent/arm.toml"), "{err}");
}

#[test]
fn stability_of_the_benchmark_arm() {
    let (code, out, err) = flexarm(&["stability", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let zeros: Vec<f64> = v["gamma_zeros"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(zeros.len(), 2);
    // docs/ARCHITECTURE.md, §Benchmark arm: near 1.9 ft and 3.64 ft with a consistent model.
    assert!(
        (zeros[0] - 1.9).abs() < 0.05 && (zeros[1] - 3.64).abs() < 0.02,
        "{zeros:?}"
    );
    let eta_star = v["eta_star"].as_f64().unwrap();
    assert_eq!(eta_star, zeros[0]);
    for row in v["zero_dynamics"].as_array().unwrap() {
        let eta = row["eta"].as_f64().unwrap();
        let verdict = row["stability"].as_str().unwrap();
        let ev = row["eigenvalues"].as_array().unwrap();
        assert_eq!(ev.len(), 4, "2m eigenvalues at eta {eta}");
        let max_re = ev
            .iter()
            .map(|z| z[0].as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max);
        if eta < eta_star {
            assert_eq!(verdict, "marginally stable", "eta {eta}");
            assert!(max_re.abs() < 1e-6, "eta {eta}: {max_re}");
        } else {
            assert_eq!(verdict, "unstable", "eta {eta}");
            assert!(max_re > 1.0, "eta {eta}: {max_re}");
        }
    }
    let (code, out, _) = flexarm(&["stability"]);
    assert_eq!(code, 0);
    assert!(out.contains("eta* = 1.88"), "{out}");
}

#[test]
fn stability_of_a_rigid_arm_file_and_bad_files() {
    let file = arm_file(
        "[arm]\nlength = 1.0\nmass_per_length = 1.0\nflexural_rigidity = 10.0\nhub_inertia = 0.5\nmodes = 0\n",
    );
    let (code, out, err) = flexarm(&["stability", "--arm", file.path(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["eta_star"].is_null());
    assert_eq!(v["gamma_zeros"].as_array().unwrap().len(), 0);
    let bad = arm_file(
        "[arm]\nlength = 1.0\nmass_per_length = 1.0\nflexural_rigidity = 10.0\nhub_inertia = -0.5\n",
    );
    let (code, _, err) = flexarm(&["stability", "--arm", bad.path()]);
    assert_ne!(code, 0);
    assert!(
        err.contains("arm.hub_inertia") && err.contains("-0.5"),
        "{err}"
    );
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("flexarm-cli-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn run_writes_trajectory_and_summary() {
    let file = arm_file("[controller]\nkind = \"pd-feedforward\"\n[simulation]\nduration = 0.5\n");
    let dir = temp_dir("run-ok");
    let (code, _, err) = flexarm(&["run", file.path(), "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,theta,theta_dot,theta_ref,output,output_ref,tip_x,tip_x_ref,tip_deflection,torque,delta_1,delta_2,delta_dot_1,delta_dot_2"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 501);
    assert!(rows.iter().all(|r| r.len() == 14));
    assert!((rows[500][0] - 0.5).abs() < 1e-12);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["diverged"], false);
    assert!(summary["divergence_time"].is_null());
    assert_eq!(summary["samples"], 501);
    assert!(summary["rhs_evaluations"].as_u64().unwrap() > 500);
    // The summary's maximum joint error is that of the CSV rows (recomputed here).
    let max_err = rows
        .iter()
        .map(|r| (r[1] - r[3]).abs())
        .fold(0.0, f64::max)
        .to_degrees();
    assert!((summary["max_joint_error_deg"].as_f64().unwrap() - max_err).abs() < 1e-12);
    for key in [
        "max_output_error_deg",
        "max_tip_x_error",
        "max_tip_x_error_after",
        "max_abs_torque",
    ] {
        assert!(summary.get(key).is_some(), "{key}");
    }
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}"); // trajectory.csv, summary.json, scenario.toml
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn diverged_run_still_writes_both_files_and_exits_3() {
    let file = arm_file(
        "[controller]\nkind = \"point-inversion\"\neta = 2.0\nallow_unstable = true\n[simulation]\nduration = 0.1\n",
    );
    let dir = temp_dir("run-diverged");
    let (code, _, err) = flexarm(&["run", file.path(), "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("diverged"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["diverged"], true);
    let t = summary["divergence_time"].as_f64().unwrap();
    assert!(t > 0.0 && t < 0.1);
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().count() as u64,
        1 + summary["samples"].as_u64().unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scenario_exits_non_zero_naming_the_key() {
    let file = arm_file("[controller]\nkind = \"point-inversion\"\neta = 7.5\n");
    let dir = temp_dir("run-bad");
    let (code, _, err) = flexarm(&["run", file.path(), "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        err.contains("controller.eta") && err.contains("7.5"),
        "{err}"
    );
    assert!(!dir.exists(), "no output for a rejected scenario");
}

/// What `flexarm paper --out DIR` must have written into `dir` (its stdout `out`, its stderr
/// `err`); run by `cli_reliability::paper_twice_into_the_same_directory`, which runs the
/// command (one run of it serves both tests).
pub(crate) fn check_paper_output(dir: &std::path::Path, out: &str, err: &str) {
    assert!(out.contains("REPORT.md"), "{out}");
    // One progress line per scenario on stderr.
    assert_eq!(err.lines().count(), 9, "{err}");
    for n in 3..=19 {
        let svg = std::fs::read_to_string(dir.join(format!("fig{n:02}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains(&format!("Figure {n}.")),
            "fig{n:02}"
        );
        assert!(
            svg.contains("<polyline") || svg.contains("<path"),
            "fig{n:02} has no curve"
        );
    }
    for name in ["stability_map.svg", "stability_map_damped.svg"] {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        // One filled cell per grid point (26 η × 21 T_s) and the legend's eight swatches.
        assert!(
            svg.starts_with("<svg") && svg.matches("<rect").count() >= 26 * 21 + 8,
            "{name}"
        );
        assert!(svg.contains("continuous-time boundary"), "{name}");
    }
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    assert!(
        report.contains("| 18 |") && report.contains("0.934"),
        "{report}"
    );
    assert!(dir.join("runs/point_inversion_2p0/summary.json").exists());
    // "From measurements": the table's numbers (max joint error, max tip-x error, residual
    // over [T + 1, T + 2]) of the joint inversion from the state and from the Kalman filter,
    // and of LQG: the targets of output feedback.
    assert!(report.contains("\n## From measurements\n"), "{report}");
    let row = |law: &str, reads: &str| -> Vec<f64> {
        let start = format!("| {law} | {reads} | completed |");
        let line = report
            .lines()
            .find(|l| l.starts_with(&start))
            .unwrap_or_else(|| panic!("no row {start}"));
        line[start.len()..]
            .split('|')
            .take(4)
            .map(|c| c.trim().parse().unwrap())
            .collect()
    };
    let (full, kalman, lqg) = (
        row("joint inversion", "state"),
        row("joint inversion", "Kalman"),
        row("LQG (16384 counts)", "Kalman"),
    );
    assert!(kalman[0] <= 0.1, "joint error from the filter {kalman:?}");
    assert!(
        (kalman[1] - full[1]).abs() <= 0.1 * full[1],
        "{kalman:?} vs {full:?}"
    );
    assert!(lqg[2] <= 2e-3, "LQG residual {lqg:?}");
    // "Two links": the benchmark move under joint inversion is the one `flexarm run
    // scenarios/two_link.toml` makes (its joint errors, to the report's four decimals), both
    // PD laws diverge at 1 ms and complete at 20 µs, and the frequency figure is written.
    assert!(report.contains("\n## Two links\n"), "{report}");
    let line = report
        .lines()
        .find(|l| l.starts_with("| joint-inversion | 2 | 1 ms | completed |"))
        .expect("the benchmark move's row");
    let cells: Vec<&str> = line.split('|').map(str::trim).collect();
    let joint: Vec<f64> = cells[5].split(", ").map(|v| v.parse().unwrap()).collect();
    let scratch = crate::common::scratch("paper-two-link");
    let run_dir = scratch.join("run");
    let (code, _, run_err) = crate::common::flexarm(&[
        "run",
        "scenarios/two_link.toml",
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{run_err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    for (i, want) in joint.iter().enumerate() {
        let got = summary["joint_error_deg"][i].as_f64().unwrap();
        assert!(
            (got - want).abs() <= 5e-5,
            "joint {i}: {got} vs the report's {want}"
        );
    }
    for law in ["pd", "pd-feedforward"] {
        assert!(
            report.contains(&format!("| {law} | 2 | 1 ms | diverged at ")),
            "{law}"
        );
        assert!(
            report.contains(&format!("| {law} | 2 | 20 µs | completed |")),
            "{law}"
        );
    }
    let svg = std::fs::read_to_string(dir.join("two_link_frequencies.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("elbow angle"),
        "two_link_frequencies.svg"
    );
}

#[test]
fn sweep_writes_csv_and_svg() {
    let file = arm_file(
        "[controller]\nkind = \"point-inversion\"\neta = 0.5\nallow_unstable = true\n[simulation]\nduration = 0.3\nsolver = \"rk4\"\n[sweep]\nparameter = \"eta\"\nfrom = 0.5\nto = 2.0\ncount = 4\n",
    );
    let dir = temp_dir("sweep");
    let (code, out, err) = flexarm(&[
        "sweep",
        file.path(),
        "--out",
        dir.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("4 runs"), "{out}");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(lines[0].starts_with("index,eta,diverged,"));
    assert!(lines[4].starts_with("3,2,true,"), "{}", lines[4]);
    let svg = std::fs::read_to_string(dir.join("sweep.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("max_tip_x_error against eta"));
    let _ = std::fs::remove_dir_all(&dir);
}
