//! Chains in the simulator: a one-link chain under the chain laws is the one-link arm under the
//! one-link laws; joint inversion tracks two joints to the sample-and-hold error; the joint PD's
//! sampled rate loop at the elbow is stable exactly below the bound its effective inertia
//! gives; the zero dynamics of joint inversion are the locked chain's.

use flexarm_chain::{Chain, FlexibleChain, joint_zero_dynamics, natural_frequencies};
use flexarm_control::{
    ChainJointInversion, ChainPd, ChainPdFeedforward, Controller, Cycloidal, Gains,
    InversionOptions, JointCycloidal, JointInversion, JointReference, MultiController, Pd,
    PdFeedforward,
};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::chain::ChainSimulation;
use flexarm_sim::{Settings, Simulation, Solver};
use std::f64::consts::FRAC_PI_2;

/// The paper's benchmark arm (undamped, two modes) and the same arm as a one-link chain.
fn one_link() -> (FlexibleArm<f64>, Chain) {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let chain = Chain::one_link(&arm).unwrap();
    (FlexibleArm::new(&arm).unwrap(), chain)
}

/// A one-link law and its chain counterpart.
type LawPair = (Box<dyn Controller<f64>>, Box<dyn MultiController<f64>>);

#[test]
fn a_one_link_chains_laws_are_the_one_link_laws() {
    let (arm, chain) = one_link();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let g = Gains::de_luca_siciliano_1989();
    let mut pairs: Vec<LawPair> = vec![
        (
            Box::new(Pd::new(&arm, g)),
            Box::new(ChainPd::new(&chain, g).unwrap()),
        ),
        (
            Box::new(PdFeedforward::new(&arm, g)),
            Box::new(ChainPdFeedforward::new(&chain, g).unwrap()),
        ),
        (
            Box::new(JointInversion::closed_loop(&arm, g, InversionOptions::default()).unwrap()),
            Box::new(ChainJointInversion::new(model, g)),
        ),
    ];
    let reference = Cycloidal::de_luca_siciliano_1989();
    for (one, many) in pairs.iter_mut() {
        for (t, x) in [
            (0.3, [0.01, 2e-3, -1e-3, 0.5, 0.02, -0.1]),
            (1.1, [0.9, -5e-3, 4e-4, 1.2, -0.3, 0.2]),
        ] {
            let r = reference.sample(t);
            let mut jr = JointReference::zeros(1);
            (jr.theta[0], jr.theta_dot[0], jr.theta_ddot[0]) = (r.y, r.y_dot, r.y_ddot);
            let u1 = one.torque(t, &x, &r);
            let mut u = [0.0];
            many.torques(t, &x, &jr, &mut u);
            assert!(
                (u[0] - u1).abs() < 1e-11 * u1.abs().max(1.0),
                "{} vs {u1}",
                u[0]
            );
        }
    }
}

use flexarm_control::Trajectory as _;

#[test]
fn a_one_link_chain_runs_as_the_one_link_arm_in_the_simulator() {
    // The same law, plant and integrator through the two loops: the records agree to rounding.
    let (arm, chain) = one_link();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let g = Gains::de_luca_siciliano_1989();
    let settings = Settings {
        duration: 3.0,
        solver: Solver::Rk4 { substeps: 4 },
        ..Settings::default()
    };
    let reference = Cycloidal::de_luca_siciliano_1989();
    let mut law = JointInversion::closed_loop(&arm, g, InversionOptions::default()).unwrap();
    let one = Simulation::builder(&arm, &mut law, &reference)
        .settings(settings)
        .run()
        .unwrap();
    let motion = JointCycloidal::new(&[0.0], &[std::f64::consts::FRAC_PI_2], 2.0).unwrap();
    let mut chain_law = ChainJointInversion::new(model.clone(), g);
    let many = ChainSimulation::builder(&model, &mut chain_law, &motion)
        .settings(settings)
        .run()
        .unwrap();
    assert_eq!(one.record.len(), many.record.len());
    let mut worst = 0.0f64;
    for k in 0..one.record.len() {
        let (a, b) = (one.record.state_at(k).unwrap(), many.record.state(k));
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs());
        }
        worst = worst.max((one.record.torque[k] - many.record.torque(k)[0]).abs());
    }
    assert!(worst < 1e-10, "largest difference {worst:e}");
    // The tip: the one-link record's tip_x is the chain's tip x.
    let k = one.record.len() - 1;
    assert!((one.record.tip_x[k] - many.record.tip[k][0]).abs() < 1e-10);
}

