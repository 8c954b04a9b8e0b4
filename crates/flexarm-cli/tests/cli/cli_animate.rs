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

/// `--out` naming one of the run's own files, or something that is not a regular file, is
/// refused and leaves it as it was (the page had replaced the CSV, and a FIFO or a device such
/// as `/dev/full` by a regular file, with exit 0).
#[test]
fn the_page_is_not_written_over_the_runs_files_or_special_files() {
    let root = scratch("animate-out");
    let run = run_scenario(
        &root,
        "[simulation]\nduration = 0.2\nsolver = \"rk4\"\n",
        &[],
    );
    for input in ["trajectory.csv", "scenario.toml", "summary.json"] {
        let path = run.join(input);
        let before = std::fs::read(&path).unwrap();
        let (code, _, err) = flexarm(&[
            "animate",
            run.to_str().unwrap(),
            "--out",
            path.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{input}: {err}");
        assert!(
            err.contains(&format!("the run's own {input}")),
            "{input}: {err}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), before, "{input} unchanged");
    }
    let fifo = root.join("fifo");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let (code, _, err) = flexarm(&[
        "animate",
        run.to_str().unwrap(),
        "--out",
        fifo.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("is a FIFO, not a regular file"), "{err}");
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
}

/// A CSV with a joint or a mode that the run directory's `scenario.toml` does not have is not
/// of that run: refused, naming the column (it was drawn as the scenario's arm, without them).
#[test]
fn a_csv_with_more_joints_or_modes_than_the_scenario_is_refused() {
    let root = scratch("animate-extra");
    // One link: a plant of three modes run, the scenario then without them (two modes).
    let simulation = "[simulation]\nduration = 0.2\nsolver = \"rk4\"\n";
    let run = run_scenario(&root, &format!("[plant]\nmodes = 3\n\n{simulation}"), &[]);
    std::fs::write(run.join("scenario.toml"), simulation).unwrap();
    let (code, _, err) = flexarm(&["animate", run.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("the column `delta_3` is beyond"), "{err}");
    // A chain: one link fewer, then one mode fewer on link 1.
    let two_link = crate::common::two_link_text().replace("duration = 4.0", "duration = 0.2");
    let root = scratch("animate-extra-chain");
    let run = run_scenario(&root, &two_link, &[]);
    let cases = [
        (one_link_of(&two_link), "`theta_2`"),
        (
            two_link.replacen("modes = 2", "modes = 1", 1),
            "`delta_1_2`",
        ),
    ];
    for (text, column) in cases {
        std::fs::write(run.join("scenario.toml"), &text).unwrap();
        let (code, _, err) = flexarm(&["animate", run.to_str().unwrap()]);
        assert_eq!(code, 1, "{column}: {err}");
        assert!(
            err.contains(&format!("the column {column} is beyond")),
            "{column}: {err}"
        );
    }
}

/// The chain file `text` without its second link (a one-link chain).
fn one_link_of(text: &str) -> String {
    let second = text.match_indices("[[link]]").nth(1).unwrap().0;
    let end = text.find("hub_mass = 1.0\n").unwrap() + "hub_mass = 1.0\n".len();
    format!("{}{}", &text[..second], &text[end..])
        .replace("[0.0, 0.0]", "[0.0]")
        .replace("[90.0, 90.0]", "[90.0]")
}
