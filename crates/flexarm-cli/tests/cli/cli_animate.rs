//! `flexarm animate`: the embedded data round-trips to the run's CSV, the page is
//! self-contained, and a directory without its scenario is refused clearly.

use crate::common::{flexarm, run_scenario, scratch};

#[test]
fn embedded_data_round_trips_to_the_csv() {
    let root = scratch("animate");
    let run = run_scenario(
        &root,
        "[simulation]\nduration = 0.5\nsolver = \"rk4\"\n",
        &[],
    );
    let page = root.join("page.html");
    let (code, out, err) = flexarm(&[
        "animate",
        run.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("page.html"), "{out}");
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: no external resource of any kind.
    for needle in ["http://", "https://", "<link", "src=", "@import", "url("] {
        let outside_svg_ns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
        assert!(!outside_svg_ns.contains(needle), "{needle}");
    }
    let json = html
        .split("const D = ")
        .nth(1)
        .and_then(|r| r.split(";\n").next())
        .expect("the embedded data");
    let d: serde_json::Value = serde_json::from_str(json).unwrap();
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(d["stride"], 1);
    let series = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    for (key, column) in [("t", "t"), ("theta", "theta"), ("theta_ref", "theta_ref")] {
        let embedded = series(&d[key]);
        assert_eq!(embedded.len(), rows.len());
        for (k, v) in embedded.iter().enumerate() {
            assert_eq!(v.to_bits(), rows[k][col(column)].to_bits(), "{key} row {k}");
        }
    }
    for i in 0..2 {
        let embedded = series(&d["delta"][i]);
        for (k, v) in embedded.iter().enumerate() {
            assert_eq!(
                v.to_bits(),
                rows[k][col(&format!("delta_{}", i + 1))].to_bits()
            );
        }
    }
    // 51 points along the link; the mode shapes vanish at the clamp.
    assert_eq!(d["xi"].as_array().unwrap().len(), 51);
    assert_eq!(d["phi"][0][0].as_f64(), Some(0.0));
    assert!(d["magnification"].as_f64().unwrap() >= 1.0);

    // Without scenario.toml (a directory not written by `flexarm run`): a clear refusal.
    std::fs::remove_file(run.join("scenario.toml")).unwrap();
    let (code, _, err) = flexarm(&["animate", run.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        err.contains("scenario.toml") && err.contains("flexarm run"),
        "{err}"
    );
}