/// The two-link benchmark, both joints 0 → 90° in 2 s under joint inversion at sample time
/// `ts`: the largest joint error (deg) over 2.5 s.
fn joint_inversion_error(ts: f64) -> f64 {
    let chain = Chain::two_link_benchmark().unwrap();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let motion = JointCycloidal::new(&[0.0, 0.0], &[std::f64::consts::FRAC_PI_2; 2], 2.0).unwrap();
    let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
    let sim = ChainSimulation::builder(&model, &mut law, &motion)
        .settings(Settings {
            duration: 2.5,
            sample_time: ts,
            ..Settings::default()
        })
        .run()
        .unwrap();
    assert!(sim.termination.is_completed(), "{:?}", sim.termination);
    sim.metrics().max_joint_error_deg
}

#[test]
fn joint_inversion_tracks_both_joints_to_the_sample_and_hold_error() {
    // The law makes θ̈ = a exactly at the sample instants; the torque held over a sample lags
    // the one the state needs by O(T_s), so the joint error is first order in T_s (measured:
    // 0.899°, 0.453°, 0.227°, 0.114°, 0.057°, 0.028° from 2 ms to 62.5 µs, halving each time).
    let (coarse, fine) = (joint_inversion_error(1e-3), joint_inversion_error(2.5e-4));
    let ratio = coarse / fine;
    assert!(
        (3.6..4.4).contains(&ratio),
        "joint error {coarse:e}° at 1 ms, {fine:e}° at 0.25 ms (ratio {ratio}, first order: 4)"
    );
}

#[test]
fn the_elbow_pd_is_stable_exactly_below_its_rate_loops_bound() {
    // Joint PD scaled by the rigid chain's inertia B̂₂₂ acts at the elbow on the instantaneous
    // inertia 1/(B⁻¹)₂₂ (the elbow's reaction turns link 1's tip, which carries almost none):
    // the sampled rate loop is stable for T_s < 2 (B⁻¹)₂₂⁻¹ / (k_v B̂₂₂).
    let chain = Chain::two_link_benchmark().unwrap();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let g = Gains::de_luca_siciliano_1989();
    let b = model.inertia(&[0.0; 6]).unwrap();
    let j_eff = 1.0 / b.clone().try_inverse().unwrap()[(1, 1)];
    let scale = ChainPd::<f64>::new(&chain, g).unwrap().scale()[1];
    let bound = 2.0 * j_eff / (g.kv() * scale);
    let motion = JointCycloidal::new(&[0.0, 0.0], &[std::f64::consts::FRAC_PI_2; 2], 2.0).unwrap();
    let run = |ts: f64| {
        let mut law = ChainPd::new(&chain, g).unwrap();
        ChainSimulation::builder(&model, &mut law, &motion)
            .settings(Settings {
                duration: 0.3,
                sample_time: ts,
                ..Settings::default()
            })
            .run()
            .unwrap()
            .termination
    };
    assert!(run(0.8 * bound).is_completed(), "T_s = 0.8 × {bound:e} s");
    assert!(run(1.25 * bound).is_failure(), "T_s = 1.25 × {bound:e} s");
    // The bound is far below a millisecond: 35 µs for the benchmark.
    assert!(bound < 5e-5, "{bound:e}");
}

#[test]
fn joint_inversions_zero_dynamics_are_the_locked_chains_vibration() {
    let chain = Chain::two_link_benchmark().unwrap();
    for theta2 in [0.0, 1.0, 2.5] {
        let z = joint_zero_dynamics(&chain, &[0.0, theta2]).unwrap();
        let f = natural_frequencies(&chain, &[0.0, theta2])
            .unwrap()
            .locked_hz;
        let mut imag: Vec<f64> = z
            .iter()
            .filter(|(_, im)| *im > 0.0)
            .map(|(_, im)| im / (2.0 * std::f64::consts::PI))
            .collect();
        imag.sort_by(f64::total_cmp);
        assert_eq!(
            (imag.len(), z.len()),
            (f.len(), 2 * f.len()),
            "one pair per mode"
        );
        for (a, b) in imag.iter().zip(&f) {
            assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
        }
        assert!(z.iter().all(|(re, _)| re.abs() < 1e-9));
    }
    // With modal damping every zero moves into the left half-plane.
    let damped = chain
        .with_link(0, chain.links()[0].with_modal_damping(0.2))
        .unwrap()
        .with_link(1, chain.links()[1].with_modal_damping(0.2))
        .unwrap();
    let z = joint_zero_dynamics(&damped, &[0.0, 1.0]).unwrap();
    assert!(z.iter().all(|(re, _)| *re < 0.0), "{z:?}");
}

