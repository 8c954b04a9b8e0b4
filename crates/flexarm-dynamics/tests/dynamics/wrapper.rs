//! A user's plant wrapper that overrides only `rhs` keeps everything else of the inner plant:
//! the kinematics, the breakpoints and the exponential integrator's data (the hub-driven arm
//! and its hub torque), compared against the inner plant directly.

use flexarm_dynamics::wrappers::{PayloadChange, TorqueSaturation};
use flexarm_dynamics::{Arm, FlexibleArm, Plant, PlantWrapper, Scalar};
use std::cell::Cell;

/// Counts the right-hand side evaluations and forwards them; nothing else is written.
struct Counting<P> {
    inner: P,
    calls: Cell<usize>,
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

type Inner = TorqueSaturation<PayloadChange<FlexibleArm<f64>>>;

/// A saturated arm that grasps a heavier payload at 1 s (same shapes before and after).
fn inner() -> Inner {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let light = FlexibleArm::<f64>::new(&arm).unwrap();
    let beam = arm.beam().with_payload_scaled(4.0).unwrap();
    let heavy = FlexibleArm::with_shapes(&arm.with_beam(beam), light.shapes().clone()).unwrap();
    let grasp = PayloadChange::new(light, heavy, 1.0).unwrap();
    TorqueSaturation::new(grasp, 2.0).unwrap()
}

fn same_arm(a: Option<&FlexibleArm<f64>>, b: Option<&FlexibleArm<f64>>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => std::ptr::eq(a, b),
        _ => false,
    }
}

#[test]
fn a_wrapper_overriding_only_rhs_keeps_the_rest_of_the_inner_plant() {
    let user = Counting {
        inner: inner(),
        calls: Cell::new(0),
    };
    let inner: &Inner = &user.inner;
    let (plant, inner): (&dyn Plant<f64>, &dyn Plant<f64>) = (&user, inner);

    assert_eq!(plant.state_dim(), inner.state_dim());
    assert_eq!(plant.breakpoints(), inner.breakpoints());
    assert_eq!(plant.breakpoints(), &[1.0]);
    assert_eq!(plant.transforms_torque(), inner.transforms_torque());

    let (k, ki) = (plant.kinematics().unwrap(), inner.kinematics().unwrap());
    assert_eq!(k.length(), ki.length());
    assert_eq!(k.modes(), ki.modes());
    for eta in [0.0, 1.3, 4.0] {
        assert_eq!(
            k.deflection_row(eta).unwrap(),
            ki.deflection_row(eta).unwrap()
        );
        assert_eq!(k.output_row(eta).unwrap(), ki.output_row(eta).unwrap());
    }

    let x = [0.1, 0.01, -0.002, 0.5, 0.03, 0.1];
    for t in [0.0, 1.5] {
        // The segment switch reaches the payload change through both wrappers.
        plant.enter_segment(t);
        assert!(same_arm(plant.hub_driven_arm(), inner.hub_driven_arm()));
        for u in [-5.0, 0.7, 5.0] {
            assert_eq!(
                plant.hub_torque(t, x[0], x[3], u),
                inner.hub_torque(t, x[0], x[3], u)
            );
            assert_eq!(
                plant.applied_torque(t, &x, u),
                inner.applied_torque(t, &x, u)
            );
            let (mut dx, mut dxi) = ([0.0; 6], [0.0; 6]);
            plant.rhs(t, &x, u, &mut dx);
            inner.rhs(t, &x, u, &mut dxi);
            assert_eq!(dx, dxi);
        }
    }
    // The override ran, and it is the only rhs the wrapper has.
    assert_eq!(user.calls.get(), 6);
    // After the grasp the active arm is the heavy one.
    let heavy = plant.hub_driven_arm().unwrap();
    assert!(heavy.arm().beam().payload_mass() > 0.009);
}

#[test]
fn a_boxed_plant_forwards_everything() {
    let boxed: Box<dyn Plant<f64>> = Box::new(inner());
    // With `PlantWrapper` in scope, call through `Plant` (here a `&dyn Plant` of the box).
    let boxed: &dyn Plant<f64> = &boxed;
    let direct = inner();
    assert_eq!(boxed.state_dim(), Plant::<f64>::state_dim(&direct));
    assert_eq!(boxed.breakpoints(), Plant::<f64>::breakpoints(&direct));
    assert!(boxed.kinematics().is_some() && boxed.hub_driven_arm().is_some());
    assert!(boxed.transforms_torque());
    assert_eq!(boxed.hub_torque(0.0, 0.0, 0.0, 9.0), 2.0);
}
