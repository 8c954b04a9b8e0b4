//! `flexarm plot RUN_DIR`: the figures of a run, and clear errors for what is not a run.

use crate::common::{flexarm, run_scenario, scratch};

#[test]
fn plot_writes_the_figures_of_a_run() {
    let root = scratch("plot");
    let run = run_scenario(
        &root,
        "[simulation]\nduration = 0.2\nsolver = \"rk4\"\n",
        &[],
    );
    let (code, out, err) = flexarm(&["plot", run.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for name in [
        "joint_error.svg",
        "output_error.svg",
        "tip_error.svg",
        "torque.svg",
        "deflections.svg",
        "tip_deflection.svg",
    ] {
        assert!(out.contains(name), "{out}");
        let svg = std::fs::read_to_string(run.join(name)).unwrap();
        assert!(
            svg.starts_with("<svg") && (svg.contains("<polyline") || svg.contains("<path")),
            "{name}"
        );
    }
    // Two modes: one curve each in the deflection figure (its legend names them).
    let d = std::fs::read_to_string(run.join("deflections.svg")).unwrap();
    assert!(d.contains("delta_1") && d.contains("delta_2"));

    // Not a run directory, and a damaged CSV: exit 1 naming the file (and the line).
    let (code, _, err) = flexarm(&["plot", root.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("trajectory.csv"), "{err}");
    let csv = run.join("trajectory.csv");
    let mut text = std::fs::read_to_string(&csv).unwrap();
    text.push_str("0.3,oops\n");
    std::fs::write(&csv, text).unwrap();
    let (code, _, err) = flexarm(&["plot", run.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        err.contains("trajectory.csv") && err.contains("line 203"),
        "{err}"
    );
}

/// A multi-rate measurement (`every = 2`) writes NaN in its `y_i` column at the samples where
/// it is not read, as the README documents: `plot` and `animate` take that run directory (they
/// refused every non-finite field), and a NaN in any other column is still refused.
#[test]
fn a_multi_rate_measurements_nan_readings_are_plotted_as_gaps() {
    let root = scratch("plot-multi-rate");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/joint_inversion_estimated.toml"
    ))
    .unwrap()
    .replace("position = 0.1\n", "position = 0.1\nevery = 2\n");
    let text = format!("{text}\n[simulation]\nduration = 0.5\n");
    let run = run_scenario(&root, &text, &[]);
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let y2 = header.iter().position(|c| *c == "y_2").unwrap();
    let row = |k: usize| {
        csv.lines()
            .nth(k + 1)
            .unwrap()
            .split(',')
            .nth(y2)
            .unwrap()
            .to_string()
    };
    assert!(
        row(0) != "NaN" && row(1) == "NaN",
        "y_2 is read every other sample"
    );
    for cmd in ["plot", "animate"] {
        let (code, _, err) = flexarm(&[cmd, run.to_str().unwrap()]);
        assert_eq!(code, 0, "{cmd}: {err}");
    }
    // NaN where no reading is missing: refused as before.
    let theta = header.iter().position(|c| *c == "theta").unwrap();
    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let mut f: Vec<&str> = lines[3].split(',').collect();
    f[theta] = "NaN";
    lines[3] = f.join(",");
    std::fs::write(run.join("trajectory.csv"), lines.join("\n")).unwrap();
    let (code, _, err) = flexarm(&["plot", run.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("line 4, column `theta`: `NaN`"), "{err}");
}
