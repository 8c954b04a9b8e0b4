//! `flexarm run` with the composable-simulator tables ([initial], [sensor], plant wrappers,
//! plant modes, controller kind "none"), checked through the files it writes.

use flexarm::dynamics::{Arm, FlexibleArm};
use std::process::Command;

/// The workspace root: the binary runs there, so that the repository's relative paths
/// (`scenarios/…`, `examples/…`) resolve as they do for a user in a checkout.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// A run directory and scenario file of its own, removed on drop.
struct Case(crate::common::Scratch);

impl Case {
    fn new(tag: &str, scenario: &str) -> Self {
        let d = crate::common::scratch(&format!("compose-{tag}"));
        std::fs::write(d.join("s.toml"), scenario).unwrap();
        Case(d)
    }
    /// Runs the scenario into `out/`; returns (exit code, stderr).
    fn run(&self) -> (i32, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_flexarm"))
            .current_dir(ROOT)
            .arg("run")
            .arg(self.0.join("s.toml"))
            .arg("--out")
            .arg(self.0.join("out"))
            .output()
            .unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }
    /// The CSV's header and rows.
    fn csv(&self) -> (Vec<String>, Vec<Vec<f64>>) {
        let text = std::fs::read_to_string(self.0.join("out/trajectory.csv")).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        (header, rows)
    }
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column `{name}` in {header:?}"))
}

#[test]
fn free_vibration_conserves_energy_in_the_csv() {
    let case = Case::new(
        "free",
        "[controller]\nkind = \"none\"\n[initial]\ntheta = 0.3\ntheta_dot = 0.5\ndelta = [0.02, -0.001]\ndelta_dot = [0.0, 0.05]\n[simulation]\nduration = 3.0\nsolver = \"dop853\"\nrtol = 1e-12\natol = 1e-14\n",
    );
    let (code, err) = case.run();
    assert_eq!(code, 0, "{err}");
    let (h, rows) = case.csv();
    let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let state = |r: &Vec<f64>| {
        [
            r[col(&h, "theta")],
            r[col(&h, "delta_1")],
            r[col(&h, "delta_2")],
            r[col(&h, "theta_dot")],
            r[col(&h, "delta_dot_1")],
            r[col(&h, "delta_dot_2")],
        ]
    };
    assert_eq!(state(&rows[0]), [0.3, 0.02, -0.001, 0.5, 0.0, 0.05]);
    let e0 = model.energy(&state(&rows[0]));
    let worst = rows
        .iter()
        .map(|r| (model.energy(&state(r)) / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
    // Free motion: no torque, and the hub keeps moving (momentum is conserved, not θ).
    assert!(rows.iter().all(|r| r[col(&h, "torque")] == 0.0));
    assert!(rows.last().unwrap()[col(&h, "theta")] > 1.0);
}

#[test]
fn a_torque_limit_is_recorded_as_the_applied_torque() {
    let case = Case::new(
        "sat",
        "[plant]\ntorque_limit = 2.0\n[simulation]\nduration = 1.5\n",
    );
    let (code, err) = case.run();
    assert_eq!(code, 0, "{err}");
    let (h, rows) = case.csv();
    let (u, ua) = (col(&h, "torque"), col(&h, "torque_applied"));
    assert!(rows.iter().all(|r| r[ua].abs() <= 2.0));
    assert!(rows.iter().any(|r| r[u].abs() > 2.0), "the limit is active");
    assert!(rows.iter().all(|r| r[u].abs() > 2.0 || r[u] == r[ua]));
}

#[test]
fn plant_modes_actuator_and_sensors_shape_the_csv() {
    let case = Case::new(
        "spill",
        "[plant]\nmodes = 5\nactuator_time_constant = 0.002\n[sensor]\nencoder_counts_per_rev = 4096\nnoise_std = 1e-5\nnoise_seed = 3\ndelay_samples = 1\n[simulation]\nduration = 0.2\nsolver = \"rk4\"\nsubsteps = 20\n",
    );
    let (code, err) = case.run();
    assert_eq!(code, 0, "{err}");
    let (h, rows) = case.csv();
    for name in ["delta_5", "delta_dot_5", "extra_1", "torque_applied"] {
        col(&h, name);
    }
    assert_eq!(rows[0].len(), h.len());
    // The actuator state starts at 0 and lags the command.
    let (u, tau) = (col(&h, "torque"), col(&h, "extra_1"));
    assert_eq!(rows[0][tau], 0.0);
    assert!(rows[10][tau] != rows[10][u]);
    // Same seed, same run (reproducible noise).
    let first = std::fs::read_to_string(case.0.join("out/trajectory.csv")).unwrap();
    std::fs::remove_dir_all(case.0.join("out")).unwrap();
    assert_eq!(case.run().0, 0);
    let second = std::fs::read_to_string(case.0.join("out/trajectory.csv")).unwrap();
    assert_eq!(first, second);
}

#[test]
fn new_keys_are_checked_by_name() {
    let cases: &[(&str, &[&str])] = &[
        ("[initial]\ndelta = [0.1]\n", &["initial.delta", "2"]),
        (
            "[initial]\ndelta_dot = [0.0, inf]\n",
            &["`initial.delta_dot[1]` = inf"],
        ),
        ("[initial]\ntheta = nan\n", &["initial.theta"]),
        ("[plant]\nmodes = 1\n", &["plant.modes"]),
        (
            "[plant]\ntorque_limit = -1.0\n",
            &["plant.torque_limit", "-1"],
        ),
        (
            "[plant]\nhub_coulomb_friction = inf\n",
            &["plant.hub_coulomb_friction"],
        ),
        (
            "[plant]\nactuator_time_constant = 0.0\n",
            &["plant.actuator_time_constant"],
        ),
        (
            "[sensor]\nnoise_std = [1.0, 2.0]\n",
            &["sensor.noise_std", "6"],
        ),
        (
            "[sensor]\nencoder_counts_per_rev = 0\n",
            &["sensor.encoder_counts_per_rev"],
        ),
        ("[sensor]\ndelay_samples = -1\n", &["sensor.delay_samples"]),
        (
            "[simulation]\nrecord_every = 0\n",
            &["simulation.record_every"],
        ),
        (
            "[controller]\nkind = \"nope\"\n",
            &["controller.kind", "none"],
        ),
        ("[arm.length]\nx = 1\n", &["arm.length"]),
    ];
    for (text, needles) in cases {
        let case = Case::new("bad", text);
        let (code, err) = case.run();
        assert_eq!(code, 1, "{text}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{text}: `{n}` not in {err}");
        }
        assert!(
            !case.0.join("out").exists(),
            "{text}: no output for a refused run"
        );
    }
}
