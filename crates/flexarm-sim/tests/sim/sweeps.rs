//! Parameter sweeps: deterministic across thread counts, diverged runs are rows.

use flexarm_sim::sweep::{METRICS, sweep_csv};
use flexarm_sim::{Sweep, SweepParameter};

const ETA: &str = "[controller]\nkind = \"point-inversion\"\neta = 0.5\nallow_unstable = true\n[simulation]\nduration = 0.5\nsolver = \"rk4\"\n[sweep]\nparameter = \"eta\"\nfrom = 0.2\nto = 2.0\ncount = 10\n";

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let sweep = Sweep::from_toml(ETA, "eta.toml").unwrap();
    let one = sweep.run(Some(1), &|| {}).unwrap();
    let two = sweep.run(Some(2), &|| {}).unwrap();
    let four = sweep.run(Some(4), &|| {}).unwrap();
    assert_eq!(one, two);
    assert_eq!(one, four);
    assert_eq!(
        sweep_csv(SweepParameter::Eta, &one),
        sweep_csv(SweepParameter::Eta, &four)
    );
    // In input order, with the grid values.
    for (i, r) in one.iter().enumerate() {
        assert_eq!(r.index, i);
        assert!((r.value - (0.2 + 0.2 * i as f64)).abs() < 1e-12);
    }
    // η = 2 ft (beyond η*) diverges and is a row, not an aborted sweep.
    let last = one.last().unwrap();
    assert!(last.diverged && last.stop_time.is_some_and(|t| t < 0.1) && last.metrics.is_some());
    assert!(!one[0].diverged && one[0].error.is_none());
}

#[test]
fn progress_is_reported_once_per_run() {
    let sweep = Sweep::from_toml(ETA, "eta.toml").unwrap();
    let count = std::sync::atomic::AtomicUsize::new(0);
    sweep
        .run(Some(2), &|| {
            count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .unwrap();
    assert_eq!(count.into_inner(), 10);
}

#[test]
fn random_draws_are_seeded_and_in_range() {
    let text = "[plant]\nmodal_damping = 0.1\n[simulation]\nduration = 0.2\n[sweep]\nparameter = \"payload_scale\"\nfrom = 0.5\nto = 3.0\ncount = 200\ndraws = \"random\"\nseed = 7\n";
    let a = Sweep::from_toml(text, "r.toml").unwrap();
    let b = Sweep::from_toml(text, "r.toml").unwrap();
    assert_eq!(a.values, b.values);
    assert!(a.values.iter().all(|v| (0.5..3.0).contains(v)));
    let mean = a.values.iter().sum::<f64>() / 200.0;
    assert!((mean - 1.75).abs() < 0.15, "{mean}");
    let other = Sweep::from_toml(&text.replace("seed = 7", "seed = 8"), "r.toml").unwrap();
    assert_ne!(a.values, other.values);
    // The payload really changes the plant.
    let rows = Sweep::from_toml(&text.replace("count = 200", "count = 2"), "r.toml")
        .unwrap()
        .run(None, &|| {})
        .unwrap();
    assert_ne!(rows[0].metrics, rows[1].metrics);
}

#[test]
fn refused_designs_are_rows_with_an_error() {
    // Without allow_unstable, η beyond η* is refused per run.
    let text = ETA.replace("allow_unstable = true\n", "");
    let rows = Sweep::from_toml(&text, "eta.toml")
        .unwrap()
        .run(Some(2), &|| {})
        .unwrap();
    let last = rows.last().unwrap();
    assert!(
        last.metrics.is_none() && last.error.as_deref().is_some_and(|e| e.contains("eta*")),
        "{last:?}"
    );
}

#[test]
fn bad_sweep_files_name_the_key() {
    let bad = [
        (
            ETA.replace("parameter = \"eta\"", "parameter = \"mass\""),
            "sweep.parameter",
        ),
        (ETA.replace("count = 10", "count = 0"), "sweep.count"),
        // The documented maximum of runs, each of 501 samples: too much work for one sweep.
        (ETA.replace("count = 10", "count = 1000000"), "sweep.count"),
        (
            ETA.replace("count = 10", "count = 10\nmetric = \"speed\""),
            "sweep.metric",
        ),
        (
            ETA.replace("count = 10", "count = 10\ndraws = \"sobol\""),
            "sweep.draws",
        ),
        (
            ETA.replace("count = 10", "count = 10\nseed = 3"),
            "sweep.seed",
        ),
        (
            ETA.replace("count = 10", "count = 10\ncolour = 3"),
            "colour",
        ),
        (ETA.replace("[sweep]", "[sweeps]"), "sweep"),
        (
            ETA.replace(
                "kind = \"point-inversion\"\neta = 0.5\nallow_unstable = true",
                "kind = \"pd\"",
            ),
            "sweep.parameter",
        ),
        // A gain swept under a law without a joint PD would change nothing.
        (
            ETA.replace(
                "kind = \"point-inversion\"\neta = 0.5\nallow_unstable = true",
                "kind = \"lqr\"",
            )
            .replace(
                "parameter = \"eta\"\nfrom = 0.2\nto = 2.0",
                "parameter = \"kp\"\nfrom = 100.0\nto = 2000.0",
            ),
            "sweep.parameter` = \"kp\"",
        ),
    ];
    for (text, key) in bad {
        let e = Sweep::from_toml(&text, "s.toml").unwrap_err().to_string();
        assert!(e.contains(key), "{key}: {e}");
    }
    assert_eq!(METRICS.len(), 9);
    assert!(
        METRICS.contains(&"max_tip_x_error_during")
            && METRICS.contains(&"max_tip_deflection_after")
    );
}
