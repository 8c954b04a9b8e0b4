//! `flexarm modes --arm CHAIN.toml`: each link's clamped-mass problem and the linearized chain's
//! frequencies, against the exact beam of `flexarm zeros --exact`, the one-link `[arm]` files
//! and loads computed by hand; input errors naming the key.

use crate::common::{flexarm, flexarm_run, scratch, two_link_text};
use serde_json::Value;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = flexarm(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).expect("one JSON object")
}

#[test]
fn the_two_link_benchmarks_links_carry_everything_beyond_them() {
    let v = json(&["modes", "--arm", "scenarios/two_link.toml", "--json"]);
    let links = v["links"].as_array().unwrap();
    assert_eq!(links.len(), 2);
    for link in links {
        assert_eq!(link["mode_basis"], "clamped-mass");
    }
    // Link 1 carries the elbow hub (1 kg, 0.1 kg m²), link 2 (0.1 kg; 0.2·0.5³/3 about the
    // elbow) and the payload (0.1 kg at 0.5 m; 0.0005 kg m²).
    let m1 = links[0]["tip_mass"].as_f64().unwrap();
    let j1 = links[0]["tip_inertia"].as_f64().unwrap();
    assert!((m1 - 1.2).abs() < 1e-12, "{m1}");
    assert!(
        (j1 - (0.1 + 0.2 * 0.125 / 3.0 + 0.1 * 0.25 + 0.0005)).abs() < 1e-12,
        "{j1}"
    );
    // Each link's problem is the one-link arm's with that load: the `[arm]` file's modes.
    let root = scratch("chain-modes");
    for (i, (m, j)) in [(m1, j1), (0.1, 0.0005)].into_iter().enumerate() {
        let arm = root.join(format!("link{i}.toml"));
        std::fs::write(
            &arm,
            format!("[arm]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\npayload_mass = {m:e}\npayload_inertia = {j:e}\n"),
        )
        .unwrap();
        let one = json(&["modes", "--arm", arm.to_str().unwrap(), "--json"]);
        assert_eq!(floats(&one["beta"]), floats(&links[i]["beta"]));
        assert_eq!(
            floats(&one["frequency_hz"]),
            floats(&links[i]["frequencies_hz"])
        );
    }
    let chain = &v["chain"];
    assert_eq!(floats(&chain["theta"]), vec![0.0, 0.0]);
    let (locked, free) = (
        floats(&chain["locked_frequencies_hz"]),
        floats(&chain["free_frequencies_hz"]),
    );
    assert_eq!((locked.len(), free.len()), (4, 4));
    // Interlacing of a constrained system: freeing the two joints (two constraints) moves the
    // k-th frequency up, but not beyond the locked (k + 2)-th.
    for k in 0..4 {
        assert!(free[k] >= locked[k], "free {free:?} locked {locked:?}");
        if k + 2 < 4 {
            assert!(
                free[k] <= locked[k + 2] * (1.0 + 1e-12),
                "free {free:?} locked {locked:?}"
            );
        }
    }
    // The human-readable table prints the same numbers.
    let (code, out, _) = flexarm(&["modes", "--arm", "scenarios/two_link.toml"]);
    assert_eq!(code, 0);
    assert!(
        out.contains(&format!("{:.6}", locked[0])) && out.contains(&format!("{:.6}", free[3])),
        "{out}"
    );
}

