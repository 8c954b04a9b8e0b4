//! Stable (non-causal) inversion of the tip angle y(L) on the benchmark arm: tracking on the
//! nominal model to the zero-order hold's order, a bounded internal trajectory, and the
//! residual tip vibration after the move.

use flexarm_control::{
    Controller, Cycloidal, Gains, Reference, StableInversion, StableOptions, Trajectory,
};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::{Settings, Simulation, Solver};

/// A law evaluated `offset` s later than the simulation clock (the run starts at −t_pre).
struct Shifted<'a>(&'a mut StableInversion, f64);

impl Controller<f64> for Shifted<'_> {
    fn torque(&mut self, t: f64, x: &[f64], r: &Reference<f64>) -> f64 {
        self.0.torque(t + self.1, x, r)
    }
}

struct Run {
    sim: Simulation,
    start: f64,
}

fn run(eta: f64, sample_time: f64, horizon: f64) -> (Run, StableInversion) {
    let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let motion = Cycloidal::de_luca_siciliano_1989();
    let mut law = StableInversion::new(
        &arm,
        eta,
        &motion,
        Gains::de_luca_siciliano_1989(),
        StableOptions::default(),
    )
    .unwrap();
    let start = law.start_time();
    // The plant starts at rest where the desired trajectory starts (δ_d(−t_pre) ≈ 1e-8 of its
    // peak, so at rest).
    let (theta0, ..) = law.desired(start);
    let mut x0 = vec![0.0; 6];
    x0[0] = theta0;
    let shifted_motion = move |t: f64| motion.sample(t + start);
    let copy = law.clone();
    let sim = Simulation::builder(&arm, &mut Shifted(&mut law, start), &shifted_motion)
        .initial_state(&x0)
        .output_eta(eta)
        .settings(Settings {
            duration: horizon - start,
            sample_time,
            solver: Solver::Dopri5 {
                rtol: 1e-10,
                atol: 1e-12,
            },
            ..Settings::default()
        })
        .run()
        .unwrap();
    (Run { sim, start }, copy)
}

fn max_output_error_deg(r: &Run) -> f64 {
    let rec = &r.sim.record;
    (0..rec.len())
        .map(|k| (rec.output[k] - rec.output_ref[k]).abs().to_degrees())
        .fold(0.0, f64::max)
}

#[test]
fn tip_tracking_on_the_nominal_arm() {
    let (r, law) = run(4.0, 1e-3, 4.0);
    let (iterations, residual) = law.convergence();
    eprintln!(
        "Picard: {iterations} iterations, residual {residual:e}; t_pre = {}",
        -r.start
    );
    assert!(residual <= 1e-12 && iterations < 10);
    let rec = &r.sim.record;
    // Tip-x error over the whole run and after the move (t > 2 s on the motion's clock).
    let tip = |after: bool| {
        (0..rec.len())
            .filter(|&k| !after || rec.t[k] + r.start > 2.0)
            .map(|k| (rec.tip_x[k] - rec.tip_x_ref[k]).abs())
            .fold(0.0, f64::max)
    };
    let y_err = max_output_error_deg(&r);
    eprintln!(
        "eta = L: max |y(L) - y_d| = {y_err:.3e} deg, max tip-x error {:.3e} ft, after the move {:.3e} ft",
        tip(false),
        tip(true)
    );
    // Targets: 0.005 deg, 1.5e-3 ft, residual 2e-4 ft.
    assert!(y_err < 0.005, "{y_err}");
    assert!(tip(false) < 1.5e-3);
    assert!(tip(true) < 2e-4);
}

/// Over 60 s the loop stays bounded (no sampled-data drift): the tip error at the end is as
/// small as after the move.
#[test]
fn bounded_over_a_minute() {
    let (r, _) = run(4.0, 1e-3, 60.0);
    let rec = &r.sim.record;
    let late = (0..rec.len())
        .filter(|&k| rec.t[k] + r.start > 50.0)
        .map(|k| (rec.tip_x[k] - rec.tip_x_ref[k]).abs())
        .fold(0.0, f64::max);
    eprintln!("tip-x error over 50..60 s: {late:.3e} ft");
    assert!(late < 2e-4, "{late}");
}

