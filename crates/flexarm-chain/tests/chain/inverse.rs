//! Inverse dynamics against forward dynamics: the two must undo each other.

use crate::common::{Lcg, three_links};
use flexarm_chain::FlexibleChain;

/// Joint angles within ±1 rad and rates ±1 rad/s; modal amplitudes ±0.01 and their rates ±0.1
/// (tip deflections of a few per cent of the links).
fn state(rng: &mut Lcg, n: usize, dof: usize) -> (Vec<f64>, Vec<f64>) {
    let mut q = rng.vec(dof, 0.01);
    let mut qd = rng.vec(dof, 0.1);
    for i in 0..n {
        q[i] *= 100.0;
        qd[i] *= 10.0;
    }
    (q, qd)
}

#[test]
fn generalized_forces_of_the_forward_accelerations_are_the_joint_torques() {
    let mut rng = Lcg(21);
    let chain = three_links(9.81);
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let (n, dof) = (chain.len(), chain.dof());
    for _ in 0..20 {
        let (q, qd) = state(&mut rng, n, dof);
        let tau = rng.vec(n, 2.0);
        let qdd = model.accelerations(&q, &qd, &tau).unwrap();
        let mut f = vec![0.0; dof];
        model
            .generalized_forces(&q, &qd, qdd.as_slice(), &mut f)
            .unwrap();
        // The forces are sums of terms as large as the elastic ones (|Kδ| ≈ 10): 1e-12 of them.
        let h = model.terms(&q, &qd).unwrap().bias.amax().max(1.0);
        for (i, fi) in f.iter().enumerate() {
            let want = if i < n { tau[i] } else { 0.0 };
            assert!(
                (fi - want).abs() < 1e-12 * h,
                "Q[{i}] = {fi}, expected {want}"
            );
        }
    }
}

#[test]
fn joint_inversion_torques_give_the_asked_joint_accelerations() {
    let mut rng = Lcg(8);
    let chain = three_links(9.81);
    let model = FlexibleChain::<f64>::new(&chain).unwrap();
    let (n, dof) = (chain.len(), chain.dof());
    for _ in 0..20 {
        let (q, qd) = state(&mut rng, n, dof);
        let a = rng.vec(n, 5.0);
        let mut tau = vec![0.0; n];
        model
            .joint_inversion_torques(&q, &qd, &a, &mut tau)
            .unwrap();
        let qdd = model.accelerations(&q, &qd, &tau).unwrap();
        // θ̈ comes out of a solve with B: 1e-12 of the forces' size, times ‖B⁻¹‖ (the chain's
        // smallest joint inertias are 1e-4 of its largest).
        let t = model.terms(&q, &qd).unwrap();
        let inv = t.inertia.clone().try_inverse().unwrap().amax();
        let bound = 1e-12 * t.bias.amax().max(1.0) * inv;
        for i in 0..n {
            assert!(
                (qdd[i] - a[i]).abs() < bound,
                "θ̈[{i}] = {}, asked {} (bound {bound:e})",
                qdd[i],
                a[i]
            );
        }
    }
}
