//! The composable simulator: plant wrappers against the bare plant and against energy balance,
//! observers, other scalar types, spillover plants and closure-built sweeps.

use flexarm_control::{
    Controller, Cycloidal, Gains, InversionOptions, JointInversion, Pd, Reference,
};
use flexarm_dynamics::wrappers::{HubFriction, PayloadChange, TorqueSaturation};
use flexarm_dynamics::{Arm, ArmKinematics, ArmState, FlexibleArm, Plant};
use flexarm_sim::sweep::{CustomSweep, SweepRow};
use flexarm_sim::{Flow, Sample, Settings, Simulation, Solver, Termination};
use num_dual::Dual64;

fn arm() -> Arm {
    Arm::de_luca_siciliano_1989().unwrap()
}

fn model() -> FlexibleArm<f64> {
    FlexibleArm::new(&arm()).unwrap()
}

fn joint_inversion(model: &FlexibleArm<f64>) -> JointInversion<f64> {
    JointInversion::closed_loop(
        model,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap()
}

fn settings(duration: f64, solver: Solver) -> Settings {
    Settings {
        duration,
        solver,
        ..Settings::default()
    }
}

const DOP853: Solver = Solver::Dop853 {
    rtol: 1e-12,
    atol: 1e-14,
};

#[test]
fn wrappers_switched_off_reproduce_the_bare_plant() {
    let m = model();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let s = settings(2.5, Solver::default());
    let bare = Simulation::builder(&m, &mut joint_inversion(&m), &reference)
        .settings(s)
        .run()
        .unwrap();
    let saturated = TorqueSaturation::new(m.clone(), 1e9).unwrap();
    let frictionless = HubFriction::new(m.clone(), 0.0, 0.0, 1e-3).unwrap();
    let same_payload = PayloadChange::new(m.clone(), m.clone(), 1.0).unwrap();
    let plants: [&dyn Plant<f64>; 3] = [&saturated, &frictionless, &same_payload];
    for p in plants {
        let sim = Simulation::builder(p, &mut joint_inversion(&m), &reference)
            .settings(s)
            .run()
            .unwrap();
        assert_eq!(sim.record.state, bare.record.state);
        assert_eq!(sim.record.torque, bare.record.torque);
    }
}

#[test]
fn saturation_bounds_the_applied_torque_and_passes_it_inside() {
    let m = model();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let limit = 2.0; // the unsaturated law peaks near 2.94 ft·lb
    let plant = TorqueSaturation::new(m.clone(), limit).unwrap();
    let sim = Simulation::builder(&plant, &mut joint_inversion(&m), &reference)
        .settings(settings(4.0, Solver::default()))
        .run()
        .unwrap();
    let r = &sim.record;
    assert_eq!(r.torque_applied.len(), r.len());
    let mut clipped = 0;
    for (u, ua) in r.torque.iter().zip(&r.torque_applied) {
        assert!(ua.abs() <= limit, "{ua}");
        if u.abs() <= limit {
            assert_eq!(u, ua);
        } else {
            assert_eq!(*ua, limit.copysign(*u));
            clipped += 1;
        }
    }
    assert!(clipped > 10, "the limit must be active: {clipped} samples");
}

/// An arm plant with three extra states integrating the power terms of the energy balance:
/// W_in = ∫ u θ̇, W_f = ∫ τ_f θ̇ (hub friction), W_d = ∫ δ̇ᵀFδ̇ (modal damping).
struct PowerMeter {
    plant: HubFriction<FlexibleArm<f64>>,
}

impl Plant<f64> for PowerMeter {
    fn state_dim(&self) -> usize {
        self.plant.state_dim() + 3
    }
    fn rhs(&self, t: f64, x: &[f64], u: f64, dx: &mut [f64]) {
        let n = self.plant.state_dim();
        self.plant.rhs(t, &x[..n], u, &mut dx[..n]);
        let s = ArmState::new(&x[..n]);
        let f = self.plant.inner().damping();
        dx[n] = u * s.theta_dot();
        dx[n + 1] = self.plant.friction_torque(s.theta_dot()) * s.theta_dot();
        dx[n + 2] = s
            .delta_dot()
            .iter()
            .zip(f.iter())
            .map(|(d, f)| f * d * d)
            .sum::<f64>();
    }
    fn kinematics(&self) -> Option<&dyn ArmKinematics<f64>> {
        self.plant.kinematics()
    }
}

#[test]
fn friction_and_damping_close_the_energy_balance() {
    let damped = FlexibleArm::new(&arm().with_modal_damping(0.2).unwrap()).unwrap();
    let plant = PowerMeter {
        plant: HubFriction::new(damped.clone(), 0.05, 0.03, 2e-3).unwrap(),
    };
    let reference = Cycloidal::de_luca_siciliano_1989();
    let mut law = Pd::new(&damped, Gains::de_luca_siciliano_1989());
    let mut x0 = vec![0.0; 9];
    x0[1] = 0.01; // an initial deflection, so that damping works from the start
    let sim = Simulation::builder(&plant, &mut law, &reference)
        .initial_state(&x0)
        .settings(settings(3.0, DOP853))
        .run()
        .unwrap();
    let e0 = damped.energy(&x0[..6]);
    let (mut worst, mut friction_work) = (0.0f64, 0.0f64);
    for k in 0..sim.record.len() {
        let x = sim.record.state_at(k).unwrap();
        let e = damped.energy(&x[..6]);
        let balance = e - e0 - (x[6] - x[7] - x[8]);
        worst = worst.max(balance.abs());
        friction_work = x[7];
    }
    assert!(
        friction_work > 1e-3,
        "friction must dissipate: {friction_work}"
    );
    assert!(
        worst < 1e-9 * (e0 + friction_work),
        "energy balance off by {worst:e}"
    );
}

#[test]
fn an_observer_stops_the_run_normally_with_the_partial_record() {
    let m = model();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let mut seen = 0usize;
    let mut stop_at_45 = |s: &Sample<'_, f64>| {
        seen += 1;
        if s.state[0] > std::f64::consts::FRAC_PI_4 {
            Flow::Stop
        } else {
            Flow::Continue
        }
    };
    let sim = Simulation::builder(&m, &mut joint_inversion(&m), &reference)
        .observer(&mut stop_at_45)
        .run()
        .unwrap();
    let Termination::StoppedByObserver { time: t_stop } = sim.termination else {
        panic!("expected a stop by the observer, got {:?}", sim.termination);
    };
    // The cycloid passes 45° at T/2 = 1 s by symmetry.
    assert!((t_stop - 1.0).abs() < 2e-3, "{t_stop}");
    assert_eq!(sim.record.len(), seen);
    assert_eq!(*sim.record.t.last().unwrap(), t_stop);
    assert!(sim.record.theta.last().unwrap() > &std::f64::consts::FRAC_PI_4);
}