#[test]
fn a_one_link_chain_converges_to_the_exact_beams_poles_and_zeros() {
    // The torque-free frequencies of a one-link chain are the poles of the hub torque → θ
    // transfer function of the exact beam, and the locked ones its zeros (the clamped beam).
    let root = scratch("chain-exact");
    let arm = root.join("arm.toml");
    std::fs::write(&arm, "[arm]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\npayload_mass = 0.1\npayload_inertia = 0.0005\nhub_inertia = 0.1\n").unwrap();
    let chain = root.join("chain.toml");
    std::fs::write(&chain, "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\nhub_inertia = 0.1\n[payload]\nmass = 0.1\ninertia = 0.0005\n").unwrap();
    let exact = json(&[
        "zeros",
        "--arm",
        arm.to_str().unwrap(),
        "--eta",
        "0",
        "--exact",
        "--max-frequency",
        "300",
        "--json",
    ]);
    let positive = |key: &str| -> Vec<f64> {
        exact[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[1].as_f64().unwrap() / (2.0 * std::f64::consts::PI))
            .filter(|&f| f > 1e-9)
            .collect()
    };
    let (poles, zeros) = (positive("poles"), positive("zeros"));
    assert_eq!((poles.len(), zeros.len()), (3, 3), "{exact}");
    let c = json(&[
        "modes",
        "--arm",
        chain.to_str().unwrap(),
        "--modes",
        "10",
        "--json",
    ]);
    let locked = floats(&c["chain"]["locked_frequencies_hz"]);
    let free = floats(&c["chain"]["free_frequencies_hz"]);
    // The clamped problem's modes are exact (the link's own eigenfunctions); the pinned beam
    // in ten clamped-mass modes is a Rayleigh–Ritz approximation, measured within 4e-12 of the
    // exact poles for the first three (its deformation relative to the hub frame is clamped at
    // the base, so the basis fits it closely).
    for (a, b) in locked.iter().zip(&zeros) {
        assert!((a / b - 1.0).abs() < 1e-9, "locked {a} vs exact zero {b}");
    }
    for (a, b) in free.iter().zip(&poles) {
        assert!(
            a / b - 1.0 > -1e-9 && a / b - 1.0 < 1e-4,
            "free {a} vs exact pole {b}"
        );
    }
}

#[test]
fn bad_chain_files_name_the_key() {
    let link = "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\n";
    let cases: Vec<(String, &[&str])> = vec![
        (
            format!("{link}hub_mass = 1.0\n"),
            &["link[0].hub_mass", "fixed base"],
        ),
        (
            format!("{link}{link}flexural_rigidity2 = 3\n"),
            &["flexural_rigidity2"],
        ),
        (
            link.replace("0.2", "-0.2"),
            &["link[0].mass_per_length", "-0.2"],
        ),
        (format!("{link}modes = 51\n"), &["link[0].modes", "51"]),
        (
            format!("{link}mode_basis = \"free\"\n"),
            &["link[0].mode_basis", "free"],
        ),
        (
            format!("{link}[payload]\nmass = -1.0\n"),
            &["payload.mass", "-1"],
        ),
        (
            format!("{link}[initial]\ntheta = [0.0, 1.0]\n"),
            &["initial.theta", "one entry per link"],
        ),
        (
            format!("{link}[trajectory]\nstart_deg = [inf]\n"),
            &["`trajectory.start_deg[0]`", "inf"],
        ),
        (
            format!(
                "{link}[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\nhub_inertia = 0.1\n[initial]\ntheta = [0.1, nan]\n"
            ),
            &["`initial.theta[1]`", "NaN"],
        ),
        (format!("gravity = nan\n{link}"), &["gravity", "NaN"]),
        (
            format!("{link}[controller]\nkind = \"pid\"\n"),
            &["controller.kind", "pid"],
        ),
        (format!("{link}[sensor]\nnoise_std = 0.1\n"), &["sensor"]),
        ("link = []\n".to_string(), &["link", "at least one"]),
    ];
    let root = scratch("chain-bad");
    for (i, (body, needles)) in cases.iter().enumerate() {
        let file = root.join(format!("bad{i}.toml"));
        std::fs::write(&file, body).unwrap();
        let (code, out, err) = flexarm(&["modes", "--arm", file.to_str().unwrap()]);
        assert_eq!(code, 1, "accepted or wrong code:\n{body}\n{err}");
        assert!(out.is_empty(), "printed output for a bad file: {out}");
        for n in *needles {
            assert!(
                err.contains(n),
                "error for\n{body}\ndoes not name `{n}`: {err}"
            );
        }
        assert!(
            err.contains(file.to_str().unwrap()),
            "names the file: {err}"
        );
    }
}

/// The columns of a CSV file by header name.
fn csv_columns(text: &str) -> std::collections::HashMap<String, Vec<f64>> {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: std::collections::HashMap<String, Vec<f64>> =
        header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for line in lines {
        for (h, v) in header.iter().zip(line.split(',')) {
            cols.get_mut(h).unwrap().push(v.parse().unwrap());
        }
    }
    cols
}

