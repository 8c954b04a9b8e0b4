//! The library's extension points as a user meets them: a closure is a controller (the same
//! run, bit for bit, as the law written as a struct), and a plant wrapper that overrides only
//! `rhs` keeps the exponential integrator (the same run as its inner plant's).

use flexarm::control::{Controller, Cycloidal, Reference};
use flexarm::dynamics::wrappers::HubFriction;
use flexarm::dynamics::{Arm, ArmState, FlexibleArm, Plant, PlantWrapper, Scalar};
use flexarm::sim::{Settings, Simulation, Solver};
use std::cell::Cell;

/// Rigid-model PD + feedforward with tip-rate feedback, as a struct.
struct TipRatePd {
    b_hat: f64,
    tip: Vec<f64>,
}

impl Controller<f64> for TipRatePd {
    fn torque(&mut self, _t: f64, x: &[f64], r: &Reference<f64>) -> f64 {
        let s = ArmState::new(x);
        let tip_rate: f64 = self.tip.iter().zip(s.delta_dot()).map(|(p, d)| p * d).sum();
        let (e, e_dot) = (r.y - s.theta(), r.y_dot - s.theta_dot());
        self.b_hat * (r.y_ddot + 100.0 * e_dot + 2500.0 * e) - 2.0 * tip_rate
    }
}

fn arm() -> FlexibleArm<f64> {
    FlexibleArm::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap()
}

#[test]
fn a_closure_controller_runs_bit_for_bit_as_the_same_law_as_a_struct() {
    let plant = arm();
    let trajectory = Cycloidal::de_luca_siciliano_1989();
    let (b_hat, tip) = (
        plant.b11(&[0.0, 0.0]),
        plant.tip_values().iter().copied().collect::<Vec<_>>(),
    );
    let mut closure = |_t: f64, x: &[f64], r: &Reference<f64>| {
        let s = ArmState::new(x);
        let tip_rate: f64 = tip.iter().zip(s.delta_dot()).map(|(p, d)| p * d).sum();
        let (e, e_dot) = (r.y - s.theta(), r.y_dot - s.theta_dot());
        b_hat * (r.y_ddot + 100.0 * e_dot + 2500.0 * e) - 2.0 * tip_rate
    };
    let by_closure = Simulation::builder(&plant, &mut closure, &trajectory)
        .run()
        .unwrap();
    let mut law = TipRatePd {
        b_hat,
        tip: tip.clone(),
    };
    let by_struct = Simulation::builder(&plant, &mut law, &trajectory)
        .run()
        .unwrap();
    assert!(by_struct.record.len() > 1000);
    assert_eq!(by_closure.record, by_struct.record);
    assert_eq!(
        by_closure.stats.rhs_evaluations,
        by_struct.stats.rhs_evaluations
    );
}

/// Counts the right-hand side evaluations; nothing else is written.
struct Counting<P> {
    inner: P,
    calls: Cell<u64>,
}

impl<P> PlantWrapper for Counting<P> {
    type Inner = P;
    fn inner(&self) -> &P {
        &self.inner
    }
    fn rhs<T: Scalar>(&self, t: T, x: &[T], u: T, dx: &mut [T])
    where
        P: Plant<T>,
    {
        self.calls.set(self.calls.get() + 1);
        self.inner.rhs(t, x, u, dx)
    }
}

#[test]
fn a_wrapper_overriding_only_rhs_keeps_the_exponential_integrator() {
    let trajectory = Cycloidal::de_luca_siciliano_1989();
    let settings = Settings {
        solver: Solver::DEFAULT_EXPONENTIAL,
        ..Settings::default()
    };
    let friction = || HubFriction::new(arm(), 0.05, 0.02, 1e-3).unwrap();
    let mut law = |_t: f64, x: &[f64], r: &Reference<f64>| {
        let s = ArmState::new(x);
        2500.0 * (r.y - s.theta()) + 100.0 * (r.y_dot - s.theta_dot())
    };
    let inner = friction();
    let direct = Simulation::builder(&inner, &mut law, &trajectory)
        .settings(settings)
        .run()
        .unwrap();
    let wrapped = Counting {
        inner: friction(),
        calls: Cell::new(0),
    };
    let through = Simulation::builder(&wrapped, &mut law, &trajectory)
        .settings(settings)
        .run()
        .unwrap();
    assert_eq!(through.solver, direct.solver);
    assert_eq!(through.record, direct.record);
    // The record still carries the arm's outputs (the kinematics were forwarded).
    assert!(through.record.modes() == 2 && through.metrics().max_tip_x_error.is_some());
}