#[test]
fn the_error_is_the_zero_order_holds() {
    // Halving the sample time halves the tracking error (a first-order hold error).
    let (a, _) = run(4.0, 2e-3, 3.0);
    let (b, _) = run(4.0, 1e-3, 3.0);
    let (ea, eb) = (max_output_error_deg(&a), max_output_error_deg(&b));
    eprintln!("2 ms: {ea:.3e} deg, 1 ms: {eb:.3e} deg, ratio {}", ea / eb);
    assert!((ea / eb - 2.0).abs() < 0.4, "{ea} / {eb}");
}

#[test]
fn the_internal_trajectory_is_bounded_and_decays_at_both_ends() {
    let (_, law) = run(4.0, 1e-3, 0.5);
    let peak = (0..4000)
        .map(|k| law.desired(-1.0 + 1e-3 * k as f64).3[0].abs())
        .fold(0.0, f64::max);
    let at = |t: f64| law.desired(t).3[0].abs();
    assert!(peak > 1e-4 && peak < 1.0, "{peak}");
    assert!(
        at(law.start_time()) < 1e-7 * peak,
        "{}",
        at(law.start_time())
    );
    // Before the motion the unstable mode's pre-actuation grows like e^{σt}.
    assert!(at(-0.05) < at(-0.01));
}