#[test]
fn a_chain_run_writes_its_columns_and_metrics_that_the_csv_reproduces() {
    let root = scratch("chain-run");
    let out = root.join("run");
    let (code, stdout, err) = flexarm_run("scenarios/two_link.toml", &out, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("joint-inversion") && stdout.contains("4001 samples"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "t,theta_1,theta_2,delta_1_1,delta_1_2,delta_2_1,delta_2_2,theta_dot_1,theta_dot_2,delta_dot_1_1,delta_dot_1_2,delta_dot_2_1,delta_dot_2_2,theta_ref_1,theta_ref_2,tip_x,tip_y,tip_x_ref,tip_y_ref,torque_1,torque_2"
    );
    let c = csv_columns(&csv);
    assert_eq!(c["t"].len(), 4001);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // The reference: each joint's cycloid 0 → 90° in 2 s, and the rigid chain's tip at it.
    for (k, &t) in c["t"].iter().enumerate() {
        let tau = (t / 2.0).min(1.0);
        let want = std::f64::consts::FRAC_PI_2
            * (tau - (2.0 * std::f64::consts::PI * tau).sin() / (2.0 * std::f64::consts::PI));
        for j in ["theta_ref_1", "theta_ref_2"] {
            assert!(
                (c[j][k] - want).abs() < 1e-12,
                "{j} at {t}: {} vs {want}",
                c[j][k]
            );
        }
        let (a1, a2) = (
            c["theta_ref_1"][k],
            c["theta_ref_1"][k] + c["theta_ref_2"][k],
        );
        assert!((c["tip_x_ref"][k] - 0.5 * (a1.cos() + a2.cos())).abs() < 1e-12);
        assert!((c["tip_y_ref"][k] - 0.5 * (a1.sin() + a2.sin())).abs() < 1e-12);
    }
    // summary.json's metrics from the columns.
    let max_abs = |v: Vec<f64>| v.into_iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (i, joint) in ["1", "2"].iter().enumerate() {
        let e = max_abs(
            c[&format!("theta_{joint}")]
                .iter()
                .zip(&c[&format!("theta_ref_{joint}")])
                .map(|(a, b)| (a - b).to_degrees())
                .collect(),
        );
        assert!((summary["joint_error_deg"][i].as_f64().unwrap() - e).abs() < 1e-12 * e.max(1.0));
        let u = max_abs(c[&format!("torque_{joint}")].clone());
        assert!((summary["abs_torque"][i].as_f64().unwrap() - u).abs() < 1e-12 * u);
    }
    let tip_error = |after: bool| {
        max_abs(
            (0..c["t"].len())
                .filter(|&k| (c["t"][k] > 2.0 + 1e-12) == after)
                .map(|k| {
                    (c["tip_x"][k] - c["tip_x_ref"][k]).hypot(c["tip_y"][k] - c["tip_y_ref"][k])
                })
                .collect(),
        )
    };
    assert!((summary["max_tip_error_during"].as_f64().unwrap() - tip_error(false)).abs() < 1e-12);
    assert!((summary["max_tip_error_after"].as_f64().unwrap() - tip_error(true)).abs() < 1e-12);
    assert_eq!(summary["diverged"], Value::Bool(false));
    assert_eq!(
        std::fs::read_to_string(out.join("scenario.toml")).unwrap(),
        two_link_text()
    );
}

#[test]
fn a_diverging_chain_run_keeps_its_partial_record_and_exits_3() {
    // The elbow PD at 1 ms: its rate loop needs T_s below 35 µs (see the simulator's tests).
    let root = scratch("chain-diverge");
    let file = root.join("pd.toml");
    let text = two_link_text().replace("kind = \"joint-inversion\"", "kind = \"pd\"");
    std::fs::write(&file, text).unwrap();
    let out = root.join("run");
    let (code, said, err) = flexarm_run(&file, &out, &[]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("diverged at t = "), "{err}");
    // It stopped during the move: the residual phase has no value, said as such (not NaN).
    assert!(
        said.contains("after none") && !said.contains("NaN"),
        "{said}"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["diverged"], Value::Bool(true));
    assert!(summary["max_tip_error_after"].is_null(), "{summary}");
    let rows = std::fs::read_to_string(out.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(rows > 2 && rows < 100, "{rows} rows");
}

#[test]
fn bad_chain_scenarios_name_the_key() {
    let base = two_link_text();
    let cases: Vec<(String, &[&str])> = vec![
        (
            base.replace("kind = \"joint-inversion\"", "kind = \"lqr\""),
            &["controller.kind", "lqr"],
        ),
        (
            base.replace(
                "kind = \"joint-inversion\"",
                "kind = \"joint-inversion\"\nkp = -1.0",
            ),
            &["controller.kp", "-1"],
        ),
        (
            base.replace("kind = \"joint-inversion\"", "kind = \"none\"\nkp = 2500.0"),
            &["`controller.kp` = 2500", "\"none\" has no joint PD"],
        ),
        (
            base.replace(
                "sample_time = 0.001",
                "sample_time = 0.001\nsolver = \"exponential\"",
            ),
            &["simulation.solver", "exponential"],
        ),
        (
            base.replace("sample_time = 0.001", "sample_time = 5.0"),
            &["simulation.sample_time, simulation.duration", "5 / 4"],
        ),
        // Both keys of the two-key check, a tiny value in scientific notation (it was 300
        // digits, and only sample_time was named).
        (
            base.replace("duration = 4.0", "duration = 1e-300"),
            &[
                "simulation.sample_time, simulation.duration",
                "0.001 / 1e-300",
            ],
        ),
        // Rates and angles bounded as one link's: θ̇ = 1e300 gave a NaN torque at t = 0, written
        // into the CSV; the value in scientific notation (it was 80 digits).
        (
            base.replace(
                "[simulation]",
                "[initial]\ntheta_dot = [0.0, 1e300]\n\n[simulation]",
            ),
            &["initial.theta_dot[1]", "= 1e300", "at most 1e9"],
        ),
        (
            base.replace("end_deg = [90.0, 90.0]", "end_deg = [90.0, -2e9]"),
            &["trajectory.end_deg[1]", "at most 1e9 deg"],
        ),
        (
            base.replace("duration = 2.0", "duration = 0.0"),
            &["trajectory.duration", "0"],
        ),
        (
            base.replace("end_deg = [90.0, 90.0]", "end_deg = [90.0]"),
            &["trajectory.end_deg", "one entry per link"],
        ),
        (
            base.replace("kind = \"cycloidal\"", "kind = \"polynomial\""),
            &["trajectory.kind", "polynomial"],
        ),
        (
            base.replace("[simulation]", "[simulation]\nkp = 3.0"),
            &["simulation", "kp"],
        ),
    ];
    let root = scratch("chain-bad-run");
    assert_runs_refused(&root, &cases);
    // A chain's --animate writes the chain's page; `flexarm plot` draws its figures.
    let out = root.join("animated");
    let (code, _, err) = flexarm_run("scenarios/two_link.toml", &out, &["--animate"]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(out.join("animation.html")).unwrap();
    assert!(
        html.contains("\"chain\":true") && html.contains("the rigid chain"),
        "chain page"
    );
    let (code, stdout, err) = flexarm(&["plot", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for f in [
        "joint_error.svg",
        "tip_error.svg",
        "torque.svg",
        "deflections.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.starts_with("<svg") && stdout.contains(f), "{f}");
    }
    let joints = std::fs::read_to_string(out.join("joint_error.svg")).unwrap();
    assert!(
        joints.contains("joint 1") && joints.contains("joint 2"),
        "one curve per joint"
    );
    // A finite tip coordinate near f64's overflow: refused, naming the figure and the series
    // (plotters' tick search on an end-point error of 1e308 did not end).
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let col = lines[0].split(',').position(|c| c == "tip_y_ref").unwrap();
    let mut fields: Vec<&str> = lines[5].split(',').collect();
    fields[col] = "1e308";
    lines[5] = fields.join(",");
    std::fs::write(out.join("trajectory.csv"), lines.join("\n")).unwrap();
    let (code, _, err) = flexarm(&["plot", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("tip_error.svg: the series `tip error` has the y value 1e308"),
        "{err}"
    );
}

/// The benchmark chain's tip on a line in 8 s (`kind = "tip-line"`), a 10 s run.
fn tip_line_scenario() -> String {
    two_link_text()
        .replace("kind = \"cycloidal\"", "kind = \"tip-line\"")
        .replace("start_deg = [0.0, 0.0]", "start_xy = [0.8, 0.2]")
        .replace("end_deg = [90.0, 90.0]", "end_xy = [0.2, 0.7]")
        .replace("duration = 2.0", "duration = 8.0")
        .replace("duration = 4.0", "duration = 10.0")
}

#[test]
fn a_tip_line_moves_the_rigid_tip_on_the_line_and_the_flexible_one_close_to_it() {
    let root = scratch("chain-tip-line");
    let file = root.join("line.toml");
    std::fs::write(&file, tip_line_scenario()).unwrap();
    let out = root.join("run");
    let (code, _, err) = flexarm_run(&file, &out, &[]);
    assert_eq!(code, 0, "{err}");
    let c = csv_columns(&std::fs::read_to_string(out.join("trajectory.csv")).unwrap());
    for (k, &t) in c["t"].iter().enumerate() {
        let tau = (t / 8.0).min(1.0);
        let s = tau - (2.0 * std::f64::consts::PI * tau).sin() / (2.0 * std::f64::consts::PI);
        let want = [0.8 - 0.6 * s, 0.2 + 0.5 * s];
        let got = [c["tip_x_ref"][k], c["tip_y_ref"][k]];
        assert!(
            (got[0] - want[0]).hypot(got[1] - want[1]) < 1e-12,
            "t = {t}: {got:?} vs {want:?}"
        );
    }
    // The run starts on the line (θ(0) from the inverse kinematics) and, slow against the
    // chain's 0.44 Hz, keeps the deflected tip within 2 cm of it.
    assert!((c["tip_x"][0] - 0.8).abs() < 1e-12 && (c["tip_y"][0] - 0.2).abs() < 1e-12);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let during = summary["max_tip_error_during"].as_f64().unwrap();
    assert!(during < 0.02, "tip error {during} m");
    // Keys that do not belong to the kind, and lines out of reach, are refused.
    let base = tip_line_scenario();
    let cases: Vec<(String, &[&str])> = vec![
        (
            base.replace("start_xy = [0.8, 0.2]", "start_xy = [0.8]"),
            &["trajectory.start_xy", "two finite numbers"],
        ),
        (
            base.replace("end_xy = [0.2, 0.7]", "end_xy = [0.2, 0.7]\nelbow = \"up\""),
            &["trajectory.elbow", "up"],
        ),
        (
            base.replace(
                "end_xy = [0.2, 0.7]",
                "end_xy = [0.2, 0.7]\nstart_deg = [0.0, 0.0]",
            ),
            &["trajectory.start_deg", "tip-line"],
        ),
        (
            base.replace("end_xy = [0.2, 0.7]", "end_xy = [1.2, 0.7]"),
            &["trajectory.start_xy, trajectory.end_xy", "workspace"],
        ),
        (
            base.replace("start_xy = [0.8, 0.2]", ""),
            &["trajectory.start_xy", "required"],
        ),
    ];
    assert_runs_refused(&root, &cases);
}

#[test]
fn a_chain_of_rigid_links_has_no_frequencies_and_runs() {
    // Every link without modes: no flexible problem (empty lists, no eigenproblem of size 0),
    // and a run of the rigid chain under PD, whose rate loop is then stable at 1 ms.
    let root = scratch("chain-rigid");
    let file = root.join("rigid.toml");
    let text = two_link_text()
        .replace("modes = 2", "modes = 0")
        .replace("kind = \"joint-inversion\"", "kind = \"pd\"");
    std::fs::write(&file, text).unwrap();
    let v = json(&["modes", "--arm", file.to_str().unwrap(), "--json"]);
    assert_eq!(v["chain"]["locked_frequencies_hz"], serde_json::json!([]));
    assert_eq!(v["chain"]["free_frequencies_hz"], serde_json::json!([]));
    assert_eq!(v["links"][0]["beta"], serde_json::json!([]));
    let v = json(&[
        "modes",
        "--arm",
        "scenarios/two_link.toml",
        "--modes",
        "0",
        "--json",
    ]);
    assert_eq!(v["chain"]["locked_frequencies_hz"], serde_json::json!([]));
    let out = root.join("run");
    let (code, _, err) = flexarm_run(&file, &out, &[]);
    assert_eq!(code, 0, "{err}");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["max_deflection_ratio"].as_f64(), Some(0.0));
    assert!(!err.contains("warning"), "{err}");
}

#[test]
fn a_run_beyond_small_deflections_warns() {
    // The benchmark's 2 s move deflects link 1 to nearly its length (REPORT.md: 99 %):
    // summary.json says how far, and stderr warns with the same number.
    let root = scratch("chain-warn");
    let out = root.join("run");
    let (code, _, err) = flexarm_run("scenarios/two_link.toml", &out, &[]);
    assert_eq!(code, 0, "{err}");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let r = summary["max_deflection_ratio"].as_f64().unwrap();
    assert!(r > 0.5 && r < 1.0, "{r}");
    assert!(
        err.contains(&format!("deflected to {:.0} % of its length", 100.0 * r)),
        "{err}"
    );
}

/// Each case's text written into `root` and run: exit 1, an error naming every needle and the
/// file, and no output directory left.
fn assert_runs_refused(root: &std::path::Path, cases: &[(String, &[&str])]) {
    for (i, (body, needles)) in cases.iter().enumerate() {
        let file = root.join(format!("bad{i}.toml"));
        std::fs::write(&file, body).unwrap();
        let out = root.join(format!("out{i}"));
        let (code, _, err) = flexarm_run(&file, &out, &[]);
        assert_eq!(code, 1, "case {i}: {err}");
        for n in needles.iter().chain(&[file.to_str().unwrap()]) {
            assert!(
                err.contains(n),
                "case {i}: error does not name `{n}`: {err}"
            );
        }
        assert!(!out.exists(), "case {i}: an output directory was left");
    }
}

#[test]
fn a_one_link_chain_file_runs_as_the_same_arm_file() {
    // The same arm as an `[arm]` file and as a one-link chain file, both under the default law
    // (joint inversion), integrator and settings: the runs agree column by column (measured
    // 1.7e-15 at most).
    let root = scratch("chain-one-link-run");
    let (arm, chain) = (root.join("arm.toml"), root.join("chain.toml"));
    std::fs::write(&arm, "[arm]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\npayload_mass = 0.1\npayload_inertia = 0.0005\nhub_inertia = 0.1\n[trajectory]\nend_deg = 60.0\nduration = 3.0\n").unwrap();
    std::fs::write(&chain, "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\nhub_inertia = 0.1\n[payload]\nmass = 0.1\ninertia = 0.0005\n[trajectory]\nend_deg = [60.0]\nduration = 3.0\n").unwrap();
    let run = |file: &std::path::Path, name: &str| {
        let out = root.join(name);
        let (code, _, err) = flexarm_run(file, &out, &[]);
        assert_eq!(code, 0, "{err}");
        csv_columns(&std::fs::read_to_string(out.join("trajectory.csv")).unwrap())
    };
    let (a, c) = (run(&arm, "arm"), run(&chain, "chain"));
    assert_eq!(a["t"].len(), c["t"].len());
    for (one, many) in [
        ("theta", "theta_1"),
        ("delta_1", "delta_1_1"),
        ("delta_2", "delta_1_2"),
        ("theta_dot", "theta_dot_1"),
        ("delta_dot_1", "delta_dot_1_1"),
        ("theta_ref", "theta_ref_1"),
        ("torque", "torque_1"),
        ("tip_x", "tip_x"),
        ("tip_x_ref", "tip_x_ref"),
    ] {
        let worst = a[one]
            .iter()
            .zip(&c[many])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max);
        assert!(worst < 1e-12, "{one} vs {many}: {worst:e}");
    }
}

#[test]
fn a_links_eigenproblem_error_names_the_chains_keys_not_the_arm_table() {
    // Each parameter admissible, their product not: ρA L underflows to 0 (only the link's own
    // two keys are to blame); a payload so heavy that the first link's frequency equation
    // overflows (the load beyond the link, which its tip carries).
    let base = "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\n";
    let cases: [(String, &[&str]); 5] = [
        (
            format!(
                "{base}[[link]]\nlength = 5e-324\nmass_per_length = 0.2\nflexural_rigidity = 1.0\n"
            ),
            &[
                "`link[1].mass_per_length, link[1].length` = (as given)",
                "`link[1].length` = 5e-324",
                "the link mass rho_A L = 0e0",
            ],
        ),
        (
            format!("{base}[payload]\nmass = 1e300\n"),
            &[
                "payload.mass",
                "the tip mass",
                "`link[0].length`",
                "not finite",
            ],
        ),
        (
            // With the elbow hub and link 2 the first link's tip also carries an inertia, and
            // its frequency equation fails at a tiny β, said in scientific notation.
            format!(
                "{base}[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\nhub_mass = 1.0\n[payload]\nmass = 1e300\ninertia = 0.0005\n"
            ),
            &[
                "the tip mass, the tip inertia",
                "at beta = 1.3",
                "e-76 = NaN",
            ],
        ),
        (
            // A second link of 1e103 m: the inertia link 1's tip carries overflows, which
            // the eigenproblem refuses as a parameter (its payload inertia).
            format!(
                "{base}[[link]]\nlength = 1e103\nmass_per_length = 0.2\nflexural_rigidity = 1.0\n"
            ),
            &[
                "tip inertia inf): the tip inertia = inf: must be finite",
                // The one extreme input named as the key, the others listed after.
                "invalid value for `link[1].length` = 1e103:",
                "(computed from link[0].length, ",
            ],
        ),
        (
            // A rotor of 1e20 beside ordinary ones: B is not positive definite in f64; the
            // error names that key (it listed eleven).
            format!(
                "{base}[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\nhub_inertia = 1e20\n"
            ),
            &[
                "invalid value for `link[1].hub_inertia` = 1e20:",
                "not positive definite",
                "link[0].hub_inertia; this one is the most extreme",
            ],
        ),
    ];
    let root = scratch("chain-modes-error");
    for (i, (body, needles)) in cases.iter().enumerate() {
        let file = root.join(format!("bad{i}.toml"));
        std::fs::write(&file, body).unwrap();
        let (code, _, err) = flexarm(&["modes", "--arm", file.to_str().unwrap()]);
        assert_eq!(code, 1, "case {i}: {err}");
        for n in *needles {
            assert!(err.contains(n), "case {i}: does not say `{n}`: {err}");
        }
        // A chain file has no `[arm]` table (the one-link eigenproblem's own wording).
        assert!(!err.contains("[arm]"), "case {i}: {err}");
    }
}

#[test]
fn a_runs_summary_line_prints_huge_values_in_scientific_notation() {
    // A gravity of 1e300 m/s²: finite, so accepted, and the solver stops at once with torques
    // of order 1e295 N·m, which six fixed decimals would spell in hundreds of digits.
    let root = scratch("chain-huge-summary");
    let file = root.join("huge.toml");
    let text = two_link_text();
    std::fs::write(&file, format!("gravity = 1e300\n{text}")).unwrap();
    let (_, said, err) = flexarm_run(&file, &root.join("run"), &[]);
    let line = said
        .lines()
        .find(|l| l.contains("max |u| ("))
        .unwrap_or_else(|| panic!("no summary line: {said}\n{err}"));
    let torques = line.split("max |u| (").nth(1).unwrap();
    let first: f64 = torques.split([',', ')']).next().unwrap().parse().unwrap();
    assert!(first > 1e200 && torques.contains("e29"), "{line}");
    assert!(line.len() < 400, "{} characters: {line}", line.len());
}

#[test]
fn an_rk4_chain_run_is_held_to_the_budget_of_its_evaluations_work() {
    // Three links of 30 modes: N = 93 coordinates, each evaluation factoring a 93 × 93 B(q),
    // 2N + N³/200 = 4 207.8 units of the budget instead of the state size's 186: 59 413
    // evaluations by default instead of 1.34·10⁶. RK4 at 5 substeps over 4 s needs 80 000,
    // refused before the run with the work's limit.
    let link = |i: usize| {
        format!(
            "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\nmodes = 30\nhub_inertia = 0.1\n{}",
            if i > 0 { "hub_mass = 1.0\n" } else { "" }
        )
    };
    let chain: String = (0..3).map(link).collect();
    let body = format!(
        "{chain}[controller]\nkind = \"none\"\n[simulation]\nduration = 4.0\nsolver = \"rk4\"\nsubsteps = 5\n"
    );
    let root = scratch("chain-rk4-work");
    assert_runs_refused(
        &root,
        &[(
            body,
            &[
                "`simulation`",
                "RK4 evaluations",
                "= 8e4",
                "limit of 5.9413e4",
            ],
        )],
    );
}

/// A chain file given to a command that reads one-link files is refused naming `link` and
/// saying what it is (serde said "unknown field `link`, expected `arm`").
#[test]
fn one_link_commands_say_that_a_chain_file_is_one() {
    let root = scratch("chain-to-one-link");
    let file = root.join("two_link.toml");
    std::fs::write(&file, two_link_text()).unwrap();
    let f = file.to_str().unwrap();
    let out = root.join("out");
    let o = out.to_str().unwrap();
    for args in [
        vec!["sweep", f, "--out", o],
        vec!["stability", "--arm", f],
        vec!["compare", "--arm", f, "--out", o],
        vec!["design", "kalman", f],
    ] {
        let (code, _, err) = flexarm(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(
            err.contains(f) && err.contains("`link` = [[link]] tables: a chain file"),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?}");
    }
}
