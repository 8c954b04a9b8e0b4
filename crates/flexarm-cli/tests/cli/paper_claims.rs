//! One test per claim of §5 of the paper, on our model, with tolerances taken from the claim.

use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm_cli::paper::run_scenario;

fn metrics(name: &str) -> flexarm::sim::Metrics {
    let run = run_scenario(name).unwrap();
    assert!(run.divergence_time().is_none(), "{name} diverged");
    run.metrics()
}

#[test]
fn feedforward_reduces_the_pd_joint_error_at_least_fivefold() {
    let (pd, ff) = (metrics("pd"), metrics("pd_feedforward"));
    assert!(
        pd.max_joint_error_deg >= 5.0 * ff.max_joint_error_deg,
        "{} vs {}",
        pd.max_joint_error_deg,
        ff.max_joint_error_deg
    );
    // "No significant differences occurred for the end-point tracking": within 20 %.
    assert!((pd.max_tip_x_error.unwrap() / ff.max_tip_x_error.unwrap() - 1.0).abs() < 0.2);
}

#[test]
fn closed_loop_inversion_keeps_the_joint_error_below_0_006_deg() {
    let cl = metrics("joint_inversion");
    assert!(
        cl.max_joint_error_deg <= 0.006,
        "{}",
        cl.max_joint_error_deg
    );
    // Control effort after T (Fig. 7).
    let run = run_scenario("joint_inversion").unwrap();
    assert!(run.sim.record.torque_in(2.001, 4.0).unwrap() > 1e-3);
}

#[test]
fn closed_loop_inversion_is_robust_to_a_doubled_load() {
    let dl = metrics("joint_inversion_double_load");
    assert!(
        dl.max_joint_error_deg <= 0.006,
        "{}",
        dl.max_joint_error_deg
    );
}

#[test]
fn open_and_closed_loop_end_point_errors_agree_within_ten_percent() {
    let (ol, cl) = (
        metrics("joint_inversion_open_loop"),
        metrics("joint_inversion"),
    );
    assert!((ol.max_tip_x_error.unwrap() / cl.max_tip_x_error.unwrap() - 1.0).abs() < 0.1);
    // "The required torque input is very similar."
    assert!((ol.max_abs_torque / cl.max_abs_torque - 1.0).abs() < 0.1);
}

#[test]
fn passive_damping_cuts_the_residual_tip_vibration_at_least_fivefold() {
    let last = |name: &str| {
        run_scenario(name)
            .unwrap()
            .sim
            .record
            .tip_x_error_in(3.0, 4.0)
            .unwrap()
    };
    let (undamped, damped) = (
        last("joint_inversion_double_load"),
        last("joint_inversion_double_load_damped"),
    );
    assert!(undamped >= 5.0 * damped, "{undamped} vs {damped}");
    // With damping the joint lags slightly (Fig. 11) but stays small.
    let (d, u) = (
        metrics("joint_inversion_double_load_damped"),
        metrics("joint_inversion_double_load"),
    );
    assert!(d.max_joint_error_deg > u.max_joint_error_deg && d.max_joint_error_deg < 0.05);
    // Open loop with damping: smaller residual than without.
    let (olf, ol) = (
        metrics("joint_inversion_open_loop_damped"),
        metrics("joint_inversion_open_loop"),
    );
    assert!(olf.max_tip_x_error_after.unwrap() < ol.max_tip_x_error_after.unwrap());
}

#[test]
fn point_inversion_at_0_9_ft_lowers_the_end_point_error_to_at_most_0_7_times() {
    let (p, cl) = (metrics("point_inversion_0p9"), metrics("joint_inversion"));
    assert!(
        p.max_tip_x_error.unwrap() <= 0.7 * cl.max_tip_x_error.unwrap(),
        "{} vs {}",
        p.max_tip_x_error.unwrap(),
        cl.max_tip_x_error.unwrap()
    );
}