/// Below η* every zero is marginal or stable, nothing is integrated backward, and the stable
/// inversion is the causal point inversion: the same torque along the paper's η = 0.9 ft run,
/// up to the sampling of the feedforward.
#[test]
fn below_eta_star_it_is_the_causal_point_inversion() {
    use flexarm_control::{InversionOptions, PointInversion};
    let (stable, law) = run(0.9, 1e-3, 4.0);
    assert_eq!(law.start_time(), 0.0);
    let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let mut causal = PointInversion::new(
        &arm,
        0.9,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap();
    let sim = Simulation::builder(&arm, &mut causal, &Cycloidal::de_luca_siciliano_1989())
        .initial_state(&[0.0; 6])
        .output_eta(0.9)
        .settings(Settings {
            duration: 4.0,
            ..Settings::default()
        })
        .run()
        .unwrap();
    let (a, b) = (&stable.sim.record, &sim.record);
    // The hub angle and the first modal deflection of the two runs over the move and the first
    // half second after it (the sampled causal loop then grows at 1.09 1/s, REPORT.md).
    let window = (0..a.len().min(b.len())).filter(|&k| a.t[k] <= 2.5);
    let (mut dtheta, mut ddelta, mut peak_delta) = (0.0f64, 0.0f64, 0.0f64);
    for k in window {
        dtheta = dtheta.max((a.theta[k] - b.theta[k]).abs());
        let (da, db) = (a.delta_at(k).unwrap()[0], b.delta_at(k).unwrap()[0]);
        ddelta = ddelta.max((da - db).abs());
        peak_delta = peak_delta.max(db.abs());
    }
    eprintln!(
        "eta = 0.9: max |dtheta| {dtheta:.3e} rad, max |d delta_1| {ddelta:.3e} of {peak_delta:.3e}"
    );
    // Measured 9.5e-5 rad and 2.2e-4 of 3.6e-2 (0.6 %).
    assert!(dtheta < 3e-4, "{dtheta}");
    assert!(ddelta < 2e-2 * peak_delta, "{ddelta} vs {peak_delta}");
}

/// `[controller] kind = "stable-inversion"`: the run starts at −t_pre (negative times in the
/// record), the motion at 0, and the tip tracks; the keys are checked.
#[test]
fn scenario_runs_from_minus_the_preactuation() {
    use flexarm_sim::{Scenario, ScenarioError};
    let sc = Scenario::from_toml(
        "[controller]\nkind = \"stable-inversion\"\neta = 4.0\n",
        "si.toml",
    )
    .unwrap();
    let sim = sc.run().unwrap();
    let rec = &sim.record;
    // 13.8/σ with σ = 53.0 1/s of the two-mode model's tip zero, rounded up to 1 ms.
    assert!((rec.t[0] + 0.348).abs() < 1e-12, "{}", rec.t[0]);
    assert!((rec.t[rec.len() - 1] - 4.0).abs() < 1e-9);
    let m = sim.metrics();
    assert!(m.max_output_error_deg < 0.005, "{}", m.max_output_error_deg);
    assert!(m.max_tip_x_error.unwrap() < 1.5e-3);
    assert!(m.max_tip_x_error_after.unwrap() < 2e-4);
    // The precomputation's convergence, as `flexarm run` prints it.
    let law = sc.stable_inversion().unwrap().unwrap();
    let (iterations, residual) = law.convergence();
    assert!(iterations < 10 && residual <= 1e-12 && (law.start_time() + 0.348).abs() < 1e-12);
    // Running that law is the scenario's run.
    let again = sc.run_stable_inversion(law, &mut []).unwrap();
    assert_eq!(again.record.t, rec.t);
    assert_eq!(again.record.torque, rec.torque);
    // A user pre-actuation of 0.5 s.
    let sc = Scenario::from_toml(
        "[controller]\nkind = \"stable-inversion\"\neta = 4.0\npreactuation = 0.5\n[simulation]\nduration = 2.5\n",
        "si.toml",
    )
    .unwrap();
    assert!((sc.run().unwrap().record.t[0] + 0.5).abs() < 1e-12);
    for (text, key) in [
        (
            "[controller]\nkind = \"stable-inversion\"\n",
            "controller.eta",
        ),
        (
            "[controller]\nkind = \"pd\"\npostactuation = 1.0\n",
            "controller.postactuation",
        ),
        (
            "[controller]\nkind = \"stable-inversion\"\neta = 4.0\npreactuation = -1\n",
            "controller.preactuation",
        ),
        (
            "[controller]\nkind = \"stable-inversion\"\neta = 9.0\n",
            "controller.eta",
        ),
    ] {
        match Scenario::from_toml(text, "bad.toml") {
            Err(ScenarioError::Invalid { key: k, .. }) => assert_eq!(k, key, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
}

/// At the end: the backward (unstable) part is exactly zero after the window, and the forward
/// part decays. For the tip of the two-mode model both zero pairs are real (±53.0 1/s and a
/// faster one), so the internal trajectory decays at both ends even without damping; with
/// modal damping as well.
#[test]
fn the_internal_trajectory_decays_after_the_move() {
    let base = Arm::de_luca_siciliano_1989().unwrap();
    let motion = Cycloidal::de_luca_siciliano_1989();
    for c in [0.0, 0.02] {
        let arm = FlexibleArm::new(&base.with_modal_damping(c).unwrap()).unwrap();
        let law = StableInversion::new(
            &arm,
            4.0,
            &motion,
            Gains::de_luca_siciliano_1989(),
            StableOptions::default(),
        )
        .unwrap();
        let d = |t: f64| law.desired(t).3.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let peak = (0..3000)
            .map(|k| d(-0.5 + 1e-3 * k as f64))
            .fold(0.0, f64::max);
        let late = (0..1000)
            .map(|k| d(10.0 + 1e-3 * k as f64))
            .fold(0.0, f64::max);
        assert!(late < 1e-6 * peak, "c = {c}: {late} vs {peak}");
    }
}

/// A model without modes has no zero dynamics to split: refused as a parameter, not a panic
/// (nalgebra's eigenvalues of the empty matrix indexed out of bounds, exit 70 from the CLI).
#[test]
fn a_model_without_modes_is_refused() {
    let rigid = Arm::de_luca_siciliano_1989().unwrap().with_modes(0);
    let arm = FlexibleArm::new(&rigid).unwrap();
    let Err(e) = StableInversion::new(
        &arm,
        4.0,
        &Cycloidal::de_luca_siciliano_1989(),
        Gains::de_luca_siciliano_1989(),
        StableOptions::default(),
    ) else {
        panic!("refused");
    };
    assert!(e.to_string().contains("`modes` = 0"), "{e}");
}

/// An iterate that is not finite is refused, naming `modes`: it passed the convergence test
/// (`f64::max` drops a NaN, so the change came out 0) and the run diverged at its first
/// sample with a NaN torque. On this arm (L = 1, ρA = 0.2, EI = 1, payload 0.1, hub 0.1; the
/// grid at 1 ms) the tip's law is finite at 10 modes, and at 25 the iteration diverges to NaN.
#[test]
fn a_law_that_is_not_finite_is_refused() {
    use flexarm_dynamics::modes::{Beam, BeamParameters, ModeBasis};
    let beam = Beam::new(BeamParameters {
        length: 1.0,
        mass_per_length: 0.2,
        flexural_rigidity: 1.0,
        payload_mass: 0.1,
        payload_inertia: 0.0,
    })
    .unwrap();
    for modes in [10, 25] {
        let arm = Arm::new(beam, 0.1, modes, ModeBasis::ClampedMass, 0.0).unwrap();
        let model = FlexibleArm::new(&arm).unwrap();
        let law = StableInversion::new(
            &model,
            1.0,
            &Cycloidal::de_luca_siciliano_1989(),
            Gains::de_luca_siciliano_1989(),
            StableOptions {
                step: 1e-3,
                ..StableOptions::default()
            },
        );
        match (modes, law) {
            (10, Ok(law)) => {
                for k in 0..=200 {
                    let t = law.start_time() + k as f64 * 0.01;
                    let (theta, theta_dot, u, d, dd) = law.desired(t);
                    assert!(
                        [theta, theta_dot, u]
                            .iter()
                            .chain(&d)
                            .chain(&dd)
                            .all(|v| v.is_finite()),
                        "t = {t}"
                    );
                }
            }
            (25, Err(e)) => assert!(e.to_string().contains("`modes` = 25"), "{e}"),
            (m, other) => panic!("{m} modes: {:?}", other.map(|l| l.convergence())),
        }
    }
}

/// The grid is bounded (points × 2m ≤ 10⁷): a long pre-actuation (1000 s, the scenario's
/// largest) took minutes, and the one computed from a slow unstable zero (a very soft link)
/// asked for petabytes and aborted. Both are refused at once, naming the pre-actuation.
#[test]
fn a_grid_too_large_is_refused() {
    use flexarm_dynamics::modes::{Beam, BeamParameters, ModeBasis};
    let benchmark = FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let soft = Beam::new(BeamParameters {
        flexural_rigidity: 1e-6,
        ..Beam::de_luca_siciliano_1989().unwrap().parameters()
    })
    .unwrap();
    let soft =
        FlexibleArm::new(&Arm::new(soft, 1.0, 2, ModeBasis::ClampedMass, 0.0).unwrap()).unwrap();
    for (model, preactuation, needle) in [
        (&benchmark, Some(1000.0), "`preactuation` = 1000"),
        (&soft, None, "computed from the slowest unstable zero"),
    ] {
        let e = StableInversion::new(
            model,
            4.0,
            &Cycloidal::de_luca_siciliano_1989(),
            Gains::de_luca_siciliano_1989(),
            StableOptions {
                preactuation,
                ..StableOptions::default()
            },
        )
        .map(|_| ())
        .unwrap_err();
        assert!(e.to_string().contains(needle), "{e}");
    }
}
