//! `[trajectory] shaper`: the shaped paper move leaves a fraction of the residual tip vibration
//! of the unshaped one, robustly to payload error; the TOML keys are checked.

use flexarm_sim::{Scenario, ScenarioError};

/// Residual tip vibration: max |tip-x error| after the (shaped) reference ends, over a run of
/// 5 s (at least 2.5 s after every move of the test).
fn residual(shaper: Option<&str>, law: &str, payload_scale: f64) -> f64 {
    let shaper = shaper.map_or(String::new(), |s| format!("shaper = \"{s}\"\n"));
    let text = format!(
        "[plant]\npayload_scale = {payload_scale}\n[trajectory]\n{shaper}[controller]\nkind = \"{law}\"\n[simulation]\nduration = 5.0\n"
    );
    let sim = Scenario::from_toml(&text, "test.toml")
        .unwrap()
        .run()
        .unwrap();
    sim.metrics().max_tip_x_error_after.unwrap()
}

#[test]
fn zvd_shaped_joint_inversion_leaves_almost_no_residual_vibration() {
    // Measured (ft): unshaped 0.02543 / 0.02283 / 0.008637, ZVD 1.80e-4 / 5.79e-6 / 5.20e-5
    // at payload scales 0.7 / 1.0 / 1.3 (controller on the nominal model).
    for (scale, bound) in [(0.7, 0.2), (1.0, 0.05), (1.3, 0.2)] {
        let plain = residual(None, "joint-inversion", scale);
        let shaped = residual(Some("zvd"), "joint-inversion", scale);
        eprintln!("payload x{scale}: unshaped {plain:.4e} ft, ZVD {shaped:.4e} ft");
        assert!(shaped < bound * plain, "x{scale}: {shaped} vs {plain}");
        assert!(shaped < 0.02 * plain, "x{scale}: {shaped} vs {plain}");
    }
}

#[test]
fn ei_leaves_its_tolerance_and_zv_less_than_the_unshaped() {
    let plain = residual(None, "joint-inversion", 1.0);
    // EI is designed to leave V_tol = 5 % at the design frequency (measured 5.0 %; the second
    // mode is not shaped).
    let ei = residual(Some("ei"), "joint-inversion", 1.0);
    assert!((ei / plain - 0.05).abs() < 0.01, "{}", ei / plain);
    let zv = residual(Some("zv"), "joint-inversion", 1.0);
    assert!(zv < 0.01 * plain, "{zv} vs {plain}");
    // PD: the shaper is designed on the flexible pairs of its closed loop.
    let pd = residual(None, "pd", 1.0);
    let pd_zvd = residual(Some("zvd"), "pd", 1.0);
    assert!(pd_zvd < 0.01 * pd, "{pd_zvd} vs {pd}");
}

#[test]
fn shaper_keys_are_checked() {
    let key_of = |text: &str| match Scenario::from_toml(text, "bad.toml") {
        Err(ScenarioError::Invalid { key, .. }) => key,
        other => panic!("{text}: {other:?}"),
    };
    for (text, key) in [
        ("[trajectory]\nshaper = \"zz\"\n", "trajectory.shaper"),
        (
            "[trajectory]\nshaper_modes = 2\n",
            "trajectory.shaper_modes",
        ),
        (
            "[trajectory]\nshaper = \"zvd\"\nshaper_vtol = 0.1\n",
            "trajectory.shaper_vtol",
        ),
        (
            // Out of the EI shaper's own range: the tolerance is wrong, not the shaper.
            "[trajectory]\nshaper = \"ei\"\nshaper_vtol = 1.5\n",
            "trajectory.shaper_vtol",
        ),
        (
            "[trajectory]\nshaper = \"zvd\"\nshaper_modes = 3\n",
            "trajectory.shaper_modes",
        ),
        (
            "[trajectory]\nshaper = \"zvd\"\nshaper_modes = 0\n",
            "trajectory.shaper_modes",
        ),
        (
            "[trajectory]\nshaper = \"zvd\"\n[controller]\nkind = \"none\"\n",
            "trajectory.shaper",
        ),
    ] {
        assert_eq!(key_of(text), key, "{text}");
    }
    // Two modes of the joint laws' zero dynamics: accepted, and the move lengthens by one
    // period of the first clamped-mass mode plus one of the second.
    let sc = Scenario::from_toml(
        "[trajectory]\nshaper = \"zvd\"\nshaper_modes = 2\n",
        "ok.toml",
    )
    .unwrap();
    use flexarm_control::Trajectory;
    let d = sc.trajectory.duration().unwrap();
    assert!(d > 2.0 + 0.46 && d < 2.0 + 0.55, "{d}");
}
