//! Records: CSV round trips, the errors (each naming file, line and column), noise and the
//! noise estimate, and that no input makes the parser panic.

use flexarm_identify::{IdentifyError, Record, estimate_noise_std, rms};
use proptest::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

fn sample_record(n: usize, tip: bool) -> Record {
    let dt = 1e-3;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    Record {
        torque: t.iter().map(|t| (3.0 * t).cos() * 1.7e-3).collect(),
        theta: t.iter().map(|t| (2.0 * t).sin() / 3.0).collect(),
        tip_deflection: tip.then(|| t.iter().map(|t| -1e-7 * (50.0 * t).sin()).collect()),
        t,
    }
}

fn error(text: &str) -> String {
    Record::parse_csv(text, "arm.csv").unwrap_err().to_string()
}

#[test]
fn csv_round_trip_is_exact() {
    let dir = std::env::temp_dir().join(format!("flexarm-identify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for tip in [false, true] {
        let r = sample_record(500, tip);
        r.validate().unwrap();
        let back = Record::parse_csv(r.to_csv(), "mem").unwrap();
        assert_eq!(back, r);
        let path = dir.join(format!("record-{tip}.csv"));
        r.write_csv(&path).unwrap();
        assert_eq!(Record::read_csv(&path).unwrap(), r);
    }
    std::fs::remove_dir_all(&dir).unwrap();
    let e = Record::read_csv("/nonexistent/arm.csv").unwrap_err();
    assert!(matches!(e, IdentifyError::Io { .. }));
    assert!(e.to_string().starts_with("/nonexistent/arm.csv: "), "{e}");
}

#[test]
fn a_flexarm_trajectory_csv_is_read_by_column_name() {
    let header = "t,theta,theta_dot,theta_ref,output,output_ref,tip_x,tip_x_ref,tip_deflection,\
                  torque,delta_1,delta_2,delta_dot_1,delta_dot_2";
    let mut text = format!("{header}\n");
    for k in 0..4 {
        let t = k as f64 * 0.001;
        let row: Vec<String> = (0..14)
            .map(|c| format!("{}", c as f64 + 100.0 * t))
            .collect();
        text += &format!("{t},{}\n", row[1..].join(","));
    }
    let r = Record::parse_csv(&text, "trajectory.csv").unwrap();
    assert_eq!(r.t, [0.0, 0.001, 0.002, 0.003]);
    assert_eq!(r.theta, [1.0, 1.1, 1.2, 1.3]);
    assert_eq!(r.tip_deflection.unwrap(), [8.0, 8.1, 8.2, 8.3]);
    assert_eq!(r.torque, [9.0, 9.1, 9.2, 9.3]);

    // CRLF line ends, a byte-order mark, spaces around fields and quotes are all fine.
    let r = Record::parse_csv(
        "\u{feff}t , torque,\"theta\"\r\n0, 1 ,2\r\n1,1,\"3\"\r\n2,1,4\r\n",
        "x",
    )
    .unwrap();
    assert_eq!(r.theta, [2.0, 3.0, 4.0]);
    assert_eq!(r.dt(), 1.0);
}

#[test]
fn errors_name_the_file_line_and_column() {
    let cases: &[(&str, &[&str])] = &[
        (
            "t,theta\n0,0\n1,1\n2,2\n",
            &[
                "arm.csv: line 1: missing column `torque`",
                "the header has `t`, `theta`",
            ],
        ),
        (
            "",
            &[
                "arm.csv: line 1: missing column `t`",
                "the file has no header",
            ],
        ),
        (
            "t,torque,theta\n0,1,0\n1,1,x1\n2,1,2\n",
            &["arm.csv: line 3, column `theta`: `x1` is not a number"],
        ),
        (
            "t,torque,theta\n0,1,0\n1,,1\n2,1,2\n",
            &["arm.csv: line 3, column `torque`: `` is not a number"],
        ),
        (
            "t,torque,theta,tip_deflection\n0,1,0,0\n1,1,1,NaN\n2,1,2,0\n",
            &["arm.csv: line 3, column `tip_deflection`: `NaN` is not a finite number"],
        ),
        (
            "t,torque,theta\n0,1,0\n1,1e999,1\n2,1,2\n",
            &["arm.csv: line 3, column `torque`: `1e999` is not a finite number"],
        ),
        (
            "t,torque,theta\ninf,1,0\n1,1,1\n2,1,2\n",
            &["arm.csv: line 2, column `t`: `inf` is not a finite number"],
        ),
        (
            "t,torque,theta\n0,1,0\n1,1\n2,1,2\n",
            &["arm.csv: line 3: 2 fields, the header has 3"],
        ),
        (
            "t,torque,theta\n0,1,0\n1,1,1\n",
            &["arm.csv: line 3: the file ends after 2 data rows; a record needs at least 3"],
        ),
        (
            "t,torque,theta\n0,1,0\n1,1,1\n1,1,2\n",
            &[
                "arm.csv: line 4, column `t`: t = 1 (row 2) does not increase from the previous row's t = 1",
            ],
        ),
        (
            "t,torque,theta\n0,1,0\n0.001,1,1\n0.002,1,2\n0.0030001,1,2\n0.004,1,2\n",
            &[
                "arm.csv: line 5, column `t`: the step into row 3 (t = 0.0030001)",
                "must be uniformly sampled",
            ],
        ),
        (
            "t,torque,theta,t\n0,1,0,0\n1,1,1,1\n2,1,2,2\n",
            &["arm.csv: line 1: column `t` appears more than once"],
        ),
        (
            "t,torque,theta\n0,1,0\n1,1,\"1\n2,1,2\n",
            &["arm.csv: line 3, column `theta`: `1\n2,1,2` is not a number"],
        ),
    ];
    for (text, expected) in cases {
        let message = error(text);
        for part in *expected {
            assert!(
                message.contains(part),
                "{text:?}:\n  got  {message}\n  want {part}"
            );
        }
    }
    // Lines count blank lines and the lines inside quoted fields.
    let message = error("t,torque,theta\n\n0,1,0\n\"1\nz\",1,1\n2,1,2\nx,1,2\n");
    assert!(
        message.starts_with("arm.csv: line 4, column `t`: `1\nz` is not a number"),
        "{message}"
    );
    let message = error("t,torque,theta\n\n0,1,0\n1,1,1\n\n2,1,2\nx,1,2\n");
    assert!(
        message.starts_with("arm.csv: line 7, column `t`: `x`"),
        "{message}"
    );
    // A long field is quoted in part.
    let message = error(&format!("t,torque,theta\n0,1,{}\n", "9".repeat(400) + "x"));
    assert!(
        message.contains("…` is not a number") && message.len() < 200,
        "{message}"
    );
    // Validating a record built by hand names the line it would have in its CSV.
    let mut r = sample_record(5, false);
    r.t[3] = r.t[2];
    assert!(
        r.validate()
            .unwrap_err()
            .to_string()
            .starts_with("record: line 5, column `t`: t =")
    );
    r.t.pop();
    assert!(matches!(
        r.validate(),
        Err(IdentifyError::DimensionMismatch { what: "torque", .. })
    ));
}

#[test]
fn noise_is_deterministic_and_at_the_requested_level() {
    let r = sample_record(20_000, true);
    let a = r.with_noise(0.05, 1);
    assert_eq!(a, r.with_noise(0.05, 1));
    assert_ne!(a.theta, r.with_noise(0.05, 2).theta);
    assert_eq!((&a.t, &a.torque), (&r.t, &r.torque));
    assert_eq!(r.with_noise(0.0, 3), r);
    let noise =
        |x: &[f64], y: &[f64]| -> Vec<f64> { x.iter().zip(y).map(|(a, b)| a - b).collect() };
    let theta_noise = noise(&a.theta, &r.theta);
    let tip_noise = noise(
        a.tip_deflection.as_ref().unwrap(),
        r.tip_deflection.as_ref().unwrap(),
    );
    for (n, clean) in [
        (&theta_noise, &r.theta),
        (&tip_noise, r.tip_deflection.as_ref().unwrap()),
    ] {
        let ratio = rms(n) / (0.05 * rms(clean));
        assert!((ratio - 1.0).abs() < 0.03, "noise level ratio {ratio}");
        // Roughly Gaussian: about 68% within one std.
        let within = n.iter().filter(|v| v.abs() < 0.05 * rms(clean)).count() as f64;
        assert!((within / n.len() as f64 - 0.6827).abs() < 0.02);
    }
    // The two channels' noises are independent.
    let corr = theta_noise
        .iter()
        .zip(&tip_noise)
        .map(|(a, b)| a * b)
        .sum::<f64>()
        / (rms(&theta_noise) * rms(&tip_noise) * theta_noise.len() as f64);
    assert!(corr.abs() < 0.03, "{corr}");
    // A negative level means the same |level|.
    assert_eq!(r.with_noise(-0.05, 1), a);
}

#[test]
fn noise_std_estimate_is_within_five_percent() {
    for (seed, sigma, frequency) in [
        (1, 1e-3, 1.0),
        (2, 1e-2, 5.0),
        (3, 1e-4, 0.5),
        (4, 3e-3, 2.0),
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<f64> = (0..20_000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                (std::f64::consts::TAU * frequency * t).sin()
                    + sigma * rng.sample::<f64, _>(StandardNormal)
            })
            .collect();
        let estimate = estimate_noise_std(&x);
        assert!(
            (estimate / sigma - 1.0).abs() < 0.05,
            "seed {seed}: {estimate} vs {sigma}"
        );
    }
    // On a record made noisy by with_noise, too.
    let r = sample_record(20_000, false);
    let noisy = r.with_noise(0.01, 5);
    let sigma = 0.01 * rms(&r.theta);
    assert!((estimate_noise_std(&noisy.theta) / sigma - 1.0).abs() < 0.05);
    assert!(estimate_noise_std(&[1.0, 2.0, 3.0]).is_nan());
    assert!(estimate_noise_std(&[1.0, 2.0, f64::NAN, 3.0, 4.0]).is_nan());
}

