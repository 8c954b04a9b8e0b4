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