#[test]
fn f32_simulation_matches_f64() {
    let reference = Cycloidal::de_luca_siciliano_1989();
    let rk4 = settings(4.0, Solver::Rk4 { substeps: 1 });
    let m64 = model();
    let s64 = Simulation::builder(&m64, &mut joint_inversion(&m64), &reference)
        .settings(rk4)
        .run()
        .unwrap();
    let m32 = FlexibleArm::<f32>::new(&arm()).unwrap();
    let mut law32 = JointInversion::closed_loop(
        &m32,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap();
    let s32 = Simulation::builder(&m32, &mut law32, &reference)
        .settings(rk4)
        .run()
        .unwrap();
    let worst = s64
        .record
        .theta
        .iter()
        .zip(&s32.record.theta)
        .map(|(a, b)| (a - f64::from(*b)).abs())
        .fold(0.0, f64::max);
    assert!(worst.to_degrees() < 1e-4, "{} deg", worst.to_degrees());
    // Dop853 (ode_solvers, f64 vectors) is refused for f32.
    let dop853 = Solver::Dop853 {
        rtol: 1e-9,
        atol: 1e-12,
    };
    let err = Simulation::builder(&m32, &mut law32, &reference)
        .settings(settings(1.0, dop853))
        .run()
        .unwrap_err();
    assert!(err.to_string().contains("f64 only"), "{err}");
}

#[test]
fn dual_simulation_differentiates_with_respect_to_the_initial_angle() {
    let reference = Cycloidal::de_luca_siciliano_1989();
    let rk4 = settings(1.5, Solver::Rk4 { substeps: 2 });
    let theta0 = 0.01;
    let dual = FlexibleArm::<Dual64>::new(&arm()).unwrap();
    let mut law = JointInversion::closed_loop(
        &dual,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )
    .unwrap();
    let mut x0 = vec![Dual64::from(0.0); 6];
    x0[0] = Dual64::new(theta0, 1.0);
    let sd = Simulation::builder(&dual, &mut law, &reference)
        .initial_state(&x0)
        .settings(rk4)
        .run()
        .unwrap();
    let m = model();
    let run = |th: f64| {
        let mut x = vec![0.0; 6];
        x[0] = th;
        Simulation::builder(&m, &mut joint_inversion(&m), &reference)
            .initial_state(&x)
            .settings(rk4)
            .run()
            .unwrap()
    };
    let h = 1e-6;
    let (plus, minus) = (run(theta0 + h), run(theta0 - h));
    let mut checked = 0;
    for k in (0..sd.record.len()).step_by(50) {
        for (d, p, q) in [
            (
                sd.record.theta[k],
                plus.record.theta[k],
                minus.record.theta[k],
            ),
            (
                sd.record.tip_x[k],
                plus.record.tip_x[k],
                minus.record.tip_x[k],
            ),
            (
                sd.record.torque[k],
                plus.record.torque[k],
                minus.record.torque[k],
            ),
        ] {
            let fd = (p - q) / (2.0 * h);
            let scale = fd.abs().max(1e-3);
            assert!(
                (d.eps - fd).abs() < 1e-6 * scale.max(1.0),
                "k = {k}: dual {} vs finite difference {fd}",
                d.eps
            );
            checked += 1;
        }
    }
    assert!(checked > 50);
    // In continuous time the error decays as e^{-50 t}(1 + 50 t) (the double pole at -50);
    // the 1 ms hold changes that by a few per cent: dθ/dθ₀ at 0.05 s.
    let k = 50;
    let expected = (-2.5f64).exp() * 3.5;
    let got = sd.record.theta[k].eps;
    assert!((got / expected - 1.0).abs() < 0.05, "{got} vs {expected}");
}

#[test]
fn a_plant_with_more_modes_is_measured_in_the_controllers_modes() {
    let m = model();
    let big = FlexibleArm::with_shapes(
        &arm().with_modes(6),
        flexarm_dynamics::modes::ModeShapes::for_beam(arm().beam(), arm().basis(), 6).unwrap(),
    )
    .unwrap();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let mut seen = Vec::new();
    let mut watch = |s: &Sample<'_, f64>| {
        seen.push((s.measurement.to_vec(), s.state.to_vec()));
        Flow::Continue
    };
    let sim = Simulation::builder(&big, &mut joint_inversion(&m), &reference)
        .settings(settings(0.3, Solver::default()))
        .observer(&mut watch)
        .run()
        .unwrap();
    assert_eq!(sim.record.modes(), 6);
    for (y, x) in &seen {
        assert_eq!(y.len(), 6);
        assert_eq!(&y[..3], &x[..3]);
        assert_eq!(&y[3..], &x[7..10]);
    }
}