/// The two-link benchmark's rigid chain (no modes) in a vertical plane.
fn rigid_in_gravity() -> Chain {
    Chain::two_link_benchmark()
        .unwrap()
        .rigid()
        .with_gravity(9.81)
        .unwrap()
}

#[test]
fn the_pd_with_gravity_compensation_holds_a_rigid_chain_exactly_against_gravity() {
    // At rest on θ_d the law's torque is g_r(θ_d), the chain's own gravity torque: the rigid
    // chain stays where it starts (no error to the rounding), while the same PD gains without
    // the compensation would leave e = (B̂ k_p)⁻¹ g (the test computes that offset for scale).
    // The law and the plant share the model's gravity terms, which the chain's energy tests
    // check independently; this test checks the law's use of them.
    let chain = rigid_in_gravity();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let hold = [0.3, 0.5];
    let motion = JointCycloidal::new(&hold, &hold, 1.0).unwrap();
    let g = Gains::de_luca_siciliano_1989();
    let mut law = ChainPd::new(&chain, g).unwrap();
    let sim = ChainSimulation::builder(&model, &mut law, &motion)
        .settings(Settings {
            duration: 2.0,
            ..Settings::default()
        })
        .run()
        .unwrap();
    assert!(sim.termination.is_completed());
    let mut gravity = [0.0; 2];
    model
        .generalized_forces(&hold, &[0.0; 2], &[0.0; 2], &mut gravity)
        .unwrap();
    let law = ChainPd::<f64>::new(&chain, g).unwrap();
    let offset_deg = (gravity[1] / (law.scale()[1] * g.kp())).abs().to_degrees();
    let m = sim.metrics();
    assert!(offset_deg > 1e-2, "gravity matters here: {offset_deg}°");
    assert!(
        m.max_joint_error_deg < 1e-9,
        "{:?} (uncompensated offset {offset_deg}°)",
        m.joint_error_deg
    );
}

#[test]
fn the_rigid_computed_torque_tracks_a_rigid_chain_in_gravity_to_the_sample_and_hold_error() {
    // PD + feedforward on a rigid chain is the exact computed torque: the error comes from the
    // zero-order hold alone, first order in T_s.
    let chain = rigid_in_gravity();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let motion = JointCycloidal::new(&[0.0, 0.0], &[FRAC_PI_2, -FRAC_PI_2], 2.0).unwrap();
    let run = |ts: f64| {
        let mut law = ChainPdFeedforward::new(&chain, Gains::de_luca_siciliano_1989()).unwrap();
        let sim = ChainSimulation::builder(&model, &mut law, &motion)
            .settings(Settings {
                duration: 2.5,
                sample_time: ts,
                ..Settings::default()
            })
            .run()
            .unwrap();
        assert!(sim.termination.is_completed());
        sim.metrics().max_joint_error_deg
    };
    let (coarse, fine) = (run(1e-3), run(2.5e-4));
    assert!(coarse < 0.05, "{coarse}°");
    let ratio = coarse / fine;
    assert!(
        (3.5..4.5).contains(&ratio),
        "{coarse}° at 1 ms, {fine}° at 0.25 ms"
    );
}

