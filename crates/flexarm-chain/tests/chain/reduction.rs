//! A one-link chain is the one-link model of `flexarm-dynamics`.

use crate::common::{Lcg, rk4_step};
use flexarm_chain::{Chain, FlexibleChain};
use flexarm_dynamics::{Arm, FlexibleArm};

/// The paper's benchmark arm with m modes and damping c, and the same arm as a one-link chain.
fn pair(m: usize, c: f64) -> (FlexibleArm<f64>, FlexibleChain<f64>) {
    let arm = Arm::de_luca_siciliano_1989()
        .unwrap()
        .with_modes(m)
        .with_modal_damping(c)
        .unwrap();
    let chain = Chain::one_link(&arm).unwrap();
    (
        FlexibleArm::new(&arm).unwrap(),
        FlexibleChain::new(&chain).unwrap(),
    )
}

#[test]
fn a_one_link_chains_inertia_and_accelerations_are_the_one_link_models() {
    let mut rng = Lcg(7);
    for m in [1, 2, 4] {
        let (arm, chain) = pair(m, 0.2);
        for _ in 0..20 {
            let q = rng.vec(m + 1, 0.3);
            let qd = rng.vec(m + 1, 2.0);
            let u = 5.0 * rng.next();
            let b_arm = arm.inertia(&q[1..]);
            let b_chain = chain.inertia(&q).unwrap();
            let scale = b_arm.amax();
            assert!(
                (&b_arm - &b_chain).amax() < 1e-13 * scale,
                "m = {m}: B differs by {:e}",
                (&b_arm - &b_chain).amax()
            );
            let x: Vec<f64> = q.iter().chain(&qd).copied().collect();
            let a_arm = arm.forward_dynamics(&x, u);
            let a_chain = chain.accelerations(&q, &qd, &[u]).unwrap();
            let mut expected = vec![a_arm.theta_ddot];
            expected.extend(a_arm.delta_ddot.iter());
            let size = expected.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (e, g) in expected.iter().zip(a_chain.iter()) {
                assert!((e - g).abs() < 1e-11 * size, "m = {m}: q̈ {g} vs {e}");
            }
        }
    }
}

#[test]
fn a_one_link_chains_trajectory_is_the_one_link_models_to_1e_10() {
    // A PD-driven 2 s move with damped modes, both models stepped by the same RK4.
    let (arm, chain) = pair(3, 0.2);
    let n = arm.state_dim();
    let torque = |x: &[f64]| 60.0 * (1.0 - x[0]) - 20.0 * x[4];
    let f_arm = |x: &[f64], dx: &mut [f64]| {
        use flexarm_dynamics::Plant;
        arm.rhs(0.0, x, torque(x), dx)
    };
    let f_chain = |x: &[f64], dx: &mut [f64]| chain.rhs(x, &[torque(x)], dx);
    let (mut xa, mut xc) = (vec![0.0; n], vec![0.0; n]);
    xa[1] = 1e-3;
    xc[1] = 1e-3;
    let mut worst = 0.0f64;
    for _ in 0..4000 {
        rk4_step(&f_arm, &mut xa, 5e-4);
        rk4_step(&f_chain, &mut xc, 5e-4);
        for (a, c) in xa.iter().zip(&xc) {
            worst = worst.max((a - c).abs());
        }
    }
    // θ reached 1 rad and the rates are O(1): 1e-10 is about a thousand roundings.
    assert!(xa[0] > 0.5, "the move happened: θ = {}", xa[0]);
    assert!(worst < 1e-10, "largest state difference {worst:e}");
}