/// A user's law: PD on θ plus a gain on the tip rate.
struct TipRate {
    b_hat: f64,
    kw: f64,
    tip: Vec<f64>,
}

impl Controller<f64> for TipRate {
    fn torque(&mut self, _t: f64, x: &[f64], r: &Reference<f64>) -> f64 {
        let s = ArmState::new(x);
        let w_dot: f64 = self.tip.iter().zip(s.delta_dot()).map(|(p, d)| p * d).sum();
        self.b_hat * (r.y_ddot + 100.0 * (r.y_dot - s.theta_dot()) + 2500.0 * (r.y - s.theta()))
            + self.kw * w_dot
    }
}

#[test]
fn a_closure_sweep_of_a_custom_law_equals_single_runs() {
    let m = model();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let s = settings(1.0, Solver::default());
    let build = |kw: f64| -> Result<(FlexibleArm<f64>, TipRate), flexarm_sim::SimError> {
        let model = model();
        let law = TipRate {
            b_hat: model.b11(&[0.0, 0.0]),
            kw,
            tip: model.tip_values().iter().copied().collect(),
        };
        Ok((model, law))
    };
    let values = vec![-4.0, -2.0, 0.0, 2.0];
    let rows = CustomSweep::new(values.clone(), &reference)
        .settings(s)
        .threads(2)
        .run(build)
        .unwrap();
    for (i, &kw) in values.iter().enumerate() {
        let (plant, mut law) = build(kw).unwrap();
        let single = Simulation::builder(&plant, &mut law, &reference)
            .settings(s)
            .run();
        assert_eq!(rows[i], SweepRow::from_result(i, kw, single));
    }
    // The tip-rate gain changes the result (so the rows are not trivially equal).
    assert_ne!(rows[0].metrics, rows[2].metrics);
    let _ = m;
}