#[test]
fn an_observer_sees_every_sample_and_can_stop_a_chain_run() {
    use flexarm_sim::Flow;
    use flexarm_sim::chain::ChainSample;
    let chain = Chain::two_link_benchmark().unwrap();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let motion = JointCycloidal::new(&[0.0, 0.0], &[FRAC_PI_2; 2], 8.0).unwrap();
    let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
    let mut seen = Vec::new();
    let mut watch = |s: &ChainSample<'_, f64>| {
        seen.push((s.k, s.t, s.state[1], s.torques[1], s.reference.theta[1]));
        if s.state[1] > std::f64::consts::FRAC_PI_4 {
            Flow::Stop
        } else {
            Flow::Continue
        }
    };
    let sim = ChainSimulation::builder(&model, &mut law, &motion)
        .observer(&mut watch)
        .settings(Settings {
            duration: 10.0,
            ..Settings::default()
        })
        .run()
        .unwrap();
    let stop = match sim.termination {
        flexarm_sim::Termination::StoppedByObserver { time } => time,
        other => panic!("{other:?}"),
    };
    // The elbow's reference reaches 45° at 4 s (half the cycloid); the joint follows within
    // the sample-and-hold error, so the stop comes within a few samples of 4 s.
    assert!((stop - 4.0).abs() < 0.01, "stopped at {stop}");
    // Every sample was seen once, in order, with what the record holds.
    assert_eq!(seen.len(), sim.stats.samples);
    assert_eq!(sim.record.len(), seen.len());
    for (k, (i, t, th2, u2, r2)) in seen.iter().enumerate() {
        assert_eq!((*i, *t), (k, sim.record.t[k]));
        assert_eq!(*th2, sim.record.state(k)[1]);
        assert_eq!(*u2, sim.record.torque(k)[1]);
        assert_eq!(*r2, sim.record.reference(k)[1]);
    }
    assert!(
        seen[seen.len() - 2].2 <= std::f64::consts::FRAC_PI_4
            && seen[seen.len() - 1].2 > std::f64::consts::FRAC_PI_4
    );
}

/// A user's chain plant that forwards the model and implements only the three required
/// methods of `ChainKinematics` (the defaults supply `tip_position` and
/// `tip_deflections_into`), optionally with one tip deflection too many.
struct UserChain {
    model: FlexibleChain<f64>,
    extra_deflection: bool,
}

impl flexarm_dynamics::MultiPlant<f64> for UserChain {
    fn state_dim(&self) -> usize {
        self.model.state_dim()
    }
    fn inputs(&self) -> usize {
        self.model.links()
    }
    fn rhs_inputs(&self, t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        self.model.rhs_inputs(t, x, u, dx);
    }
    fn kinematics(&self) -> Option<&dyn flexarm_dynamics::ChainKinematics<f64>> {
        Some(self)
    }
}

impl flexarm_dynamics::ChainKinematics<f64> for UserChain {
    fn link_lengths(&self) -> Vec<f64> {
        flexarm_dynamics::ChainKinematics::link_lengths(&self.model)
    }
    fn joint_positions(&self, x: &[f64]) -> Vec<[f64; 2]> {
        flexarm_dynamics::ChainKinematics::joint_positions(&self.model, x)
    }
    fn tip_deflections(&self, x: &[f64]) -> Vec<f64> {
        let mut w = flexarm_dynamics::ChainKinematics::tip_deflections(&self.model, x);
        if self.extra_deflection {
            w.push(0.0);
        }
        w
    }
}

/// The trait's default `tip_position` and `tip_deflections_into` (through the allocating
/// methods) record the same run as the model's own overrides, bit for bit; kinematics that
/// disagree with themselves are refused before the run.
#[test]
fn a_user_chain_with_only_the_required_kinematics_records_the_same_run() {
    use flexarm_dynamics::MultiPlant as _;
    let chain = Chain::two_link_benchmark().unwrap();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let motion = JointCycloidal::new(&[0.0, 0.0], &[FRAC_PI_2; 2], 8.0).unwrap();
    let settings = Settings {
        duration: 2.0,
        ..Settings::default()
    };
    let run = |plant: &dyn flexarm_dynamics::MultiPlant<f64>| {
        let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
        ChainSimulation::builder(plant, &mut law, &motion)
            .settings(settings)
            .run()
    };
    let own = run(&model).unwrap();
    let user = UserChain {
        model: model.clone(),
        extra_deflection: false,
    };
    assert_eq!(user.inputs(), 2);
    let theirs = run(&user).unwrap();
    assert_eq!(own.record.len(), 2001);
    assert_eq!(own.record, theirs.record);
    // The tip moved (the comparison is not of two empty columns).
    assert!(own.record.tip.last().unwrap()[1] > 0.1);
    let broken = UserChain {
        model: model.clone(),
        extra_deflection: true,
    };
    match run(&broken) {
        Err(flexarm_sim::SimError::KinematicsMismatch {
            lengths: 2,
            points: 3,
            deflections: 3,
        }) => {}
        other => panic!("{:?}", other.map(|s| s.termination)),
    }
}

