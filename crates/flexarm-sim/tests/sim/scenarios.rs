//! Scenario files: defaults, overrides and errors naming the key.

use flexarm_control::Trajectory;
use flexarm_sim::scenario::ControllerKind;
use flexarm_sim::{Scenario, ScenarioError, Solver};

fn err(text: &str) -> String {
    match Scenario::from_toml(text, "test.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn empty_scenario_has_the_papers_defaults() {
    let s = Scenario::from_toml("", "empty.toml").unwrap();
    assert_eq!(s.settings.duration, 4.0);
    assert_eq!(s.settings.sample_time, 1e-3);
    // "auto", which is Dopri5 at rtol 1e-9 for the paper's two-mode arm.
    assert_eq!(s.settings.solver, Solver::Auto);
    let short = Scenario::from_toml("[simulation]\nduration = 0.01\n", "short.toml").unwrap();
    assert_eq!(short.run().unwrap().solver, Some(Solver::DEFAULT_DOPRI5));
    assert_eq!((s.gains.kp(), s.gains.kv()), (2500.0, 100.0));
    assert_eq!(s.controller_kind, ControllerKind::JointInversion);
    assert_eq!(
        s.nominal,
        flexarm_dynamics::Arm::de_luca_siciliano_1989().unwrap()
    );
    assert_eq!(s.plant_arm, s.nominal);
    let r = s.trajectory.sample(2.0);
    assert!((r.y - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
}

#[test]
fn plant_overrides_keep_the_controllers_shapes() {
    let s = Scenario::from_toml(
        "[plant]\npayload_scale = 2.0\nmodal_damping = 0.2\n",
        "x.toml",
    )
    .unwrap();
    let (n, p) = (
        s.nominal.beam().parameters(),
        s.plant_arm.beam().parameters(),
    );
    assert_eq!(p.payload_mass, 2.0 * n.payload_mass);
    assert_eq!(p.payload_inertia, 2.0 * n.payload_inertia);
    assert_eq!(s.plant_arm.modal_damping(), 0.2);
    let (model, plant) = s.models().unwrap();
    // Same shapes, so the same tip values; the plant's B22 now couples the modes.
    assert_eq!(model.tip_values(), plant.tip_values());
    assert!(plant.b22()[(0, 1)].abs() > 1e-6 * plant.b22()[(0, 0)]);
    assert!(model.b22()[(0, 1)].abs() < 1e-12 * model.b22()[(0, 0)]);
    // Damping uses the controller's shapes' stiffness: f_i = 0.2 √k_i.
    for i in 0..2 {
        assert!((plant.damping()[i] - 0.2 * model.stiffness()[i].sqrt()).abs() < 1e-12);
    }
}

#[test]
fn bad_scenarios_name_the_key_and_value() {
    let cases: &[(&str, &[&str])] = &[
        ("[simulation]\nduraton = 4.0\n", &["duraton"]),
        ("[controler]\nkind = \"pd\"\n", &["controler"]),
        (
            "[simulation]\nsample_time = \"1ms\"\n",
            &["simulation.sample_time"],
        ),
        (
            "[arm]\nlength = -4.0\nmass_per_length = 0.005\nflexural_rigidity = 28.0\n",
            &["arm.length", "-4"],
        ),
        ("[plant]\nlength = -4.0\n", &["plant.length", "-4"]),
        (
            "[simulation]\nsample_time = 0.0\n",
            &["simulation.sample_time", "0"],
        ),
        (
            "[controller]\nkind = \"point-inversion\"\neta = 5.0\n",
            &["controller.eta", "5"],
        ),
        (
            "[controller]\nkind = \"point-inversion\"\neta = 0.0\n",
            &["controller.eta", "0"],
        ),
        (
            "[controller]\nkind = \"point-inversion\"\neta = 2.0\n",
            &["controller.eta", "2", "eta*"],
        ),
        (
            "[controller]\nkind = \"point-inversion\"\n",
            &["controller.eta", "missing"],
        ),
        (
            "[controller]\nkind = \"pd\"\neta = 0.5\n",
            &["controller.eta"],
        ),
        (
            "[controller]\nkind = \"lqg\"\n",
            &["controller.kind", "lqg"],
        ),
        ("[controller]\nkp = -1.0\n", &["controller.kp", "-1"]),
        (
            "[trajectory]\nkind = \"spline\"\n",
            &["trajectory.kind", "spline"],
        ),
        ("[trajectory]\nduration = 0.0\n", &["trajectory.duration"]),
        (
            "[simulation]\nsolver = \"euler\"\n",
            &["simulation.solver", "euler"],
        ),
        ("[simulation]\nsubsteps = 4\n", &["simulation.substeps"]),
        ("[simulation]\nnodes = 3\n", &["simulation.nodes"]),
        (
            "[simulation]\nsolver = \"exponential\"\nnodes = 9\n",
            &["simulation.nodes", "1..=6"],
        ),
        (
            "[simulation]\nsolver = \"exponential\"\nrtol = 1e-6\n",
            &["simulation.rtol"],
        ),
        (
            "[plant]\nactuator_time_constant = 0.01\n[simulation]\nsolver = \"exponential\"\n",
            &["simulation.solver", "actuator_time_constant"],
        ),
        ("[plant]\nmodes = 1\n", &["plant.modes"]),
        (
            "[plant]\npayload_scale = -2.0\n",
            &["plant.payload_scale", "-2"],
        ),
    ];
    for (text, needles) in cases {
        let msg = err(text);
        for n in *needles {
            assert!(
                msg.contains(n),
                "error for\n{text}\ndoes not mention `{n}`: {msg}"
            );
        }
    }
    assert!(matches!(
        Scenario::read(std::path::Path::new("/nonexistent.toml")),
        Err(ScenarioError::Io { .. })
    ));
}

#[test]
fn unstable_point_runs_when_asked() {
    let s = Scenario::from_toml(
        "[controller]\nkind = \"point-inversion\"\neta = 2.0\nallow_unstable = true\n[simulation]\nduration = 0.1\n",
        "p2.toml",
    )
    .unwrap();
    assert_eq!(s.output_eta(), 2.0);
    assert!(matches!(
        s.run().unwrap().termination,
        flexarm_sim::Termination::Diverged { .. }
    ));
}

#[test]
fn exponential_solver_keys() {
    let s = Scenario::from_toml(
        "[simulation]\nsolver = \"exponential\"\nnodes = 2\nsubsteps = 3\nduration = 0.05\n",
        "e.toml",
    )
    .unwrap();
    assert_eq!(
        s.settings.solver,
        Solver::Exponential {
            nodes: 2,
            substeps: 3
        }
    );
    let sim = s.run().unwrap();
    assert_eq!(sim.solver, Some(s.settings.solver));
    // A many-mode plant under "auto" runs the exponential integrator.
    let s = Scenario::from_toml(
        "[plant]\nmodes = 30\n[simulation]\nduration = 0.05\n",
        "auto.toml",
    )
    .unwrap();
    assert_eq!(s.run().unwrap().solver, Some(Solver::DEFAULT_EXPONENTIAL));
    let json = flexarm_sim::io::summary_json(&s.run().unwrap());
    assert_eq!(json["solver"], "exponential");
}