/// A plant that is not an arm: a rigid hub with a motor lag, J θ̈ = τ − b θ̇, T τ̇ = u − τ.
struct LaggedHub;

impl Plant<f64> for LaggedHub {
    fn state_dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, x: &[f64], u: f64, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = (x[2] - 0.5 * x[1]) / 2.0;
        dx[2] = (u - x[2]) / 0.01;
    }
}

#[test]
fn a_plant_that_is_not_an_arm_simulates_and_records_its_state() {
    let reference = Cycloidal::de_luca_siciliano_1989();
    let mut pd = |_t: f64, x: &[f64], r: &Reference<f64>| 200.0 * (r.y - x[0]) - 40.0 * x[1];
    struct Closure<F>(F);
    impl<F: FnMut(f64, &[f64], &Reference<f64>) -> f64> Controller<f64> for Closure<F> {
        fn torque(&mut self, t: f64, x: &[f64], r: &Reference<f64>) -> f64 {
            (self.0)(t, x, r)
        }
    }
    let mut law = Closure(&mut pd);
    let sim = Simulation::builder(&LaggedHub, &mut law, &reference)
        .settings(settings(3.0, DOP853))
        .run()
        .unwrap();
    let r = &sim.record;
    assert_eq!(r.layout.modes, None);
    assert_eq!(r.state.len(), 3 * r.len());
    assert!(r.tip_x.is_empty() && r.theta_dot.is_empty());
    assert_eq!(r.output, r.theta);
    // The hub follows the move (PD on a lagged rigid hub): within a few degrees at the end.
    let end = r.state_at(r.len() - 1).unwrap();
    assert!(
        (end[0] - std::f64::consts::FRAC_PI_2).abs() < 0.05,
        "{end:?}"
    );
    let m = sim.metrics();
    assert!(m.max_tip_x_error.is_none());
    let csv = flexarm_sim::io::trajectory_csv(&sim);
    assert!(
        csv.starts_with("t,output,output_ref,torque,x_1,x_2,x_3\n"),
        "{}",
        &csv[..60]
    );
}

#[test]
fn a_payload_change_inside_a_sample_is_integrated_up_to_its_time() {
    let m = model();
    let reference = Cycloidal::de_luca_siciliano_1989();
    let s = settings(2.5, DOP853);
    let bare = Simulation::builder(&m, &mut joint_inversion(&m), &reference)
        .settings(s)
        .run()
        .unwrap();
    // The same plant on both sides of t = 1.0004 s: the integration restarts there, so the run
    // equals the bare one to the solver's tolerance (not bit for bit).
    let same = PayloadChange::new(m.clone(), m.clone(), 1.0004).unwrap();
    let split = Simulation::builder(&same, &mut joint_inversion(&m), &reference)
        .settings(s)
        .run()
        .unwrap();
    assert!(split.stats.solver_steps > bare.stats.solver_steps);
    let worst = split
        .record
        .state
        .iter()
        .zip(&bare.record.state)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst:e}");
    // A heavier payload from 1.0004 s on: identical before, different after.
    let heavy_arm = arm().with_beam(arm().beam().with_payload_scaled(3.0).unwrap());
    let heavy = FlexibleArm::with_shapes(&heavy_arm, m.shapes().clone()).unwrap();
    let grasp = PayloadChange::new(m.clone(), heavy, 1.0004).unwrap();
    let g = Simulation::builder(&grasp, &mut joint_inversion(&m), &reference)
        .settings(s)
        .run()
        .unwrap();
    let n = 6;
    let k_switch = 1000; // t = 1.000 s, the last sample before the grasp
    assert_eq!(
        &g.record.state[..(k_switch + 1) * n],
        &split.record.state[..(k_switch + 1) * n]
    );
    assert!((g.record.tip_deflection[2000] - split.record.tip_deflection[2000]).abs() > 1e-4);
}