/// A plant that counts its own evaluations and declares a work per evaluation.
struct Costly {
    model: FlexibleChain<f64>,
    work: f64,
    calls: std::cell::Cell<u64>,
}

impl flexarm_dynamics::MultiPlant<f64> for Costly {
    fn state_dim(&self) -> usize {
        self.model.state_dim()
    }
    fn inputs(&self) -> usize {
        self.model.links()
    }
    fn rhs_inputs(&self, t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        self.calls.set(self.calls.get() + 1);
        self.model.rhs_inputs(t, x, u, dx);
    }
    fn evaluation_work(&self) -> f64 {
        self.work
    }
}

/// The budget runs out inside a hold interval: the plant is not evaluated once more than the
/// budget allows, and the run ends at that interval's start with the state the plant really
/// reached there (the same, bit for bit, as an unlimited run's at that sample), not one
/// advanced by the integrator after the budget was spent. A plant's declared work per
/// evaluation divides the default budget.
#[test]
fn a_chain_runs_budget_stops_it_inside_an_interval_at_the_last_state_reached() {
    let chain = Chain::two_link_benchmark().unwrap();
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let motion = JointCycloidal::new(&[0.0, 0.0], &[FRAC_PI_2; 2], 8.0).unwrap();
    let run = |plant: &dyn flexarm_dynamics::MultiPlant<f64>, settings: Settings| {
        let mut law = ChainJointInversion::new(model.clone(), Gains::de_luca_siciliano_1989());
        ChainSimulation::builder(plant, &mut law, &motion)
            .settings(settings)
            .run()
            .unwrap()
    };
    let short = Settings {
        duration: 0.2,
        ..Settings::default()
    };
    let full = run(&model, short);
    assert!(matches!(
        full.termination,
        flexarm_sim::Termination::Completed
    ));
    // 1 001 evaluations, at about 13 per 1 ms interval on this move: the budget runs out
    // inside an interval unless it happens to end one (then the next interval's first call
    // is refused), either way before the plant is called a 1 002nd time.
    for (settings, work, limit) in [
        (
            Settings {
                max_rhs_evaluations: Some(1_001),
                ..short
            },
            12.0,
            1_001,
        ),
        (short, flexarm_sim::settings::DEFAULT_WORK / 1_001.0, 1_001),
    ] {
        let plant = Costly {
            model: model.clone(),
            work,
            calls: std::cell::Cell::new(0),
        };
        let cut = run(&plant, settings);
        let t = match cut.termination {
            flexarm_sim::Termination::BudgetExceeded { time, limit: l } => {
                assert_eq!(l, limit);
                time
            }
            other => panic!("{other:?}"),
        };
        assert_eq!(plant.calls.get(), limit);
        assert_eq!(cut.stats.rhs_evaluations, limit);
        let k = cut.record.len() - 1;
        assert_eq!(cut.record.t[k], t);
        let j = (t / 1e-3).round() as usize;
        assert!(j > 10 && j < 190, "stopped at {t}");
        assert_eq!(full.record.t[j], t);
        assert_eq!(cut.record.state(k), full.record.state(j));
        assert_eq!(cut.record.torque(k), full.record.torque(j));
        // The samples before are the unlimited run's too, and none is repeated.
        assert_eq!(cut.record.t[..], full.record.t[..=j]);
    }
    // Recording every 7th sample, the sample the run ends at is recorded once, after the
    // last multiple of 7 before it (or as that multiple, when it is one).
    for limit in [1_001, 1_200, 1_500] {
        let cut = run(
            &model,
            Settings {
                max_rhs_evaluations: Some(limit),
                record_every: 7,
                ..short
            },
        );
        let t = match cut.termination {
            flexarm_sim::Termination::BudgetExceeded { time, .. } => time,
            other => panic!("{other:?}"),
        };
        let j = (t / 1e-3).round() as usize;
        let ks: Vec<usize> = cut
            .record
            .t
            .iter()
            .map(|t| (t / 1e-3).round() as usize)
            .collect();
        let mut want: Vec<usize> = (0..=j).step_by(7).collect();
        if j % 7 != 0 {
            want.push(j);
        }
        assert_eq!(ks, want, "limit {limit}");
        let k = cut.record.len() - 1;
        assert_eq!(cut.record.state(k), full.record.state(j));
    }
}
