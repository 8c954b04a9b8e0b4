//! Sharded sweeps: the shards' rows together are the whole sweep, row for row, and
//! `sweep merge` writes the same sweep.csv and sweep.svg as the unsharded run.

use crate::common::flexarm;

const SWEEP: &str = "[controller]\nkind = \"point-inversion\"\neta = 0.5\nallow_unstable = true\n[simulation]\nduration = 0.1\nsolver = \"rk4\"\n[sweep]\nparameter = \"eta\"\nfrom = 0.5\nto = 2.5\ncount = 7\nmetric = \"max_output_error_deg\"\n";

#[test]
fn merged_shards_are_the_whole_sweep() {
    let root = std::env::temp_dir().join(format!("flexarm-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let file = root.join("sweep.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let f = file.to_str().unwrap();
    let whole = root.join("whole");
    let (code, _, err) = flexarm(&["sweep", f, "--out", whole.to_str().unwrap()]);
    assert!(code == 0 || code == 3, "{err}");
    let mut shards = Vec::new();
    for i in 1..=3 {
        let d = root.join(format!("shard{i}"));
        let (code, out, err) = flexarm(&[
            "sweep",
            f,
            "--shard",
            &format!("{i}/3"),
            "--out",
            d.to_str().unwrap(),
            "--threads",
            "1",
        ]);
        assert!(code == 0 || code == 3, "{err}");
        assert!(out.contains("shard.json"), "{out}");
        assert!(!d.join("sweep.svg").exists());
        // Rows i - 1, i + 2, … of the whole sweep.
        let csv = std::fs::read_to_string(d.join("sweep.csv")).unwrap();
        let indices: Vec<usize> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect();
        assert_eq!(indices, (i - 1..7).step_by(3).collect::<Vec<_>>());
        shards.push(d);
    }
    let merged = root.join("merged");
    // In any order.
    let (code, _, err) = flexarm(&[
        "sweep",
        "merge",
        shards[2].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for name in ["sweep.csv", "sweep.svg"] {
        let a = std::fs::read_to_string(whole.join(name)).unwrap();
        let b = std::fs::read_to_string(merged.join(name)).unwrap();
        assert!(a == b, "{name} differs");
    }
    // The merged sweep is not written in place of a shard, even with --force (the shard's
    // shard.json was gone and the merge could not be run again).
    let shard_json = std::fs::read(shards[2].join("shard.json")).unwrap();
    let (code, _, err) = flexarm(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        shards[2].to_str().unwrap(),
        "--out",
        shards[2].to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("it is the shard"), "{err}");
    assert_eq!(
        std::fs::read(shards[2].join("shard.json")).unwrap(),
        shard_json
    );
    // A missing shard, a repeated one, and a bad --shard are errors.
    let (code, _, err) = flexarm(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        root.join("m2").to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("missing"), "{err}");
    let (code, _, err) = flexarm(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        "--out",
        root.join("m3").to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("twice"), "{err}");
    // A shard's sweep.csv whose cells are not what `flexarm sweep` writes: refused naming the
    // file, the line and the column (the merge copied them into the merged sweep.csv).
    let csv = std::fs::read_to_string(shards[0].join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let first_row = csv.lines().nth(1).unwrap();
    // index, eta, diverged, stop_time, samples, rhs_evaluations, the metrics, then the quoted
    // error message (which may hold commas).
    let n = header.len() - 1;
    let cells: Vec<&str> = first_row.splitn(n + 1, ',').collect();
    assert_eq!(cells[2], "false", "{first_row}");
    let metric = header
        .iter()
        .position(|c| *c == "max_output_error_deg")
        .unwrap();
    let with = |col: usize, value: &str| {
        let mut c = cells.clone();
        c[col] = value;
        c.join(",")
    };
    let tampered = [
        (
            with(metric, "abc"),
            "column `max_output_error_deg`: `abc` is not",
        ),
        (
            with(metric, "1.2.3"),
            "column `max_output_error_deg`: `1.2.3` is not",
        ),
        (with(3, "inf"), "column `stop_time`: `inf` is not"),
        (with(4, "-5"), "column `samples`: `-5` is not a count"),
        (
            with(2, "maybe"),
            "column `diverged`: `maybe` is not true or false",
        ),
        (with(0, "99"), "row index 99 is beyond the sweep's 7 rows"),
        (cells[..n].join(","), "fields, the header has"),
        // A metric that is not finite in a row that did not diverge.
        (
            with(metric, "NaN"),
            "`NaN` is not empty or a finite number (the row did not diverge)",
        ),
        // Quotes as no sweep writes them: an error message never closed (a CSV reader then
        // read the rows after it as one field), a quote inside an unquoted field.
        (
            format!("{},\"unterminated", cells[..n].join(",")),
            "a quote that does not open or close a field",
        ),
        (
            with(metric, "1\"5"),
            "a quote that does not open or close a field",
        ),
    ];
    // Merges the three shards with the first one's sweep.csv replaced by `text`.
    let merge_text = |name: &str, text: &str| {
        let d = root.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(shards[0].join("shard.json"), d.join("shard.json")).unwrap();
        std::fs::write(d.join("sweep.csv"), text).unwrap();
        flexarm(&[
            "sweep",
            "merge",
            d.to_str().unwrap(),
            shards[1].to_str().unwrap(),
            shards[2].to_str().unwrap(),
            "--out",
            root.join(format!("{name}-merged")).to_str().unwrap(),
        ])
    };
    // The same with the first row of the first shard replaced by `row`.
    let merge_with = |name: &str, row: &str| merge_text(name, &csv.replacen(first_row, row, 1));
    // What a sweep writes for a run that diverged on a torque that is not finite (its peak
    // |u| recorded as inf or NaN) is merged.
    for (k, value) in ["inf", "NaN"].into_iter().enumerate() {
        let mut c = cells.clone();
        (c[2], c[metric]) = ("true", value);
        let (code, _, err) = merge_with(&format!("non-finite{k}"), &c.join(","));
        assert_eq!(code, 0, "{value}: {err}");
    }
    for (k, (row, needle)) in tampered.iter().enumerate() {
        let (code, _, err) = merge_with(&format!("tampered{k}"), row);
        assert_eq!(code, 1, "{row}: {err}");
        assert!(err.contains(needle), "{row}: {err}");
        assert!(err.contains("line 2"), "{err}");
        assert!(err.contains(&format!("tampered{k}")), "{err}");
    }
    // A row given twice (row 0 in place of row 3): named with both places, not "the shards
    // hold 6 rows, the sweep has 6".
    let second_row = csv.lines().nth(2).unwrap();
    let (code, _, err) = merge_text("twice", &csv.replacen(second_row, first_row, 1));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("line 3: row 0 is also at line 2") && err.contains("twice"),
        "{err}"
    );
    // --force on a directory that holds a shard would replace the shards with the merge.
    let (code, _, err) = flexarm(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        shards[2].to_str().unwrap(),
        "--out",
        root.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("an input of this command") && err.contains("shard1"),
        "{err}"
    );
    assert!(shards.iter().all(|d| d.join("shard.json").exists()));
    for bad in ["0/3", "4/3", "x", "1/0"] {
        let (code, _, err) = flexarm(&[
            "sweep",
            f,
            "--shard",
            bad,
            "--out",
            root.join("b").to_str().unwrap(),
        ]);
        // A usage error, as for the other flags' values out of range.
        assert_eq!(code, 2, "{bad}");
        assert!(err.contains("--shard"), "{err}");
    }
    let (code, _, err) = flexarm(&[
        "sweep",
        "merge",
        root.to_str().unwrap(),
        "--out",
        root.join("m4").to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("shard.json"), "{err}");
    // A damaged shard.json (N = 0) is an error naming it, not a division by zero.
    let meta = shards[0].join("shard.json");
    let text = std::fs::read_to_string(&meta)
        .unwrap()
        .replace("\"of\": 3", "\"of\": 0");
    std::fs::write(&meta, text).unwrap();
    let (code, _, err) = flexarm(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        "--out",
        root.join("m5").to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("shard.json") && err.contains("1 <= I <= N"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&root);
}