#[test]
fn point_inversion_at_2_ft_exceeds_one_degree_output_error_before_0_1_s() {
    let run = run_scenario("point_inversion_2p0").unwrap();
    let t = run.divergence_time().expect("η = 2 ft must diverge");
    assert!(t < 0.1, "diverged only at {t}");
    let r = &run.sim.record;
    let first = (0..r.len())
        .find(|&k| (r.output[k] - r.output_ref[k]).to_degrees().abs() > 1.0)
        .map(|k| r.t[k]);
    assert!(first.is_some_and(|t| t < 0.1), "{first:?}");
}

#[test]
fn second_node_of_the_acceleration_distribution_is_near_3_65_ft() {
    let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let z = model.gamma_zeros().unwrap();
    assert_eq!(z.len(), 2);
    assert!((z[1] - 3.650).abs() < 0.02, "{z:?}");
    // And the first zero is near 1.9 ft, not the paper's 0.934 ft
    // (docs/ARCHITECTURE.md, §Benchmark arm).
    assert!((z[0] - 1.9).abs() < 0.05, "{z:?}");
}

#[test]
fn identified_arm_reproduces_the_stated_figures_within_two_percent() {
    let id = flexarm::modes::Identification::de_luca_siciliano_1989().unwrap();
    for r in id.frequency_residuals.iter().chain(&id.stiffness_residuals) {
        assert!(r.abs() < 0.02, "{r}");
    }
}

/// The report's section on what the paper's analysis misses: η* falls like 1/m, the exact beam
/// makes every η > 0 non-minimum phase, and the η = 0.9 ft run diverges after its horizon.
#[test]
fn beyond_the_paper_section() {
    let arm = flexarm::dynamics::Arm::de_luca_siciliano_1989().unwrap();
    let text = include_str!("../../../../scenarios/point_inversion_0p9.toml");
    let model = flexarm::dynamics::FlexibleArm::new(&arm).unwrap();
    let maps = flexarm_cli::beyond::stability_maps(&model).unwrap();
    let s = flexarm_cli::beyond::section(&arm, text, Ok((&maps.0, &maps.1)));
    // η* column of the table, m = 2 … 200: decreasing, m·η* within 3.6 … 3.8 ft.
    let rows: Vec<(f64, f64)> = s
        .lines()
        .filter_map(|l| {
            let c: Vec<&str> = l.split('|').map(str::trim).collect();
            (c.len() == 5).then(|| Some((c[1].parse().ok()?, c[2].parse().ok()?)))?
        })
        .collect();
    assert_eq!(rows.len(), 7, "{s}");
    for w in rows.windows(2) {
        assert!(w[1].1 < w[0].1, "{rows:?}");
    }
    for (m, e) in &rows {
        assert!((3.6..3.8).contains(&(m * e)), "{rows:?}");
    }
    // The 2-mode model hides the real zero at η = 0.9 ft that the exact beam has.
    assert!(
        s.contains("| 0.9 | 1819.67 | 88.9 | none (looks minimum phase) |"),
        "{s}"
    );
    // The extended run diverges, after the paper's 4 s.
    let t: f64 = s
        .split("diverges at t = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .expect("a divergence time");
    assert!(t > 4.0 && t < 300.0, "{t}");
    // The inversion designed on the sampled model: marginal undamped (every sampled zero on
    // the unit circle, one at −1), unstable with damping (the sampling zero leaves the circle);
    // both checked by simulation in crates/flexarm-analysis/tests/analysis/map.rs.
    assert!(
        s.contains("| undamped | 1 (to round-off) | -1.000000 (real) | 0 (to round-off) |"),
        "{s}"
    );
    assert!(s.contains("| modal damping c = 0.02 | 1 +3.69"), "{s}");
    // With c = 0.02 the sampled continuous design is stable at the paper's point.
    let row = s
        .lines()
        .find(|l| l.starts_with("| 1.000 |"))
        .expect("the 1 ms row of the map table");
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let stable_up_to: f64 = cells[2].parse().unwrap();
    let sigma: f64 = cells[3].parse().unwrap();
    assert!(stable_up_to >= 0.9 && sigma < 0.0, "{row}");
}