/// CSV-like text: a header of some known and unknown names, rows of numbers, junk and
/// separators.
fn csv_like() -> impl Strategy<Value = String> {
    let name = prop_oneof![
        Just("t".to_string()),
        Just("torque".to_string()),
        Just("theta".to_string()),
        Just("tip_deflection".to_string()),
        "[a-z_]{0,6}",
    ];
    let field = prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        (0u32..5).prop_map(|k| format!("{}", k as f64 * 0.5)),
        "[-+0-9.eEinfNa\" ]{0,8}",
    ];
    let row = prop::collection::vec(field, 0..6).prop_map(|f| f.join(","));
    (
        prop::collection::vec(name, 0..6),
        prop::collection::vec(row, 0..8),
        "[\r\n,\"]{0,2}",
    )
        .prop_map(|(header, rows, tail)| format!("{}\n{}{tail}", header.join(","), rows.join("\n")))
}

/// Nearly valid records: the columns in any order with extras, uniform t most of the time,
/// and now and then a junk field, a missing field or a jump in t.
fn nearly_valid() -> impl Strategy<Value = String> {
    let columns = prop_oneof![
        Just(vec!["t", "torque", "theta"]),
        Just(vec!["t", "torque", "theta", "tip_deflection", "extra"]),
        Just(vec!["note", "theta", "t", "torque"]),
    ]
    .prop_shuffle();
    let cell = prop_oneof![
        40 => (-1e3f64..1e3).prop_map(|v| v.to_string()),
        1 => "[-+0-9.eEinfNa ]{0,4}",
        1 => Just(String::new()),
    ];
    let rows = prop::collection::vec(prop::collection::vec(cell, 5), 0..8);
    (
        columns,
        rows,
        1e-4f64..1.0,
        prop::option::of(0usize..8),
        0u8..3,
    )
        .prop_map(|(columns, rows, dt, glitch, kind)| {
            let mut text = columns.join(",") + "\n";
            for (k, cells) in rows.iter().enumerate() {
                let mut fields: Vec<String> = columns
                    .iter()
                    .zip(cells)
                    .map(|(c, v)| {
                        if *c == "t" {
                            format!("{}", k as f64 * dt)
                        } else {
                            v.clone()
                        }
                    })
                    .collect();
                if glitch == Some(k) {
                    let i = columns.iter().position(|c| *c == "t").unwrap_or(0);
                    match kind {
                        0 => drop(fields.pop()),
                        1 => fields[i] = format!("{}", (k as f64 + 0.5) * dt),
                        _ => fields[i] = format!("{}", (k as f64 - 1.0) * dt),
                    }
                }
                text += &(fields.join(",") + "\n");
            }
            text
        })
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = Record::parse_csv(&bytes, "random");
    }

    #[test]
    fn csv_like_text_never_panics(text in prop_oneof![csv_like(), nearly_valid()]) {
        if let Ok(r) = Record::parse_csv(&text, "random") {
            // What parses is a valid record that round-trips.
            prop_assert!(r.validate().is_ok());
            prop_assert_eq!(Record::parse_csv(r.to_csv(), "again").unwrap(), r);
        } else {
            let message = Record::parse_csv(&text, "random").unwrap_err().to_string();
            prop_assert!(message.starts_with("random: line "), "{}", message);
        }
    }

    #[test]
    fn uniform_records_parse(n in 3usize..40, t0 in -1e3f64..1e3, dt in 1e-6f64..10.0) {
        let t: Vec<f64> = (0..n).map(|k| t0 + k as f64 * dt).collect();
        let text = format!(
            "theta,t,torque\n{}",
            t.iter().map(|t| format!("0,{t},1\n")).collect::<String>()
        );
        let parsed = Record::parse_csv(&text, "u");
        // t0 + k dt rounds: uniform to 1e-6 unless dt is tiny next to |t0|.
        if dt > 1e-6 * t0.abs() {
            prop_assert_eq!(parsed.unwrap().t, t);
        }
    }
}
